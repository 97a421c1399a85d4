//! The synthetic I-80 benchmark: labelled demonstrations cut from seeded reactive-traffic scenes
//! (IDM + MOBIL, so every lane change happens because the lane ahead is slow and the next lane has
//! a gap), standing in for NGSIM's uncongested and congested periods by several densities.
//!
//! Generation is deterministic in `(seed, config)`. Scene k is recorded with seed
//! `splitmix(seed, k)` at density `densities[(k / 3) % len]`; every third scene (k % 3 == 2) is a test
//! scene, so train and test share no scene time window. Candidate windows of each scene are taken
//! in a seeded random order, at most `max_per_scene` per skill, until every skill has its quota in
//! both splits.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::demo::{Demo, DemoSet, IntentDemo, Split, TIME_LIMIT_FACTOR};
use super::intent::intent_window;
use super::label::{windows, LabelRules, Skill, Window};
use super::ngsim::i80_road;
use crate::error::{DataFault, Error, Result};
use crate::sim::intent::IntentLaw;
use crate::sim::record::record_reactive_intents;
use crate::sim::road::Road;
use crate::sim::vehicle::VehicleClass;
use crate::sim::{SimConfig, SimRng};

/// Configuration of the synthetic benchmark; `SyntheticConfig::default()` with a seed is the
/// published I-80 benchmark (150 demonstrations, 50 per skill).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct SyntheticConfig {
    /// Seed of the whole dataset.
    pub seed: u64,
    /// Training demonstrations per skill (the paper's 50).
    pub per_skill: usize,
    /// Validation demonstrations per skill, from their own scenes (for tuning and training logs).
    pub validation_per_skill: usize,
    /// Test demonstrations per skill, from their own scenes (read by evaluation only).
    pub test_per_skill: usize,
    /// Traffic densities of the scenes (vehicles per km per lane), used in turn.
    pub densities: Vec<f64>,
    /// Recorded length of each scene (s).
    pub scene_seconds: f64,
    /// Largest number of demonstrations per skill taken from one scene.
    pub max_per_scene: usize,
    /// Give up after this many scenes.
    pub max_scenes: usize,
    /// Desired speeds of the drivers (m/s).
    pub speed_range: [f64; 2],
    /// Road geometry (I-80's by default).
    pub road: Road,
    /// Labelling rules.
    pub rules: LabelRules,
    /// Latent intents (the `i80-intent` benchmark): labels are the drivers' intents and windows
    /// are anchored on where they were drawn (`data::intent`); none for `i80-synthetic`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub intent: Option<IntentLaw>,
}

impl Default for SyntheticConfig {
    fn default() -> Self {
        SyntheticConfig {
            seed: 1,
            per_skill: 50,
            validation_per_skill: 17,
            test_per_skill: 50,
            densities: vec![15.0, 25.0, 40.0],
            scene_seconds: 80.0,
            max_per_scene: 4,
            max_scenes: 400,
            speed_range: [18.0, 30.0],
            road: i80_road(),
            rules: LabelRules::default(),
            intent: None,
        }
    }
}

/// The synthetic driving benchmarks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Benchmark {
    /// Labels are realised lane changes of IDM + MOBIL drivers (the paper's setting).
    I80Synthetic,
    /// Labels are latent intents; one situation meets several skills (`sim::intent`).
    I80Intent,
}
crate::choice::choice!(Benchmark { I80Synthetic => "i80-synthetic", I80Intent => "i80-intent" });

impl Benchmark {
    /// The benchmark's configuration with `seed`; `beta` and `kappa` set the intent law of
    /// `i80-intent` (its defaults where `None`).
    ///
    /// # Errors
    /// [`Error::Config`] for `beta` or `kappa` given to `i80-synthetic`, which has no intents.
    pub fn config(
        self,
        seed: u64,
        beta: Option<f64>,
        kappa: Option<f64>,
    ) -> Result<SyntheticConfig> {
        match self {
            Benchmark::I80Synthetic => {
                if beta.is_some() || kappa.is_some() {
                    return Err(Error::config(
                        "beta, kappa",
                        "belong to i80-intent (i80-synthetic has no intents)",
                    ));
                }
                Ok(SyntheticConfig {
                    seed,
                    ..Default::default()
                })
            }
            Benchmark::I80Intent => {
                let law = IntentLaw::default();
                Ok(SyntheticConfig {
                    seed,
                    ..SyntheticConfig::i80_intent(IntentLaw {
                        beta: beta.unwrap_or(law.beta),
                        kappa: kappa.unwrap_or(law.kappa),
                        ..law
                    })
                })
            }
        }
    }
}

/// Length of the `i80-intent` road (m): I-80's lanes and on-ramp, extended past the study
/// area's 503 m so that a window that starts before the commit point ends on the road.
pub const INTENT_ROAD_M: f64 = 700.0;

impl SyntheticConfig {
    /// The `i80-intent` benchmark under the intent law `law` (the headline: its default, beta 1
    /// and kappa 0.5): the I-80 road extended to [`INTENT_ROAD_M`], lighter traffic (10-20
    /// vehicles/km/lane, in which a driver who must change lanes finds a gap in most windows),
    /// and 160 test demonstrations per skill (more than 300 of them start in lanes 2-5, where all three
    /// skills are feasible).
    pub fn i80_intent(law: IntentLaw) -> SyntheticConfig {
        SyntheticConfig {
            test_per_skill: 160,
            densities: vec![10.0, 15.0, 20.0],
            max_scenes: 1000,
            road: Road {
                length_m: INTENT_ROAD_M,
                ..i80_road()
            },
            intent: Some(law),
            ..Default::default()
        }
    }

    /// Which benchmark this configuration builds.
    pub fn benchmark(&self) -> Benchmark {
        if self.intent.is_some() {
            Benchmark::I80Intent
        } else {
            Benchmark::I80Synthetic
        }
    }
}

impl SyntheticConfig {
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, m: String| Err(Error::config(field, m));
        if self.per_skill == 0 || self.per_skill > 10_000 {
            return bad(
                "perSkill",
                format!("must be in 1..=10000, got {}", self.per_skill),
            );
        }
        for (name, n) in [
            ("validationPerSkill", self.validation_per_skill),
            ("testPerSkill", self.test_per_skill),
        ] {
            if n == 0 || n > 10_000 {
                return bad(name, format!("must be in 1..=10000, got {n}"));
            }
        }
        if self.densities.is_empty()
            || self
                .densities
                .iter()
                .any(|d| !(d.is_finite() && *d > 0.0 && *d <= 150.0))
        {
            return bad(
                "densities",
                "must be a non-empty list of values in (0, 150]".into(),
            );
        }
        if !(self.scene_seconds >= 20.0 && self.scene_seconds <= 3600.0) {
            return bad(
                "sceneSeconds",
                format!("must be in [20, 3600], got {}", self.scene_seconds),
            );
        }
        if self.max_per_scene == 0 || self.max_scenes == 0 {
            return bad("maxPerScene, maxScenes", "must be positive".into());
        }
        self.road.validate()?;
        self.rules.validate()?;
        if let Some(law) = &self.intent {
            law.validate()?;
        }
        let sim = self.sim_config(0, self.densities[0]);
        sim.validate()
    }

    fn sim_config(&self, seed: u64, density: f64) -> SimConfig {
        SimConfig {
            seed,
            density,
            speed_range: self.speed_range,
            road: self.road.clone(),
            ego_x: 10.0,
            warmup_s: 20.0,
            // each scene's drivers draw their intents from streams of the scene's seed
            intent: self.intent.clone().map(|law| IntentLaw {
                stream: seed,
                ..law
            }),
            ..Default::default()
        }
    }
}

/// The split of scene k is `SCENE_CYCLE[k % 7]`: three training scenes, one validation scene,
/// three test scenes, so that the splits share no scene (hence no time window of traffic).
pub const SCENE_CYCLE: [Split; 7] = [
    Split::Train,
    Split::Train,
    Split::Train,
    Split::Validation,
    Split::Test,
    Split::Test,
    Split::Test,
];

pub use crate::sim::base::splitmix;

/// Generate the benchmark; `progress(fraction, message)` is called after every scene.
///
/// # Errors
/// [`Error::Config`] for an invalid config (naming the field); [`Error::Data`] of kind
/// `Empty` when `maxScenes` scenes do not hold the demonstrations asked for.
pub fn generate(config: &SyntheticConfig, progress: &mut dyn FnMut(f64, &str)) -> Result<DemoSet> {
    config.validate()?;
    let frames = (config.scene_seconds / crate::sim::DT).round() as u32;
    let quota = |split: Split| match split {
        Split::Train => config.per_skill,
        Split::Validation => config.validation_per_skill,
        Split::Test => config.test_per_skill,
    };
    // The evaluation time limit of a window (see `DemoSet::time_limit`).
    let limit =
        |w: &crate::data::label::Window| ((w.frames - 1) as f64 * TIME_LIMIT_FACTOR).ceil() as u32;
    let mut have = std::collections::HashMap::<(Split, Skill), usize>::new();
    let mut scenes = Vec::new();
    let mut demos: Vec<Demo> = Vec::new();
    let needed = 3 * (config.per_skill + config.validation_per_skill + config.test_per_skill);
    for k in 0..config.max_scenes {
        if demos.len() >= needed {
            break;
        }
        let split = SCENE_CYCLE[k % SCENE_CYCLE.len()];
        if Skill::ALL
            .iter()
            .all(|&s| have.get(&(split, s)).copied().unwrap_or(0) >= quota(split))
        {
            continue;
        }
        // Scenes come in cycles of one density, so every split sees every density.
        let density = config.densities[(k / SCENE_CYCLE.len()) % config.densities.len()];
        let seed = splitmix(config.seed, k as u64);
        let sim = config.sim_config(seed, density);
        let mut rng = SimRng::seed_from_u64(seed);
        let (mut scene, intents) = record_reactive_intents(&sim, frames, &mut rng);
        scene.name = format!(
            "synthetic i80 seed {} scene {k} density {density}",
            config.seed
        );
        let fits = |w: &Window| w.start_frame + limit(w) < frames;
        let mut cands: Vec<(Window, Option<IntentDemo>)> = if config.intent.is_some() {
            intents
                .iter()
                .filter_map(|r| {
                    let t = scene.track(r.vehicle)?;
                    let w = intent_window(t, r, &config.rules, config.road.length_m, seed)?;
                    (t.class == VehicleClass::Car).then_some((w.window, Some(w.intent)))
                })
                .filter(|(w, _)| fits(w))
                .collect()
        } else {
            scene
                .tracks
                .iter()
                .filter(|t| t.class == VehicleClass::Car)
                .flat_map(|t| windows(t, &config.rules, config.road.length_m))
                // The scene must go on for the whole evaluation time limit.
                .filter(fits)
                .map(|w| (w, None))
                .collect()
        };
        cands.sort_by_key(|(w, _)| (w.vehicle, w.start_frame));
        cands.shuffle(&mut rng);
        let mut chosen = Vec::new();
        let mut taken = std::collections::HashMap::<Skill, usize>::new();
        for (w, intent) in cands {
            let h = have.entry((split, w.skill)).or_default();
            let t = taken.entry(w.skill).or_default();
            if *h >= quota(split) || *t >= config.max_per_scene {
                continue;
            }
            chosen.push((w, intent));
            *h += 1;
            *t += 1;
        }
        if !chosen.is_empty() {
            // Keep only the frames the chosen windows replay, up to their time limits, and of
            // them the rows their episodes can see (`data::cut`).
            let lo = chosen.iter().map(|(w, _)| w.start_frame).min().unwrap_or(0);
            let hi = chosen
                .iter()
                .map(|(w, _)| w.start_frame + limit(w))
                .max()
                .unwrap_or(0);
            let scene = scene.trimmed(lo, hi);
            let windows: Vec<_> = chosen.iter().map(|(w, _)| (*w, split)).collect();
            let (store, cut) = super::cut::cut(&scene, &windows, scenes.len())?;
            demos.extend(cut.into_iter().zip(&chosen).map(|(mut d, (_, intent))| {
                d.intent = *intent;
                d
            }));
            scenes.push(store);
        }
        progress(
            demos.len() as f64 / needed as f64,
            &format!("scene {k}: {} of {needed} demonstrations", demos.len()),
        );
    }
    if demos.len() < needed {
        let mut found: Vec<_> = have
            .iter()
            .map(|((sp, sk), n)| format!("{sp:?} {}: {n}", sk.name()))
            .collect();
        found.sort();
        return Err(Error::data(DataFault::Empty, format!(
            "only {} of {needed} demonstrations found in {} scenes ({}); raise maxScenes or sceneSeconds",
            demos.len(),
            config.max_scenes,
            found.join(", ")
        )));
    }
    // Order: train, validation, test, then by skill, for stable indices.
    demos.sort_by_key(|d| (d.split, d.skill, d.scene, d.vehicle, d.start_frame));
    let name = match &config.intent {
        Some(law) => format!(
            "i80-intent seed {} beta {} kappa {}",
            config.seed, law.beta, law.kappa
        ),
        None => format!("i80-synthetic seed {}", config.seed),
    };
    Ok(DemoSet {
        intent_law: config.intent.clone(),
        name,
        scenes,
        demos,
    })
}

/// A small `i80-intent` set for tests: `per_skill` training demonstrations per skill, one each
/// for validation and test.
#[cfg(test)]
pub(crate) fn small_intent_set(per_skill: usize) -> std::sync::Arc<DemoSet> {
    let mut config = Benchmark::I80Intent.config(1, None, None).unwrap();
    (
        config.per_skill,
        config.validation_per_skill,
        config.test_per_skill,
    ) = (per_skill, 1, 1);
    std::sync::Arc::new(generate(&config, &mut |_, _| {}).unwrap())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Env;

    /// The page's first-drive demonstrations (`www/models/first-demos.bin`, read before the
    /// Worker has built the benchmark, so that the first Watch drives within seconds) are the
    /// first six test demonstrations of the benchmark in the page's interleaved order (left,
    /// keep, right, left, ...: `interleaved` in `www/view/state.js`), byte for byte, and
    /// `first-demos.json` names their indices and checksums. `TRIPLE_GAIL_BLESS=1` writes both.
    #[test]
    fn the_pages_first_drive_demonstrations_are_current() {
        let set = generate(&SyntheticConfig::default(), &mut |_, _| {}).unwrap();
        let mut by = [Vec::new(), Vec::new(), Vec::new()];
        for (i, d) in set.demos.iter().enumerate() {
            if d.split == Split::Test {
                by[d.skill.index()].push(i);
            }
        }
        let order: Vec<usize> = (0..by.iter().map(Vec::len).max().unwrap())
            .flat_map(|k| by.iter().filter_map(move |b| b.get(k).copied()))
            .collect();
        let indices = &order[..6];
        let first = set.subset(indices).unwrap();
        let bytes = first.to_bytes();
        let manifest = format!(
            "{{\"of\": \"{}\", \"checksum\": \"{}\", \"indices\": {:?}}}\n",
            set.checksum(),
            first.checksum(),
            indices
        );
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/www/models/");
        if std::env::var_os("TRIPLE_GAIL_BLESS").is_some() {
            std::fs::write(format!("{dir}first-demos.bin"), &bytes).unwrap();
            std::fs::write(format!("{dir}first-demos.json"), &manifest).unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(format!("{dir}first-demos.json")).unwrap(),
            manifest,
            "www/models/first-demos.json is current (TRIPLE_GAIL_BLESS=1 writes it)"
        );
        assert!(
            std::fs::read(format!("{dir}first-demos.bin")).unwrap() == bytes,
            "www/models/first-demos.bin is current (TRIPLE_GAIL_BLESS=1 writes it)"
        );
        let back = DemoSet::from_bytes(&bytes).unwrap();
        assert_eq!(back.checksum(), first.checksum());
        let skills: Vec<usize> = back.demos.iter().map(|d| d.skill.index()).collect();
        assert_eq!(skills, [0, 1, 2, 0, 1, 2]);
    }

    /// A larger training split (`demos --train-per-skill`) leaves the validation and test
    /// splits the same demonstrations: each scene's split and traffic depend on its index alone.
    #[test]
    fn a_larger_training_split_keeps_validation_and_test() {
        let small = SyntheticConfig {
            per_skill: 3,
            validation_per_skill: 2,
            test_per_skill: 2,
            ..Benchmark::I80Intent.config(1, None, None).unwrap()
        };
        let large = SyntheticConfig {
            per_skill: 9,
            ..small.clone()
        };
        let (a, b) = (
            generate(&small, &mut |_, _| {}).unwrap(),
            generate(&large, &mut |_, _| {}).unwrap(),
        );
        assert_eq!(b.counts(Some(Split::Train)).left, 9);
        let held_out = |set: &DemoSet, split: Split| -> Vec<(u32, u32, Vec<f32>, Vec<f32>)> {
            set.demos
                .iter()
                .filter(|d| d.split == split)
                .map(|d| (d.vehicle, d.start_frame, d.obs.clone(), d.actions.clone()))
                .collect()
        };
        for split in [Split::Validation, Split::Test] {
            let (x, y) = (held_out(&a, split), held_out(&b, split));
            assert_eq!(x.len(), 6, "{split:?}");
            assert!(x == y, "{split:?} holds the same demonstrations");
        }
    }

    #[test]
    fn benchmark_is_deterministic_balanced_and_replayable() {
        let config = SyntheticConfig::default();
        let set = generate(&config, &mut |_, _| {}).unwrap();
        for (split, n) in [
            (Split::Train, 50),
            (Split::Validation, 17),
            (Split::Test, 50),
        ] {
            let c = set.counts(Some(split));
            assert_eq!((c.left, c.keep, c.right), (n, n, n), "{split:?}");
        }
        // the splits share no scene, hence no scene time window
        let scenes_of = |s: Split| -> std::collections::HashSet<usize> {
            set.demos
                .iter()
                .filter(|d| d.split == s)
                .map(|d| d.scene)
                .collect()
        };
        let (tr, va, te) = (
            scenes_of(Split::Train),
            scenes_of(Split::Validation),
            scenes_of(Split::Test),
        );
        assert!(tr.is_disjoint(&va) && tr.is_disjoint(&te) && va.is_disjoint(&te));
        // every lane-change demo holds exactly its one event, keeping demos none (on the ego's
        // rows as the replay store keeps them, which cover its window)
        let stored: Vec<_> = set.scenes.iter().map(|s| s.to_scene()).collect();
        for d in &set.demos {
            let track = stored[d.scene]
                .tracks
                .iter()
                .find(|t| {
                    t.id == d.vehicle
                        && t.first_frame <= d.start_frame
                        && t.last_frame() >= d.start_frame + d.frames - 1
                })
                .expect("the ego's window is kept");
            let events: Vec<_> = crate::data::label::track_changes(track, &config.rules)
                .into_iter()
                .filter(|e| e.frame >= d.start_frame && e.frame < d.start_frame + d.frames)
                .collect();
            match d.skill {
                Skill::Keep => assert!(events.is_empty()),
                s => assert!(events.len() == 1 && events[0].skill() == s, "{d:?}"),
            }
            assert_eq!(d.obs.len(), d.frames as usize * crate::sim::OBS_SIZE);
            assert!(d.obs.iter().chain(&d.actions).all(|v| v.is_finite()));
        }
        let again = generate(&config, &mut |_, _| {}).unwrap();
        assert_eq!(set.checksum(), again.checksum());
        assert_eq!(
            set.checksum(),
            include_str!("../../datasets/i80-synthetic/checksum.txt").trim(),
            "datasets/ is current"
        );
        let other = generate(
            &SyntheticConfig {
                seed: 2,
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap();
        assert_ne!(set.checksum(), other.checksum());
        let mut env = Env::new(crate::sim::SimConfig::default()).unwrap();
        let success = set.expert_replay_success(&mut env).unwrap();
        assert!(success >= 0.99, "expert replay success {success}");
    }

    #[test]
    fn expert_observations_match_the_env_during_replay() {
        let config = SyntheticConfig {
            per_skill: 2,
            validation_per_skill: 1,
            test_per_skill: 1,
            ..Default::default()
        };
        let set = generate(&config, &mut |_, _| {}).unwrap();
        let mut env = Env::new(crate::sim::SimConfig::default()).unwrap();
        for (i, d) in set.demos.iter().enumerate() {
            set.reset_env(&mut env, i).unwrap();
            for t in 0..d.horizon() as usize {
                let o = env.observation();
                let want = &d.obs[t * crate::sim::OBS_SIZE..(t + 1) * crate::sim::OBS_SIZE];
                let worst = o
                    .iter()
                    .zip(want)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0f32, f32::max);
                assert!(
                    worst < 1e-4,
                    "demo {i} step {t}: observation differs by {worst}"
                );
                env.step([d.actions[2 * t] as f64, d.actions[2 * t + 1] as f64]);
            }
        }
    }

    #[test]
    fn reset_from_demo_with_reactive_traffic() {
        let config = SyntheticConfig {
            per_skill: 3,
            validation_per_skill: 1,
            test_per_skill: 1,
            ..Default::default()
        };
        let set = generate(&config, &mut |_, _| {}).unwrap();
        let mut env = Env::new(crate::sim::SimConfig::default()).unwrap();
        let mut ok = 0;
        for (i, d) in set.demos.iter().enumerate() {
            set.reset_env_reactive(&mut env, i).unwrap();
            assert_eq!(env.mode(), crate::sim::TrafficMode::Reactive);
            assert!(env.world().drivers[1..].iter().all(|d| !d.replayed));
            assert_eq!(*env.ego(), set.start_state(i).unwrap());
            let mut info = env.info();
            for t in 0..d.horizon() as usize {
                info = env.step([d.actions[2 * t] as f64, d.actions[2 * t + 1] as f64]);
                if info.done {
                    break;
                }
            }
            ok += usize::from(info.success);
        }
        // Reactive traffic no longer does what the recording did (cars change lanes on their own),
        // so the open-loop expert actions are not guaranteed; most still get through.
        assert!(
            ok as f64 >= 0.75 * set.demos.len() as f64,
            "{ok} of {}",
            set.demos.len()
        );
    }

    #[test]
    fn bad_configs_are_refused() {
        for c in [
            SyntheticConfig {
                per_skill: 0,
                ..Default::default()
            },
            SyntheticConfig {
                test_per_skill: 0,
                ..Default::default()
            },
            SyntheticConfig {
                densities: vec![],
                ..Default::default()
            },
            SyntheticConfig {
                densities: vec![f64::NAN],
                ..Default::default()
            },
        ] {
            assert!(
                matches!(generate(&c, &mut |_, _| {}), Err(Error::Config { .. })),
                "{c:?}"
            );
        }
    }
}

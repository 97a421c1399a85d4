//! Cutting demonstrations out of a scene, with the traffic their episodes replay.
//!
//! A demonstration set keeps, of each scene, only the rows an episode from one of its windows can
//! see ([`replay_store`]): rows in a window's frames (up to its evaluation time limit) of
//! vehicles within sensing range of any place the ego can have reached by then. The ego's reach
//! is bounded by its top acceleration and speed in every direction, so dropping the other rows
//! changes no observation, collision or outcome of an episode driven from the observation (a
//! policy, the expert's actions). The IDM-based controllers look for a leader at any distance
//! and so could, in principle, see a car the store dropped. The kept rows go into the compact
//! [`ReplayScene`], and the demonstrations' observations are built against that same store, so
//! the expert's recorded observations are exactly what a replayed episode shows.

use std::sync::Arc;

use super::demo::{Demo, DemoSet, Split, TIME_LIMIT_FACTOR};
use super::label::Window;
use crate::error::{DataFault, Error, Result};
use crate::sim::observe::{KinematicFeatures, ObservationBuilder, OBS_SIZE};
use crate::sim::replay::ReplayTraffic;
use crate::sim::traffic::TrafficModel;
use crate::sim::vehicle::Vehicle;
use crate::sim::vehicle::{VehicleClass, ACCEL_RANGE, ACTION_SIZE, MAX_SPEED};
use crate::sim::world::{Driver, World};
use crate::sim::{ReplayScene, Scene, SimRng};

/// Metres beyond the sensing range (bumper to bumper) and both half-lengths that a kept row may
/// be, for rounding.
const SLACK_M: f64 = 1.0;

/// The evaluation time limit of a window in steps (see `DemoSet::time_limit`).
pub fn time_limit(w: &Window) -> u32 {
    ((w.frames - 1) as f64 * TIME_LIMIT_FACTOR).ceil() as u32
}

/// The farthest a vehicle starting at `v0` can travel in `t` seconds, at the top acceleration
/// and at most the top speed (or `v0`, if faster).
pub fn reach(v0: f64, t: f64) -> f64 {
    let a = ACCEL_RANGE.1;
    let top = MAX_SPEED.max(v0);
    let tc = ((top - v0) / a).clamp(0.0, t);
    v0 * tc + 0.5 * a * tc * tc + top * (t - tc)
}

/// The replay store of `scene` for `windows`: the rows any of their episodes can see.
pub fn replay_store(scene: &Scene, windows: &[Window]) -> Result<ReplayScene> {
    let range = KinematicFeatures::default().range_m;
    // (first frame, last frame, start state) of every window's episode
    let mut eps: Vec<(u32, u32, Vehicle)> = Vec::with_capacity(windows.len());
    for w in windows {
        let ego = scene
            .track(w.vehicle)
            .and_then(|t| t.vehicle_at(w.start_frame))
            .ok_or_else(|| {
                Error::data(
                    DataFault::Missing,
                    format!(
                        "vehicle {} has no row at frame {}",
                        w.vehicle, w.start_frame
                    ),
                )
            })?;
        eps.push((w.start_frame, w.start_frame + time_limit(w), ego));
    }
    // the episodes running at each frame
    let lo = scene.first_frame();
    let hi = scene.last_frame();
    let mut at: Vec<Vec<usize>> = vec![Vec::new(); (hi - lo + 1) as usize];
    for (e, &(a, b, _)) in eps.iter().enumerate() {
        for f in a.max(lo)..=b.min(hi) {
            at[(f - lo) as usize].push(e);
        }
    }
    Ok(ReplayScene::keeping(scene, &mut |t, f, p| {
        at[(f - lo) as usize].iter().any(|&e| {
            let (a, _, ego) = &eps[e];
            let t_s = (f - a) as f64 * scene.dt;
            let near = reach(ego.speed, t_s) + range + 0.5 * (ego.length + t.length) + SLACK_M;
            (p.x - ego.x).abs() <= near
        })
    }))
}

/// The demonstrations of `windows` (with their splits) in `scene`, and the replay store they
/// share; their `scene` index is `scene_index`.
pub fn cut(
    scene: &Scene,
    windows: &[(Window, Split)],
    scene_index: usize,
) -> Result<(Arc<ReplayScene>, Vec<Demo>)> {
    let ws: Vec<Window> = windows.iter().map(|(w, _)| *w).collect();
    let store = Arc::new(replay_store(scene, &ws)?);
    let demos = windows
        .iter()
        .map(|(w, split)| make_demo(scene, &store, scene_index, w, *split))
        .collect::<Result<_>>()?;
    Ok((store, demos))
}

/// Cut the demonstration of `window` from `scene`: the ego's recorded states and actions (or
/// inferred ones) from the scene, the observations by the simulator's observation builder with
/// the traffic replayed from `store`.
pub fn make_demo(
    scene: &Scene,
    store: &Arc<ReplayScene>,
    scene_index: usize,
    window: &Window,
    split: Split,
) -> Result<Demo> {
    let track = scene.track(window.vehicle).ok_or_else(|| {
        Error::data(
            DataFault::Missing,
            format!("vehicle {} is not in the scene", window.vehicle),
        )
    })?;
    let builder = KinematicFeatures::default();
    let mut world = World::new(scene.road.clone(), scene.dt);
    let mut replay = ReplayTraffic::new(store.clone(), window.start_frame, Some(window.vehicle));
    let mut rng = <SimRng as rand::SeedableRng>::seed_from_u64(0);
    let n = window.frames as usize;
    let mut obs = vec![0f32; n * OBS_SIZE];
    let mut actions = vec![0f32; n * ACTION_SIZE];
    let mut positions = vec![0f32; n * 2];
    let mut start = None;
    for k in 0..n {
        let f = window.start_frame + k as u32;
        let ego = track.vehicle_at(f).ok_or_else(|| {
            Error::data(
                DataFault::Missing,
                format!("vehicle {} has no row at frame {f}", window.vehicle),
            )
        })?;
        start.get_or_insert(ego);
        world.clear();
        world.push(ego, Driver::ego(ego.speed, scene.road.lane_at(ego.y)));
        world.has_ego = true;
        if k == 0 {
            replay.populate(&mut world, &mut rng);
        } else {
            replay.step(&mut world, &mut rng);
        }
        world.reindex();
        builder.build(&world, 0, &mut obs[k * OBS_SIZE..(k + 1) * OBS_SIZE]);
        actions[2 * k] = ego.accel as f32;
        actions[2 * k + 1] = ego.steering as f32;
        positions[2 * k] = ego.x as f32;
        positions[2 * k + 1] = ego.y as f32;
    }
    Ok(Demo {
        scene: scene_index,
        vehicle: window.vehicle,
        start_frame: window.start_frame,
        frames: window.frames,
        skill: window.skill,
        event_frame: window.event_frame,
        intent: None,
        split,
        start: start.ok_or_else(|| Error::data(DataFault::Empty, "a window of no frames"))?,
        obs,
        actions,
        positions,
    })
}

/// Demonstrations of every labelled window of the cars in one scene (a loaded NGSIM file). The
/// split is by time: windows that end before the frame at `1 - validation_share - test_share` of
/// the scene are training data, windows between it and the frame at `1 - test_share` validation
/// data, windows after that test data; windows across a cut are dropped, so the splits share no
/// time window. A window counts until the end of its evaluation time limit
/// ([`DemoSet::time_limit`]), which must fit in the scene.
///
/// # Errors
/// [`Error::Config`] for invalid shares or rules, [`Error::Data`] saying why where the scene
/// gives no demonstration.
pub fn from_scene(
    scene: Scene,
    rules: &super::label::LabelRules,
    validation_share: f64,
    test_share: f64,
) -> Result<DemoSet> {
    from_scene_or_reason(scene, rules, validation_share, test_share)?
        .map_err(|why| Error::data(DataFault::Empty, why))
}

/// A scene's demonstrations, or why it has none.
pub type Cut = std::result::Result<DemoSet, String>;

/// [`from_scene`], a scene without demonstrations being `Ok(Err(why))`: a benchmark of several
/// files may have one too short to give any.
///
/// # Errors
/// [`Error::Config`] for invalid shares or rules.
pub fn from_scene_or_reason(
    scene: Scene,
    rules: &super::label::LabelRules,
    validation_share: f64,
    test_share: f64,
) -> Result<Cut> {
    rules.validate()?;
    for (name, v) in [
        ("validationShare", validation_share),
        ("testShare", test_share),
    ] {
        if !(0.0..1.0).contains(&v) {
            return Err(Error::config(name, format!("must be in [0, 1), got {v}")));
        }
    }
    if validation_share + test_share >= 1.0 {
        return Err(Error::config(
            "validationShare + testShare",
            format!("must be below 1, got {}", validation_share + test_share),
        ));
    }
    let (first, last) = (scene.first_frame(), scene.last_frame());
    let at = |share: f64| first + ((last - first) as f64 * (1.0 - share)).round() as u32;
    let (cut_val, cut_test) = (at(validation_share + test_share), at(test_share));
    let mut windows = Vec::new();
    let (mut cars, mut found, mut late) = (0, 0, 0);
    for t in scene.tracks.iter().filter(|t| t.class == VehicleClass::Car) {
        cars += 1;
        for w in super::label::windows(t, rules, scene.road.length_m) {
            found += 1;
            // The scene must go on for the whole evaluation time limit, and the traffic an
            // evaluation replays belongs to the window's own split.
            let limit = ((w.frames - 1) as f64 * TIME_LIMIT_FACTOR).ceil() as u32;
            if w.start_frame + limit > last {
                late += 1;
                continue;
            }
            let (start, end) = (w.start_frame, w.start_frame + limit + 1);
            let split = if end <= cut_val {
                Split::Train
            } else if start >= cut_val && end <= cut_test {
                Split::Validation
            } else if start >= cut_test {
                Split::Test
            } else {
                continue;
            };
            windows.push((w, split));
        }
    }
    if windows.is_empty() {
        return Ok(Err(no_demonstrations(&scene, rules, cars, found, late)));
    }
    let (store, demos) = cut(&scene, &windows, 0)?;
    Ok(Ok(DemoSet {
        name: scene.name.clone(),
        scenes: vec![store],
        demos,
        intent_law: None,
    }))
}

/// Why a scene gave no demonstration: how many cars were read, how many labelled windows they
/// had, and what removed each of them.
fn no_demonstrations(
    scene: &Scene,
    rules: &super::label::LabelRules,
    cars: usize,
    found: usize,
    late: usize,
) -> String {
    let seconds = |frames: u32| f64::from(frames) / 10.0;
    let span = seconds(scene.last_frame() - scene.first_frame());
    let why = if cars == 0 {
        "no car in it (trucks and motorcycles are not demonstrations)".to_string()
    } else if found == 0 {
        format!(
            "none of its {cars} cars has a labelled window: one needs {:.0} s of driving at {} m/s or more{}",
            seconds(rules.window),
            rules.min_speed_mps,
            if rules.to_road_end {
                format!(" that reaches the road's end at {:.0} m", scene.road.length_m)
            } else {
                String::new()
            }
        )
    } else {
        format!(
            "its {cars} cars have {found} labelled windows, but {late} end too late for the \
             evaluation's time limit ({TIME_LIMIT_FACTOR} x a window) within the {span:.0} s \
             recorded, and {} cross a boundary between the train, validation and test periods \
             (a longer recording, or smaller shares, keeps them)",
            found - late
        )
    };
    format!("no demonstrations in {}: {why}", scene.name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::label::{windows, LabelRules};
    use crate::sim::record::record_reactive;
    use crate::sim::{Env, ReplayStart, SimConfig};
    use rand::SeedableRng;

    /// The claim of the module: an episode from a window sees the same, bit for bit, whether the
    /// store keeps every row of the scene or only the window's, for the ego at full throttle
    /// (the farthest it can reach ahead), braking to a stop (traffic from behind) and weaving.
    #[test]
    fn the_kept_rows_are_all_an_episode_can_see() {
        // sparse traffic, where the nearest neighbours are far (and the band matters), and dense
        for density in [6.0, 50.0] {
            kept_rows_at(density);
        }
    }

    fn kept_rows_at(density: f64) {
        let config = SimConfig {
            density,
            ..SimConfig::default()
        };
        let scene = record_reactive(&config, 420, &mut SimRng::seed_from_u64(9));
        let ws: Vec<Window> = scene
            .tracks
            .iter()
            .flat_map(|t| windows(t, &LabelRules::default(), scene.road.length_m))
            .filter(|w| w.start_frame + time_limit(w) <= scene.last_frame())
            .take(3)
            .collect();
        assert!(!ws.is_empty(), "the scene has windows");
        let whole = Arc::new(ReplayScene::whole(&scene));
        let mut env = Env::new(config).unwrap();
        let mut lengths = Vec::new();
        let mut far = 0;
        for w in &ws {
            // each window's own store, the sparsest
            let kept = Arc::new(replay_store(&scene, std::slice::from_ref(w)).unwrap());
            assert!(
                kept.rows() < whole.rows(),
                "{} of {}",
                kept.rows(),
                whole.rows()
            );
            let track = scene.track(w.vehicle).unwrap();
            let ego = track.vehicle_at(w.start_frame).unwrap();
            // the expert's recorded actions (then coasting), faster than the expert, slower
            for extra in [0.0, 1.5, -1.5] {
                let policy = |k: u32| {
                    track
                        .at(w.start_frame + k)
                        .map_or([0.0, 0.0], |p| [p.accel + extra, p.steering])
                };
                let run = |store: &Arc<ReplayScene>, env: &mut Env| {
                    env.reset_replay(&ReplayStart {
                        scene: store.clone(),
                        start_frame: w.start_frame,
                        ego,
                        exclude_id: Some(w.vehicle),
                        horizon: time_limit(w),
                        destination_m: None,
                    });
                    let mut seen = vec![env.observation()];
                    for k in 0.. {
                        let info = env.step(policy(k));
                        seen.push(env.observation());
                        if info.done {
                            seen.push(vec![info.steps as f32, f32::from(u8::from(info.collided))]);
                            break;
                        }
                    }
                    seen
                };
                let (a, b) = (run(&kept, &mut env), run(&whole, &mut env));
                assert_eq!(a.len(), b.len(), "vehicle {}", w.vehicle);
                lengths.push(a.len());
                // neighbour slots (13.., 4 numbers each) holding a car more than 40 m away
                far += b
                    .iter()
                    .filter(|o| o.len() == 37)
                    .flat_map(|o| {
                        (13..37)
                            .step_by(4)
                            .filter(move |&q| o[q] == 1.0 && o[q + 1] > 0.4)
                    })
                    .count();
                for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                    let same = x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits());
                    assert!(same, "vehicle {} step {k}: {x:?} vs {y:?}", w.vehicle);
                }
            }
        }
        // the expert's own episodes run their whole windows
        assert!(
            lengths
                .iter()
                .step_by(3)
                .zip(&ws)
                .all(|(&n, w)| n > w.frames as usize),
            "{lengths:?}"
        );
        assert!(far > 0, "some neighbours seen are beyond 40 m");
    }

    #[test]
    fn reach_accelerates_to_the_top_speed_then_holds_it() {
        assert_eq!(reach(10.0, 0.0), 0.0);
        assert!((reach(10.0, 1.0) - (10.0 + 0.5 * ACCEL_RANGE.1)).abs() < 1e-12);
        let tc = (MAX_SPEED - 10.0) / ACCEL_RANGE.1;
        let at_top = 10.0 * tc + 0.5 * ACCEL_RANGE.1 * tc * tc;
        assert!((reach(10.0, tc + 2.0) - (at_top + 2.0 * MAX_SPEED)).abs() < 1e-9);
        // faster than the top speed already: holds its own
        assert_eq!(reach(50.0, 2.0), 100.0);
    }
}

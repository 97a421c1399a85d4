//! Whether a controller reproduces the experts' *distribution* of skills, not one realised label:
//! the measures of the `i80-intent` benchmark, where one start meets several skills.
//!
//! - **Counterfactual experts.** The generator is ours, so the experts' skill distribution at a
//!   start is exact: the intent autopilot (the experts' law) is rerun from the start under each
//!   feasible intent c, and its realised skill r_c is weighted by the generator's p(c | s) at the
//!   commit point: `experts[r_c] += p(c | s)`.
//! - **`modeTv`**: per start, the total variation between the executed-skill histogram of K
//!   deployments of the controller and the experts' distribution, averaged over starts. A
//!   controller that maps a start to one skill scores about 1 - max_c p(c | s); a perfect
//!   sampler scores the sampling error of K draws (`noiseFloor`, its expectation for a sampler
//!   of the experts' own distribution).
//! - **Mode blending** on one trajectory: an abort (more than 0.9 m toward a neighbouring lane
//!   from the start lane's centre, then not completed), a straddle (the centre within half a
//!   car's width, 0.9 m, of a lane marking for more than 2 s) and reversals of the lateral
//!   velocity (sign changes beyond 0.2 m/s).

use serde::{Deserialize, Serialize};

use super::controllers::{drive, run_controller, Controller, LabelSource};
use crate::algo::rollout::EpisodeResult;
use crate::choice::Choice;
use crate::data::Split;
use crate::error::{DataFault, Error, Result};
use crate::sim::base::DT;
use crate::sim::intent::IntentLaw;
use crate::task::{HighwayTask, Task};

/// Lane width of the benchmarks (m).
const LANE_M: f64 = 3.7;
/// An abort: this far (m) toward a neighbouring lane, then back.
pub const ABORT_M: f64 = 0.9;
/// A straddle: the centre this close (m) to a lane marking...
pub const STRADDLE_M: f64 = 0.9;
/// ... for longer than this (s).
pub const STRADDLE_S: f64 = 2.0;
/// Lateral speeds (m/s) below this do not count as a direction for reversals.
pub const REVERSAL_MPS: f64 = 0.2;

/// Total variation between two distributions over the three skills.
pub fn total_variation(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    0.5 * a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>()
}

/// What a trajectory of lateral positions `ys` (m, one per 0.1 s step) shows of mode blending.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Blending {
    /// Went more than [`ABORT_M`] toward a neighbouring lane without ending in it.
    pub aborted: bool,
    /// Sat across a marking for more than [`STRADDLE_S`].
    pub straddled: bool,
    /// Reversals of the lateral velocity.
    pub reversals: usize,
}

/// The mode blending of the lateral positions `ys` (m, one per step) of a trajectory that
/// starts in the lane centred nearest `ys[0]`.
pub fn blending(ys: &[f64]) -> Blending {
    let Some(&y0) = ys.first() else {
        return Blending::default();
    };
    let lane = |y: f64| (y / LANE_M).floor();
    let centre = (lane(y0) + 0.5) * LANE_M;
    let end_lane = lane(*ys.last().unwrap_or(&y0));
    let out = ys.iter().map(|y| y - centre);
    let (lo, hi) = out.fold((0f64, 0f64), |(lo, hi), d| (lo.min(d), hi.max(d)));
    let aborted = (lo < -ABORT_M && end_lane >= lane(y0)) || (hi > ABORT_M && end_lane <= lane(y0));
    let near_marking = |y: f64| {
        let m = (y / LANE_M).round() * LANE_M;
        (y - m).abs() < STRADDLE_M
    };
    let (mut run, mut longest) = (0usize, 0usize);
    for &y in ys {
        run = if near_marking(y) { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    let straddled = longest as f64 * DT > STRADDLE_S;
    let mut reversals = 0;
    let mut last_sign = 0.0;
    for w in ys.windows(2) {
        let v = (w[1] - w[0]) / DT;
        if v.abs() > REVERSAL_MPS {
            let s = v.signum();
            if last_sign != 0.0 && s != last_sign {
                reversals += 1;
            }
            last_sign = s;
        }
    }
    Blending {
        aborted,
        straddled,
        reversals,
    }
}

/// The pooled executed-skill frequencies of a controller and of the counterfactual experts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct SkillFrequencies {
    /// The controller's: left, keep, right.
    pub agent: [f64; 3],
    /// The experts': left, keep, right.
    pub experts: [f64; 3],
}

/// How a controller's skills compare with the experts' distribution, and how it blends modes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct ModeReport {
    /// Mean over starts of the total variation between the controller's executed-skill
    /// histogram (of `deployments` runs) and the experts' distribution.
    pub mode_tv: f64,
    /// The expected `modeTv` of a perfect sampler of the experts' distribution with as many
    /// deployments: the floor sampling error puts under the figure.
    pub noise_floor: f64,
    /// Starts.
    pub starts: usize,
    /// Deployments per start.
    pub deployments: usize,
    /// Pooled executed-skill frequencies.
    pub skill_frequencies: SkillFrequencies,
    /// Share of runs that aborted a lane change.
    pub abort_rate: f64,
    /// Share of runs that straddled a marking.
    pub straddle_rate: f64,
    /// Lateral-velocity reversals per run.
    pub reversals_per_run: f64,
}

/// The counterfactual experts at a set of starts: the intent autopilot's run from each start
/// under every intent, and the skill distribution they imply there.
#[derive(Clone, Debug)]
pub struct Counterfactual {
    /// The starts (task episodes).
    pub episodes: Vec<usize>,
    /// Per intent (left, keep, right), the intent autopilot's run from each start.
    pub runs: [Vec<EpisodeResult>; 3],
    /// Per start, p(c | s) at the commit point.
    pub prior: Vec<[f64; 3]>,
    /// Per start, the experts' skill distribution: each run's realised skill weighted by the
    /// prior of its intent (normalised over the runs that realised one skill).
    pub experts: Vec<[f64; 3]>,
}

impl Counterfactual {
    /// The counterfactual experts at `episodes`.
    ///
    /// # Errors
    /// [`Error::Data`] for demonstrations without intents.
    pub fn new(task: &HighwayTask, episodes: &[usize]) -> Result<Self> {
        let demos = &task.demos().demos;
        let prior = episodes
            .iter()
            .map(|&ep| {
                demos[ep]
                    .intent
                    .map(|it| it.probabilities.map(f64::from))
                    .ok_or_else(|| {
                        Error::data(
                            DataFault::Unsupported,
                            "modes and commanded runs measure against counterfactual experts, \
                             which need demonstrations of intents (i80-intent)",
                        )
                    })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut runs: [Vec<EpisodeResult>; 3] = Default::default();
        for (c, r) in runs.iter_mut().enumerate() {
            let direction = c as i8 - 1;
            *r = drive(task, episodes, |env, _| {
                env.intent_autopilot_action(direction)
            })?;
        }
        let experts = prior
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let mut h = [0.0; 3];
                for c in 0..3 {
                    if let Some(r) = runs[c][k].realised.filter(|_| p[c] > 0.0) {
                        h[r] += p[c];
                    }
                }
                // a run that crossed two lanes counts for none
                let total: f64 = h.iter().sum();
                if total > 0.0 {
                    h.iter_mut().for_each(|x| *x /= total);
                }
                h
            })
            .collect();
        Ok(Counterfactual {
            episodes: episodes.to_vec(),
            runs,
            prior,
            experts,
        })
    }

    /// Whether intent `c` is feasible at start `k` (lanes 1 and 6 rule one out).
    pub fn feasible(&self, k: usize, c: usize) -> bool {
        self.prior[k][c] > 0.0
    }
}

/// The counterfactual experts' skill distribution at each of `episodes`: the intent autopilot
/// from each start under every feasible intent, its realised skill weighted by p(c | s).
///
/// # Errors
/// [`Error::Data`] for demonstrations without intents.
pub fn expert_distributions(task: &HighwayTask, episodes: &[usize]) -> Result<Vec<[f64; 3]>> {
    Ok(Counterfactual::new(task, episodes)?.experts)
}

/// The starts of `split` a report measures: on `i80-intent` with `headline`, those in lanes 2-5.
///
/// # Errors
/// [`Error::Data`] when none is left.
pub fn measured_episodes(task: &HighwayTask, split: Split, headline: bool) -> Result<Vec<usize>> {
    if task.demos().intent_law.is_none() {
        return Err(Error::data(
            DataFault::Unsupported,
            "modes, commanded runs and phases measure demonstrations of latent intents \
             (i80-intent); these have none",
        ));
    }
    let demos = &task.demos().demos;
    let eps: Vec<usize> = task
        .episodes(split)
        .into_iter()
        .filter(|&i| {
            !headline
                || demos[i]
                    .intent
                    .is_some_and(|it| (2..=5).contains(&it.start_lane))
        })
        .collect();
    if eps.is_empty() {
        return Err(Error::data(
            DataFault::Empty,
            format!("no {} demonstrations to measure", split.name()),
        ));
    }
    Ok(eps)
}

/// The expected total variation between `dist` and the histogram of `k` draws from it.
fn sampling_tv(dist: &[f64; 3], k: usize, draws: &mut impl FnMut() -> f64) -> f64 {
    // Monte Carlo over 200 histograms: the exact sum over multinomials is not worth it.
    let mut total = 0.0;
    for _ in 0..200 {
        let mut h = [0.0; 3];
        for _ in 0..k {
            let c = (IntentLaw::direction(*dist, draws()) + 1) as usize;
            h[c] += 1.0 / k as f64;
        }
        total += total_variation(&h, dist);
    }
    total / 200.0
}

/// An error unless `k` deployments per start is a sensible number.
fn check_deployments(k: usize) -> Result<()> {
    if !(1..=1000).contains(&k) {
        return Err(Error::config(
            "deployments",
            format!("must be in 1..=1000, got {k}"),
        ));
    }
    Ok(())
}

/// Measure a controller's modes on the test demonstrations of `split` (at most `episodes` of
/// them; on `i80-intent` the headline is those that start in lanes 2-5, `headline`) with `k`
/// deployments per start (only the intent autopilot with sampled labels differs between them).
///
/// # Errors
/// [`Error::Config`] for `k` outside 1..=1000, [`Error::Data`] for demonstrations without intents.
pub fn mode_report(
    task: &HighwayTask,
    controller: Controller,
    label: LabelSource,
    split: Split,
    headline: bool,
    k: usize,
) -> Result<ModeReport> {
    check_deployments(k)?;
    let cf = Counterfactual::new(task, &measured_episodes(task, split, headline)?)?;
    let stochastic = controller == Controller::IntentAutopilot && label == LabelSource::Sampled;
    modes(&cf, k, stochastic, |draw, eps| {
        run_controller(task, controller, label, draw, eps)
    })
}

/// The modes of the runs `run(draw, starts)` returns, `k` deployments per start of `cf` (one
/// run if not `stochastic`, counted `k` times) against its experts.
///
/// # Errors
/// [`Error::Config`] for `k` outside 1..=1000; what `run` returns.
pub fn modes(
    cf: &Counterfactual,
    k: usize,
    stochastic: bool,
    mut run: impl FnMut(u64, &[usize]) -> Result<Vec<EpisodeResult>>,
) -> Result<ModeReport> {
    check_deployments(k)?;
    let eps = &cf.episodes;
    let runs = if stochastic { k } else { 1 };
    let mut hist = vec![[0.0; 3]; eps.len()];
    let (mut aborts, mut straddles, mut reversals, mut n) = (0usize, 0usize, 0usize, 0usize);
    for draw in 0..runs {
        let results = run(draw as u64 + 1, eps)?;
        for (h, r) in hist.iter_mut().zip(&results) {
            if let Some(c) = r.realised {
                h[c] += 1.0 / runs as f64;
            }
            let ys: Vec<f64> = r.positions.iter().map(|p| p.1).collect();
            let b = blending(&ys);
            aborts += usize::from(b.aborted);
            straddles += usize::from(b.straddled);
            reversals += b.reversals;
            n += 1;
        }
    }
    let experts = &cf.experts;
    let tv = hist
        .iter()
        .zip(experts)
        .map(|(h, e)| total_variation(h, e))
        .sum::<f64>()
        / eps.len() as f64;
    let mut state = 0x5EED_u64;
    let mut uniform = || {
        state = crate::sim::base::splitmix(state, 1);
        crate::sim::base::unit(state)
    };
    let floor = experts
        .iter()
        .map(|e| sampling_tv(e, k, &mut uniform))
        .sum::<f64>()
        / eps.len() as f64;
    let pool = |hs: &[[f64; 3]]| {
        let mut p = [0.0; 3];
        for h in hs {
            for c in 0..3 {
                p[c] += h[c] / hs.len() as f64;
            }
        }
        p
    };
    Ok(ModeReport {
        mode_tv: tv,
        noise_floor: floor,
        starts: eps.len(),
        deployments: k,
        skill_frequencies: SkillFrequencies {
            agent: pool(&hist),
            experts: pool(experts),
        },
        abort_rate: aborts as f64 / n as f64,
        straddle_rate: straddles as f64 / n as f64,
        reversals_per_run: reversals as f64 / n as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(f: impl Fn(f64) -> f64, seconds: f64) -> Vec<f64> {
        (0..=(seconds / DT) as usize)
            .map(|k| f(k as f64 * DT))
            .collect()
    }

    #[test]
    fn blending_is_what_it_says_on_hand_made_trajectories() {
        // lane 3's centre; a clean change to the left: 1.5 m/s for 2.5 s, then the new lane's
        let centre = 2.5 * LANE_M;
        let change = path(|t| centre - (1.5 * t).min(LANE_M), 12.0);
        assert_eq!(blending(&change), Blending::default());
        // an abort: 1.2 m toward the left lane over 3 s, and back
        let abort = path(
            |t| centre - 1.2 * (std::f64::consts::PI * t.min(3.0) / 3.0).sin(),
            12.0,
        );
        let b = blending(&abort);
        assert!(b.aborted && !b.straddled && b.reversals == 1, "{b:?}");
        // a straddle: on the marking for 3 s, then back
        let straddle = path(
            |t| {
                if (2.0..5.0).contains(&t) {
                    centre - 1.8
                } else {
                    centre
                }
            },
            12.0,
        );
        let b = blending(&straddle);
        assert!(b.straddled && b.aborted, "{b:?}");
        // a weave over two periods: four reversals
        let weave = path(
            |t| centre + 0.5 * (std::f64::consts::PI * t / 2.0).sin(),
            8.0,
        );
        assert_eq!(blending(&weave).reversals, 4);
        assert!(!blending(&weave).aborted);
    }

    #[test]
    fn total_variation_scores_a_collapsed_controller_and_a_perfect_sampler() {
        let experts = [0.3, 0.4, 0.3];
        // mode-collapsed onto keep
        assert!((total_variation(&[0.0, 1.0, 0.0], &experts) - 0.6).abs() < 1e-12);
        // a perfect sampler with exact frequencies
        assert!(total_variation(&experts, &experts).abs() < 1e-15);
        // the sampling floor falls as deployments grow, toward 0
        let mut s = 7u64;
        let mut u = || {
            s = crate::sim::base::splitmix(s, 1);
            crate::sim::base::unit(s)
        };
        let (f10, f100) = (
            sampling_tv(&experts, 10, &mut u),
            sampling_tv(&experts, 100, &mut u),
        );
        assert!(f10 > 0.1 && f10 < 0.25 && f100 < 0.07, "{f10} {f100}");
        assert!(sampling_tv(&[0.0, 1.0, 0.0], 10, &mut u) < 1e-12);
    }

    #[test]
    fn the_intent_benchmark_tells_a_mode_averaging_controller_from_a_multi_modal_one() {
        use crate::data::synthetic::{generate, Benchmark};
        let config = Benchmark::I80Intent.config(1, None, None).unwrap();
        let set = std::sync::Arc::new(generate(&config, &mut |_, _| {}).unwrap());
        let task = HighwayTask::new(set).unwrap();
        let split = Split::Validation;
        let blind = mode_report(
            &task,
            Controller::Autopilot,
            LabelSource::True,
            split,
            true,
            1,
        )
        .unwrap();
        let sampler = mode_report(
            &task,
            Controller::IntentAutopilot,
            LabelSource::Sampled,
            split,
            true,
            20,
        )
        .unwrap();
        assert!(blind.mode_tv >= 0.3, "{blind:?}");
        assert!(
            sampler.mode_tv <= sampler.noise_floor + 0.05 && sampler.mode_tv < blind.mode_tv - 0.15,
            "{sampler:?}"
        );
        // the experts' distribution is one, whoever is measured against it
        assert_eq!(
            blind.skill_frequencies.experts,
            sampler.skill_frequencies.experts
        );
        assert!(mode_report(
            &task,
            Controller::Autopilot,
            LabelSource::True,
            split,
            true,
            0
        )
        .is_err());
    }
}

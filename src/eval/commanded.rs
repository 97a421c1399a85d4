//! Whether a conditioned generator does the skill it is told to, from every start: the
//! `commanded` deployment of the `i80-intent` benchmark (a counterfactual "+label" run for each
//! feasible label) against the counterfactual experts, the intent autopilot commanded alike.
//!
//! - **`controllability`**: per skill c, the share of feasible starts where the commanded agent
//!   arrives safely having done c, divided by the same share for the intent autopilot (the
//!   feasibility ceiling: where the experts' own law finds no gap, nobody can). It can exceed 1
//!   where the agent takes gaps the law refuses. `min` is the worst skill's.
//! - **`klPerCommandedSkill`**: KL(experts || agent) of the (x, y) displacements, per commanded
//!   skill, on the starts where the experts did that skill.
//! - **Crossing time**: on the starts where both changed lanes as commanded, the agent's lane
//!   crossing minus the experts' (s): its mean absolute value and its mean (late is positive).

use serde::{Deserialize, Serialize};

use super::controllers::{drive, run_controller, Controller, LabelSource};
use super::kl::{kl_divergence, PositionHistogram};
use super::modes::Counterfactual;
use super::skills::PerSkill;
use crate::algo::rollout::EpisodeResult;
use crate::error::Result;
use crate::sim::base::DT;
use crate::task::{HighwayTask, Task};

/// Lane width of the benchmarks (m).
const LANE_M: f64 = 3.7;

/// Per skill, the commanded agent's safe arrivals with the skill done relative to the experts'.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[cfg_attr(target_arch = "wasm32", tsify(missing_as_null))]
pub struct Controllability {
    /// Lane change left (absent where the experts never could).
    pub left: Option<f64>,
    /// Lane keeping.
    pub keep: Option<f64>,
    /// Lane change right.
    pub right: Option<f64>,
    /// The smallest of the three.
    pub min: Option<f64>,
}

/// A value per lane change (absent where no start had one to compare).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[cfg_attr(target_arch = "wasm32", tsify(missing_as_null))]
pub struct PerChange {
    /// Lane change left.
    pub left: Option<f64>,
    /// Lane change right.
    pub right: Option<f64>,
}

/// What the commanded deployment measures.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct CommandedReport {
    /// Starts.
    pub starts: usize,
    /// Commanded success relative to the experts' (see the module).
    pub controllability: Controllability,
    /// The commanded agent's share of feasible starts with a safe arrival and the skill done.
    pub success: PerSkill,
    /// The same for the intent autopilot: the ceiling.
    pub ceiling: PerSkill,
    /// The agent's skill success commanded with each start's true label (the "+label" row on
    /// these starts).
    pub true_label_skill_success: f64,
    /// The intent autopilot's, its ceiling.
    pub true_label_ceiling: f64,
    /// KL(experts || agent) of the position distribution per commanded skill (nats).
    pub kl_per_commanded_skill: PerSkill,
    /// Mean absolute difference of the lane-crossing times, agent against experts (s).
    pub crossing_time_error_s: PerChange,
    /// Mean difference of the crossing times (s; positive: the agent crosses later).
    pub crossing_time_bias_s: PerChange,
}

/// The first step whose lane differs from the start's, in lateral positions `ys` (m).
pub fn crossing_step(ys: &[f64]) -> Option<usize> {
    let lane = |y: f64| (y / LANE_M).floor();
    let l0 = lane(*ys.first()?);
    ys.iter().position(|&y| lane(y) != l0)
}

fn done(r: &EpisodeResult, c: usize) -> bool {
    r.success && r.realised == Some(c)
}

fn ys(r: &EpisodeResult) -> Vec<f64> {
    r.positions.iter().map(|p| p.1).collect()
}

/// Score `agent[c][k]`, the agent's run commanded c from start k of `cf`, against `cf`'s experts.
pub fn score_commanded(
    task: &HighwayTask,
    cf: &Counterfactual,
    agent: &[Vec<EpisodeResult>; 3],
) -> CommandedReport {
    let n = cf.episodes.len();
    let mut ratio = [None; 3];
    let mut success = [0.0; 3];
    let mut ceiling = [0.0; 3];
    let mut kl = [0.0; 3];
    let mut err = [None; 3];
    let mut bias = [None; 3];
    for c in 0..3 {
        let feasible: Vec<usize> = (0..n).filter(|&k| cf.feasible(k, c)).collect();
        let a = feasible.iter().filter(|&&k| done(&agent[c][k], c)).count();
        let e = feasible
            .iter()
            .filter(|&&k| done(&cf.runs[c][k], c))
            .count();
        let m = feasible.len().max(1) as f64;
        success[c] = a as f64 / m;
        ceiling[c] = e as f64 / m;
        ratio[c] = (e > 0).then(|| a as f64 / e as f64);
        let (mut expert, mut rollout) =
            (PositionHistogram::default(), PositionHistogram::default());
        let mut diffs = Vec::new();
        for &k in &feasible {
            if !done(&cf.runs[c][k], c) {
                continue;
            }
            expert.add_episode(&cf.runs[c][k].positions);
            rollout.add_episode(&agent[c][k].positions);
            if c != 1 && done(&agent[c][k], c) {
                if let (Some(ta), Some(te)) = (
                    crossing_step(&ys(&agent[c][k])),
                    crossing_step(&ys(&cf.runs[c][k])),
                ) {
                    diffs.push((ta as f64 - te as f64) * DT);
                }
            }
        }
        kl[c] = kl_divergence(&expert, &rollout);
        if !diffs.is_empty() {
            let len = diffs.len() as f64;
            err[c] = Some(diffs.iter().map(|d| d.abs()).sum::<f64>() / len);
            bias[c] = Some(diffs.iter().sum::<f64>() / len);
        }
    }
    let (mut own, mut best) = (0usize, 0usize);
    for (k, &ep) in cf.episodes.iter().enumerate() {
        let c = task.label(ep);
        own += usize::from(done(&agent[c][k], c));
        best += usize::from(done(&cf.runs[c][k], c));
    }
    let per = |v: [f64; 3]| PerSkill::from_fn(|c| v[c]);
    CommandedReport {
        starts: n,
        controllability: Controllability {
            left: ratio[0],
            keep: ratio[1],
            right: ratio[2],
            min: ratio
                .iter()
                .flatten()
                .copied()
                .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.min(x)))),
        },
        success: per(success),
        ceiling: per(ceiling),
        true_label_skill_success: own as f64 / n.max(1) as f64,
        true_label_ceiling: best as f64 / n.max(1) as f64,
        kl_per_commanded_skill: per(kl),
        crossing_time_error_s: PerChange {
            left: err[0],
            right: err[2],
        },
        crossing_time_bias_s: PerChange {
            left: bias[0],
            right: bias[2],
        },
    }
}

/// The commanded report of the runs `run(c, starts)` returns (commanded label c from each start
/// of `cf`).
///
/// # Errors
/// What `run` returns.
pub fn commanded_report(
    task: &HighwayTask,
    cf: &Counterfactual,
    mut run: impl FnMut(usize, &[usize]) -> Result<Vec<EpisodeResult>>,
) -> Result<CommandedReport> {
    let mut agent: [Vec<EpisodeResult>; 3] = Default::default();
    for (c, a) in agent.iter_mut().enumerate() {
        *a = run(c, &cf.episodes)?;
    }
    Ok(score_commanded(task, cf, &agent))
}

/// The commanded report of a controller that learns nothing: the intent autopilot commanded
/// each label (the ceiling itself), or a label-blind controller, which does what it does
/// whatever it is told.
///
/// # Errors
/// As the task's environments.
pub fn controller_commanded(
    task: &HighwayTask,
    cf: &Counterfactual,
    controller: Controller,
) -> Result<CommandedReport> {
    commanded_report(task, cf, |c, eps| {
        if controller == Controller::IntentAutopilot {
            let direction = c as i8 - 1;
            drive(task, eps, |env, _| env.intent_autopilot_action(direction))
        } else {
            run_controller(task, controller, LabelSource::True, 1, eps)
        }
    })
}

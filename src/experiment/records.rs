//! What the driving grid keeps: one run's record, and the rows that learn nothing, measured once
//! (they have no seed), which the reports put beside the runs.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::data::Split;
use crate::error::Result;
use crate::eval::commanded::controller_commanded;
use crate::eval::controllers::{Controller, LabelSource};
use crate::eval::evaluate::{
    evaluate_controller, evaluate_controller_with, evaluate_expert, label_rule_accuracy,
};
use crate::eval::metrics::{EvalReport, SelectionAccuracy};
use crate::eval::modes::{measured_episodes, mode_report, Counterfactual};
use crate::eval::phases::phase_report;
use crate::task::{EvalTraffic, HighwayTask, Task};

/// One trained and evaluated driving run (a JSON file of the grid).
pub type RunRecord = super::grid::Run<EvalReport>;

/// The rows that learn nothing, measured once (they have no seed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Baselines {
    /// Constant speed, zero steering.
    pub zero: EvalReport,
    /// The label-blind IDM lane keeper.
    pub keep: EvalReport,
    /// The label-blind IDM + MOBIL autopilot (the synthetic experts' own law).
    pub autopilot: EvalReport,
    /// The expert replaying its actions.
    pub expert: EvalReport,
    /// The rule that reads the label from the lateral displacement so far.
    pub label_rule: SelectionAccuracy,
    /// On `i80-intent`: the rows that learn nothing with the benchmark's measures, by name
    /// (made by `intent_baselines`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub intent: BTreeMap<String, EvalReport>,
}

/// The rows that learn nothing on `task`'s test split: the zero controller, the IDM lane keeper,
/// the label-blind autopilot, the expert's replay, the label rule and, on `i80-intent`,
/// [`intent_baselines`].
///
/// # Errors
/// As the evaluations.
pub fn baselines(task: &HighwayTask) -> Result<Baselines> {
    let c = |k| evaluate_controller(task, k, Split::Test, None);
    Ok(Baselines {
        zero: c(Controller::Zero)?,
        keep: c(Controller::Keep)?,
        autopilot: c(Controller::Autopilot)?,
        expert: evaluate_expert(task, &task.episodes(Split::Test))?,
        label_rule: label_rule_accuracy(task, Split::Test, 3),
        intent: if task.demos().intent_law.is_some() {
            intent_baselines(task)?
        } else {
            Default::default()
        },
    })
}

/// The rows that learn nothing on `i80-intent`'s test split, in replay and in reactive traffic,
/// each with its modes (50 deployments for the sampled intent autopilot, one otherwise), its
/// commanded runs and (once, in replay) the phases of the law and the hindsight rule.
///
/// # Errors
/// [`Error::Data`](crate::Error::Data) for demonstrations without intents.
pub fn intent_baselines(task: &HighwayTask) -> Result<BTreeMap<String, EvalReport>> {
    use crate::eval::controllers::Controller as C;
    let mut out = BTreeMap::new();
    for traffic in [EvalTraffic::Replay, EvalTraffic::Reactive] {
        let t = task.clone().with_traffic(traffic);
        let eps = measured_episodes(&t, Split::Test, true)?;
        let cf = Counterfactual::new(&t, &eps)?;
        for (name, c, label, k) in INTENT_ROWS {
            let mut r = evaluate_controller_with(&t, c, label, Split::Test, None)?;
            r.modes = Some(Box::new(mode_report(&t, c, label, Split::Test, true, k)?));
            r.commanded = Some(Box::new(controller_commanded(&t, &cf, c)?));
            if traffic == EvalTraffic::Replay && c == C::Zero {
                r.phases = Some(Box::new(phase_report(&t, Split::Test, &eps, None)));
            }
            let key = match traffic {
                EvalTraffic::Replay => name.to_string(),
                EvalTraffic::Reactive => format!("{name}, reactive"),
            };
            out.insert(key, r);
        }
    }
    Ok(out)
}

/// `i80-intent`'s rows that learn nothing: (name, controller, label, deployments for the modes);
/// the reactive traffic's are keyed `"{name}, reactive"`.
pub const INTENT_ROWS: [(&str, Controller, LabelSource, usize); 6] = [
    ("zero", Controller::Zero, LabelSource::True, 1),
    ("keep", Controller::Keep, LabelSource::True, 1),
    (
        "label-blind autopilot",
        Controller::Autopilot,
        LabelSource::True,
        1,
    ),
    ("expert replay", Controller::Expert, LabelSource::True, 1),
    (
        "intent autopilot, true label",
        Controller::IntentAutopilot,
        LabelSource::True,
        1,
    ),
    (
        "intent autopilot, sampled label",
        Controller::IntentAutopilot,
        LabelSource::Sampled,
        50,
    ),
];

/// Rows that learn nothing for a test: `r` for every controller row, and `intent`.
#[cfg(test)]
pub(crate) fn baselines_of(r: &EvalReport, intent: BTreeMap<String, EvalReport>) -> Baselines {
    Baselines {
        zero: r.clone(),
        keep: r.clone(),
        autopilot: r.clone(),
        expert: r.clone(),
        label_rule: SelectionAccuracy::default(),
        intent,
    }
}

/// A run of `variant` with seed `seed` from a committed run file, its test outcomes replaced
/// by `skill[e]` over 120 episodes of 40 scenes (or its means alone without `skill`).
#[cfg(test)]
pub(crate) fn run_with(variant: &str, seed: u64, skill: Option<&[bool]>) -> RunRecord {
    let text = include_str!("../../docs/results/runs/gail-s1.json");
    let mut r: RunRecord = serde_json::from_str(text).unwrap();
    r.variant = variant.into();
    r.seed = seed;
    r.traces = None;
    // a run of the means alone, as made before per-episode outcomes were kept
    r.test.per_episode = None;
    if let Some(skill) = skill {
        r.test.per_episode = Some(
            skill
                .iter()
                .enumerate()
                .map(|(e, &ok)| crate::eval::metrics::EpisodeScore {
                    episode: e,
                    scene: e / 3,
                    success: true,
                    skill_success: ok,
                    collided: false,
                    distance_m: 200.0,
                    label: None,
                    realised: None,
                })
                .collect(),
        );
        r.test.skill_success_rate =
            skill.iter().filter(|&&x| x).count() as f64 / skill.len() as f64;
    }
    r
}

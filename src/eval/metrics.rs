//! The paper's metrics, computed the same way for any controller (a trained model or the expert
//! replaying its recorded actions).
//!
//! * **Success rate**: episodes that reach the demonstration's horizon or the road's end without
//!   a collision and without leaving the road.
//! * **Mean distance**: metres travelled along the road before the episode ended.
//! * **KL per skill**: KL(expert || rollout) of the (x, y) displacement histograms of the
//!   episodes of each label ([`super::kl`]); identical sets give 0.
//! * **Lane-change completion per skill**: share of the episodes of a label whose ego ended
//!   in the lane that label names (one lane left, the same lane, one lane right).
//! * **Skill success**: success, and the episode ended in the lane its label names.
//! * **Selection accuracy** (for models with a selector, and for the label-reading rule): per-step
//!   accuracy of the label against the demonstration's along held-out expert demonstrations, as
//!   the plain argmax, with the deployment rule (hysteresis), and on the steps before the lane
//!   crossing only.

use serde::{Deserialize, Serialize};

use super::commanded::CommandedReport;
use super::kl::{kl_divergence, PositionHistogram};
use super::modes::ModeReport;
use super::phases::PhaseReport;
pub use super::skills::PerSkill;
use crate::algo::rollout::EpisodeResult;
use crate::task::Task;

/// What `triple-gail eval --json` prints and `Trainer.evaluate()` returns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[cfg_attr(target_arch = "wasm32", tsify(missing_as_null))]
#[serde(rename_all = "camelCase")]
pub struct EvalReport {
    /// Episodes evaluated.
    pub episodes: usize,
    /// Share of successful episodes.
    pub success_rate: f64,
    /// Share of episodes that succeeded and did the lane change their label names (left: ended one
    /// lane left; keep: in the start lane; right: one lane right): Table I's headline.
    pub skill_success_rate: f64,
    /// Share of episodes ended by a collision (the rest of the failures left the road).
    pub collision_rate: f64,
    /// Mean distance travelled (m).
    pub mean_distance_m: f64,
    /// Per-step argmax accuracy of the selector along the split's expert demonstrations (Table
    /// II); absent for controllers without a selector.
    pub selection_accuracy: Option<f64>,
    /// The same with the deployment rule (hysteresis).
    pub selection_accuracy_hysteresis: Option<f64>,
    /// The argmax accuracy on the steps before each lane change's crossing (and every step of a
    /// keeping demonstration): intent, not hindsight.
    pub selection_accuracy_pre_crossing: Option<f64>,
    /// KL(expert || rollout) of the position distribution per skill (nats).
    pub kl_per_skill: PerSkill,
    /// Share of each skill's episodes that ended in the lane the skill names.
    pub lane_change_completion: PerSkill,
    /// Mean episode length (steps).
    pub mean_steps: f64,
    /// On `i80-intent`, when asked for: the deployment's skills against the counterfactual
    /// experts' distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub modes: Option<Box<ModeReport>>,
    /// On `i80-intent`, when asked for: every feasible label commanded from every start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub commanded: Option<Box<CommandedReport>>,
    /// On `i80-intent`, when asked for: the selector's scores by phase.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub phases: Option<Box<PhaseReport>>,
    /// For a generator with the onset head: its event and first steering teacher-forced on the
    /// split's expert states.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub onset: Option<super::onset::OnsetDiagnostics>,
    /// When asked for (`perEpisode`): every episode's outcome, for statistics over test scenes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub per_episode: Option<Vec<EpisodeScore>>,
}

/// One evaluated episode's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct EpisodeScore {
    /// The task's episode (demonstration).
    pub episode: usize,
    /// Its scene: episodes of one scene share traffic, so statistics resample scenes.
    pub scene: usize,
    /// Reached the destination without a collision or leaving the road.
    pub success: bool,
    /// Succeeded and did the labelled skill.
    pub skill_success: bool,
    /// Ended by a collision.
    pub collided: bool,
    /// Distance travelled (m).
    pub distance_m: f64,
    /// The episode's (demonstration's) label (absent in run records written before it was kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub label: Option<usize>,
    /// The skill the episode did (its realised label), where the task tells one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub realised: Option<usize>,
}

/// The outcomes of finished episodes.
pub fn episode_scores<T: Task>(task: &T, results: &[EpisodeResult]) -> Vec<EpisodeScore> {
    results
        .iter()
        .map(|r| EpisodeScore {
            episode: r.episode,
            scene: task.scene(r.episode),
            success: r.success,
            skill_success: r.success && r.realised == Some(r.label),
            collided: r.collided,
            distance_m: r.distance,
            label: Some(r.label),
            realised: r.realised,
        })
        .collect()
}

/// The three selection accuracies of a label source along expert demonstrations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct SelectionAccuracy {
    /// Per-step argmax.
    pub raw: f64,
    /// With the deployment rule.
    pub hysteresis: f64,
    /// Argmax before the crossing only.
    pub pre_crossing: f64,
}

/// Aggregate finished episodes into a report; expert positions come from the task.
pub fn summarise<T: Task>(
    task: &T,
    results: &[EpisodeResult],
    selection: Option<SelectionAccuracy>,
) -> EvalReport {
    let n = results.len().max(1) as f64;
    let kl = PerSkill::from_fn(|c| {
        let mut expert = PositionHistogram::default();
        let mut rollout = PositionHistogram::default();
        for r in results.iter().filter(|r| r.label == c) {
            expert.add_episode(&task.expert_positions(r.episode));
            rollout.add_episode(&r.positions);
        }
        kl_divergence(&expert, &rollout)
    });
    let completion = PerSkill::from_fn(|c| {
        let of: Vec<_> = results.iter().filter(|r| r.label == c).collect();
        if of.is_empty() {
            return 0.0;
        }
        of.iter().filter(|r| r.realised == Some(c)).count() as f64 / of.len() as f64
    });
    EvalReport {
        episodes: results.len(),
        success_rate: results.iter().filter(|r| r.success).count() as f64 / n,
        skill_success_rate: results
            .iter()
            .filter(|r| r.success && r.realised == Some(r.label))
            .count() as f64
            / n,
        collision_rate: results.iter().filter(|r| r.collided).count() as f64 / n,
        mean_distance_m: results.iter().map(|r| r.distance).sum::<f64>() / n,
        selection_accuracy: selection.map(|s| s.raw),
        selection_accuracy_hysteresis: selection.map(|s| s.hysteresis),
        selection_accuracy_pre_crossing: selection.map(|s| s.pre_crossing),
        kl_per_skill: kl,
        lane_change_completion: completion,
        mean_steps: results.iter().map(|r| r.steps as f64).sum::<f64>() / n,
        modes: None,
        commanded: None,
        phases: None,
        onset: None,
        per_episode: None,
    }
}

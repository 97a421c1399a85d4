//! What one training iteration reports: every field a number, so that JS gets a plain object and
//! `metrics.jsonl` one line per iteration.

use serde::{Deserialize, Serialize};

/// What one iteration did; every field a number, so that JS gets a plain object.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct IterationMetrics {
    /// Iteration index (1-based once done).
    pub iteration: f64,
    /// Discriminator loss (binary cross entropy, weighted).
    pub disc_loss: f64,
    /// Mean D on expert triples (want 0).
    pub d_expert: f64,
    /// Mean D on generated triples (want 1 from the discriminator's view).
    pub d_generated: f64,
    /// The share of expert and generated triples the discriminator tells apart in its update.
    #[serde(default)]
    pub d_accuracy: f64,
    /// Selector loss (all terms).
    pub selector_loss: f64,
    /// Its adversarial term sum_c C log D.
    pub selector_adversarial: f64,
    /// The size of the adversarial signal the selector gets: the mean over generated pairs of
    /// the spread (largest minus smallest) of log D(s, a, c) over the labels. Near 0, the
    /// discriminator does not care which label a pair carries and the adversarial term cannot
    /// teach the selector anything.
    #[serde(default)]
    pub selector_signal_spread: f64,
    /// The standard deviation of the reward -log D over the generated samples, within each
    /// label, averaged over the labels: near 0, the reward is a constant that teaches the
    /// generator nothing.
    #[serde(default)]
    pub reward_std: f64,
    /// R_E.
    pub r_e: f64,
    /// R_G.
    pub r_g: f64,
    /// lambda_G of this iteration.
    pub lambda_g: f64,
    /// Value loss (MSE of scaled returns).
    pub value_loss: f64,
    /// KL(old || new) of the policy step.
    pub policy_kl: f64,
    /// Surrogate improvement of the policy step.
    pub policy_improvement: f64,
    /// 1 if the policy step was accepted, 0 if TRPO kept the old policy.
    pub step_accepted: f64,
    /// Policy entropy (nats).
    pub entropy: f64,
    /// Mean reward -log D per step.
    pub mean_reward: f64,
    /// Share of the iteration's rollouts without collision or leaving the road.
    pub rollout_success: f64,
    /// Share of the iteration's rollouts that ended in a terminal state (a game's end, a
    /// collision, leaving the road, a reached destination) rather than at the horizon.
    #[serde(default)]
    pub rollout_terminated: f64,
    /// With absorbing states, the reward -log D of the absorbing state, averaged over the
    /// labels (0 without).
    #[serde(default)]
    pub absorbing_reward: f64,
    /// Mean distance of the rollouts (m).
    pub rollout_distance_m: f64,
    /// With the onset head and a label-conditioned generator: the share of the iteration's
    /// rollouts under a lateral label (left or right) in which the generator began a lane
    /// change (whether the event fires along its own trajectories, beside the teacher-forced
    /// ranking `eval --split validation` reports); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub rollout_lateral_onset: Option<f64>,
    /// Per-step selector accuracy (argmax) on the validation demonstrations (0 without a
    /// selector).
    pub selection_accuracy: f64,
    /// Environment steps this iteration.
    pub env_steps: f64,
    /// Environment steps so far.
    pub total_env_steps: f64,
    /// Warm-start loss (behaviour cloning MSE), on the first iteration only.
    pub bc_loss: f64,
    /// Wall-clock seconds of this iteration.
    pub seconds: f64,
    /// Of which: the rollouts (simulation and the policy's forward passes).
    pub rollout_seconds: f64,
    /// Of which: the rewards -log D and the advantages (the value net's forward pass, GAE).
    pub reward_seconds: f64,
    /// Of which: every player's update. Natively the policy's runs beside the three others, so
    /// the four phases below overlap and sum to more than this.
    pub update_seconds: f64,
    /// The policy update (TRPO's gradient, conjugate gradient and line search, or PPO).
    pub policy_seconds: f64,
    /// The value net's epochs.
    pub value_seconds: f64,
    /// The discriminator's epochs.
    pub disc_seconds: f64,
    /// The selector's epochs.
    pub selector_seconds: f64,
    /// Of which: the warm start (first iteration) or BC's epoch, and the validation accuracy.
    pub other_seconds: f64,
}

impl IterationMetrics {
    /// The same metrics with every wall-clock field zeroed, for comparing two runs.
    pub fn without_timings(mut self) -> Self {
        self.seconds = 0.0;
        self.rollout_seconds = 0.0;
        self.reward_seconds = 0.0;
        self.update_seconds = 0.0;
        self.policy_seconds = 0.0;
        self.value_seconds = 0.0;
        self.disc_seconds = 0.0;
        self.selector_seconds = 0.0;
        self.other_seconds = 0.0;
        self
    }
}

//! The training configuration shared by Rust, the CLI and JS (camelCase JSON), its presets and
//! its validation.
//!
//! A config is read as a preset with overrides: `{ "preset": "web", "seed": 3, "iterations": 20 }`
//! starts from the `web` preset and changes two fields. Unknown fields and out-of-range values are
//! errors that name the field.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::nn::{DiscShape, NetShape};

pub mod validate;

/// The training algorithm: the paper's and its baselines, on the same networks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Behaviour cloning: the policy's mean regressed onto the expert's actions, one epoch per
    /// iteration, no environment steps (unconditioned unless `conditioned`).
    Bc,
    /// GAIL: pi(a | s) against D(s, a), no labels and no selector.
    Gail,
    /// Conditional GAIL: generator and discriminator conditioned on the demonstrations' labels; at
    /// deployment the label comes from a classifier trained once by cross entropy
    /// (`selectorWarmEpochs`) and then frozen.
    Cgail,
    /// The three-player algorithm of the paper (Algorithm 1).
    TripleGail,
}

impl Algorithm {
    /// Every algorithm, in the tables' order.
    pub const ALL: [Algorithm; 4] = [
        Algorithm::Bc,
        Algorithm::Gail,
        Algorithm::Cgail,
        Algorithm::TripleGail,
    ];

    /// The CLI's and JS's name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Bc => "bc",
            Algorithm::Gail => "gail",
            Algorithm::Cgail => "cgail",
            Algorithm::TripleGail => "triple-gail",
        }
    }
}

crate::choice::choice!(Algorithm {
    Bc => "bc",
    Gail => "gail",
    Cgail => "cgail",
    TripleGail => "triple-gail",
});

/// A named starting point for the configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The paper's network widths; for full runs with the native CLI.
    Paper,
    /// Small networks and batches that train in a browser tab.
    Web,
    /// For tests and smoke runs: a few minutes natively.
    Quick,
}

crate::choice::choice!(Preset { Paper => "paper", Web => "web", Quick => "quick" });

/// Where the generator's reward comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum RewardSource {
    /// -log D(s, a, c), the method's reward.
    #[default]
    Discriminator,
    /// The task's own outcome, +1 at the end of an episode that succeeds (a won game) and -1 at
    /// the end of one that fails, with rollouts to the evaluation horizon (whole games on
    /// Mini-RTS): a check that the policy optimiser can improve on its warm start at all.
    Environment,
}

crate::choice::choice!(RewardSource { Discriminator => "discriminator", Environment => "environment" });

/// The policy optimiser.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum PolicyOptimizer {
    /// Trust-region policy optimisation, as in the paper.
    Trpo,
    /// Proximal policy optimisation with the clipped surrogate.
    Ppo,
}

/// TRPO's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct TrpoConfig {
    /// Trust region: the largest mean KL(old || new) of a step.
    pub max_kl: f64,
    /// Conjugate-gradient iterations.
    pub cg_iters: usize,
    /// Damping added to the Fisher-vector product.
    pub damping: f64,
    /// Backtracking steps of the line search (each halves the step).
    pub backtracks: usize,
    /// A step is accepted only if its KL is within this factor of `maxKl`.
    pub kl_tolerance: f64,
    /// The Fisher-vector products of conjugate gradient use every `fisherSubsample`-th sample of
    /// the batch (1 = all; OpenAI baselines' TRPO uses every 5th). The gradient, the step's KL
    /// and the line search always use the whole batch.
    pub fisher_subsample: usize,
}

impl Default for TrpoConfig {
    fn default() -> Self {
        TrpoConfig {
            max_kl: 0.01,
            cg_iters: 10,
            damping: 0.1,
            backtracks: 10,
            kl_tolerance: 1.5,
            fisher_subsample: 5,
        }
    }
}

/// PPO's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Ratio clip.
    pub clip: f64,
    /// Epochs over the batch per iteration.
    pub epochs: usize,
    /// Adam learning rate.
    pub lr: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            clip: 0.2,
            epochs: 5,
            lr: 3e-4,
        }
    }
}

/// Schedule of the R_G weight: 0 for `warmup` iterations, then a linear ramp over `ramp`
/// iterations up to `max`, which it keeps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct LambdaGSchedule {
    /// Final weight.
    pub max: f64,
    /// Iterations with weight 0.
    pub warmup: usize,
    /// Iterations of the linear ramp.
    pub ramp: usize,
}

impl Default for LambdaGSchedule {
    fn default() -> Self {
        LambdaGSchedule {
            max: 0.3,
            warmup: 5,
            ramp: 10,
        }
    }
}

impl LambdaGSchedule {
    /// The weight at iteration `it` (0-based).
    pub fn at(&self, it: usize) -> f64 {
        if it < self.warmup {
            0.0
        } else if self.ramp == 0 {
            self.max
        } else {
            self.max * (((it - self.warmup + 1) as f64) / self.ramp as f64).min(1.0)
        }
    }
}

/// Everything a training run needs besides the data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct TrainConfig {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// The preset the run started from (informative once read).
    pub preset: Preset,
    /// Seed of network initialisation, sampling and batching.
    pub seed: u64,
    /// Training iterations (Algorithm 1's outer loop).
    pub iterations: usize,
    /// Demonstrations rolled out per iteration (sampled without replacement; all of them if
    /// larger than the training split).
    pub episodes_per_iteration: usize,
    /// Discount.
    pub gamma: f64,
    /// GAE lambda.
    pub gae_lambda: f64,
    /// Policy optimiser.
    pub optimizer: PolicyOptimizer,
    /// TRPO settings.
    pub trpo: TrpoConfig,
    /// PPO settings.
    pub ppo: PpoConfig,
    /// Entropy weight lambda_H of the policy objective.
    pub entropy_weight: f64,
    /// Initial log standard deviation of the policy (in scaled action units).
    pub init_log_std: f64,
    /// Adam learning rate of the value net.
    pub value_lr: f64,
    /// Epochs of the value net per iteration.
    pub value_epochs: usize,
    /// Minibatch size of every Adam update.
    pub minibatch: usize,
    /// Weight omega of generated triples against selector-labelled ones in the discriminator.
    pub omega: f64,
    /// Weight lambda_E of the selector's cross entropy on expert data.
    pub lambda_e: f64,
    /// Schedule of lambda_G, the weight of the selector's cross entropy on generated data.
    pub lambda_g: LambdaGSchedule,
    /// Adam learning rate of the discriminator.
    pub disc_lr: f64,
    /// Epochs of the discriminator per iteration.
    pub disc_epochs: usize,
    /// Rewards -log D are clipped to [0, rewardClip] (D >= exp(-rewardClip)).
    pub reward_clip: f64,
    /// Where the generator's reward comes from (the discriminator unless a diagnosis says
    /// otherwise).
    #[serde(default)]
    pub reward: RewardSource,
    /// Absorbing states (Kostrikov et al., 2019, DAC): an episode that ends in a terminal state
    /// (a game's end, a collision, a reached destination) leads to an absorbing state, which D
    /// sees among the generated triples and, for demonstrations that end so, the expert's (its
    /// state input gains an indicator), and whose reward `-log D` the return collects for ever
    /// after, instead of 0. Off, a terminal state is worth 0. Episodes cut by the horizon
    /// bootstrap from their last state either way.
    #[serde(default)]
    pub absorbing: bool,
    /// Rollouts run to the episode's end (a whole Mini-RTS game; a drive to its evaluation time
    /// limit) instead of the demonstration's length, so that the states past it get an
    /// adversarial update too. Off by default (the paper's rollouts follow the demonstrations);
    /// a reward from the environment always runs whole episodes.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub whole_episodes: bool,
    /// Adam learning rate of the selector.
    pub selector_lr: f64,
    /// Epochs of the selector per iteration.
    pub selector_epochs: usize,
    /// Epochs of behaviour cloning of the generator on the expert data before the first
    /// iteration; 0 turns the generator's warm start off. (For `bc` it is the learning rate's
    /// companion only: BC trains one epoch per iteration.)
    pub bc_epochs: usize,
    /// Epochs of cross entropy of the selector on the expert data before the first iteration
    /// (R_E's warm start, its own switch so that an ablation without R_E gets none of it); for
    /// `cgail` the classifier's whole training.
    #[serde(default = "default_selector_warm_epochs")]
    pub selector_warm_epochs: usize,
    /// Adam learning rate of the warm starts and of `bc`.
    pub bc_lr: f64,
    /// Whether the generator and the discriminator see the label: `null` is the algorithm's own
    /// choice (`bc`, `gail`: no; `cgail`, `triple-gail`: yes); `bc` with `true` is BC+label.
    #[serde(default)]
    pub conditioned: Option<bool>,
    /// Deployment: a new label is adopted once it has been the selector's argmax for this many
    /// consecutive steps (1 = plain argmax).
    pub hysteresis_steps: usize,
    /// Deployment: the selector's probabilities are taken at the temperature that fits the
    /// validation demonstrations best (its negative log-likelihood; the trained network runs at
    /// 1 in training). Off, at 1, as the paper deploys it.
    #[serde(default = "default_true")]
    pub calibrate_selector: bool,
    /// The onset head's cross entropy against the squared error in behaviour cloning (0.1: of
    /// 0.03, 0.1, 0.3 and 1, the best validation skill success of BC+label on `i80-intent`, three
    /// seeds; at 1 the event's gradients, 80 times weighted, crowd out the steering's).
    #[serde(default = "default_onset_loss_weight")]
    pub onset_loss_weight: f64,
    /// Deployment of the onset head's event: `null` draws it from a seeded stream (the default),
    /// a number in (0, 1) begins a change once its probability passes it.
    #[serde(default)]
    pub onset_threshold: Option<f64>,
    /// Generator (policy and value) widths.
    pub generator: NetShape,
    /// Selector widths.
    pub selector: NetShape,
    /// Discriminator widths.
    pub discriminator: DiscShape,
}

impl TrainConfig {
    /// The configuration of a preset.
    pub fn preset(p: Preset) -> Self {
        let base = TrainConfig {
            algorithm: Algorithm::TripleGail,
            preset: p,
            seed: 1,
            iterations: 300,
            episodes_per_iteration: 150,
            gamma: 0.99,
            gae_lambda: 0.95,
            optimizer: PolicyOptimizer::Trpo,
            trpo: TrpoConfig::default(),
            ppo: PpoConfig::default(),
            entropy_weight: 0.0,
            init_log_std: -1.0,
            value_lr: 1e-3,
            value_epochs: 5,
            minibatch: 256,
            omega: 0.5,
            lambda_e: 1.0,
            lambda_g: LambdaGSchedule::default(),
            disc_lr: 3e-4,
            disc_epochs: 1,
            reward_clip: 10.0,
            reward: RewardSource::Discriminator,
            absorbing: false,
            whole_episodes: false,
            selector_lr: 1e-3,
            selector_epochs: 1,
            bc_epochs: 20,
            selector_warm_epochs: 20,
            bc_lr: 1e-3,
            conditioned: None,
            hysteresis_steps: 3,
            calibrate_selector: true,
            onset_loss_weight: default_onset_loss_weight(),
            onset_threshold: None,
            generator: NetShape::paper(),
            selector: NetShape::paper(),
            discriminator: DiscShape::paper(),
        };
        match p {
            // 150 episodes make about 17,500 samples per iteration; minibatches of 512 halve the
            // Adam steps (and their per-step cost) of 256 (the paper gives no minibatch size)
            Preset::Paper => TrainConfig {
                minibatch: 512,
                ..base
            },
            Preset::Web => TrainConfig {
                iterations: 30,
                episodes_per_iteration: 24,
                generator: NetShape::web(),
                selector: NetShape::web(),
                discriminator: DiscShape::small(),
                ..base
            },
            Preset::Quick => TrainConfig {
                iterations: 100,
                episodes_per_iteration: 33,
                generator: NetShape::quick(),
                selector: NetShape::quick(),
                discriminator: DiscShape::small(),
                ..base
            },
        }
    }

    /// A config from JSON: the `preset` field (default `quick`) with the other fields as
    /// overrides. Errors name the offending field.
    pub fn from_json(v: serde_json::Value) -> Result<Self> {
        let serde_json::Value::Object(user) = v else {
            return Err(Error::config("", "a training config must be a JSON object"));
        };
        let preset = match user.get("preset") {
            None => Preset::Quick,
            Some(p) => serde_json::from_value(p.clone()).map_err(|_| {
                Error::config(
                    "preset",
                    format!(
                        "must be one of {}, got {p}",
                        crate::choice::names::<Preset>().join(", ")
                    ),
                )
            })?,
        };
        let mut merged = serde_json::to_value(TrainConfig::preset(preset))
            .map_err(|e| Error::config("", e.to_string()))?;
        merge(&mut merged, serde_json::Value::Object(user));
        let config: TrainConfig = serde_path_to_error::deserialize(merged).map_err(|e| {
            let path = e.path().to_string();
            Error::config(path, format!("is invalid: {}", e.into_inner()))
        })?;
        config.validate()?;
        Ok(config)
    }
}

fn default_selector_warm_epochs() -> usize {
    20
}

fn default_onset_loss_weight() -> f64 {
    0.1
}

fn default_true() -> bool {
    true
}

impl TrainConfig {
    /// Whether the generator and discriminator are given the label.
    pub fn is_conditioned(&self) -> bool {
        self.conditioned.unwrap_or(matches!(
            self.algorithm,
            Algorithm::Cgail | Algorithm::TripleGail
        ))
    }

    /// Whether the model has a trained selector that picks the label at deployment.
    pub fn has_selector(&self) -> bool {
        matches!(self.algorithm, Algorithm::Cgail | Algorithm::TripleGail)
    }
}

/// Overlay `over` onto `base`, recursing into objects.
fn merge(base: &mut serde_json::Value, over: serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn presets_validate_and_overrides_apply() {
        for p in [Preset::Paper, Preset::Web, Preset::Quick] {
            TrainConfig::preset(p).validate().unwrap();
        }
        let c =
            TrainConfig::from_json(json!({"preset": "web", "seed": 3, "trpo": {"maxKl": 0.02}}))
                .unwrap();
        assert_eq!(c.preset, Preset::Web);
        assert_eq!(c.seed, 3);
        assert_eq!(c.trpo.max_kl, 0.02);
        assert_eq!(
            c.trpo.cg_iters, 10,
            "nested defaults survive a partial override"
        );
        assert_eq!(c.generator, NetShape::web());
    }

    #[test]
    fn bad_configs_name_the_field() {
        let err = |v| TrainConfig::from_json(v).unwrap_err().to_string();
        assert!(err(json!({"omega": 1.5})).contains("omega"));
        assert!(err(json!({"trpo": {"maxKL": 0.1}})).contains("maxKL"));
        assert!(err(json!({"preset": "huge"})).contains("preset"));
        assert!(err(json!({"algorithm": "gail2"})).contains("algorithm"));
        assert!(err(json!({"iterations": -1})).contains("iterations"));
        assert!(err(json!({"gamma": "0.9"})).contains("gamma"));
        assert!(err(json!([1, 2])).contains("object"));
    }

    #[test]
    fn lambda_g_is_off_during_warmup_then_ramps() {
        let s = LambdaGSchedule {
            max: 0.5,
            warmup: 2,
            ramp: 4,
        };
        let v: Vec<f64> = (0..8).map(|i| s.at(i)).collect();
        assert_eq!(&v[..2], &[0.0, 0.0]);
        assert!((v[2] - 0.125).abs() < 1e-12 && (v[5] - 0.5).abs() < 1e-12 && v[7] == 0.5);
    }
}

//! The three players' networks (the generator's policy and value net, the selector, the
//! discriminator) and their Adam states, built from a config and a task's sizes.

use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::tensor::Device;

use super::config::TrainConfig;
use crate::nn::{ConditionedNet, Discriminator, GaussianPolicy};
use crate::task::TaskSpec;

/// The four networks of Triple-GAIL.
#[derive(Clone, Debug)]
pub struct Players {
    /// pi(a | s, c).
    pub policy: GaussianPolicy,
    /// V(s, c), predicting returns / `value::VALUE_SCALE`.
    pub value: ConditionedNet,
    /// C(c | s, a_prev), as logits.
    pub selector: ConditionedNet,
    /// D(s, a, c), as a logit.
    pub disc: Discriminator,
}

impl Players {
    /// Fresh networks on `device`, initialised from burn's RNG (seed it first for a reproducible
    /// run), in a fixed order: policy, value, selector, discriminator.
    pub fn new(config: &TrainConfig, spec: &TaskSpec, device: &Device) -> Self {
        let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
        Players {
            policy: GaussianPolicy::new(
                &config.generator,
                sd,
                k,
                ad,
                config.init_log_std as f32,
                device,
            ),
            value: ConditionedNet::new(&config.generator, sd, k, 1, device),
            selector: ConditionedNet::new(&config.selector, sd, ad, k, device),
            disc: Discriminator::new(
                &config.discriminator,
                disc_state(config, spec),
                ad,
                k,
                device,
            ),
        }
    }

    /// How many parameters each network of [`Players::new`] has, in its order.
    pub fn parameters(config: &TrainConfig, spec: &TaskSpec) -> [usize; 4] {
        let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
        [
            GaussianPolicy::parameters(&config.generator, sd, k, ad),
            ConditionedNet::parameters(&config.generator, sd, k, 1),
            ConditionedNet::parameters(&config.selector, sd, ad, k),
            Discriminator::parameters(&config.discriminator, disc_state(config, spec), ad, k),
        ]
    }
}

/// D's state inputs: the task's state, and the absorbing-state indicator with `absorbing`.
pub fn disc_state(config: &TrainConfig, spec: &TaskSpec) -> usize {
    spec.state_size + usize::from(config.absorbing)
}

/// The players' Adam states.
pub struct Optimisers {
    /// The policy's (used by the warm start and PPO; TRPO takes no optimiser step).
    pub policy: ModuleOptimizer,
    /// The value net's.
    pub value: ModuleOptimizer,
    /// The selector's.
    pub selector: ModuleOptimizer,
    /// The discriminator's.
    pub disc: ModuleOptimizer,
}

/// A fresh Adam optimiser with burn's defaults.
pub fn adam() -> ModuleOptimizer {
    AdamConfig::new().init()
}

impl Default for Optimisers {
    fn default() -> Self {
        Optimisers {
            policy: adam(),
            value: adam(),
            selector: adam(),
            disc: adam(),
        }
    }
}

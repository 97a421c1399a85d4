//! What every update of one iteration reads, passed as one value instead of five arguments.

use burn::tensor::Device;

use super::config::TrainConfig;
use crate::task::TaskSpec;

/// The context of one iteration's updates: the task's sizes, the config, where the networks
/// train (`dev`, with autodiff) and run without gradients (`idev`), and the iteration's index
/// (from 0; errors name it from 1).
#[derive(Clone, Copy)]
pub struct UpdateCtx<'a> {
    /// The task's sizes.
    pub spec: &'a TaskSpec,
    /// The training configuration.
    pub config: &'a TrainConfig,
    /// The autodiff device the updates run on.
    pub dev: &'a Device,
    /// The same device without autodiff, for inference.
    pub idev: &'a Device,
    /// The iteration, from 0.
    pub iteration: usize,
}

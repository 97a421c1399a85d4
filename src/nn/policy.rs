//! The generator's policy pi(a | s, c): a diagonal Gaussian over scaled actions (see
//! `task::TaskSpec::action_scale`) whose mean is a [`ConditionedNet`] of the normalised state and
//! the one-hot label.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor};

use super::net::{ConditionedNet, NetShape};

/// ln(2 pi) / 2.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// pi(a | s, c): a diagonal Gaussian whose mean is a conditioned net of (state, one-hot label)
/// and whose log standard deviation is a free parameter per action dimension (state
/// independent).
#[derive(Module, Debug)]
pub struct GaussianPolicy {
    /// Mean network.
    pub mean: ConditionedNet,
    /// Log standard deviation, one per action dimension.
    pub log_std: Param<Tensor<1>>,
}

impl GaussianPolicy {
    /// How many parameters [`GaussianPolicy::new`] makes for these sizes.
    pub fn parameters(shape: &NetShape, state: usize, labels: usize, actions: usize) -> usize {
        ConditionedNet::parameters(shape, state, labels, actions).saturating_add(actions)
    }

    /// A policy from `state` features and `labels` one-hot inputs to `actions` dimensions.
    pub fn new(
        shape: &NetShape,
        state: usize,
        labels: usize,
        actions: usize,
        init_log_std: f32,
        device: &Device,
    ) -> Self {
        GaussianPolicy {
            mean: ConditionedNet::new(shape, state, labels, actions, device),
            log_std: Param::from_tensor(Tensor::full([actions], init_log_std, device)),
        }
    }

    /// Action means `[batch, actions]`; `c` holds one-hot labels.
    pub fn forward(&self, s: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
        self.mean.forward_onehot(s, c)
    }

    /// log pi(a | s, c) per row, `[batch, 1]`, from the means of [`forward`](Self::forward).
    pub fn log_prob(&self, mean: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
        let [n, m] = mean.dims();
        let log_std = self.log_std.val().unsqueeze::<2>().expand([n, m]);
        let z = (a - mean) * log_std.clone().neg().exp();
        (z.square().mul_scalar(-0.5) - log_std - HALF_LN_2PI).sum_dim(1)
    }

    /// Entropy of the Gaussian (nats), a scalar tensor.
    pub fn entropy(&self) -> Tensor<1> {
        let m = self.log_std.val().dims()[0] as f32;
        self.log_std.val().sum().add_scalar(m * (0.5 + HALF_LN_2PI))
    }
}

//! The four networks of Triple-GAIL: the Gaussian policy and the value net of the generator, the
//! selector and the discriminator. States reach them normalised and actions scaled (see
//! `algo::task::TaskSpec::action_scale`), so every input is of order one.

use burn::module::{Module, Param};
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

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

    /// Action means `[batch, actions]`.
    pub fn forward(&self, s: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
        self.mean.forward(s, c)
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

/// Widths of the discriminator: one FC layer per input branch, then a joint FC branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct DiscShape {
    /// Width of each input branch (state, action, label).
    pub branch: usize,
    /// Joint hidden widths.
    pub joint: [usize; 2],
}

impl DiscShape {
    /// The paper's: 64 units per branch, then 128 x 64.
    pub fn paper() -> Self {
        DiscShape {
            branch: 64,
            joint: [128, 64],
        }
    }
    /// Browser and test size.
    pub fn small() -> Self {
        DiscShape {
            branch: 32,
            joint: [64, 32],
        }
    }
}

/// D(s, a, c) as a logit: sigmoid(logit) -> 1 on generated triples, 0 on expert ones.
#[derive(Module, Debug)]
pub struct Discriminator {
    s: Linear,
    a: Linear,
    c: Linear,
    j1: Linear,
    j2: Linear,
    out: Linear,
}

impl Discriminator {
    /// A discriminator of `state`, `actions` and `labels` inputs.
    pub fn new(
        shape: &DiscShape,
        state: usize,
        actions: usize,
        labels: usize,
        device: &Device,
    ) -> Self {
        let l = |a, b| LinearConfig::new(a, b).init(device);
        Discriminator {
            s: l(state, shape.branch),
            a: l(actions, shape.branch),
            c: l(labels, shape.branch),
            j1: l(3 * shape.branch, shape.joint[0]),
            j2: l(shape.joint[0], shape.joint[1]),
            out: l(shape.joint[1], 1),
        }
    }

    /// Logits `[batch, 1]`.
    pub fn forward(&self, s: Tensor<2>, a: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
        let h = Tensor::cat(
            vec![
                relu(self.s.forward(s)),
                relu(self.a.forward(a)),
                relu(self.c.forward(c)),
            ],
            1,
        );
        let h = relu(self.j2.forward(relu(self.j1.forward(h))));
        self.out.forward(h)
    }
}

//! The discriminator D(s, a, c) of Triple-GAIL: one FC branch per input (normalised state, scaled
//! action, one-hot label), then a joint FC branch to one logit.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// Widths of the discriminator: one FC layer per input branch, then a joint FC branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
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
    /// How many parameters [`Discriminator::new`] makes for these sizes.
    pub fn parameters(shape: &DiscShape, state: usize, actions: usize, labels: usize) -> usize {
        use super::net::dense;
        let b = shape.branch;
        [
            dense(state, b),
            dense(actions, b),
            dense(labels, b),
            dense(3 * b, shape.joint[0]),
            dense(shape.joint[0], shape.joint[1]),
            dense(shape.joint[1], 1),
        ]
        .iter()
        .fold(0, |n, &k| n.saturating_add(k))
    }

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

    /// Whether the state input carries the absorbing-state indicator for states of `state`
    /// features (the net was made with `state + 1` state inputs).
    pub fn has_indicator(&self, state: usize) -> bool {
        self.s.weight.dims()[0] == state + 1
    }

    /// Logits `[batch, 1]` of real states `s` (normalised, without the indicator; a net with the
    /// absorbing-state indicator gets it as 0).
    pub fn forward(&self, s: Tensor<2>, a: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
        let [n, state] = s.dims();
        let s = if self.has_indicator(state) {
            let zero = super::host::matrix(&vec![0.0; n], 1, &s.device());
            Tensor::cat(vec![s, zero], 1)
        } else {
            s
        };
        self.forward_marked(s, a, c)
    }

    /// Logits `[batch, 1]` of the absorbing state (every state feature 0, the indicator 1; the
    /// action 0) under the one-hot labels `c`, for a net of `state` state features and
    /// `actions` action inputs that has the indicator.
    pub fn forward_absorbing(&self, c: Tensor<2>, state: usize, actions: usize) -> Tensor<2> {
        let [n, _] = c.dims();
        let device = c.device();
        let mut s = vec![0f32; n * (state + 1)];
        for row in s.chunks_mut(state + 1) {
            row[state] = 1.0;
        }
        let s = super::host::matrix(&s, state + 1, &device);
        let a = super::host::matrix(&vec![0.0; n * actions], actions, &device);
        self.forward_marked(s, a, c)
    }

    /// Logits of states that already hold the indicator column, where the net has one.
    fn forward_marked(&self, s: Tensor<2>, a: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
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

//! The paper's conditioned network: the input vector runs through its own FC branch, the
//! conditioning vector (a one-hot label, or the previous action for the selector) through a
//! smaller FC branch whose last layer expands it to the input branch's feature size; the two are
//! concatenated and run through a joint FC branch to the output.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

/// Widths of a conditioned network.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct NetShape {
    /// Hidden widths of the input branch (the last one is the feature size).
    pub input: [usize; 2],
    /// Hidden width of the conditioning branch before its expansion to the feature size.
    pub condition: usize,
    /// Hidden widths of the joint branch.
    pub joint: [usize; 2],
}

impl NetShape {
    /// The paper's generator/selector widths: state FC 256x256, label FC 128 (expanded to 256),
    /// joint 256x128.
    pub fn paper() -> Self {
        NetShape {
            input: [256, 256],
            condition: 128,
            joint: [256, 128],
        }
    }
    /// Small enough to train in a browser tab.
    pub fn web() -> Self {
        NetShape {
            input: [64, 64],
            condition: 32,
            joint: [64, 32],
        }
    }
    /// For tests and smoke runs.
    pub fn quick() -> Self {
        NetShape {
            input: [64, 64],
            condition: 16,
            joint: [64, 32],
        }
    }
}

/// f(x, c) with separate branches for x and c.
#[derive(Module, Debug)]
pub struct ConditionedNet {
    x1: Linear,
    x2: Linear,
    c1: Linear,
    c2: Linear,
    j1: Linear,
    j2: Linear,
    out: Linear,
}

/// Weights and biases of a dense layer from `a` to `b` units.
pub(crate) fn dense(a: usize, b: usize) -> usize {
    a.saturating_mul(b).saturating_add(b)
}

impl ConditionedNet {
    /// How many parameters [`ConditionedNet::new`] makes for these sizes (what a model file's
    /// section must hold before the network is built to read it).
    pub fn parameters(shape: &NetShape, x_size: usize, c_size: usize, out_size: usize) -> usize {
        let feat = shape.input[1];
        [
            dense(x_size, shape.input[0]),
            dense(shape.input[0], feat),
            dense(c_size, shape.condition),
            dense(shape.condition, feat),
            dense(2 * feat, shape.joint[0]),
            dense(shape.joint[0], shape.joint[1]),
            dense(shape.joint[1], out_size),
        ]
        .iter()
        .fold(0, |n, &k| n.saturating_add(k))
    }

    /// A network from `x_size` and `c_size` inputs to `out_size` outputs.
    pub fn new(
        shape: &NetShape,
        x_size: usize,
        c_size: usize,
        out_size: usize,
        device: &Device,
    ) -> Self {
        let l = |a, b| LinearConfig::new(a, b).init(device);
        let feat = shape.input[1];
        ConditionedNet {
            x1: l(x_size, shape.input[0]),
            x2: l(shape.input[0], feat),
            c1: l(c_size, shape.condition),
            c2: l(shape.condition, feat),
            j1: l(2 * feat, shape.joint[0]),
            j2: l(shape.joint[0], shape.joint[1]),
            out: l(shape.joint[1], out_size),
        }
    }

    /// Forward pass: `x` is `[batch, x_size]`, `c` is `[batch, c_size]`.
    pub fn forward(&self, x: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
        let x = relu(self.x2.forward(relu(self.x1.forward(x))));
        let c = relu(self.c2.forward(relu(self.c1.forward(c))));
        let h = Tensor::cat(vec![x, c], 1);
        let h = relu(self.j2.forward(relu(self.j1.forward(h))));
        self.out.forward(h)
    }

    /// The same network with its outputs multiplied by `k` (its last layer's weights and bias
    /// scaled): a softmax over them is the original's at temperature `1 / k`.
    pub fn with_output_scale(mut self, k: f32) -> Self {
        self.out.weight = burn::module::Param::from_tensor(self.out.weight.val().mul_scalar(k));
        if let Some(b) = self.out.bias.take() {
            self.out.bias = Some(burn::module::Param::from_tensor(b.val().mul_scalar(k)));
        }
        self
    }

    /// [`forward`](Self::forward) for a `c` whose rows are one-hot (a label): the same function,
    /// cheaper. The condition branch and its half of the first joint layer take only `c_size`
    /// distinct values, so they are computed once per label and each row picks its own by a
    /// product with `c`; this saves about a third of the paper-sized generator's arithmetic.
    pub fn forward_onehot(&self, x: Tensor<2>, c: Tensor<2>) -> Tensor<2> {
        let [_, k] = c.dims();
        let eye = Tensor::eye(k, &c.device());
        let per_label = relu(self.c2.forward(relu(self.c1.forward(eye))));
        let w = self.j1.weight.val();
        let [inputs, width] = w.dims();
        let feat = inputs / 2;
        let wx = w.clone().slice([0..feat, 0..width]);
        let wc = w.slice([feat..inputs, 0..width]);
        let x = relu(self.x2.forward(relu(self.x1.forward(x))));
        let mut h = x.matmul(wx) + c.matmul(per_label.matmul(wc));
        if let Some(b) = &self.j1.bias {
            h = h + b.val().unsqueeze::<2>();
        }
        let h = relu(self.j2.forward(relu(h)));
        self.out.forward(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Distribution;

    #[test]
    fn forward_onehot_is_forward_on_one_hot_rows() {
        let dev = Device::flex();
        let net = ConditionedNet::new(&NetShape::paper(), 41, 3, 2, &dev);
        let x = Tensor::<2>::random([50, 41], Distribution::Normal(0.0, 1.0), &dev);
        let labels: Vec<f32> = (0..50)
            .flat_map(|i| {
                let mut r = [0f32; 3];
                r[i % 3] = 1.0;
                r
            })
            .collect();
        let c = crate::nn::host::matrix(&labels, 3, &dev);
        let a = crate::nn::host::values(net.forward(x.clone(), c.clone()));
        let b = crate::nn::host::values(net.forward_onehot(x, c));
        let scale = a.iter().fold(0f32, |m, v| m.max(v.abs()));
        let err = a
            .iter()
            .zip(&b)
            .fold(0f32, |m, (p, q)| m.max((p - q).abs()));
        assert!(scale > 1e-3, "outputs not all zero ({scale})");
        assert!(
            err <= 1e-5 * scale.max(1.0),
            "max difference {err} at scale {scale}"
        );
    }
}

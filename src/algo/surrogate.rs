//! The data of one policy update and the quantities both policy optimisers need: the
//! importance-weighted surrogate `mean(ratio * advantage) + lambda_H * H` and the mean
//! KL(old || new), for the diagonal Gaussian policy, the categorical one (the network's outputs
//! are then logits and an action is a one-hot vector), the factored Bernoulli one over flags
//! (one logit per flag, an action a 0/1 vector) or the onset head's Gaussian and masked event
//! ([`onset`]).

use burn::tensor::activation::{log_sigmoid, log_softmax, sigmoid, softmax};
use burn::tensor::{Device, Tensor, TensorData};

use super::onset;
use crate::nn::host::matrix;
use crate::nn::GaussianPolicy;
use crate::task::Head;

/// The samples of one policy update (host vectors, row-major).
#[derive(Clone, Debug, Default)]
pub struct PolicyData {
    /// `n x state` normalised states.
    pub s: Vec<f32>,
    /// `n x labels` one-hot labels.
    pub c: Vec<f32>,
    /// `n x actions` scaled actions taken.
    pub a: Vec<f32>,
    /// `n` advantages (normalised by the caller).
    pub adv: Vec<f32>,
    /// With the onset head, `n x 2` allowed events (begin left, begin right; 1 or 0) of each
    /// row; empty otherwise.
    pub allowed: Vec<f32>,
    /// With the lane-change primitive, `n x g` weights of the Gaussian's dimensions in the
    /// log-probability ([`crate::task::TaskSpec::gaussian_weights`]); empty otherwise.
    pub gauss_weights: Vec<f32>,
}

/// Tensors of a [`PolicyData`] on one device, with the old policy's means and log-probabilities.
pub struct PolicyBatch {
    pub(crate) s: Tensor<2>,
    pub(crate) c: Tensor<2>,
    pub(crate) a: Tensor<2>,
    pub(crate) adv: Tensor<2>,
    pub(crate) old_mean: Tensor<2>,
    pub(crate) old_logp: Tensor<2>,
    pub(crate) old_log_std: Tensor<1>,
    pub(crate) n: usize,
    /// The policy's distribution.
    pub(crate) head: Head,
    /// The onset head's additive event masks (`[n, 3]`) and Gaussian dimensions.
    pub(crate) onset: Option<(Tensor<2>, usize)>,
    /// The Gaussian dimensions' weights in the log-probability (`[n, g]`), with the primitive.
    pub(crate) gauss_weights: Option<Tensor<2>>,
}

/// What one policy update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PolicyStep {
    /// Mean KL(old || new) of the accepted step (0 if rejected).
    pub kl: f64,
    /// Surrogate improvement of the accepted step.
    pub improvement: f64,
    /// Whether a step was taken.
    pub accepted: bool,
    /// Policy entropy after the step (nats).
    pub entropy: f64,
}

impl PolicyBatch {
    /// Move `d` to `device` and record `policy`'s means and log-probabilities as the old policy.
    pub fn new(
        d: &PolicyData,
        (state, labels, head): (usize, usize, Head),
        policy: &GaussianPolicy,
        device: &Device,
    ) -> Self {
        let n = d.adv.len();
        let actions = d.a.len() / n.max(1);
        let s = matrix(&d.s, state, device);
        let c = matrix(&d.c, labels, device);
        let a = matrix(&d.a, actions, device);
        let adv = matrix(&d.adv, 1, device);
        let onset = (head == Head::GaussianOnset).then(|| {
            let g = actions - crate::task::ONSET_EVENTS;
            (matrix(&onset::log_mask(&d.allowed), 3, device), g)
        });
        let gauss_weights = (!d.gauss_weights.is_empty()).then(|| {
            let g = d.gauss_weights.len() / n.max(1);
            matrix(&d.gauss_weights, g, device)
        });
        let old_mean = policy.forward(s.clone(), c.clone()).detach();
        let mut batch = PolicyBatch {
            old_logp: adv.clone(),
            s,
            c,
            a,
            adv,
            old_log_std: policy.log_std.val().detach(),
            old_mean,
            n,
            head,
            onset,
            gauss_weights,
        };
        batch.old_logp = batch
            .log_prob(policy, batch.old_mean.clone(), batch.a.clone())
            .detach();
        batch
    }

    /// log pi(a | s, c) per row (`[batch, 1]`) from the policy's outputs `out`.
    pub fn log_prob(&self, policy: &GaussianPolicy, out: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
        match &self.onset {
            Some((mask, g)) => onset::log_prob(
                policy,
                out,
                a,
                (mask.clone(), *g),
                self.gauss_weights.clone(),
            ),
            None => log_prob(policy, self.head, out, a),
        }
    }

    /// The policy's entropy (nats; for a categorical or flag policy the mean over the batch of
    /// outputs `out`), a scalar tensor.
    pub fn entropy(&self, policy: &GaussianPolicy, out: Tensor<2>) -> Tensor<1> {
        match self.head {
            Head::Categorical => {
                let lp = log_softmax(out, 1);
                (lp.clone().exp() * lp).sum_dim(1).mean().neg()
            }
            Head::Flags => {
                // per flag -p log p - (1 - p) log(1 - p), summed over the flags
                let (on, off) = (log_sigmoid(out.clone()), log_sigmoid(out.neg()));
                (on.clone().exp() * on + off.clone().exp() * off)
                    .sum_dim(1)
                    .mean()
                    .neg()
            }
            Head::Gaussian => policy.entropy(),
            Head::GaussianOnset => {
                let (mask, g) = self.onset.clone().expect("an onset batch has its masks");
                onset::entropy(policy, out, mask, g)
            }
        }
    }

    /// Surrogate `mean(ratio * adv) + entropy_weight * H` of `policy` (a scalar tensor).
    pub fn surrogate(&self, policy: &GaussianPolicy, entropy_weight: f64) -> Tensor<1> {
        let out = policy.forward(self.s.clone(), self.c.clone());
        self.surrogate_of(policy, out, entropy_weight)
    }

    /// [`surrogate`](Self::surrogate) from the policy's outputs `out` on this batch.
    fn surrogate_of(
        &self,
        policy: &GaussianPolicy,
        out: Tensor<2>,
        entropy_weight: f64,
    ) -> Tensor<1> {
        let ratio =
            (self.log_prob(policy, out.clone(), self.a.clone()) - self.old_logp.clone()).exp();
        (ratio * self.adv.clone()).mean() + self.entropy(policy, out).mul_scalar(entropy_weight)
    }

    /// The mean KL(old || policy) and the surrogate of `policy`, from one forward pass: what a
    /// line search asks of each candidate.
    pub fn kl_and_surrogate(
        &self,
        policy: &GaussianPolicy,
        entropy_weight: f64,
    ) -> (Tensor<1>, Tensor<1>) {
        let out = policy.forward(self.s.clone(), self.c.clone());
        (
            self.kl_of(policy, out.clone()),
            self.surrogate_of(policy, out, entropy_weight),
        )
    }

    /// The policy's entropy on this batch (nats), a scalar tensor.
    pub fn entropy_of(&self, policy: &GaussianPolicy) -> Tensor<1> {
        let out = if self.head != Head::Gaussian {
            policy.forward(self.s.clone(), self.c.clone())
        } else {
            // a Gaussian's entropy does not depend on the outputs
            self.old_mean.clone()
        };
        self.entropy(policy, out)
    }

    /// Mean KL(old || policy) over the batch (a scalar tensor).
    pub fn kl(&self, policy: &GaussianPolicy) -> Tensor<1> {
        let mean = policy.forward(self.s.clone(), self.c.clone());
        self.kl_of(policy, mean)
    }

    /// [`kl`](Self::kl) from the policy's outputs `mean` on this batch.
    fn kl_of(&self, policy: &GaussianPolicy, mean: Tensor<2>) -> Tensor<1> {
        match self.head {
            Head::Categorical => {
                let lp0 = log_softmax(self.old_mean.clone(), 1);
                let lp1 = log_softmax(mean, 1);
                return (lp0.clone().exp() * (lp0 - lp1)).sum_dim(1).mean();
            }
            Head::Flags => {
                // per flag p0 log(p0 / p1) + (1 - p0) log((1 - p0) / (1 - p1)), summed
                let (on0, off0) = (
                    log_sigmoid(self.old_mean.clone()),
                    log_sigmoid(self.old_mean.clone().neg()),
                );
                let (on1, off1) = (log_sigmoid(mean.clone()), log_sigmoid(mean.neg()));
                return (on0.clone().exp() * (on0 - on1) + off0.clone().exp() * (off0 - off1))
                    .sum_dim(1)
                    .mean();
            }
            Head::GaussianOnset => {
                let (mask, g) = self.onset.clone().expect("an onset batch has its masks");
                return onset::kl(
                    (self.old_mean.clone(), self.old_log_std.clone()),
                    (mean, policy.log_std.val()),
                    mask,
                    g,
                );
            }
            Head::Gaussian => {}
        }
        let [n, m] = mean.dims();
        let ls1 = policy.log_std.val().unsqueeze::<2>().expand([n, m]);
        let ls0 = self.old_log_std.clone().unsqueeze::<2>().expand([n, m]);
        let var1 = ls1.clone().mul_scalar(2.0).exp();
        let var0 = ls0.clone().mul_scalar(2.0).exp();
        let d = (self.old_mean.clone() - mean).square();
        let kl = ls1 - ls0 + (var0 + d) / var1.mul_scalar(2.0) - 0.5;
        kl.sum_dim(1).mean()
    }
}

impl PolicyBatch {
    /// The same batch on the inner (non-autodiff) device.
    pub fn inner(&self) -> PolicyBatch {
        PolicyBatch {
            s: self.s.clone().inner(),
            c: self.c.clone().inner(),
            a: self.a.clone().inner(),
            adv: self.adv.clone().inner(),
            old_mean: self.old_mean.clone().inner(),
            old_logp: self.old_logp.clone().inner(),
            old_log_std: self.old_log_std.clone().inner(),
            n: self.n,
            head: self.head,
            onset: self.onset.as_ref().map(|(m, g)| (m.clone().inner(), *g)),
            gauss_weights: self.gauss_weights.as_ref().map(|w| w.clone().inner()),
        }
    }

    /// The rows `idx` of the batch.
    pub fn rows(&self, idx: &[usize]) -> PolicyBatch {
        let device = self.s.device();
        let ids = Tensor::<1, burn::tensor::Int>::from_data(
            TensorData::new(
                idx.iter().map(|&i| i as i64).collect::<Vec<_>>(),
                [idx.len()],
            ),
            &device,
        );
        PolicyBatch {
            s: self.s.clone().select(0, ids.clone()),
            c: self.c.clone().select(0, ids.clone()),
            a: self.a.clone().select(0, ids.clone()),
            adv: self.adv.clone().select(0, ids.clone()),
            old_mean: self.old_mean.clone().select(0, ids.clone()),
            old_logp: self.old_logp.clone().select(0, ids.clone()),
            old_log_std: self.old_log_std.clone(),
            n: idx.len(),
            head: self.head,
            onset: self
                .onset
                .as_ref()
                .map(|(m, g)| (m.clone().select(0, ids.clone()), *g)),
            gauss_weights: self
                .gauss_weights
                .as_ref()
                .map(|w| w.clone().select(0, ids)),
        }
    }
}

/// log pi(a | s, c) per row: Gaussian from the means `out`, categorical from the logits `out`
/// and one-hot actions `a`, or a product of Bernoullis from one logit per flag and 0/1 `a`.
fn log_prob(policy: &GaussianPolicy, head: Head, out: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
    match head {
        Head::Categorical => (log_softmax(out, 1) * a).sum_dim(1),
        Head::Flags => flag_log_prob(out, a),
        Head::Gaussian | Head::GaussianOnset => policy.log_prob(out, a),
    }
}

/// Per row `sum_d a_d log sigmoid(z_d) + (1 - a_d) log sigmoid(-z_d)` of flag logits `z` and 0/1
/// flags `a` (`[batch, 1]`): the log-probability of the flags, and minus the binary cross
/// entropy behaviour cloning minimises.
pub fn flag_log_prob(z: Tensor<2>, a: Tensor<2>) -> Tensor<2> {
    let off = a.clone().neg().add_scalar(1.0);
    (log_sigmoid(z.clone()) * a + log_sigmoid(z.neg()) * off).sum_dim(1)
}

/// On-probabilities of flag logits (`[batch, flags]`).
pub fn flag_probabilities(logits: Tensor<2>) -> Tensor<2> {
    sigmoid(logits)
}

/// Choice probabilities of categorical logits (`[batch, choices]`).
pub fn probabilities(logits: Tensor<2>) -> Tensor<2> {
    softmax(logits, 1)
}

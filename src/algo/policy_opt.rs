//! Policy optimisation of the Gaussian generator: TRPO (the paper's) and PPO behind one
//! interface.
//!
//! TRPO maximises the importance-weighted surrogate `mean(ratio * advantage) + lambda_H * H` under
//! `mean KL(old || new) <= max_kl`. burn has no second-order gradients, so the Fisher-vector
//! product uses the analytic Fisher of a diagonal Gaussian with state-independent log-std:
//! `F v = [J^T diag(sigma^-2) J v_mean / N ; 2 v_logstd]`, where J is the Jacobian of the action
//! means over the batch. `J v` comes from a central difference of the means and `J^T u` from one
//! backward pass of `sum(mean * u)`. Conjugate gradient solves `(F + damping I) x = g`; the step
//! `x * sqrt(2 max_kl / x.Fx)` is backtracked (halving) until the KL is within `kl_tolerance *
//! max_kl` and the surrogate improves; otherwise the old parameters are kept.

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};

pub use crate::nn::host::values;

use crate::error::{Error, Result};
use crate::nn::flat;
use crate::nn::host::{matrix, scalar};
use crate::nn::models::GaussianPolicy;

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
}

/// Tensors of a [`PolicyData`] on one device, with the old policy's means and log-probabilities.
pub struct PolicyBatch {
    s: Tensor<2>,
    c: Tensor<2>,
    a: Tensor<2>,
    adv: Tensor<2>,
    old_mean: Tensor<2>,
    old_logp: Tensor<2>,
    old_log_std: Tensor<1>,
    n: usize,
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
        state: usize,
        labels: usize,
        policy: &GaussianPolicy,
        device: &Device,
    ) -> Self {
        let n = d.adv.len();
        let actions = d.a.len() / n.max(1);
        let s = matrix(&d.s, state, device);
        let c = matrix(&d.c, labels, device);
        let a = matrix(&d.a, actions, device);
        let adv = matrix(&d.adv, 1, device);
        let old_mean = policy.forward(s.clone(), c.clone()).detach();
        let old_logp = policy.log_prob(old_mean.clone(), a.clone()).detach();
        let old_log_std = policy.log_std.val().detach();
        PolicyBatch {
            s,
            c,
            a,
            adv,
            old_mean,
            old_logp,
            old_log_std,
            n,
        }
    }

    /// Surrogate `mean(ratio * adv) + entropy_weight * H` of `policy` (a scalar tensor).
    pub fn surrogate(&self, policy: &GaussianPolicy, entropy_weight: f64) -> Tensor<1> {
        let mean = policy.forward(self.s.clone(), self.c.clone());
        let ratio = (policy.log_prob(mean, self.a.clone()) - self.old_logp.clone()).exp();
        (ratio * self.adv.clone()).mean() + policy.entropy().mul_scalar(entropy_weight)
    }

    /// Mean KL(old || policy) over the batch (a scalar tensor).
    pub fn kl(&self, policy: &GaussianPolicy) -> Tensor<1> {
        let mean = policy.forward(self.s.clone(), self.c.clone());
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

/// `F v + damping v` for the policy at `policy` (autodiff) on `batch`; `v` is flat over the
/// policy's parameters (mean net first, log-std last).
pub fn fisher_vector_product(
    policy: &GaussianPolicy,
    batch: &PolicyBatch,
    v: &[f32],
    damping: f64,
) -> Vec<f32> {
    let m = policy.log_std.val().dims()[0];
    let total = v.len();
    let vmax = v[..total - m].iter().fold(0f32, |a, x| a.max(x.abs()));
    let mut out = vec![0f32; total];
    if vmax > 0.0 {
        // J v by a forward difference of the means, with a parameter change of at most 1e-3.
        let eps = 1e-3 / vmax;
        let base = flat::params(policy);
        let mut shifted = base.clone();
        for (p, x) in shifted[..total - m].iter_mut().zip(&v[..total - m]) {
            *p += eps * x;
        }
        let moved = flat::assign(policy.clone(), &shifted).valid();
        let inner_s = batch.s.clone().inner();
        let inner_c = batch.c.clone().inner();
        let jv = (moved.forward(inner_s, inner_c) - batch.old_mean.clone().inner()).div_scalar(eps);
        // u = diag(sigma^-2) J v / N
        let [n, am] = jv.dims();
        let inv_var = batch
            .old_log_std
            .clone()
            .inner()
            .mul_scalar(-2.0)
            .exp()
            .unsqueeze::<2>()
            .expand([n, am]);
        let u = (jv * inv_var).div_scalar(batch.n as f64);
        let u = Tensor::from_data(u.into_data(), &batch.s.device());
        // J^T u by one backward pass of sum(mean * u).
        let mean = policy.forward(batch.s.clone(), batch.c.clone());
        let grads = GradientsParams::from_grads((mean * u).sum().backward(), policy);
        out = flat::grads(policy, &grads);
    }
    for k in total - m..total {
        out[k] = 2.0 * v[k];
    }
    for (o, x) in out.iter_mut().zip(v) {
        *o += damping as f32 * x;
    }
    out
}

/// Solve `A x = b` by conjugate gradient with `iters` iterations.
pub fn conjugate_gradient(
    mut av: impl FnMut(&[f32]) -> Vec<f32>,
    b: &[f32],
    iters: usize,
) -> Vec<f32> {
    let mut x = vec![0f32; b.len()];
    let mut r = b.to_vec();
    let mut p = b.to_vec();
    let mut rr = flat::dot(&r, &r);
    for _ in 0..iters {
        if rr < 1e-20 {
            break;
        }
        let ap = av(&p);
        let pap = flat::dot(&p, &ap);
        if pap <= 0.0 || !pap.is_finite() {
            break;
        }
        let alpha = (rr / pap) as f32;
        for i in 0..x.len() {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        let rr_new = flat::dot(&r, &r);
        let beta = (rr_new / rr) as f32;
        for i in 0..p.len() {
            p[i] = r[i] + beta * p[i];
        }
        rr = rr_new;
    }
    x
}

/// TRPO's settings as the step needs them.
#[derive(Clone, Copy, Debug)]
pub struct TrpoParams {
    /// Trust region.
    pub max_kl: f64,
    /// CG iterations.
    pub cg_iters: usize,
    /// Damping.
    pub damping: f64,
    /// Backtracking steps.
    pub backtracks: usize,
    /// KL acceptance factor.
    pub kl_tolerance: f64,
    /// Entropy weight.
    pub entropy_weight: f64,
}

/// One TRPO step of `policy` on `batch`; returns the new (or, if no step is acceptable, the old)
/// policy. A non-finite gradient is an error.
pub fn trpo_step(
    policy: GaussianPolicy,
    batch: &PolicyBatch,
    p: &TrpoParams,
) -> Result<(GaussianPolicy, PolicyStep)> {
    let surr = batch.surrogate(&policy, p.entropy_weight);
    let surr0 = scalar(surr.clone().detach());
    let grads = GradientsParams::from_grads(surr.backward(), &policy);
    let g = flat::grads(&policy, &grads);
    if g.iter().any(|x| !x.is_finite()) {
        return Err(Error::Numeric("non-finite policy gradient".into()));
    }
    let entropy = |pol: &GaussianPolicy| scalar(pol.entropy());
    if flat::dot(&g, &g) < 1e-24 {
        let h = entropy(&policy);
        return Ok((
            policy,
            PolicyStep {
                entropy: h,
                ..Default::default()
            },
        ));
    }
    let x = conjugate_gradient(
        |v| fisher_vector_product(&policy, batch, v, p.damping),
        &g,
        p.cg_iters,
    );
    let fx = fisher_vector_product(&policy, batch, &x, p.damping);
    let xfx = flat::dot(&x, &fx);
    if !(xfx.is_finite() && xfx > 0.0) {
        return Err(Error::Numeric(format!(
            "non-finite or non-positive x.Fx ({xfx})"
        )));
    }
    let scale = (2.0 * p.max_kl / xfx).sqrt() as f32;
    let theta0 = flat::params(&policy);
    let inner_batch = batch.inner();
    let mut frac = 1f32;
    for _ in 0..p.backtracks {
        let theta: Vec<f32> = theta0
            .iter()
            .zip(&x)
            .map(|(t, d)| t + frac * scale * d)
            .collect();
        let candidate = flat::assign(policy.clone(), &theta);
        let valid = candidate.valid();
        let kl = scalar(inner_batch.kl(&valid));
        let improvement = scalar(inner_batch.surrogate(&valid, p.entropy_weight)) - surr0;
        if kl.is_finite()
            && improvement.is_finite()
            && kl <= p.kl_tolerance * p.max_kl
            && improvement > 0.0
        {
            let h = entropy(&valid);
            return Ok((
                candidate,
                PolicyStep {
                    kl,
                    improvement,
                    accepted: true,
                    entropy: h,
                },
            ));
        }
        frac *= 0.5;
    }
    let h = entropy(&policy);
    Ok((
        policy,
        PolicyStep {
            entropy: h,
            ..Default::default()
        },
    ))
}

impl PolicyBatch {
    /// The same batch on the inner (non-autodiff) device.
    fn inner(&self) -> PolicyBatch {
        PolicyBatch {
            s: self.s.clone().inner(),
            c: self.c.clone().inner(),
            a: self.a.clone().inner(),
            adv: self.adv.clone().inner(),
            old_mean: self.old_mean.clone().inner(),
            old_logp: self.old_logp.clone().inner(),
            old_log_std: self.old_log_std.clone().inner(),
            n: self.n,
        }
    }

    fn rows(&self, idx: &[usize]) -> PolicyBatch {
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
            old_logp: self.old_logp.clone().select(0, ids),
            old_log_std: self.old_log_std.clone(),
            n: idx.len(),
        }
    }
}

/// PPO's settings as the update needs them.
#[derive(Clone, Copy, Debug)]
pub struct PpoParams {
    /// Ratio clip.
    pub clip: f64,
    /// Epochs.
    pub epochs: usize,
    /// Learning rate.
    pub lr: f64,
    /// Minibatch size.
    pub minibatch: usize,
    /// Entropy weight.
    pub entropy_weight: f64,
}

/// PPO epochs of the clipped surrogate on `batch` with Adam; `order` shuffles the minibatches.
pub fn ppo_update(
    mut policy: GaussianPolicy,
    optim: &mut ModuleOptimizer,
    batch: &PolicyBatch,
    p: &PpoParams,
    mut shuffle: impl FnMut(&mut Vec<usize>),
) -> Result<(GaussianPolicy, PolicyStep)> {
    let mut order: Vec<usize> = (0..batch.n).collect();
    for _ in 0..p.epochs {
        shuffle(&mut order);
        for chunk in order.chunks(p.minibatch) {
            let b = batch.rows(chunk);
            let mean = policy.forward(b.s.clone(), b.c.clone());
            let ratio = (policy.log_prob(mean, b.a.clone()) - b.old_logp.clone()).exp();
            let clipped = ratio.clone().clamp(1.0 - p.clip, 1.0 + p.clip);
            let obj = (ratio * b.adv.clone())
                .min_pair(clipped * b.adv.clone())
                .mean()
                + policy.entropy().mul_scalar(p.entropy_weight);
            let loss = obj.neg();
            let l = scalar(loss.clone().detach());
            if !l.is_finite() {
                return Err(Error::Numeric(format!("non-finite PPO loss ({l})")));
            }
            let grads = GradientsParams::from_grads(loss.backward(), &policy);
            policy = optim.step(p.lr, policy, grads);
        }
    }
    let inner = batch.inner();
    let valid = policy.valid();
    let kl = scalar(inner.kl(&valid));
    let entropy = scalar(valid.entropy());
    Ok((
        policy,
        PolicyStep {
            kl,
            improvement: 0.0,
            accepted: true,
            entropy,
        },
    ))
}

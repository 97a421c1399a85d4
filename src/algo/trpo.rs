//! TRPO, the paper's policy optimiser, on the Gaussian generator (or, on a discrete task, the
//! categorical or flag one).
//!
//! TRPO maximises the importance-weighted surrogate `mean(ratio * advantage) + lambda_H * H` under
//! `mean KL(old || new) <= max_kl`. burn has no second-order gradients, so the Fisher-vector
//! product uses the analytic Fisher of a diagonal Gaussian with state-independent log-std:
//! `F v = [J^T diag(sigma^-2) J v_mean / N ; 2 v_logstd]`, where J is the Jacobian of the action
//! means over the batch; for a categorical policy `F v = J^T (diag(p) - p p^T) J v / N` with J the
//! Jacobian of the logits and p the old choice probabilities, and for flags
//! `F v = J^T diag(p (1 - p)) J v / N` with p the old on-probabilities (the log-std entries,
//! unused, keep `2 v`); the onset head's is block-diagonal, the Gaussian's on its means and the
//! categorical's on the event's two free logits (`algo::onset`). `J v` comes from a forward difference of the means and `J^T u` from one
//! backward pass of `sum(mean * u)`. Conjugate gradient solves `(F + damping I) x = g`; the step
//! `x * sqrt(2 max_kl / x.Fx)` is backtracked (halving) until the KL is within `kl_tolerance *
//! max_kl` and the surrogate improves; otherwise the old parameters are kept. As in OpenAI
//! baselines, the Fisher-vector products may use a regular subsample of the batch
//! (`fisherSubsample`); the step's size is then set by the subsample's curvature, and the line
//! search's KL on the whole batch still bounds it.

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

use super::config::TrainConfig;
use super::surrogate::{flag_probabilities, probabilities, PolicyBatch, PolicyStep};
use crate::error::{Error, Result};
use crate::nn::flat;
use crate::nn::host::scalar;
use crate::nn::GaussianPolicy;
use crate::task::Head;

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
        let [n, am] = jv.dims();
        let u = if let Some((mask, g)) = &batch.onset {
            // block-diagonal: sigma^-2 on the means, diag(p) - p p^T on the event's logits
            super::onset::fisher_weights(
                batch.old_mean.clone().inner(),
                batch.old_log_std.clone().inner(),
                jv,
                mask.clone().inner(),
                *g,
            )
        } else if batch.head == Head::Categorical {
            // u = (diag(p) - p p^T) J v / N, the categorical Fisher in logit space
            let p = probabilities(batch.old_mean.clone().inner());
            let pjv = (p.clone() * jv.clone()).sum_dim(1).expand([n, am]);
            (p * (jv - pjv)).div_scalar(batch.n as f64)
        } else if batch.head == Head::Flags {
            // u = diag(p (1 - p)) J v / N, the Fisher of independent Bernoullis in logit space
            let p = flag_probabilities(batch.old_mean.clone().inner());
            let var = p.clone() * p.neg().add_scalar(1.0);
            (var * jv).div_scalar(batch.n as f64)
        } else {
            // u = diag(sigma^-2) J v / N
            let inv_var = batch
                .old_log_std
                .clone()
                .inner()
                .mul_scalar(-2.0)
                .exp()
                .unsqueeze::<2>()
                .expand([n, am]);
            (jv * inv_var).div_scalar(batch.n as f64)
        };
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
    /// Fisher-vector products on every this-many-th sample (1 = all).
    pub fisher_subsample: usize,
}

impl From<&TrainConfig> for TrpoParams {
    fn from(c: &TrainConfig) -> Self {
        TrpoParams {
            max_kl: c.trpo.max_kl,
            cg_iters: c.trpo.cg_iters,
            damping: c.trpo.damping,
            backtracks: c.trpo.backtracks,
            kl_tolerance: c.trpo.kl_tolerance,
            entropy_weight: c.entropy_weight,
            fisher_subsample: c.trpo.fisher_subsample,
        }
    }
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
        return Err(Error::numeric("non-finite policy gradient"));
    }
    let inner_batch = batch.inner();
    let entropy = |valid: &GaussianPolicy| scalar(inner_batch.entropy_of(valid));
    if flat::dot(&g, &g) < 1e-24 {
        let h = entropy(&policy.valid());
        return Ok((
            policy,
            PolicyStep {
                entropy: h,
                ..Default::default()
            },
        ));
    }
    let sub;
    let fisher_batch = if p.fisher_subsample > 1 && batch.n >= 2 * p.fisher_subsample {
        let rows: Vec<usize> = (0..batch.n).step_by(p.fisher_subsample).collect();
        sub = batch.rows(&rows);
        &sub
    } else {
        batch
    };
    let x = conjugate_gradient(
        |v| fisher_vector_product(&policy, fisher_batch, v, p.damping),
        &g,
        p.cg_iters,
    );
    let fx = fisher_vector_product(&policy, fisher_batch, &x, p.damping);
    let xfx = flat::dot(&x, &fx);
    if !(xfx.is_finite() && xfx > 0.0) {
        return Err(Error::numeric(format!(
            "non-finite or non-positive x.Fx ({xfx})"
        )));
    }
    let scale = (2.0 * p.max_kl / xfx).sqrt() as f32;
    let theta0 = flat::params(&policy);
    let mut frac = 1f32;
    for _ in 0..p.backtracks {
        let theta: Vec<f32> = theta0
            .iter()
            .zip(&x)
            .map(|(t, d)| t + frac * scale * d)
            .collect();
        let candidate = flat::assign(policy.clone(), &theta);
        let valid = candidate.valid();
        let (kl, surr) = inner_batch.kl_and_surrogate(&valid, p.entropy_weight);
        let (kl, improvement) = (scalar(kl), scalar(surr) - surr0);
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
    let h = entropy(&policy.valid());
    Ok((
        policy,
        PolicyStep {
            entropy: h,
            ..Default::default()
        },
    ))
}

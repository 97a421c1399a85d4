//! PPO with the clipped surrogate, an alternative to TRPO behind the same interface.

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};

use super::config::TrainConfig;
use super::surrogate::{PolicyBatch, PolicyStep};
use crate::error::{Error, Result};
use crate::nn::host::scalar;
use crate::nn::GaussianPolicy;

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

impl From<&TrainConfig> for PpoParams {
    fn from(c: &TrainConfig) -> Self {
        PpoParams {
            clip: c.ppo.clip,
            epochs: c.ppo.epochs,
            lr: c.ppo.lr,
            minibatch: c.minibatch,
            entropy_weight: c.entropy_weight,
        }
    }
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
            let out = policy.forward(b.s.clone(), b.c.clone());
            let ratio = (b.log_prob(&policy, out.clone(), b.a.clone()) - b.old_logp.clone()).exp();
            let clipped = ratio.clone().clamp(1.0 - p.clip, 1.0 + p.clip);
            let obj = (ratio * b.adv.clone())
                .min_pair(clipped * b.adv.clone())
                .mean()
                + b.entropy(&policy, out).mul_scalar(p.entropy_weight);
            let loss = obj.neg();
            let l = scalar(loss.clone().detach());
            if !l.is_finite() {
                return Err(Error::numeric(format!("non-finite PPO loss ({l})")));
            }
            let grads = GradientsParams::from_grads(loss.backward(), &policy);
            policy = optim.step(p.lr, policy, grads);
        }
    }
    let inner = batch.inner();
    let valid = policy.valid();
    let kl = scalar(inner.kl(&valid));
    let entropy = scalar(inner.entropy_of(&valid));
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

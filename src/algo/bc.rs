//! Behaviour cloning and the warm starts: the policy's mean regressed onto the expert's actions
//! (on a discrete task: the cross entropy of its logits against the expert's choices),
//! and the selector's cross entropy on the expert's labels (R_E), both on the expert training
//! data.

use burn::tensor::activation::log_softmax;

use super::context::UpdateCtx;
use super::minibatch::{descend, minibatches, Mean};
use super::players::{Optimisers, Players};
use super::samples::{gather, onehot, ExpertSamples};
use super::surrogate::flag_log_prob;
use crate::error::Result;
use crate::nn::host::matrix;
use crate::sim::SimRng;
use crate::task::Head;

/// Epochs of the warm starts: `policy` epochs of behaviour cloning of the policy and `selector`
/// epochs of cross entropy of the selector, on the same shuffled minibatches (policy first);
/// returns the last policy epoch's mean squared error (scaled units; cross entropy on a discrete
/// task), 0 without one.
pub fn warm_start(
    nets: &mut Players,
    opts: &mut Optimisers,
    expert: &ExpertSamples,
    (policy_epochs, selector_epochs): (usize, usize),
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<f64> {
    let (spec, config, dev, iteration) = (ctx.spec, ctx.config, ctx.dev, ctx.iteration);
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let e = expert;
    let mut epoch_mean = (0, Mean::default());
    minibatches(
        rng,
        e.len(),
        policy_epochs.max(selector_epochs),
        config.minibatch,
        |epoch, chunk, _| {
            let s = matrix(&gather(&e.s, sd, chunk), sd, dev);
            if epoch < policy_epochs {
                if epoch != epoch_mean.0 {
                    epoch_mean = (epoch, Mean::default());
                }
                let c_idx: Vec<usize> = chunk.iter().map(|&i| e.c_net[i]).collect();
                let c = matrix(&onehot(&c_idx, k), k, dev);
                let a = matrix(&gather(&e.a, ad, chunk), ad, dev);
                let out = nets.policy.forward(s.clone(), c);
                let loss = match spec.head {
                    Head::Categorical => (log_softmax(out, 1) * a).sum_dim(1).mean().neg(),
                    Head::Flags => flag_log_prob(out, a).mean().neg(),
                    Head::Gaussian => (out - a).square().mean(),
                };
                let l = descend(
                    &mut opts.policy,
                    config.bc_lr,
                    &mut nets.policy,
                    loss,
                    "the BC loss",
                    iteration,
                )?;
                epoch_mean.1.add(l);
            }
            if epoch < selector_epochs {
                let c_idx: Vec<usize> = chunk.iter().map(|&i| e.c[i]).collect();
                let c = matrix(&onehot(&c_idx, k), k, dev);
                let prev = matrix(&gather(&e.prev, ad, chunk), ad, dev);
                let ce = (log_softmax(nets.selector.forward(s, prev), 1) * c)
                    .sum_dim(1)
                    .mean()
                    .neg();
                descend(
                    &mut opts.selector,
                    config.bc_lr,
                    &mut nets.selector,
                    ce,
                    "the selector's warm-start loss",
                    iteration,
                )?;
            }
            Ok(())
        },
    )?;
    Ok(epoch_mean.1.get())
}

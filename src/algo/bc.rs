//! Behaviour cloning and the warm starts: the policy's mean regressed onto the expert's actions
//! (on a discrete task: the cross entropy of its logits against the expert's choices),
//! and the selector's cross entropy on the expert's labels (R_E), both on the expert training
//! data.

use burn::tensor::activation::log_softmax;
use burn::tensor::Tensor;

use super::context::UpdateCtx;
use super::minibatch::{descend, minibatches, Mean};
use super::onset;
use super::players::{Optimisers, Players};
use super::samples::{gather, onehot, ExpertSamples};
use super::selector;
use super::surrogate::flag_log_prob;
use crate::error::Result;
use crate::nn::host::{matrix, values};
use crate::sim::SimRng;
use crate::task::{Head, ONSET_EVENTS};

/// Epochs of the warm starts: `policy` epochs of behaviour cloning of the policy and `selector`
/// epochs of cross entropy of the selector, on the same shuffled minibatches (policy first);
/// returns the last policy epoch's mean squared error (scaled units; cross entropy on a discrete
/// task), 0 without one.
///
/// With `selector_expert` (a selector that learns from other expert data than the policy,
/// [`crate::task::Task::selector_expert`]) the selector's epochs run on it after the policy's.
pub fn warm_start(
    nets: &mut Players,
    opts: &mut Optimisers,
    expert: &ExpertSamples,
    selector_expert: Option<&ExpertSamples>,
    (policy_epochs, selector_epochs): (usize, usize),
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<f64> {
    let (spec, config, dev, iteration) = (ctx.spec, ctx.config, ctx.dev, ctx.iteration);
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let e = expert;
    let (shared_epochs, own_epochs) = match selector_expert {
        None => (selector_epochs, 0),
        Some(_) => (0, selector_epochs),
    };
    let mut epoch_mean = (0, Mean::default());
    minibatches(
        rng,
        e.len(),
        policy_epochs.max(shared_epochs),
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
                    Head::GaussianOnset => {
                        let allowed = gather(&e.allowed, ONSET_EVENTS, chunk);
                        let g = spec.gaussian_dims();
                        let steered = if e.gauss_weights.is_empty() {
                            Vec::new()
                        } else {
                            gather(&e.gauss_weights, g, chunk)
                        };
                        let w = (e.onset_weight, config.onset_loss_weight as f32);
                        onset_loss(out, a, (&allowed, &steered), w, g, dev)
                    }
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
            if epoch < shared_epochs {
                selector_step(nets, opts, e, chunk, s, ctx)?;
            }
            Ok(())
        },
    )?;
    if let Some(se) = selector_expert {
        minibatches(
            rng,
            se.len(),
            own_epochs,
            config.minibatch,
            |_, chunk, _| {
                let s = matrix(&gather(&se.s, sd, chunk), sd, dev);
                selector_step(nets, opts, se, chunk, s, ctx)
            },
        )?;
    }
    Ok(epoch_mean.1.get())
}

/// One Adam step of the selector's cross entropy on the expert labels of `chunk` of `e` (whose
/// states `s` the caller has gathered).
fn selector_step(
    nets: &mut Players,
    opts: &mut Optimisers,
    e: &ExpertSamples,
    chunk: &[usize],
    s: Tensor<2>,
    ctx: &UpdateCtx,
) -> Result<()> {
    let (spec, dev) = (ctx.spec, ctx.dev);
    let (ad, k) = (spec.action_size, spec.labels);
    let c_idx: Vec<usize> = chunk.iter().map(|&i| e.c[i]).collect();
    let c = matrix(&onehot(&c_idx, k), k, dev);
    let prev = matrix(&gather(&e.prev, ad, chunk), ad, dev);
    let ce = (log_softmax(selector::logits(&nets.selector, spec, s, prev), 1) * c)
        .sum_dim(1)
        .mean()
        .neg();
    descend(
        &mut opts.selector,
        ctx.config.bc_lr,
        &mut nets.selector,
        ce,
        "the selector's warm-start loss",
        ctx.iteration,
    )?;
    Ok(())
}

/// Behaviour cloning's loss for the onset head: the mean squared error of the means on the
/// Gaussian's `g` dimensions, plus the cross entropy of the expert's event (none, left, right)
/// under the allowed events, each row that shows an event weighing `weight` (about 1 / hazard:
/// the onsets are a handful among the steps that allow one) and averaged over the rows that
/// allow any; the weight's bias is taken out of the logits (prior correction), so they stay the
/// expert's hazard. The cross entropy weighs `loss_weight` (`onsetLossWeight`) against the
/// squared error; `gauss_weights` (`n x g`, or empty for all 1) leave out of the squared error
/// the dimensions the lane-change primitive steers.
fn onset_loss(
    out: Tensor<2>,
    a: Tensor<2>,
    (allowed, gauss_weights): (&[f32], &[f32]),
    (weight, loss_weight): (f32, f32),
    g: usize,
    dev: &burn::tensor::Device,
) -> Tensor<1> {
    let n = allowed.len() / ONSET_EVENTS;
    // the cross entropy of the logits plus ln(weight) on the lateral events: weighted, its
    // optimum is the expert's odds times the weight there, so the logits themselves learn the
    // expert's odds (calibrated: the policy draws its events with the experts' hazard)
    let shift = weight.max(1.0).ln();
    let mut mask = onset::log_mask(allowed);
    for row in mask.chunks_mut(3) {
        row[1] += shift;
        row[2] += shift;
    }
    let mask = matrix(&mask, 3, dev);
    let (mean, lp) = onset::split(out, g, mask);
    let sq = (mean - a.clone().slice([0..n, 0..g])).square();
    let mse = if gauss_weights.is_empty() {
        sq.mean()
    } else {
        (sq * matrix(gauss_weights, g, dev))
            .sum()
            .div_scalar((n * g) as f64)
    };
    let events = onset::events(a, g);
    let ce = (lp * events.clone()).sum_dim(1).neg();
    let ev = values(events.clone().detach());
    let w: Vec<f32> = (0..n)
        .map(|i| {
            let open = allowed[2 * i] > 0.5 || allowed[2 * i + 1] > 0.5;
            let begun = ev[3 * i] < 0.5;
            match (open, begun) {
                (false, _) => 0.0,
                (true, true) => weight,
                (true, false) => 1.0,
            }
        })
        .collect();
    let total: f32 = w.iter().sum();
    if total <= 0.0 {
        return mse;
    }
    mse + (ce * matrix(&w, 1, dev))
        .sum()
        .div_scalar(total)
        .mul_scalar(loss_weight)
}

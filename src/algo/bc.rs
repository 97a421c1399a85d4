//! Warm starts before the first iteration: behaviour cloning of the policy means and cross
//! entropy of the selector on the expert training data.

use burn::tensor::activation::log_softmax;
use burn::tensor::Device;

use super::config::TrainConfig;
use super::minibatch::{descend, minibatches, Mean};
use super::players::{Optimisers, Players};
use super::samples::{gather, onehot, ExpertSamples};
use crate::error::Result;
use crate::nn::host::matrix;
use crate::sim::SimRng;
use crate::task::TaskSpec;

/// `config.bc_epochs` epochs of both warm starts (policy, then selector, on each minibatch) at
/// `config.bc_lr`; returns the last epoch's mean behaviour-cloning squared error (scaled units).
#[allow(clippy::too_many_arguments)]
pub fn warm_start(
    nets: &mut Players,
    opts: &mut Optimisers,
    expert: &ExpertSamples,
    spec: &TaskSpec,
    config: &TrainConfig,
    rng: &mut SimRng,
    dev: &Device,
    iteration: usize,
) -> Result<f64> {
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let e = expert;
    let mut epoch_mean = (0, Mean::default());
    minibatches(
        rng,
        e.len(),
        config.bc_epochs,
        config.minibatch,
        |epoch, chunk, _| {
            if epoch != epoch_mean.0 {
                epoch_mean = (epoch, Mean::default());
            }
            let s = matrix(&gather(&e.s, sd, chunk), sd, dev);
            let c_idx: Vec<usize> = chunk.iter().map(|&i| e.c[i]).collect();
            let c = matrix(&onehot(&c_idx, k), k, dev);
            let a = matrix(&gather(&e.a, ad, chunk), ad, dev);
            let prev = matrix(&gather(&e.prev, ad, chunk), ad, dev);
            let loss = (nets.policy.forward(s.clone(), c.clone()) - a)
                .square()
                .mean();
            let l = descend(
                &mut opts.policy,
                config.bc_lr,
                &mut nets.policy,
                loss,
                "the BC loss",
                iteration,
            )?;
            epoch_mean.1.add(l);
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
            Ok(())
        },
    )?;
    Ok(epoch_mean.1.get())
}

//! The generator's value net V(s, c): advantages and returns of generated episodes by GAE, and
//! the net's regression onto the returns.

use burn::optim::ModuleOptimizer;
use burn::tensor::Device;

use super::config::TrainConfig;
use super::context::UpdateCtx;
use super::gae::gae;
use super::minibatch::{descend, minibatches, Mean};
use super::samples::{gather, onehot, Generated};
use crate::error::Result;
use crate::nn::host::{matrix, values};
use crate::nn::ConditionedNet;
use crate::sim::SimRng;
use crate::task::{EpisodeEnd, TaskSpec};

/// The value net predicts returns divided by this.
pub const VALUE_SCALE: f32 = 10.0;

/// Advantages (normalised to zero mean and unit variance over the batch) and returns of every
/// generated step by GAE, per episode. An episode cut by the horizon bootstraps from the state
/// after its last step; a terminated one does not, unless `absorbing` gives, per label, the value
/// of the absorbing state its end leads to (in return units: its reward `/ (1 - gamma)`, as it
/// loops there for ever). `vnet` is the inference copy on `idev`.
pub fn advantages(
    vnet: &ConditionedNet,
    g: &Generated,
    rewards: &[f32],
    absorbing: Option<&[f32]>,
    spec: &TaskSpec,
    config: &TrainConfig,
    idev: &Device,
) -> (Vec<f32>, Vec<f32>) {
    let (sd, k) = (spec.state_size, spec.labels);
    let n = g.c.len();
    let c_hot = onehot(&g.c, k);
    let v_all = values(vnet.forward_onehot(matrix(&g.s, sd, idev), matrix(&c_hot, k, idev)));
    let label = |ep: &super::samples::EpisodeSpan| g.c.get(ep.start).copied().unwrap_or(0);
    // the states after the truncated episodes' last steps, valued in one pass
    let cut: Vec<_> = g
        .episodes
        .iter()
        .filter_map(|ep| ep.last.as_ref().map(|l| (ep, l)))
        .collect();
    let v_cut = if cut.is_empty() {
        Vec::new()
    } else {
        let s: Vec<f32> = cut.iter().flat_map(|(_, l)| l.iter().copied()).collect();
        let c: Vec<usize> = cut.iter().map(|(ep, _)| label(ep)).collect();
        values(vnet.forward_onehot(matrix(&s, sd, idev), matrix(&onehot(&c, k), k, idev)))
    };
    let mut v_cut = v_cut.into_iter();
    let mut adv = Vec::with_capacity(n);
    let mut ret = Vec::with_capacity(n);
    for ep in &g.episodes {
        let (start, len) = (ep.start, ep.len);
        let mut v: Vec<f32> = v_all[start..start + len]
            .iter()
            .map(|x| x * VALUE_SCALE)
            .collect();
        let (after, terminal) = match (ep.end, absorbing) {
            (EpisodeEnd::Truncated, _) => (v_cut.next().unwrap_or(0.0) * VALUE_SCALE, false),
            (EpisodeEnd::Terminated, Some(abs)) => (abs[label(ep)], false),
            (EpisodeEnd::Terminated, None) => (0.0, true),
        };
        v.push(after);
        let (a, r) = gae(
            &rewards[start..start + len],
            &v,
            terminal,
            config.gamma as f32,
            config.gae_lambda as f32,
        );
        adv.extend(a);
        ret.extend(r);
    }
    let mean_adv = adv.iter().map(|&x| x as f64).sum::<f64>() / n.max(1) as f64;
    let std_adv = (adv
        .iter()
        .map(|&x| (x as f64 - mean_adv).powi(2))
        .sum::<f64>()
        / n.max(1) as f64)
        .sqrt()
        .max(1e-8);
    let adv = adv
        .iter()
        .map(|&x| ((x as f64 - mean_adv) / std_adv) as f32)
        .collect();
    (adv, ret)
}

/// `config.value_epochs` epochs of Adam on the squared error of V(s, c) against the returns
/// `ret` / [`VALUE_SCALE`]; returns the mean loss.
pub fn update(
    value: &mut ConditionedNet,
    opt: &mut ModuleOptimizer,
    g: &Generated,
    ret: &[f32],
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<f64> {
    let (spec, config, dev, iteration) = (ctx.spec, ctx.config, ctx.dev, ctx.iteration);
    let (sd, k) = (spec.state_size, spec.labels);
    let c_hot = onehot(&g.c, k);
    let mut mean = Mean::default();
    minibatches(
        rng,
        g.c.len(),
        config.value_epochs,
        config.minibatch,
        |_, chunk, _| {
            let s = matrix(&gather(&g.s, sd, chunk), sd, dev);
            let c = matrix(&gather(&c_hot, k, chunk), k, dev);
            let target: Vec<f32> = chunk.iter().map(|&i| ret[i] / VALUE_SCALE).collect();
            let loss = (value.forward_onehot(s, c) - matrix(&target, 1, dev))
                .square()
                .mean();
            mean.add(descend(
                opt,
                config.value_lr,
                value,
                loss,
                "the value loss",
                iteration,
            )?);
            Ok(())
        },
    )?;
    Ok(mean.get())
}

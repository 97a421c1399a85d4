//! Step 2 of Algorithm 1: the rewards of one iteration's rollouts and their advantages and
//! returns.
//!
//! The reward is `-log D(s, a, c)`, clipped (or, as a diagnosis, the task's own outcome). How an
//! episode ended decides its return's tail: an episode cut by the horizon bootstraps from the
//! state after its last step; a terminated one (a game's end, a collision, a reached
//! destination) does not, unless absorbing states are on, where its end leads to the absorbing
//! state and the return collects that state's reward `-log D(s_abs, 0, c)` for ever after.

use super::config::RewardSource;
use super::context::UpdateCtx;
use super::metrics::IterationMetrics;
use super::samples::{finite, Generated};
use super::{gail, value};
use crate::error::Result;
use crate::nn::{ConditionedNet, Discriminator};

/// The rewards of `g` and their advantages and returns, by the inference copies of D and the
/// value net on `ctx.idev`; fills the rewards' part of `m` (the mean reward, its spread within
/// labels, the absorbing state's reward).
pub fn score(
    disc: &Discriminator,
    vnet: &ConditionedNet,
    g: &Generated,
    ctx: &UpdateCtx,
    m: &mut IterationMetrics,
) -> Result<(Vec<f32>, Vec<f32>)> {
    let (spec, cfg, idev) = (ctx.spec, ctx.config, ctx.idev);
    let rewards = match cfg.reward {
        RewardSource::Discriminator => gail::rewards(disc, g, spec, cfg.reward_clip, idev),
        RewardSource::Environment => outcome_rewards(g),
    };
    let absorbing = cfg
        .absorbing
        .then(|| gail::absorbing_rewards(disc, spec, cfg.reward_clip, idev));
    // the absorbing state's value: its reward, for ever
    let gamma = cfg.gamma as f32;
    let after: Option<Vec<f32>> = absorbing
        .as_ref()
        .map(|r| r.iter().map(|r| r / (1.0 - gamma)).collect());
    let advantages = value::advantages(vnet, g, &rewards, after.as_deref(), spec, cfg, idev);
    m.absorbing_reward = absorbing.map_or(0.0, |r| {
        r.iter().map(|&x| f64::from(x)).sum::<f64>() / r.len().max(1) as f64
    });
    m.mean_reward = finite(
        rewards.iter().map(|&r| r as f64).sum::<f64>() / g.c.len().max(1) as f64,
        "the mean reward",
        ctx.iteration,
    )?;
    m.reward_std = reward_std_by_label(&rewards, &g.c, spec.labels);
    Ok(advantages)
}

/// The mean over the labels present of the standard deviation of `rewards` within each label.
fn reward_std_by_label(rewards: &[f32], labels: &[usize], k: usize) -> f64 {
    let mut stds = Vec::new();
    for c in 0..k {
        let r: Vec<f64> = rewards
            .iter()
            .zip(labels)
            .filter(|(_, &l)| l == c)
            .map(|(&x, _)| f64::from(x))
            .collect();
        if r.len() > 1 {
            let m = r.iter().sum::<f64>() / r.len() as f64;
            let var = r.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (r.len() - 1) as f64;
            stds.push(var.sqrt());
        }
    }
    if stds.is_empty() {
        0.0
    } else {
        stds.iter().sum::<f64>() / stds.len() as f64
    }
}

/// The outcome reward of every generated step: 0, but +1 on the last step of an episode that
/// succeeded and -1 on the last of one that failed.
pub(crate) fn outcome_rewards(g: &Generated) -> Vec<f32> {
    let mut r = vec![0f32; g.c.len()];
    for e in g.episodes.iter().filter(|e| e.len > 0) {
        let last = e.start + e.len - 1;
        r[last] = if e.success {
            1.0
        } else if e.failed {
            -1.0
        } else {
            0.0
        };
    }
    r
}

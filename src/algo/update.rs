//! Steps 3-5 of Algorithm 1: the four players' updates from one iteration's rollouts, on two
//! lanes.
//!
//! The policy step and the other players' updates are independent given the rollouts (the
//! selector's probabilities for D come from its state before the update; the selector's
//! adversarial term reads the updated D). Natively they run on two threads scheduled by their
//! measured costs: the discriminator's epochs and then the policy step on one, the value net's
//! epochs and then the selector's (once D is updated; it is handed over with the shared RNG) on
//! the other. Each player has its own RNG or takes the shared one in a fixed order (D, then the
//! selector), so the result does not depend on the schedule; wasm runs the two lanes' work one
//! after the other.

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use web_time::Instant;

use super::config::{Algorithm, PolicyOptimizer};
use super::context::UpdateCtx;
use super::metrics::IterationMetrics;
use super::parallel;
use super::players::{Optimisers, Players};
use super::ppo::ppo_update;
use super::samples::{onehot, ExpertSamples, Generated};
use super::surrogate::{PolicyBatch, PolicyData, PolicyStep};
use super::trpo::trpo_step;
use super::{gail, selector, value};
use crate::error::{Error, Result};
use crate::nn::GaussianPolicy;
use crate::sim::SimRng;

/// What the updates of one iteration learn from: the rollouts, their advantages and returns
/// (from step 2), and the expert's training samples.
pub(crate) struct Learn<'a> {
    /// The generated samples.
    pub g: &'a Generated,
    /// Normalised advantages, one per step.
    pub adv: Vec<f32>,
    /// Returns, one per step.
    pub ret: Vec<f32>,
    /// The expert training data.
    pub expert: &'a ExpertSamples,
    /// The selector's expert training data (the same, unless the task gives the selector its
    /// own: [`crate::task::Task::selector_expert`]).
    pub selector_expert: &'a ExpertSamples,
}

/// Update the four players from `learn`, taking the players' seeds and the shared draws from
/// `rng`; fills the update's part of `m`. On an error the networks are left as they were, but
/// for the players whose update had already succeeded.
pub(crate) fn update_players(
    nets: &mut Players,
    opts: &mut Optimisers,
    rng: &mut SimRng,
    learn: Learn,
    ctx: &UpdateCtx,
    m: &mut IterationMetrics,
) -> Result<()> {
    let (spec, cfg, it) = (ctx.spec, ctx.config, ctx.iteration);
    let g = learn.g;
    let data = PolicyData {
        s: g.s.clone(),
        c: onehot(&g.c, spec.labels),
        a: g.sample.clone(),
        adv: learn.adv,
        allowed: g.allowed.clone(),
        gauss_weights: g.gauss_weights.clone(),
    };
    let batch = PolicyBatch::new(
        &data,
        (spec.state_size, spec.labels, spec.head),
        &nets.policy,
        ctx.dev,
    );
    let triple = cfg.algorithm == Algorithm::TripleGail;
    let probs = triple
        .then(|| selector::probabilities(&nets.selector.valid(), &g.s, &g.prev, spec, ctx.idev));
    let mut policy_rng = SimRng::seed_from_u64(rng.random());
    let mut value_rng = SimRng::seed_from_u64(rng.random());
    let Players {
        policy,
        value: vnet,
        selector: snet,
        disc,
    } = nets;
    let Optimisers {
        policy: popt,
        value: vopt,
        selector: sopt,
        disc: dopt,
    } = opts;
    let (expert, ret) = (learn.expert, &learn.ret);
    let learn_selector = learn.selector_expert;
    // D, updated, and the shared RNG, from the first lane to the selector on the second
    let (giver, taker) = parallel::hand_over();
    let timed = |t: Instant| t.elapsed().as_secs_f64();
    let (first, second) = parallel::lanes(
        || {
            let t = Instant::now();
            let d = gail::update(disc, dopt, g, expert, probs.as_deref(), rng, ctx);
            let td = timed(t);
            // a failed D update leaves the selector's update undone (the error is returned)
            giver.give(d.is_ok().then(|| (disc.valid(), rng)));
            let t = Instant::now();
            let p = policy_step(policy.clone(), popt, &batch, &mut policy_rng, ctx);
            (d.map(|d| (d, td)), p.map(|r| (r, timed(t))))
        },
        || {
            let t = Instant::now();
            let v = value::update(vnet, vopt, g, ret, &mut value_rng, ctx).map(|v| (v, timed(t)));
            let s = match taker.take() {
                Some((d, rng)) if triple => {
                    let t = Instant::now();
                    selector::update(snet, sopt, &d, g, learn_selector, rng, ctx)
                        .map(|s| (s, timed(t)))
                }
                _ => Ok((selector::SelectorStats::default(), 0.0)),
            };
            (v, s)
        },
    );
    let (disc_done, stepped) = first;
    let (valued, selected) = second;
    let (d, td) = disc_done?;
    let (s, ts) = selected?;
    let (v, tv) = valued?;
    let ((new_policy, step), tp) = stepped?;
    *policy = new_policy;
    m.policy_kl = step.kl;
    m.policy_improvement = step.improvement;
    m.step_accepted = if step.accepted { 1.0 } else { 0.0 };
    m.entropy = step.entropy;
    m.value_loss = v;
    m.disc_loss = d.loss;
    m.d_expert = d.d_expert;
    m.d_generated = d.d_generated;
    m.d_accuracy = d.accuracy;
    if triple {
        m.lambda_g = cfg.lambda_g.at(it);
        m.selector_loss = s.loss;
        m.selector_adversarial = s.adversarial;
        m.selector_signal_spread = s.signal_spread;
        m.r_e = s.r_e;
        m.r_g = s.r_g;
    }
    (m.policy_seconds, m.value_seconds) = (tp, tv);
    (m.disc_seconds, m.selector_seconds) = (td, ts);
    Ok(())
}

/// The policy update by the configured optimiser (`opt` and `rng` serve PPO).
fn policy_step(
    policy: GaussianPolicy,
    opt: &mut ModuleOptimizer,
    batch: &PolicyBatch,
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<(GaussianPolicy, PolicyStep)> {
    let cfg = ctx.config;
    let numeric = |e: Error| e.at_iteration(ctx.iteration + 1);
    match cfg.optimizer {
        PolicyOptimizer::Trpo => trpo_step(policy, batch, &cfg.into()).map_err(numeric),
        PolicyOptimizer::Ppo => {
            ppo_update(policy, opt, batch, &cfg.into(), |o| o.shuffle(rng)).map_err(numeric)
        }
    }
}

//! The adversarial part: the discriminator's update and the generator's rewards.
//!
//! The discriminator's convention is the paper's: D -> 1 on generated triples, 0 on expert ones.
//! It is trained by Adam on expert triples against generated triples (weight omega) and the same
//! generated (s, a) pairs labelled by the selector (weight 1 - omega), with the exact expectation
//! over the K labels, `sum_c C(c | s, a_prev) * loss(D(s, a, c))`. The reward of a generated step
//! is `-log D(s, a, c)`, clipped to `[0, rewardClip]`.

use burn::optim::ModuleOptimizer;
use burn::tensor::activation::{sigmoid, softplus};
use burn::tensor::Device;
use rand::Rng;

use super::context::UpdateCtx;
use super::minibatch::{descend, minibatches, Mean};
use super::samples::{gather, onehot, ExpertSamples, Generated};
use crate::error::Result;
use crate::nn::host::{matrix, values};
use crate::nn::Discriminator;
use crate::sim::SimRng;
use crate::task::TaskSpec;

/// Rewards `-log D(s, a, c)`, clipped to `[0, clip]`, per generated step; `disc` is the inference
/// copy (`valid()`) on `idev`.
pub fn rewards(
    disc: &Discriminator,
    g: &Generated,
    spec: &TaskSpec,
    clip: f64,
    idev: &Device,
) -> Vec<f32> {
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let logits = disc.forward(
        matrix(&g.s, sd, idev),
        matrix(&g.a, ad, idev),
        matrix(&onehot(&g.c, k), k, idev),
    );
    // -log sigmoid(l) = softplus(-l)
    values(softplus(logits.neg(), 1.0))
        .into_iter()
        .map(|r| r.clamp(0.0, clip as f32))
        .collect()
}

/// What a discriminator update did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscStats {
    /// Mean loss.
    pub loss: f64,
    /// Mean D on expert triples.
    pub d_expert: f64,
    /// Mean D on generated triples.
    pub d_generated: f64,
    /// The share of expert and generated triples D tells apart (D < 1/2 on expert ones, above
    /// on generated ones).
    pub accuracy: f64,
}

/// `config.disc_epochs` epochs of Adam on the discriminator loss over the generated data `g`,
/// each minibatch against as many expert triples drawn at random. With `probs`, the selector's
/// label probabilities of the generated steps (`n x labels`), the generated triples weigh omega
/// and the selector-labelled ones 1 - omega (Triple-GAIL); without, the generated triples weigh 1
/// (GAIL, CGAIL).
pub fn update(
    disc: &mut Discriminator,
    opt: &mut ModuleOptimizer,
    g: &Generated,
    expert: &ExpertSamples,
    probs: Option<&[f32]>,
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<DiscStats> {
    let (spec, config, dev, iteration) = (ctx.spec, ctx.config, ctx.dev, ctx.iteration);
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let omega = if probs.is_some() { config.omega } else { 1.0 };
    let ne = expert.len();
    let e = expert;
    let (mut loss_m, mut de, mut dg) = (Mean::default(), Mean::default(), Mean::default());
    let mut acc = Mean::default();
    minibatches(
        rng,
        g.c.len(),
        config.disc_epochs,
        config.minibatch,
        |_, chunk, rng| {
            let b = chunk.len();
            let e_idx: Vec<usize> = (0..b).map(|_| rng.random_range(0..ne)).collect();
            let ec: Vec<usize> = e_idx.iter().map(|&i| e.c_net[i]).collect();
            let le = disc.forward(
                matrix(&gather(&e.s, sd, &e_idx), sd, dev),
                matrix(&gather(&e.a, ad, &e_idx), ad, dev),
                matrix(&onehot(&ec, k), k, dev),
            );
            let gs = matrix(&gather(&g.s, sd, chunk), sd, dev);
            let ga = matrix(&gather(&g.a, ad, chunk), ad, dev);
            let gc: Vec<usize> = chunk.iter().map(|&i| g.c[i]).collect();
            let lg = disc.forward(gs.clone(), ga.clone(), matrix(&onehot(&gc, k), k, dev));
            // expert: -log(1 - D) = softplus(l); generated: -log D = softplus(-l)
            let mut loss = softplus(le.clone(), 1.0).mean()
                + softplus(lg.clone().neg(), 1.0).mean().mul_scalar(omega);
            let p = probs.map(|p| gather(p, k, chunk)).unwrap_or_default();
            for c in (0..k).filter(|_| probs.is_some()) {
                let lc = disc.forward(
                    gs.clone(),
                    ga.clone(),
                    matrix(&onehot(&vec![c; b], k), k, dev),
                );
                let w: Vec<f32> = (0..b).map(|j| p[j * k + c]).collect();
                loss = loss
                    + (softplus(lc.neg(), 1.0) * matrix(&w, 1, dev))
                        .mean()
                        .mul_scalar(1.0 - omega);
            }
            let d_e = values(sigmoid(le.clone().detach()).mean())[0] as f64;
            let d_g = values(sigmoid(lg.clone().detach()).mean())[0] as f64;
            let told = values(le.detach()).iter().filter(|&&l| l < 0.0).count()
                + values(lg.detach()).iter().filter(|&&l| l > 0.0).count();
            acc.add(told as f64 / (2 * b) as f64);
            let l = descend(
                opt,
                config.disc_lr,
                disc,
                loss,
                "the discriminator loss",
                iteration,
            )?;
            loss_m.add(l);
            de.add(d_e);
            dg.add(d_g);
            Ok(())
        },
    )?;
    Ok(DiscStats {
        loss: loss_m.get(),
        d_expert: de.get(),
        d_generated: dg.get(),
        accuracy: acc.get(),
    })
}

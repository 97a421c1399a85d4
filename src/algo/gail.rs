//! The adversarial part: the discriminator's update and the generator's rewards.
//!
//! The discriminator's convention is the paper's: D -> 1 on generated triples, 0 on expert ones.
//! It is trained by Adam on expert triples against generated triples (weight omega) and the same
//! generated (s, a) pairs labelled by the selector (weight 1 - omega), with the exact expectation
//! over the K labels, `sum_c C(c | s, a_prev) * loss(D(s, a, c))`. The reward of a generated step
//! is `-log D(s, a, c)`, clipped to `[0, rewardClip]`.

use burn::optim::ModuleOptimizer;
use burn::tensor::activation::{sigmoid, softplus};
use burn::tensor::{Device, Tensor};
use rand::Rng;

use super::context::UpdateCtx;
use super::minibatch::{descend, minibatches, Mean};
use super::samples::{gather, onehot, ExpertSamples, Generated};
use crate::error::Result;
use crate::nn::host::{matrix, values};
use crate::nn::Discriminator;
use crate::sim::SimRng;
use crate::task::{EpisodeEnd, TaskSpec};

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

/// Rewards `-log D(s_abs, 0, c)` of the absorbing state under every label `c`, clipped to
/// `[0, clip]`; `disc` must have the absorbing-state indicator.
pub fn absorbing_rewards(
    disc: &Discriminator,
    spec: &TaskSpec,
    clip: f64,
    idev: &Device,
) -> Vec<f32> {
    let k = spec.labels;
    let c: Vec<usize> = (0..k).collect();
    let logits = disc.forward_absorbing(
        matrix(&onehot(&c, k), k, idev),
        spec.state_size,
        spec.action_size,
    );
    values(softplus(logits.neg(), 1.0))
        .into_iter()
        .map(|r| r.clamp(0.0, clip as f32))
        .collect()
}

/// The rows D trains on from one side: `real` real triples (states, actions, labels) and after
/// them the absorbing triples of the episodes that ended in a terminal state (their labels).
struct Pool<'a> {
    s: &'a [f32],
    a: &'a [f32],
    c: &'a [usize],
    absorbing: &'a [usize],
}

impl Pool<'_> {
    fn len(&self) -> usize {
        self.c.len() + self.absorbing.len()
    }

    /// The label of row `i`.
    fn label(&self, i: usize) -> usize {
        self.c
            .get(i)
            .copied()
            .unwrap_or_else(|| self.absorbing[i - self.c.len()])
    }

    /// Rows `idx` as tensors: the real ones first, then the absorbing ones.
    fn batch(&self, idx: &[usize], spec: &TaskSpec, dev: &Device) -> Batch {
        let (sd, ad) = (spec.state_size, spec.action_size);
        let n = self.c.len();
        let real: Vec<usize> = idx.iter().copied().filter(|&i| i < n).collect();
        let mut order = real.clone();
        order.extend(idx.iter().copied().filter(|&i| i >= n));
        Batch {
            real: (!real.is_empty()).then(|| {
                (
                    matrix(&gather(self.s, sd, &real), sd, dev),
                    matrix(&gather(self.a, ad, &real), ad, dev),
                )
            }),
            absorbing: order.len() - real.len(),
            order,
        }
    }
}

/// A minibatch of one side's rows: the real triples' states and actions, then how many
/// absorbing ones; `order` says which pool row each logit is.
struct Batch {
    real: Option<(Tensor<2>, Tensor<2>)>,
    absorbing: usize,
    order: Vec<usize>,
}

impl Batch {
    /// D's logits of the rows in `order`, row j under label `labels[j]`.
    fn logits(
        &self,
        disc: &Discriminator,
        labels: &[usize],
        spec: &TaskSpec,
        dev: &Device,
    ) -> Tensor<2> {
        let k = spec.labels;
        let hot = |l: &[usize]| matrix(&onehot(l, k), k, dev);
        let real = self.order.len() - self.absorbing;
        let lr = self
            .real
            .as_ref()
            .map(|(s, a)| disc.forward(s.clone(), a.clone(), hot(&labels[..real])));
        let la = (self.absorbing > 0).then(|| {
            disc.forward_absorbing(hot(&labels[real..]), spec.state_size, spec.action_size)
        });
        match (lr, la) {
            (Some(x), Some(y)) => Tensor::cat(vec![x, y], 0),
            (Some(x), None) | (None, Some(x)) => x,
            (None, None) => matrix(&[], 1, dev),
        }
    }
}

/// `config.disc_epochs` epochs of Adam on the discriminator loss over the generated data `g`,
/// each minibatch against as many expert triples drawn at random. With `probs`, the selector's
/// label probabilities of the generated steps (`n x labels`), the generated triples weigh omega
/// and the selector-labelled ones 1 - omega (Triple-GAIL); without, the generated triples weigh 1
/// (GAIL, CGAIL). With absorbing states (`absorbing`), each side's pool holds after its real
/// triples one absorbing triple per episode that ended in a terminal state (generated: the
/// terminated rollouts, labelled as generated and, for the selector's term, with the selector's
/// probabilities at their last step; expert: `expert.terminal_labels`).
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
    let k = spec.labels;
    let omega = if probs.is_some() { config.omega } else { 1.0 };
    let e = expert;
    // the generated absorbing triples: the label and last step of every terminated episode
    let ended: Vec<(usize, usize)> = if config.absorbing {
        g.episodes
            .iter()
            .filter(|ep| ep.end == EpisodeEnd::Terminated && ep.len > 0)
            .map(|ep| (g.c[ep.start], ep.start + ep.len - 1))
            .collect()
    } else {
        Vec::new()
    };
    let gen_abs: Vec<usize> = ended.iter().map(|&(c, _)| c).collect();
    let exp_abs: &[usize] = if config.absorbing {
        &e.terminal_labels
    } else {
        &[]
    };
    let gen = Pool {
        s: &g.s,
        a: &g.a,
        c: &g.c,
        absorbing: &gen_abs,
    };
    let exp = Pool {
        s: &e.s,
        a: &e.a,
        c: &e.c_net,
        absorbing: exp_abs,
    };
    let (ne, n) = (exp.len(), g.c.len());
    // the selector's probabilities of row i of the generated pool
    let prob_row = |p: &[f32], i: usize, c: usize| {
        let step = if i < n { i } else { ended[i - n].1 };
        p[step * k + c]
    };
    let (mut loss_m, mut de, mut dg) = (Mean::default(), Mean::default(), Mean::default());
    let mut acc = Mean::default();
    minibatches(
        rng,
        gen.len(),
        config.disc_epochs,
        config.minibatch,
        |_, chunk, rng| {
            let b = chunk.len();
            let e_idx: Vec<usize> = (0..b).map(|_| rng.random_range(0..ne)).collect();
            let eb = exp.batch(&e_idx, spec, dev);
            let ec: Vec<usize> = eb.order.iter().map(|&i| exp.label(i)).collect();
            let le = eb.logits(disc, &ec, spec, dev);
            let gb = gen.batch(chunk, spec, dev);
            let gc: Vec<usize> = gb.order.iter().map(|&i| gen.label(i)).collect();
            let lg = gb.logits(disc, &gc, spec, dev);
            // expert: -log(1 - D) = softplus(l); generated: -log D = softplus(-l)
            let mut loss = softplus(le.clone(), 1.0).mean()
                + softplus(lg.clone().neg(), 1.0).mean().mul_scalar(omega);
            for c in (0..k).filter(|_| probs.is_some()) {
                let p = probs.unwrap_or_default();
                let lc = gb.logits(disc, &vec![c; b], spec, dev);
                let w: Vec<f32> = gb.order.iter().map(|&i| prob_row(p, i, c)).collect();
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

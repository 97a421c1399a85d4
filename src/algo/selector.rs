//! The selector C(c | s, a_prev): its objective, its update and its accuracy on expert data.
//!
//! The objective of Algorithm 1 (minimised) is `(1 - omega) * sum_c C(c | s, a_prev) log D(s, a, c)`
//! on generated data (D fixed; the exact expectation over labels, whose gradient flows through C)
//! `+ lambda_E * R_E + lambda_G(t) * R_G`, the cross entropies on expert data and on generated
//! data with the generating label.

use burn::optim::ModuleOptimizer;
use burn::tensor::activation::{log_softmax, softmax, softplus};
use burn::tensor::{Device, Tensor};
use rand::Rng;

use super::context::UpdateCtx;
use super::minibatch::{descend, minibatches, Mean};
use super::samples::{argmax, gather, onehot, ExpertSamples, Generated};
use crate::error::Result;
use crate::nn::host::{matrix, scalar, values};
use crate::nn::{ConditionedNet, Discriminator};
use crate::sim::SimRng;
use crate::task::TaskSpec;

/// The selector's inputs of one minibatch: generated states, previous actions, log D under every
/// label (D fixed) and generating labels (one-hot); expert states, previous actions and labels.
pub struct SelectorInputs {
    /// Generated states `[n, state]`.
    pub gen_s: Tensor<2>,
    /// Their previous actions `[n, actions]`.
    pub gen_prev: Tensor<2>,
    /// log D(s, a, c) for every label `[n, labels]` (constants).
    pub gen_log_d: Tensor<2>,
    /// Generating labels c_j, one-hot `[n, labels]`.
    pub gen_c: Tensor<2>,
    /// Expert states `[m, state]`.
    pub exp_s: Tensor<2>,
    /// Their previous actions.
    pub exp_prev: Tensor<2>,
    /// Expert labels, one-hot.
    pub exp_c: Tensor<2>,
}

/// The terms of the selector objective.
pub struct SelectorTerms {
    /// `(1 - omega) * adversarial + lambda_E * R_E + lambda_G * R_G`.
    pub loss: Tensor<1>,
    /// `mean sum_c C(c | s, a_prev) log D(s, a, c)` on generated data.
    pub adversarial: Tensor<1>,
    /// Cross entropy on expert data.
    pub r_e: Tensor<1>,
    /// Cross entropy on generated data with the generating label.
    pub r_g: Tensor<1>,
}

/// The selector's logits of states `s` and previous actions `prev`, each masked as `spec`
/// says ([`TaskSpec::selector_mask`]: a selector that reads only some of the state and no
/// previous action sees zeros elsewhere); every use of the selector goes through here.
pub fn logits(
    selector: &ConditionedNet,
    spec: &TaskSpec,
    s: Tensor<2>,
    prev: Tensor<2>,
) -> Tensor<2> {
    match spec.selector_mask() {
        None => selector.forward(s, prev),
        Some(mask) => {
            let mask = matrix(&mask, spec.state_size, &s.device());
            selector.forward(s * mask, prev.zeros_like())
        }
    }
}

/// The selector objective (minimised). The adversarial term is the exact expectation over
/// labels and its gradient flows through C into the selector.
pub fn selector_loss(
    selector: &ConditionedNet,
    spec: &TaskSpec,
    x: &SelectorInputs,
    omega: f64,
    lambda_e: f64,
    lambda_g: f64,
) -> SelectorTerms {
    let logp = log_softmax(
        logits(selector, spec, x.gen_s.clone(), x.gen_prev.clone()),
        1,
    );
    let adversarial = (logp.clone().exp() * x.gen_log_d.clone()).sum_dim(1).mean();
    let r_g = (logp * x.gen_c.clone()).sum_dim(1).mean().neg();
    let le = log_softmax(
        logits(selector, spec, x.exp_s.clone(), x.exp_prev.clone()),
        1,
    );
    let r_e = (le * x.exp_c.clone()).sum_dim(1).mean().neg();
    let loss = adversarial.clone().mul_scalar(1.0 - omega)
        + r_e.clone().mul_scalar(lambda_e)
        + r_g.clone().mul_scalar(lambda_g);
    SelectorTerms {
        loss,
        adversarial,
        r_e,
        r_g,
    }
}

/// Label probabilities C(c | s, a_prev) (`n x labels`) of normalised states and scaled previous
/// actions; `selector` is the inference copy on `idev`.
pub fn probabilities(
    selector: &ConditionedNet,
    s: &[f32],
    prev: &[f32],
    spec: &TaskSpec,
    idev: &Device,
) -> Vec<f32> {
    let (sd, ad) = (spec.state_size, spec.action_size);
    values(softmax(
        logits(selector, spec, matrix(s, sd, idev), matrix(prev, ad, idev)),
        1,
    ))
}

/// The temperature T in [1/20, 20] that minimises the mean negative log-likelihood of
/// `softmax(logits / T)` on the expert samples `e` (a validation split): a golden-section
/// search over ln T of the selector's logits, computed once (`selector` on `idev`). 1 with no
/// samples.
pub fn fit_temperature(
    selector: &ConditionedNet,
    e: &ExpertSamples,
    spec: &TaskSpec,
    idev: &Device,
) -> f64 {
    if e.is_empty() {
        return 1.0;
    }
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let z = values(logits(
        selector,
        spec,
        matrix(&e.s, sd, idev),
        matrix(&e.prev, ad, idev),
    ));
    let nll = |ln_t: f64| {
        let t = ln_t.exp();
        let mut sum = 0.0;
        for (row, &c) in z.chunks(k).zip(&e.c) {
            let top = row.iter().fold(f32::NEG_INFINITY, |m, &x| m.max(x)) as f64 / t;
            let lse = row
                .iter()
                .map(|&x| (x as f64 / t - top).exp())
                .sum::<f64>()
                .ln()
                + top;
            sum += lse - row[c] as f64 / t;
        }
        sum / e.len() as f64
    };
    let (mut lo, mut hi) = ((1.0f64 / 20.0).ln(), 20f64.ln());
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (mut fa, mut fb) = (nll(a), nll(b));
    for _ in 0..60 {
        if fa < fb {
            (hi, b, fb) = (b, a, fa);
            a = hi - phi * (hi - lo);
            fa = nll(a);
        } else {
            (lo, a, fa) = (a, b, fb);
            b = lo + phi * (hi - lo);
            fb = nll(b);
        }
    }
    ((lo + hi) / 2.0).exp()
}

/// Share of rows whose argmax of `probs` (`n x k`) is the label.
pub fn accuracy(probs: &[f32], labels: &[usize], k: usize) -> f64 {
    if labels.is_empty() {
        return 0.0;
    }
    let hits = (0..labels.len())
        .filter(|&i| argmax(&probs[i * k..(i + 1) * k]) == labels[i])
        .count();
    hits as f64 / labels.len() as f64
}

/// What a selector update did (means over its minibatches).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SelectorStats {
    /// The whole objective.
    pub loss: f64,
    /// Its adversarial term.
    pub adversarial: f64,
    /// Mean over the generated pairs of max_c log D - min_c log D (D fixed).
    pub signal_spread: f64,
    /// R_E.
    pub r_e: f64,
    /// R_G.
    pub r_g: f64,
}

/// `config.selector_epochs` epochs of Adam on the selector objective over the generated data,
/// each minibatch with as many expert steps drawn at random; `disc` (the inference copy on
/// `idev`) gives the fixed log D of every generated pair under every label. R_G weighs
/// `lambdaG` at this iteration.
pub fn update(
    selector: &mut ConditionedNet,
    opt: &mut ModuleOptimizer,
    disc: &Discriminator,
    g: &Generated,
    expert: &ExpertSamples,
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<SelectorStats> {
    let UpdateCtx {
        spec,
        config,
        dev,
        idev,
        iteration,
    } = *ctx;
    let lambda_g = config.lambda_g.at(iteration);
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let n = g.c.len();
    // log D(s, a, c) of the generated pairs under every label, with D fixed
    let (s_i, a_i) = (matrix(&g.s, sd, idev), matrix(&g.a, ad, idev));
    let mut log_d = vec![0f32; n * k];
    for c in 0..k {
        let l = disc.forward(
            s_i.clone(),
            a_i.clone(),
            matrix(&onehot(&vec![c; n], k), k, idev),
        );
        for (j, v) in values(softplus(l.neg(), 1.0)).into_iter().enumerate() {
            log_d[j * k + c] = -v;
        }
    }
    let spread = log_d
        .chunks(k)
        .map(|row| {
            let (lo, hi) = row
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            f64::from(hi - lo)
        })
        .sum::<f64>()
        / n.max(1) as f64;
    let ne = expert.len();
    let e = expert;
    let mut m = [Mean::default(); 4];
    minibatches(
        rng,
        n,
        config.selector_epochs,
        config.minibatch,
        |_, chunk, rng| {
            let b = chunk.len();
            let gc: Vec<usize> = chunk.iter().map(|&i| g.c[i]).collect();
            let e_idx: Vec<usize> = (0..b).map(|_| rng.random_range(0..ne)).collect();
            let ec: Vec<usize> = e_idx.iter().map(|&i| e.c[i]).collect();
            let terms = selector_loss(
                selector,
                spec,
                &SelectorInputs {
                    gen_s: matrix(&gather(&g.s, sd, chunk), sd, dev),
                    gen_prev: matrix(&gather(&g.prev, ad, chunk), ad, dev),
                    gen_log_d: matrix(&gather(&log_d, k, chunk), k, dev),
                    gen_c: matrix(&onehot(&gc, k), k, dev),
                    exp_s: matrix(&gather(&e.s, sd, &e_idx), sd, dev),
                    exp_prev: matrix(&gather(&e.prev, ad, &e_idx), ad, dev),
                    exp_c: matrix(&onehot(&ec, k), k, dev),
                },
                config.omega,
                config.lambda_e,
                lambda_g,
            );
            m[1].add(scalar(terms.adversarial.detach()));
            m[2].add(scalar(terms.r_e.detach()));
            m[3].add(scalar(terms.r_g.detach()));
            let l = descend(
                opt,
                config.selector_lr,
                selector,
                terms.loss,
                "the selector loss",
                iteration,
            )?;
            m[0].add(l);
            Ok(())
        },
    )?;
    Ok(SelectorStats {
        loss: m[0].get(),
        adversarial: m[1].get(),
        signal_spread: spread,
        r_e: m[2].get(),
        r_g: m[3].get(),
    })
}

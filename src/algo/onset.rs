//! The onset head ([`Head::GaussianOnset`](crate::task::Head::GaussianOnset)): a diagonal
//! Gaussian over the first `g` action dimensions and a categorical onset event over none, begin
//! left and begin right, one-hot in the last two dimensions.
//!
//! The network's outputs are `[means (g), z_left, z_right]`; the event's logits are
//! `[0, z_left, z_right]` plus an additive mask ([`log_mask`]) that rules out what the state and
//! the label forbid, so a forbidden choice has probability about `exp(-30)` and no gradient worth
//! the name. Its log-probability, entropy and KL are the Gaussian's (over the `g` dimensions) plus
//! the categorical's, and its Fisher is block-diagonal: `diag(sigma^-2)` on the means and
//! `diag(p) - p p^T` on the two free logits.

use burn::tensor::activation::log_softmax;
use burn::tensor::Tensor;

use crate::nn::host::matrix;
use crate::nn::{GaussianPolicy, Normaliser};
use crate::task::{TaskSpec, ONSET_EVENTS};

/// ln(2 pi) / 2.
const HALF_LN_2PI: f32 = 0.918_938_5;

/// The additive log-mask of a forbidden event.
pub const FORBIDDEN: f32 = -30.0;

/// Additive log-masks `n x 3` (none, left, right) of the allowed events `n x 2` (1 allowed, 0
/// not); none is always allowed.
pub fn log_mask(allowed: &[f32]) -> Vec<f32> {
    allowed
        .chunks(ONSET_EVENTS)
        .flat_map(|a| {
            [
                0.0,
                if a[0] > 0.5 { 0.0 } else { FORBIDDEN },
                if a[1] > 0.5 { 0.0 } else { FORBIDDEN },
            ]
        })
        .collect()
}

/// The means `[n, g]` and the event's log-probabilities `[n, 3]` of outputs `out` `[n, g + 2]`
/// under the additive `mask` `[n, 3]`.
pub fn split(out: Tensor<2>, g: usize, mask: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    let [n, w] = out.dims();
    let mean = out.clone().slice([0..n, 0..g]);
    let z = out.slice([0..n, g..w]);
    let zero = matrix(&vec![0.0; n], 1, &z.device());
    let logits = Tensor::cat(vec![zero, z], 1) + mask;
    (mean, log_softmax(logits, 1))
}

/// The events of actions `a` `[n, g + 2]` as one-hot rows over (none, left, right).
pub fn events(a: Tensor<2>, g: usize) -> Tensor<2> {
    let [n, w] = a.dims();
    let ev = a.slice([0..n, g..w]);
    let none = ev.clone().sum_dim(1).neg().add_scalar(1.0);
    Tensor::cat(vec![none, ev], 1)
}

/// The Gaussian's log standard deviations over the first `g` dimensions.
fn log_std(policy: &GaussianPolicy, g: usize) -> Tensor<1> {
    policy.log_std.val().slice(0..g)
}

/// log pi(a | s, c) per row (`[n, 1]`) of outputs `out` and actions `a`; with `weights`
/// (`[n, g]`, [`TaskSpec::gaussian_weights`]) each Gaussian dimension's term is weighted, so that
/// a dimension the lane-change primitive steers (weight 0) is not the policy's.
pub fn log_prob(
    policy: &GaussianPolicy,
    out: Tensor<2>,
    a: Tensor<2>,
    (mask, g): (Tensor<2>, usize),
    weights: Option<Tensor<2>>,
) -> Tensor<2> {
    let (mean, lp) = split(out, g, mask);
    let n = mean.dims()[0];
    let ls = log_std(policy, g).unsqueeze::<2>().expand([n, g]);
    let cont = a.clone().slice([0..n, 0..g]);
    let z = (cont - mean) * ls.clone().neg().exp();
    let terms = z.square().mul_scalar(-0.5) - ls - HALF_LN_2PI;
    let gauss = match weights {
        Some(w) => (terms * w).sum_dim(1),
        None => terms.sum_dim(1),
    };
    gauss + (lp * events(a, g)).sum_dim(1)
}

/// The entropy (nats): the Gaussian's over `g` dimensions plus the event's, averaged over the
/// rows of `out`; a scalar tensor.
pub fn entropy(policy: &GaussianPolicy, out: Tensor<2>, mask: Tensor<2>, g: usize) -> Tensor<1> {
    let (_, lp) = split(out, g, mask);
    let gauss = log_std(policy, g)
        .sum()
        .add_scalar(g as f32 * (0.5 + HALF_LN_2PI));
    gauss - (lp.clone().exp() * lp).sum_dim(1).mean()
}

/// The mean KL(old || new) over the rows: the Gaussians' (old means and log-std against new)
/// plus the events' under the same mask; a scalar tensor.
pub fn kl(
    (old_out, old_log_std): (Tensor<2>, Tensor<1>),
    (new_out, new_log_std): (Tensor<2>, Tensor<1>),
    mask: Tensor<2>,
    g: usize,
) -> Tensor<1> {
    let (m0, lp0) = split(old_out, g, mask.clone());
    let (m1, lp1) = split(new_out, g, mask);
    let n = m0.dims()[0];
    let ls0 = old_log_std.slice(0..g).unsqueeze::<2>().expand([n, g]);
    let ls1 = new_log_std.slice(0..g).unsqueeze::<2>().expand([n, g]);
    let (var0, var1) = (
        ls0.clone().mul_scalar(2.0).exp(),
        ls1.clone().mul_scalar(2.0).exp(),
    );
    let gauss = ls1 - ls0 + (var0 + (m0 - m1).square()) / var1.mul_scalar(2.0) - 0.5;
    let cat = (lp0.clone().exp() * (lp0 - lp1)).sum_dim(1);
    (gauss.sum_dim(1) + cat).mean()
}

/// The Fisher's output-space weighting of `J v` (`jv` `[n, g + 2]`): `sigma^-2 J v` on the
/// means and `(diag(p) - p p^T) J v` on the two logits, with `p` the old probabilities of left
/// and right; divided by `n`.
pub fn fisher_weights(
    old_out: Tensor<2>,
    old_log_std: Tensor<1>,
    jv: Tensor<2>,
    mask: Tensor<2>,
    g: usize,
) -> Tensor<2> {
    let [n, w] = jv.dims();
    let (_, lp) = split(old_out, g, mask);
    let p = lp.exp().slice([0..n, 1..3]);
    let jm = jv.clone().slice([0..n, 0..g]);
    let jz = jv.slice([0..n, g..w]);
    let inv_var = old_log_std
        .slice(0..g)
        .mul_scalar(-2.0)
        .exp()
        .unsqueeze::<2>()
        .expand([n, g]);
    let pjz = (p.clone() * jz.clone())
        .sum_dim(1)
        .expand([n, ONSET_EVENTS]);
    let u = Tensor::cat(vec![jm * inv_var, p * (jz - pjz)], 1);
    u.div_scalar(n as f64)
}

/// The event's probabilities (none, left, right; host rows of 3) of outputs `out` (host,
/// `n x (g + 2)`) under allowed events `allowed` (`n x 2`).
pub fn probabilities(out: &[f32], allowed: &[f32], g: usize) -> Vec<f32> {
    let w = g + ONSET_EVENTS;
    out.chunks(w)
        .zip(allowed.chunks(ONSET_EVENTS))
        .flat_map(|(row, a)| {
            let z = [
                0.0,
                row[g] + if a[0] > 0.5 { 0.0 } else { FORBIDDEN },
                row[g + 1] + if a[1] > 0.5 { 0.0 } else { FORBIDDEN },
            ];
            let m = z.iter().fold(f32::NEG_INFINITY, |m, &x| m.max(x));
            let e = z.map(|x| (x - m).exp());
            let s: f32 = e.iter().sum();
            e.map(|x| x / s)
        })
        .collect()
}

/// The event (0 none, 1 left, 2 right) a rule picks from probabilities `p` (none, left, right):
/// the uniform `u`'s draw, or without one the most likely lateral event if its probability is
/// above `threshold`; a forbidden event is never picked.
pub fn choose(p: &[f32], allowed: &[f32], u: Option<f32>, threshold: f32) -> usize {
    let pick = match u {
        Some(u) => super::samples::sample_choice(p, u),
        None if p[1] >= p[2] && p[1] > threshold => 1,
        None if p[2] > threshold => 2,
        None => 0,
    };
    if pick > 0 && allowed[pick - 1] < 0.5 {
        0
    } else {
        pick
    }
}

/// [`TaskSpec::onset_masks`] of normalised states `s`, read from the states un-normalised by
/// `norm`.
pub fn allowed(
    spec: &TaskSpec,
    norm: &Normaliser,
    s: &[f32],
    labels: &[Option<usize>],
) -> Vec<f32> {
    let mut raw = s.to_vec();
    norm.invert(&mut raw);
    spec.onset_masks(&raw, labels.iter().copied())
}

/// The raw actions of outputs `out` (`n x (g + 2)`): the means clipped to the action range and
/// the event under `allowed`, drawn by the uniforms `u` (one per row) or, without, the likely
/// lateral one above `threshold` ([`choose`]).
pub fn deployed(
    spec: &TaskSpec,
    out: &[f32],
    allowed: &[f32],
    u: Option<&[f32]>,
    threshold: f32,
) -> Vec<f32> {
    let (ad, g) = (spec.action_size, spec.gaussian_dims());
    let p = probabilities(out, allowed, g);
    let mut a = Vec::with_capacity(out.len());
    for (j, row) in out.chunks(ad).enumerate() {
        a.extend((0..g).map(|d| spec.raw_action(d, row[d])));
        let al = &allowed[ONSET_EVENTS * j..ONSET_EVENTS * (j + 1)];
        let e = choose(&p[3 * j..3 * j + 3], al, u.map(|u| u[j]), threshold);
        a.extend([f32::from(u8::from(e == 1)), f32::from(u8::from(e == 2))]);
    }
    a
}

/// The raw actions of a marginal policy: `mixed_out` (`n x (g + 2)`) holds the means already
/// mixed by the label probabilities `p` (`n x k`); the event comes from the mixture of each
/// label's event probabilities (its outputs in `per_label`, `k` blocks of `n` rows, each under
/// its own allowed events), thresholded.
pub fn mixed(
    spec: &TaskSpec,
    (p, per_label, allowed): (&[f32], &[f32], &[Vec<f32>]),
    mixed_out: Vec<f32>,
    threshold: f32,
) -> Vec<f32> {
    let (ad, k, g) = (spec.action_size, spec.labels, spec.gaussian_dims());
    let n = mixed_out.len() / ad;
    let mut ev = vec![0f32; n * 3];
    let mut any = vec![0f32; n * ONSET_EVENTS];
    for c in 0..k {
        let rows = &per_label[c * n * ad..(c + 1) * n * ad];
        let q = probabilities(rows, &allowed[c], g);
        for j in 0..n {
            for e in 0..3 {
                ev[3 * j + e] += p[j * k + c] * q[3 * j + e];
            }
            for e in 0..ONSET_EVENTS {
                let i = ONSET_EVENTS * j + e;
                any[i] = any[i].max(allowed[c][i]);
            }
        }
    }
    let mut a = Vec::with_capacity(mixed_out.len());
    for (j, row) in mixed_out.chunks(ad).enumerate() {
        a.extend((0..g).map(|d| spec.raw_action(d, row[d])));
        let al = &any[ONSET_EVENTS * j..ONSET_EVENTS * (j + 1)];
        let e = choose(&ev[3 * j..3 * j + 3], al, None, threshold);
        a.extend([f32::from(u8::from(e == 1)), f32::from(u8::from(e == 2))]);
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Device;

    #[test]
    fn masked_events_are_never_chosen_and_thresholds_pick_the_likely_one() {
        let out = [0.3f32, -0.1, 2.0, -1.0, 0.0, 0.0, 5.0, 5.0];
        let allowed = [1.0f32, 1.0, 0.0, 0.0];
        let p = probabilities(&out, &allowed, 2);
        assert!((p[..3].iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(p[1] > p[0] && p[0] > p[2], "{p:?}");
        // the second row forbids both: none is certain
        assert!((p[3] - 1.0).abs() < 1e-6 && p[4] < 1e-10, "{p:?}");
        assert_eq!(choose(&p[..3], &allowed[..2], None, 0.5), 1);
        assert_eq!(choose(&p[..3], &allowed[..2], None, 0.9), 0);
        assert_eq!(choose(&p[3..], &allowed[2..], Some(0.999_999), 0.5), 0);
        for u in [0.0, 0.5, 0.99] {
            assert_eq!(choose(&p[3..], &allowed[2..], Some(u), 0.0), 0);
        }
        // the host probabilities are the tensor ones
        let dev = Device::flex();
        let (_, lp) = split(
            matrix(&out, 4, &dev),
            2,
            matrix(&log_mask(&allowed), 3, &dev),
        );
        let t: Vec<f32> = crate::nn::host::values(lp.exp());
        for (a, b) in t.iter().zip(&p) {
            assert!((a - b).abs() < 1e-6, "{t:?} {p:?}");
        }
    }
}

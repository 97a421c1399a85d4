//! The marginal policy of a model, `sum_c C(c | s) pi(a | s, c)`: the generator's means under
//! every label weighted by the selector's probabilities, so that an unsure selector blends skills
//! instead of committing to a wrong one (the `mixture` deployment).

use super::Agent;
use crate::algo::onset;
use crate::algo::samples::onehot;
use crate::nn::host::{matrix, values};
use crate::task::Head;

impl Agent {
    /// The mean action of the model's marginal policy, sum_c C(c|s) pi(a|s,c), for normalised
    /// states and label probabilities `p` (`n x labels`): the generator's means under every label,
    /// weighted by the selector's probabilities, then clipped (raw; `n x actions`).
    pub fn mixture_actions(&self, s: &[f32], p: &[f32]) -> Vec<f32> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let n = s.len() / sd;
        if !self.conditioned {
            return self.actions(s, &vec![0; n]);
        }
        // One forward pass over the states repeated once per label.
        let rows: Vec<f32> = (0..k).flat_map(|_| s.iter().copied()).collect();
        let labels: Vec<usize> = (0..k).flat_map(|c| std::iter::repeat_n(c, n)).collect();
        let mut mean = values(self.policy.forward(
            matrix(&rows, sd, &self.dev),
            matrix(&onehot(&labels, k), k, &self.dev),
        ));
        match self.spec.head {
            // mix choice probabilities, not logits
            Head::Categorical => {
                for row in mean.chunks_mut(ad) {
                    let m = row.iter().fold(f32::NEG_INFINITY, |a, &x| a.max(x));
                    let z: f32 = row.iter().map(|&x| (x - m).exp()).sum();
                    row.iter_mut().for_each(|x| *x = (*x - m).exp() / z);
                }
            }
            // mix the flags' probabilities, centred so that 0 stays the threshold
            Head::Flags => mean
                .iter_mut()
                .for_each(|z| *z = 1.0 / (1.0 + (-*z).exp()) - 0.5),
            Head::Gaussian | Head::GaussianOnset => {}
        }
        let mut out = vec![0f32; n * ad];
        for c in 0..k {
            for j in 0..n {
                for d in 0..ad {
                    out[j * ad + d] += p[j * k + c] * mean[(c * n + j) * ad + d];
                }
            }
        }
        if self.has_onset() {
            return self.mixture_onset(s, p, &mean, out);
        }
        self.raw_actions(s, &out, &[], None)
    }

    /// The onset head's mixture: the means mixed as above (`out`), the event from the mixture of
    /// every label's event probabilities (each under its own mask), thresholded.
    fn mixture_onset(&self, s: &[f32], p: &[f32], per_label: &[f32], out: Vec<f32>) -> Vec<f32> {
        let (k, n) = (self.spec.labels, out.len() / self.spec.action_size);
        let allowed: Vec<Vec<f32>> = (0..k).map(|c| self.allowed(s, &vec![c; n])).collect();
        let threshold = self.onset_threshold.unwrap_or(0.5);
        let mut a = onset::mixed(&self.spec, (p, per_label, &allowed), out, threshold);
        self.leave_to_primitive(s, &mut a);
        a
    }
}

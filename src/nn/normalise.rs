//! Per-feature state normalisation, fitted to the expert training data and saved with a model, so
//! that every network input is of order one.

use serde::{Deserialize, Serialize};

/// Smallest standard deviation of the state normaliser.
const MIN_STD: f32 = 0.1;
/// Normalised states are clipped to +- this.
const STATE_CLIP: f32 = 10.0;

/// Per-feature state normalisation `(x - mean) / std`, clipped to +-10.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    /// Feature means.
    pub mean: Vec<f32>,
    /// Feature standard deviations (at least 0.1).
    pub std: Vec<f32>,
}

impl Normaliser {
    /// Fit to `n x dim` rows.
    pub fn fit(rows: &[f32], dim: usize) -> Self {
        let n = (rows.len() / dim).max(1) as f64;
        let mut mean = vec![0f64; dim];
        let mut sq = vec![0f64; dim];
        for r in rows.chunks(dim) {
            for (i, &x) in r.iter().enumerate() {
                mean[i] += x as f64;
                sq[i] += (x as f64) * (x as f64);
            }
        }
        let mean: Vec<f64> = mean.iter().map(|m| m / n).collect();
        let std = sq
            .iter()
            .zip(&mean)
            .map(|(s, m)| ((s / n - m * m).max(0.0).sqrt() as f32).max(MIN_STD))
            .collect();
        Normaliser {
            mean: mean.iter().map(|&m| m as f32).collect(),
            std,
        }
    }

    /// Undo [`Normaliser::apply`] in place (exact up to its clip): the raw rows back.
    pub fn invert(&self, rows: &mut [f32]) {
        let d = self.mean.len();
        for r in rows.chunks_mut(d) {
            for (x, (m, s)) in r.iter_mut().zip(self.mean.iter().zip(&self.std)) {
                *x = *x * s + m;
            }
        }
    }

    /// Normalise rows in place.
    pub fn apply(&self, rows: &mut [f32]) {
        let d = self.mean.len();
        for r in rows.chunks_mut(d) {
            for (x, (m, s)) in r.iter_mut().zip(self.mean.iter().zip(&self.std)) {
                *x = ((*x - m) / s).clamp(-STATE_CLIP, STATE_CLIP);
            }
        }
    }
}

//! KL divergence of the (x, y) position distribution, rollouts against demonstrations.
//!
//! Positions are displacements from each episode's start: dx along the road in [0, 400) m in 40
//! bins of 10 m, dy across the road in [-8.5, 8.5) m in 17 bins of 1 m, so that zero lateral
//! displacement lies in the middle of a bin (with a bin edge at 0, a lane-keeping expert's positions
//! split between two bins and a rollout a few centimetres off their centre scores a large
//! divergence); values outside are counted in the edge bins. Both histograms get an additive pseudo-count of 0.5 per bin (Jeffreys smoothing)
//! before normalising, so empty bins do not make the divergence infinite and identical sets give
//! exactly 0. The divergence is KL(expert || rollout) in nats.

/// Bins along the road.
pub const DX_BINS: usize = 40;
/// Bins across the road.
pub const DY_BINS: usize = 17;
const DX_RANGE: (f64, f64) = (0.0, 400.0);
const DY_RANGE: (f64, f64) = (-8.5, 8.5);
const PSEUDO_COUNT: f64 = 0.5;

/// A 2-D histogram of displacements.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionHistogram {
    counts: Vec<f64>,
}

impl Default for PositionHistogram {
    fn default() -> Self {
        PositionHistogram {
            counts: vec![0.0; DX_BINS * DY_BINS],
        }
    }
}

fn bin(v: f64, (lo, hi): (f64, f64), n: usize) -> usize {
    let k = ((v - lo) / (hi - lo) * n as f64).floor();
    if k.is_nan() {
        0
    } else {
        (k.max(0.0) as usize).min(n - 1)
    }
}

impl PositionHistogram {
    /// Add one episode's positions `(x, y)` (absolute, m); displacements are taken from the first.
    pub fn add_episode(&mut self, xy: &[(f64, f64)]) {
        let Some(&(x0, y0)) = xy.first() else { return };
        for &(x, y) in xy {
            let i = bin(x - x0, DX_RANGE, DX_BINS);
            let j = bin(y - y0, DY_RANGE, DY_BINS);
            self.counts[i * DY_BINS + j] += 1.0;
        }
    }

    /// Number of positions added.
    pub fn total(&self) -> f64 {
        self.counts.iter().sum()
    }

    fn probabilities(&self) -> Vec<f64> {
        let total = self.total() + PSEUDO_COUNT * self.counts.len() as f64;
        self.counts
            .iter()
            .map(|c| (c + PSEUDO_COUNT) / total)
            .collect()
    }
}

/// KL(expert || rollout) of two position histograms (nats).
pub fn kl_divergence(expert: &PositionHistogram, rollout: &PositionHistogram) -> f64 {
    let p = expert.probabilities();
    let q = rollout.probabilities();
    p.iter()
        .zip(&q)
        .map(|(p, q)| p * (p / q).ln())
        .sum::<f64>()
        .max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(dy: f64) -> Vec<(f64, f64)> {
        (0..130)
            .map(|t| (100.0 + 2.0 * t as f64, 5.0 + dy * t as f64 / 130.0))
            .collect()
    }

    #[test]
    fn identical_sets_give_zero_and_different_sets_do_not() {
        let mut a = PositionHistogram::default();
        let mut b = PositionHistogram::default();
        a.add_episode(&straight(0.0));
        b.add_episode(&straight(0.0));
        assert_eq!(kl_divergence(&a, &b), 0.0);
        let mut c = PositionHistogram::default();
        c.add_episode(&straight(3.7));
        let d1 = kl_divergence(&a, &c);
        assert!(d1 > 0.3, "a lane-width shift moves most of the mass: {d1}");
        // closer distributions have smaller divergence
        let mut e = PositionHistogram::default();
        e.add_episode(&straight(1.0));
        assert!(kl_divergence(&a, &e) < d1);
        assert_eq!(a.total(), 130.0);
    }
}

//! The statistics of the tables: a cell is the mean over seeds with its 95% confidence interval
//! (Student's t over seeds) and the median; a difference between two methods is a finding only
//! where its 95% interval excludes 0, from a bootstrap that resamples the seeds of each method
//! and the test scenes (shared by both, as both drive the same scenes) together, widened to at
//! least Welch's t interval on the per-seed means (a bootstrap over a few seeds is too narrow),
//! or Welch's alone where there are no per-episode values. Two evaluations of the same runs
//! (one model deployed two ways) are compared run by run ([`paired_difference`]).

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::sim::base::SimRng;

/// Two-sided 97.5% quantiles of Student's t for 1..=30 degrees of freedom.
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// The 97.5% quantile of Student's t with `df` degrees of freedom (a table to 30, then the
/// Cornish-Fisher expansion about the normal's 1.96, within 0.001 of the exact value).
pub fn t975(df: usize) -> f64 {
    if df == 0 {
        return f64::INFINITY;
    }
    if df <= 30 {
        return T975[df - 1];
    }
    let (z, d) = (1.959_964_f64, df as f64);
    z + (z.powi(3) + z) / (4.0 * d)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * d * d)
}

/// A cell of a table: the mean over seeds, its 95% interval and the median.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Estimate {
    /// Values (seeds).
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// The 95% interval's lower end (t over seeds; the mean itself for one value).
    pub low: f64,
    /// Its upper end.
    pub high: f64,
    /// The median.
    pub median: f64,
}

/// The estimate of the values `v` (none for no values).
pub fn estimate(v: &[f64]) -> Option<Estimate> {
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let half = if n > 1 {
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        t975(n - 1) * (var / n as f64).sqrt()
    } else {
        0.0
    };
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    };
    Some(Estimate {
        n,
        mean,
        low: mean - half,
        high: mean + half,
        median,
    })
}

/// A difference between two methods with its bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Difference {
    /// Mean of A minus mean of B.
    pub mean: f64,
    /// The 95% bootstrap interval's lower end.
    pub low: f64,
    /// Its upper end.
    pub high: f64,
    /// Seeds of A and of B.
    pub seeds: (usize, usize),
    /// Whether the test scenes were resampled too (per-episode values of both were there).
    pub scenes_resampled: bool,
}

impl Difference {
    /// Whether the interval excludes 0: a finding.
    pub fn resolved(&self) -> bool {
        self.low > 0.0 || self.high < 0.0
    }
}

/// Bootstrap replicates of [`difference`].
pub const REPLICATES: usize = 2000;

/// The mean over `seeds` of the mean over `episodes` (a resample: repeats count).
fn resampled_mean(values: &[Vec<f64>], seeds: &[usize], episodes: &[usize]) -> f64 {
    let mut total = 0.0;
    for &s in seeds {
        total += episodes.iter().map(|&e| values[s][e]).sum::<f64>() / episodes.len() as f64;
    }
    total / seeds.len() as f64
}

/// A's mean minus B's (`a[seed][episode]`, `b[seed][episode]`, over the same episodes with
/// scenes `scenes`), with the 95% percentile interval of [`REPLICATES`] bootstrap replicates that
/// each draw A's seeds, B's seeds and the test scenes with replacement (`seed` seeds the draws).
/// With per-seed means only (`scenes` empty, one value per seed), the scenes are not resampled.
/// `None` when either side has no seed.
pub fn difference(
    a: &[Vec<f64>],
    b: &[Vec<f64>],
    scenes: &[usize],
    seed: u64,
) -> Option<Difference> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let episodes = a[0].len();
    let by_scene = !scenes.is_empty()
        && scenes.len() == episodes
        && a.iter().chain(b).all(|v| v.len() == episodes);
    let groups: Vec<Vec<usize>> = if by_scene {
        let mut ids: Vec<usize> = scenes.to_vec();
        ids.sort_unstable();
        ids.dedup();
        ids.iter()
            .map(|&id| (0..episodes).filter(|&e| scenes[e] == id).collect())
            .collect()
    } else {
        vec![(0..a[0].len().min(b.iter().map(Vec::len).min().unwrap_or(0))).collect()]
    };
    let all: Vec<usize> = groups.iter().flatten().copied().collect();
    let all_a: Vec<usize> = (0..a.len()).collect();
    let all_b: Vec<usize> = (0..b.len()).collect();
    let mean = resampled_mean(a, &all_a, &all) - resampled_mean(b, &all_b, &all);
    let mut rng = SimRng::seed_from_u64(seed);
    let mut reps = Vec::with_capacity(REPLICATES);
    for _ in 0..REPLICATES {
        let sa: Vec<usize> = (0..a.len()).map(|_| rng.random_range(0..a.len())).collect();
        let sb: Vec<usize> = (0..b.len()).map(|_| rng.random_range(0..b.len())).collect();
        let eps: Vec<usize> = if by_scene {
            (0..groups.len())
                .flat_map(|_| groups[rng.random_range(0..groups.len())].iter().copied())
                .collect()
        } else {
            all.clone()
        };
        reps.push(resampled_mean(a, &sa, &eps) - resampled_mean(b, &sb, &eps));
    }
    reps.sort_by(f64::total_cmp);
    let q = |p: f64| reps[((p * (REPLICATES - 1) as f64).round() as usize).min(REPLICATES - 1)];
    // A bootstrap over a handful of seeds cannot see beyond them and is too narrow: the interval
    // is never narrower than Welch's t interval on the per-seed means, and is Welch's alone
    // where the scenes are not resampled.
    let (wl, wh) = welch(&seed_means(a, &all), &seed_means(b, &all));
    let (low, high) = if by_scene {
        (q(0.025).min(wl), q(0.975).max(wh))
    } else {
        (wl, wh)
    };
    Some(Difference {
        mean,
        low,
        high,
        seeds: (a.len(), b.len()),
        scenes_resampled: by_scene,
    })
}

/// A's mean minus B's where A and B are two evaluations of the same runs (`a[i]` and `b[i]` of
/// run i, on the same episodes with scenes `scenes`): a deployment of a model against another
/// of the same model. The interval is the 95% percentile interval of a bootstrap over the runs
/// and the test scenes of the per-episode differences, never narrower than the paired t
/// interval on the per-run mean differences (that interval alone without per-episode values).
/// `None` without runs or when A and B have different runs.
pub fn paired_difference(
    a: &[Vec<f64>],
    b: &[Vec<f64>],
    scenes: &[usize],
    seed: u64,
) -> Option<Difference> {
    if a.is_empty() || a.len() != b.len() {
        return None;
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let by_scene = !scenes.is_empty() && a.iter().chain(b).all(|v| v.len() == scenes.len());
    let d: Vec<Vec<f64>> = if by_scene {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p - q).collect())
            .collect()
    } else {
        a.iter()
            .zip(b)
            .map(|(x, y)| vec![mean(x) - mean(y)])
            .collect()
    };
    let per_run: Vec<f64> = d.iter().map(|v| mean(v)).collect();
    let t = estimate(&per_run)?;
    let (mut low, mut high) = if per_run.len() > 1 {
        (t.low, t.high)
    } else {
        (f64::NEG_INFINITY, f64::INFINITY)
    };
    if by_scene {
        let mut ids: Vec<usize> = scenes.to_vec();
        ids.sort_unstable();
        ids.dedup();
        let groups: Vec<Vec<usize>> = ids
            .iter()
            .map(|&id| (0..scenes.len()).filter(|&e| scenes[e] == id).collect())
            .collect();
        let mut rng = SimRng::seed_from_u64(seed);
        let mut reps: Vec<f64> = (0..REPLICATES)
            .map(|_| {
                let runs: Vec<usize> = (0..d.len()).map(|_| rng.random_range(0..d.len())).collect();
                let eps: Vec<usize> = (0..groups.len())
                    .flat_map(|_| groups[rng.random_range(0..groups.len())].iter().copied())
                    .collect();
                resampled_mean(&d, &runs, &eps)
            })
            .collect();
        reps.sort_by(f64::total_cmp);
        let q = |p: f64| reps[((p * (REPLICATES - 1) as f64).round() as usize).min(REPLICATES - 1)];
        (low, high) = (q(0.025).min(low), q(0.975).max(high));
    }
    Some(Difference {
        mean: t.mean,
        low,
        high,
        seeds: (a.len(), b.len()),
        scenes_resampled: by_scene,
    })
}

/// Each seed's mean over `episodes`.
fn seed_means(values: &[Vec<f64>], episodes: &[usize]) -> Vec<f64> {
    values
        .iter()
        .map(|v| episodes.iter().map(|&e| v[e]).sum::<f64>() / episodes.len() as f64)
        .collect()
}

/// Welch's 95% t interval of mean(a) - mean(b) (unbounded with fewer than two values a side).
pub fn welch(a: &[f64], b: &[f64]) -> (f64, f64) {
    let (na, nb) = (a.len(), b.len());
    if na < 2 || nb < 2 {
        return (f64::NEG_INFINITY, f64::INFINITY);
    }
    let var = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (qa, qb) = (var(a) / na as f64, var(b) / nb as f64);
    let d = mean(a) - mean(b);
    let se = (qa + qb).sqrt();
    if se == 0.0 {
        return (d, d);
    }
    let df = (qa + qb).powi(2) / (qa * qa / (na - 1) as f64 + qb * qb / (nb - 1) as f64);
    let half = t975(df.floor().max(1.0) as usize) * se;
    (d - half, d + half)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_paired_difference_sees_a_small_shift_that_the_seeds_spread_hides() {
        // ten runs far apart from each other; B is every run 0.02 lower on every episode
        let a: Vec<Vec<f64>> = (0..10)
            .map(|s| {
                (0..40)
                    .map(|e| 0.3 + 0.05 * s as f64 + 0.001 * (e % 7) as f64)
                    .collect()
            })
            .collect();
        let b: Vec<Vec<f64>> = a
            .iter()
            .map(|v| v.iter().map(|x| x - 0.02).collect())
            .collect();
        let scenes: Vec<usize> = (0..40).map(|e| e / 4).collect();
        let p = paired_difference(&a, &b, &scenes, 1).unwrap();
        assert!((p.mean - 0.02).abs() < 1e-12 && p.resolved(), "{p:?}");
        assert!(p.scenes_resampled);
        let unpaired = difference(&a, &b, &scenes, 1).unwrap();
        assert!(!unpaired.resolved(), "{unpaired:?}");
        // a difference that changes sign from run to run is not resolved
        let c: Vec<Vec<f64>> = a
            .iter()
            .enumerate()
            .map(|(s, v)| {
                v.iter()
                    .map(|x| x + if s % 2 == 0 { 0.03 } else { -0.03 })
                    .collect()
            })
            .collect();
        assert!(!paired_difference(&c, &a, &scenes, 1).unwrap().resolved());
        // per-run values only: the paired t interval; runs that differ cannot be paired
        let means: Vec<Vec<f64>> = a.iter().map(|v| vec![v[0]]).collect();
        let shifted: Vec<Vec<f64>> = means.iter().map(|v| vec![v[0] - 0.02]).collect();
        let t = paired_difference(&means, &shifted, &[], 1).unwrap();
        assert!(!t.scenes_resampled && t.resolved());
        assert!(paired_difference(&a, &b[..9], &scenes, 1).is_none());
    }

    #[test]
    fn the_t_interval_and_the_median() {
        // t with 4 degrees of freedom: 2.776 * s / sqrt(5)
        let e = estimate(&[1.0, 2.0, 3.0, 4.0, 10.0]).unwrap();
        let s = (((1.0f64 - 4.0).powi(2) + 4.0 + 1.0 + 0.0 + 36.0) / 4.0).sqrt();
        assert!((e.mean - 4.0).abs() < 1e-12 && e.median == 3.0);
        assert!(
            (e.high - e.mean - 2.776 * s / 5f64.sqrt()).abs() < 1e-9,
            "{e:?}"
        );
        assert_eq!(estimate(&[2.0, 4.0]).unwrap().median, 3.0);
        let one = estimate(&[0.5]).unwrap();
        assert_eq!((one.low, one.high), (0.5, 0.5));
        assert!(estimate(&[]).is_none());
        // the expansion joins the table
        assert!((t975(31) - 2.040).abs() < 0.001 && (t975(120) - 1.980).abs() < 0.001);
    }

    /// Per-episode 0/1 values of `seeds` seeds over `scenes` scenes of 5 episodes, with success
    /// probability `p` plus a per-scene difficulty shared by every method.
    fn method(p: f64, seeds: usize, scenes: usize, rng: &mut SimRng) -> Vec<Vec<f64>> {
        (0..seeds)
            .map(|_| {
                (0..scenes * 5)
                    .map(|e| {
                        let hard = if (e / 5) % 2 == 0 { -0.2 } else { 0.2 };
                        f64::from(u8::from(rng.random::<f64>() < p + hard))
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_bootstrap_resolves_a_real_difference_and_not_a_null_one() {
        let mut rng = SimRng::seed_from_u64(9);
        let scenes: Vec<usize> = (0..60 * 5).map(|e| e / 5).collect();
        let a = method(0.6, 10, 60, &mut rng);
        let b = method(0.45, 10, 60, &mut rng);
        let d = difference(&a, &b, &scenes, 1).unwrap();
        assert!(d.scenes_resampled && d.resolved(), "{d:?}");
        assert!(
            (d.mean - 0.15).abs() < 0.05 && d.low < d.mean && d.mean < d.high,
            "{d:?}"
        );
        // over many null pairs, about 5% are called resolved (not 0, not most)
        let mut resolved = 0;
        for k in 0..40 {
            let a = method(0.5, 10, 60, &mut rng);
            let b = method(0.5, 10, 60, &mut rng);
            resolved += usize::from(difference(&a, &b, &scenes, k).unwrap().resolved());
        }
        assert!(resolved <= 8, "{resolved} of 40 null differences resolved");
        // per-seed means only: the seeds are resampled, the scenes cannot be
        let means = |m: &[Vec<f64>]| -> Vec<Vec<f64>> {
            m.iter()
                .map(|v| vec![v.iter().sum::<f64>() / v.len() as f64])
                .collect()
        };
        let d2 = difference(&means(&a), &means(&b), &[], 1).unwrap();
        assert!(
            !d2.scenes_resampled && (d2.mean - d.mean).abs() < 1e-12,
            "{d2:?}"
        );
        assert!(difference(&a, &[], &scenes, 1).is_none());
        // two seeds against two: Welch's wide interval, not a bootstrap over two values
        let (lo, hi) = welch(&[0.60, 0.62], &[0.50, 0.51]);
        assert!(lo < 0.0 && hi > 0.2, "{lo} {hi}");
        assert_eq!(
            welch(&[0.6], &[0.5, 0.4]),
            (f64::NEG_INFINITY, f64::INFINITY)
        );
    }
}

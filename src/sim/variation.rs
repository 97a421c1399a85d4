//! How drivers differ from each other: per-driver IDM and MOBIL parameters and action noise.

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::base::SimRng;
use super::world::Style;
use crate::Error;

/// How drivers differ: each reactive driver draws its style uniformly from these ranges when it
/// enters, and every applied action gets small Gaussian noise. The ranges span the driver-to-driver
/// spread of calibrated IDM parameters on trajectory data (desired time gaps of about 1-2 s, jam
/// gaps of 2-4 m, comfort accelerations of 1.5-3 m/s^2 around the defaults here) and MOBIL
/// politeness from selfish (0) to half-cooperative (0.5). All zero-width ranges and zero noise give
/// the single deterministic law of earlier versions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct DriverVariation {
    /// Range of the multiplier on the IDM time headway.
    pub headway: [f64; 2],
    /// Range of the multiplier on the IDM jam gap.
    pub jam_gap: [f64; 2],
    /// Range of the multiplier on the IDM comfort acceleration.
    pub accel: [f64; 2],
    /// Range of the politeness added to MOBIL's.
    pub politeness: [f64; 2],
    /// Standard deviation of the noise added to every applied acceleration (m/s^2).
    pub accel_noise: f64,
    /// Standard deviation of the noise added to every applied steering angle (rad).
    pub steering_noise: f64,
}

impl Default for DriverVariation {
    fn default() -> Self {
        DriverVariation {
            headway: [0.7, 1.3],
            jam_gap: [0.67, 1.33],
            accel: [0.5, 1.0],
            politeness: [0.0, 0.5],
            accel_noise: 0.1,
            steering_noise: 0.001,
        }
    }
}

impl DriverVariation {
    /// No variation: every driver follows the shared law exactly, without noise.
    pub fn none() -> Self {
        DriverVariation {
            headway: [1.0, 1.0],
            jam_gap: [1.0, 1.0],
            accel: [1.0, 1.0],
            politeness: [0.0, 0.0],
            accel_noise: 0.0,
            steering_noise: 0.0,
        }
    }

    /// Draw one driver's style.
    pub fn sample(&self, rng: &mut SimRng) -> Style {
        let mut draw = |[lo, hi]: [f64; 2]| {
            if hi > lo {
                rng.random_range(lo..=hi)
            } else {
                lo
            }
        };
        Style {
            headway: draw(self.headway),
            jam_gap: draw(self.jam_gap),
            accel: draw(self.accel),
            politeness: draw(self.politeness),
        }
    }

    /// `[acceleration, steering]` with this variation's noise added (unchanged without noise).
    pub fn perturb(&self, u: [f64; 2], rng: &mut SimRng) -> [f64; 2] {
        let mut out = u;
        if self.accel_noise > 0.0 {
            out[0] += self.accel_noise * rng.sample::<f64, _>(StandardNormal);
        }
        if self.steering_noise > 0.0 {
            out[1] += self.steering_noise * rng.sample::<f64, _>(StandardNormal);
        }
        out
    }

    /// Check every field; the message names it.
    pub fn validate(&self) -> crate::Result<()> {
        for (name, [lo, hi], max) in [
            ("headway", self.headway, 3.0),
            ("jamGap", self.jam_gap, 3.0),
            ("accel", self.accel, 3.0),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi && hi <= max) {
                return Err(Error::config(
                    format!("drivers.{name}"),
                    format!("must satisfy 0 < min <= max <= {max}, got [{lo}, {hi}]"),
                ));
            }
        }
        let [lo, hi] = self.politeness;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi && hi <= 1.0) {
            return Err(Error::config(
                "drivers.politeness",
                format!("must satisfy 0 <= min <= max <= 1, got [{lo}, {hi}]"),
            ));
        }
        if !(self.accel_noise.is_finite() && (0.0..=1.0).contains(&self.accel_noise)) {
            return Err(Error::config(
                "drivers.accelNoise",
                format!("must be in [0, 1] m/s^2, got {}", self.accel_noise),
            ));
        }
        if !(self.steering_noise.is_finite() && (0.0..=0.01).contains(&self.steering_noise)) {
            return Err(Error::config(
                "drivers.steeringNoise",
                format!("must be in [0, 0.01] rad, got {}", self.steering_noise),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::driver::DriverModel;
    use crate::sim::world::Driver;
    use rand::SeedableRng;

    #[test]
    fn drivers_differ_within_their_ranges_and_none_is_the_shared_law() {
        let v = DriverVariation::default();
        let mut rng = SimRng::seed_from_u64(1);
        let styles: Vec<Style> = (0..200).map(|_| v.sample(&mut rng)).collect();
        for s in &styles {
            assert!((0.7..=1.3).contains(&s.headway) && (0.67..=1.33).contains(&s.jam_gap));
            assert!((0.5..=1.0).contains(&s.accel) && (0.0..=0.5).contains(&s.politeness));
        }
        let spread = |f: fn(&Style) -> f64| {
            let (lo, hi) = styles
                .iter()
                .map(f)
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            hi - lo
        };
        assert!(spread(|s| s.headway) > 0.5 && spread(|s| s.accel) > 0.4);
        let none = DriverVariation::none();
        assert_eq!(none.sample(&mut rng), Style::NEUTRAL);
        assert_eq!(none.perturb([1.0, 0.01], &mut rng), [1.0, 0.01]);
        assert_ne!(v.perturb([1.0, 0.01], &mut rng), [1.0, 0.01]);
        // a style changes the law: half the comfort acceleration, half the free-road pickup
        let model = DriverModel::default();
        let mut d = Driver::ego(30.0, 3);
        let full = model.idm_for(&d).accel(10.0, 30.0, None);
        d.style.accel = 0.5;
        assert!((model.idm_for(&d).accel(10.0, 30.0, None) - 0.5 * full).abs() < 1e-12);
        let bad = DriverVariation {
            headway: [1.2, 0.8],
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("drivers.headway"));
        let bad = DriverVariation {
            accel_noise: f64::NAN,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("accelNoise"));
    }
}

//! Latent intents, the law of the `i80-intent` benchmark: one situation, several skills.
//!
//! A driver draws an intent (left, keep or right) once, from a random stream of its own, when
//! its front passes the commit point (past the ramp's end). The draw is
//! p(c | s) proportional to `prior_c * exp(beta * g_c(s))` over the feasible skills, with g_c the
//! driver's own MOBIL incentive toward c's lane (g_keep = 0; lanes 1 and 6 rule one out): beta = 0
//! is a pure route intent, a large beta gives back plain MOBIL. The intent then decides *whether*
//! and *where* to change lane, traffic *when*: a lateral intent adds a route incentive toward its
//! lane that grows over `ramp_m` past the commit point and rules out the other direction; a keep
//! intent (and a reached target) raises the change threshold by `keep_threshold`. The safety
//! criterion is MOBIL's. Longitudinal driving does not depend on the intent. With `kappa > 0` a
//! driver with a lateral intent drifts `kappa * DRIFT_M` off its lane's centre toward the target
//! from the commit point until it changes: a weak cue that only the lateral history shows.

use serde::{Deserialize, Serialize};

use super::base::{splitmix, unit};
use crate::error::{Error, Result};

/// Largest drift off the lane centre (m), at `kappa = 1`.
pub const DRIFT_M: f64 = 0.4;

/// The intent law's parameters; the default is the headline benchmark's (beta 1, kappa 0.5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct IntentLaw {
    /// How strongly the situation sways the draw (per m/s^2 of incentive); 0 is a pure route intent.
    pub beta: f64,
    /// Legibility: the drift toward the target lane, as a share of [`DRIFT_M`].
    pub kappa: f64,
    /// Prior weights of left, keep and right (normalised over the feasible ones).
    pub prior: [f64; 3],
    /// Where the intent is drawn: the front's position along the road (m).
    pub commit_x_m: f64,
    /// Distance past the commit point over which the route incentive grows to its full size (m).
    pub ramp_m: f64,
    /// The route incentive at full size (m/s^2).
    pub route_bias: f64,
    /// Added to MOBIL's threshold for a driver that keeps (m/s^2).
    pub keep_threshold: f64,
    /// The incentives the draw weighs are clamped to +-this (m/s^2): MOBIL's own term reaches
    /// tens of m/s^2 beside a car, where the draw should read "unfavourable", not "impossible".
    pub incentive_bound: f64,
    /// Seed of the drivers' intent streams (each driver's is `splitmix(stream, id)`).
    pub stream: u64,
}

impl Default for IntentLaw {
    fn default() -> Self {
        IntentLaw {
            beta: 1.0,
            kappa: 0.5,
            prior: [1.0, 1.0, 1.0],
            commit_x_m: 230.0,
            ramp_m: 100.0,
            route_bias: 3.0,
            keep_threshold: 4.0,
            incentive_bound: 1.0,
            stream: 0,
        }
    }
}

/// A driver's intent, once drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intent {
    /// -1 left, 0 keep, +1 right.
    pub direction: i8,
    /// The lane it wants to reach (its own lane for keep).
    pub lane: u8,
    /// Where its front was at the draw (m).
    pub from_x: f64,
    /// p(c | s) it was drawn from: left, keep, right.
    pub probabilities: [f64; 3],
    /// Whether it is in its target lane (from then on it keeps).
    pub reached: bool,
}

/// What a recording keeps of one driver's intent (frames of the recorded scene).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct IntentRecord {
    /// The vehicle.
    pub vehicle: u32,
    /// -1 left, 0 keep, +1 right.
    pub direction: i8,
    /// Its lane at the draw.
    pub from_lane: u8,
    /// The lane it wants to reach.
    pub lane: u8,
    /// The frame from which the draw was made (its front at the commit point).
    pub commit_frame: u32,
    /// The frame from which it steered for its target lane (a lateral intent that found a gap).
    pub decision_frame: Option<u32>,
    /// p(c | s) it was drawn from: left, keep, right.
    pub probabilities: [f64; 3],
}

impl Intent {
    /// The intent `direction` of a driver in `lane` with its front at `front_x`, drawn from `p`.
    pub fn new(direction: i8, p: [f64; 3], lane: u8, front_x: f64) -> Intent {
        Intent {
            direction,
            lane: (lane as i16 + direction as i16) as u8,
            from_x: front_x,
            probabilities: p,
            reached: direction == 0,
        }
    }
}

impl IntentLaw {
    /// Check every field; the message names it.
    ///
    /// # Errors
    /// [`Error::Config`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, m: String| Err(Error::config(format!("intent.{field}"), m));
        if !(self.beta.is_finite() && (0.0..=20.0).contains(&self.beta)) {
            return bad("beta", format!("must be in [0, 20], got {}", self.beta));
        }
        // The drift must stay inside MOBIL's 0.3 m "centred" test, or the driver never decides.
        if !(self.kappa.is_finite() && (0.0..=0.7).contains(&self.kappa)) {
            return bad("kappa", format!("must be in [0, 0.7], got {}", self.kappa));
        }
        if !self.prior.iter().all(|p| p.is_finite() && *p >= 0.0) || self.prior[1] <= 0.0 {
            return bad(
                "prior",
                format!(
                    "must be finite and non-negative with keep positive, got {:?}",
                    self.prior
                ),
            );
        }
        if !(self.commit_x_m.is_finite() && self.commit_x_m > 0.0) {
            return bad(
                "commitXM",
                format!("must be positive, got {}", self.commit_x_m),
            );
        }
        if !(self.ramp_m.is_finite() && self.ramp_m > 0.0) {
            return bad("rampM", format!("must be positive, got {}", self.ramp_m));
        }
        for (name, v) in [
            ("routeBias", self.route_bias),
            ("keepThreshold", self.keep_threshold),
            ("incentiveBound", self.incentive_bound),
        ] {
            if !(v.is_finite() && (0.0..=20.0).contains(&v)) {
                return bad(name, format!("must be in [0, 20] m/s^2, got {v}"));
            }
        }
        Ok(())
    }

    /// p(c | s) over left, keep, right from the driver's incentives toward its left and right
    /// lanes (`None` where that lane does not exist).
    pub fn probabilities(&self, left: Option<f64>, right: Option<f64>) -> [f64; 3] {
        // An incentive is an acceleration difference: a few m/s^2 at most, clamped so that no
        // beta can overflow the exponential.
        let weight = |prior: f64, g: Option<f64>| {
            let g = g.map(|g| g.clamp(-self.incentive_bound, self.incentive_bound));
            g.map_or(0.0, |g| prior * (self.beta * g).exp())
        };
        let w = [
            weight(self.prior[0], left),
            self.prior[1],
            weight(self.prior[2], right),
        ];
        let total: f64 = w.iter().sum();
        w.map(|x| x / total)
    }

    /// The uniform draw in [0, 1) of vehicle `id`'s own stream.
    pub fn uniform(&self, id: u32) -> f64 {
        unit(splitmix(self.stream, u64::from(id)))
    }

    /// The direction drawn with the uniform `u` from `p` (left, keep, right): -1, 0 or +1.
    pub fn direction(p: [f64; 3], u: f64) -> i8 {
        if u < p[0] {
            -1
        } else if u < p[0] + p[1] {
            0
        } else {
            1
        }
    }

    /// The intent of a driver in `lane` whose front is at `front_x`, drawn with `u` from `p`.
    pub fn draw(&self, p: [f64; 3], u: f64, lane: u8, front_x: f64) -> Intent {
        Intent::new(Self::direction(p, u), p, lane, front_x)
    }

    /// The route incentive (m/s^2) toward the target lane of `intent` with the front at `front_x`.
    pub fn route_incentive(&self, intent: &Intent, front_x: f64) -> f64 {
        self.route_bias * ((front_x - intent.from_x) / self.ramp_m).clamp(0.0, 1.0)
    }

    /// The drift (m, signed like y: left is negative) off the lane centre of a driver with `intent`.
    pub fn drift(&self, intent: &Intent) -> f64 {
        if intent.reached {
            0.0
        } else {
            f64::from(intent.direction) * self.kappa * DRIFT_M
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_draw_follows_the_law() {
        let law = IntentLaw {
            beta: 0.0,
            ..Default::default()
        };
        assert_eq!(law.probabilities(Some(3.0), Some(-2.0)), [1.0 / 3.0; 3]);
        assert_eq!(law.probabilities(None, Some(1.0)), [0.0, 0.5, 0.5]);
        let law = IntentLaw::default();
        let p = law.probabilities(Some(1.0), Some(0.0));
        let e = std::f64::consts::E;
        assert!((p[0] - e / (e + 2.0)).abs() < 1e-12 && (p[1] - p[2]).abs() < 1e-15);
        // a large beta is plain MOBIL: the better lane wins
        let sharp = IntentLaw {
            beta: 20.0,
            ..Default::default()
        };
        assert!(sharp.probabilities(Some(1.0), Some(-1.0))[0] > 0.999);
        // the streams are uniform and the draw's shares match p
        let mut counts = [0usize; 3];
        for id in 0..30_000 {
            let u = law.uniform(id);
            assert!((0.0..1.0).contains(&u));
            counts[(law.draw(p, u, 3, 230.0).direction + 1) as usize] += 1;
        }
        for c in 0..3 {
            let share = counts[c] as f64 / 30_000.0;
            assert!((share - p[c]).abs() < 0.015, "{c}: {share} vs {}", p[c]);
        }
        let i = law.draw([0.0, 0.0, 1.0], 0.5, 3, 230.0);
        assert_eq!((i.direction, i.lane, i.reached), (1, 4, false));
        assert_eq!(law.route_incentive(&i, 230.0), 0.0);
        assert_eq!(law.route_incentive(&i, 280.0), 1.5);
        assert_eq!(law.route_incentive(&i, 900.0), 3.0);
        assert!((law.drift(&i) - 0.2).abs() < 1e-15);
        assert_eq!(law.draw([0.0, 1.0, 0.0], 0.5, 3, 230.0).lane, 3);
    }

    #[test]
    fn bad_laws_are_refused_by_name() {
        for (law, field) in [
            (
                IntentLaw {
                    beta: -1.0,
                    ..Default::default()
                },
                "intent.beta",
            ),
            (
                IntentLaw {
                    kappa: 0.9,
                    ..Default::default()
                },
                "intent.kappa",
            ),
            (
                IntentLaw {
                    prior: [1.0, 0.0, 1.0],
                    ..Default::default()
                },
                "intent.prior",
            ),
            (
                IntentLaw {
                    route_bias: f64::NAN,
                    ..Default::default()
                },
                "intent.routeBias",
            ),
        ] {
            let e = law.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        assert!(IntentLaw::default().validate().is_ok());
    }
}

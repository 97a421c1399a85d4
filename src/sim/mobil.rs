//! MOBIL lane-change decisions (Kesting, Treiber & Helbing, 2007).
//!
//! A change is safe when the new follower would brake at most `max_braking_imposed` (m/s^2), and
//! worth it when the driver's own gain plus `politeness` times the gain of the two affected
//! followers exceeds `gain_threshold` (m/s^2). Defaults follow highway-env (politeness 0, threshold
//! 0.2, braking limit 2, decisions every second, none below 1 m/s).

use crate::Error;
use serde::{Deserialize, Serialize};

/// MOBIL parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Mobil {
    /// Politeness factor p.
    pub politeness: f64,
    /// Acceleration gain threshold (m/s^2).
    pub gain_threshold: f64,
    /// Largest deceleration a change may impose on the new follower (m/s^2, positive).
    pub max_braking_imposed: f64,
    /// Seconds between two decisions of one driver.
    pub decision_period_s: f64,
    /// No lane change below this speed (m/s).
    pub min_speed: f64,
}

impl Default for Mobil {
    fn default() -> Self {
        Mobil {
            politeness: 0.0,
            gain_threshold: 0.2,
            max_braking_imposed: 2.0,
            decision_period_s: 1.0,
            min_speed: 1.0,
        }
    }
}

/// Accelerations (m/s^2) that enter one MOBIL evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub struct LaneChangeAccels {
    /// Deciding driver, current lane.
    pub own_now: f64,
    /// Deciding driver, after the change.
    pub own_after: f64,
    /// New follower (target lane) now and after the change.
    pub new_follower_now: f64,
    /// New follower after the change.
    pub new_follower_after: f64,
    /// Old follower (current lane) now.
    pub old_follower_now: f64,
    /// Old follower after the change.
    pub old_follower_after: f64,
}

impl Mobil {
    /// Incentive of a change (m/s^2), or `None` when it is unsafe.
    pub fn incentive(&self, a: &LaneChangeAccels) -> Option<f64> {
        self.incentive_for(a, self.politeness, self.max_braking_imposed)
    }

    /// Incentive for a driver of its own `politeness` who may impose at most `max_braking`
    /// (m/s^2, positive) on the new follower, or `None` when it is unsafe.
    pub fn incentive_for(
        &self,
        a: &LaneChangeAccels,
        politeness: f64,
        max_braking: f64,
    ) -> Option<f64> {
        if a.new_follower_after < -max_braking {
            return None;
        }
        let own = a.own_after - a.own_now;
        let others = (a.new_follower_after - a.new_follower_now)
            + (a.old_follower_after - a.old_follower_now);
        Some(own + politeness * others)
    }

    /// Whether a change with these accelerations should be made (safe and above the threshold).
    pub fn should_change(&self, a: &LaneChangeAccels, bias: f64) -> bool {
        self.incentive(a)
            .is_some_and(|g| g + bias > self.gain_threshold)
    }

    /// Validate parameters.
    pub fn validate(&self) -> crate::Result<()> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !ok(self.politeness)
            || !ok(self.gain_threshold)
            || !ok(self.max_braking_imposed)
            || !ok(self.min_speed)
        {
            return Err(Error::config(
                "mobil.politeness, gainThreshold, maxBrakingImposed and minSpeed",
                "must be non-negative numbers",
            ));
        }
        if !(self.decision_period_s.is_finite() && self.decision_period_s > 0.0) {
            return Err(Error::config(
                "mobil.decisionPeriodS",
                format!("must be positive, got {}", self.decision_period_s),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safety_and_gain() {
        let m = Mobil::default();
        let mut a = LaneChangeAccels {
            own_now: -1.0,
            own_after: 1.0,
            ..Default::default()
        };
        assert!(m.should_change(&a, 0.0));
        a.new_follower_after = -3.0; // would force the new follower to brake hard
        assert!(!m.should_change(&a, 0.0));
        let small = LaneChangeAccels {
            own_now: 0.0,
            own_after: 0.1,
            ..Default::default()
        };
        assert!(!m.should_change(&small, 0.0));
    }
}

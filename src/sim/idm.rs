//! Intelligent Driver Model (Treiber et al., 2000): longitudinal car following.
//!
//! Gaps are bumper to bumper (m), speeds in m/s, accelerations in m/s^2. Defaults follow
//! highway-env: comfort acceleration 3, comfort deceleration 5, time headway 1.5 s, exponent 4;
//! the jam gap is 3 m bumper to bumper (highway-env's 10 m centre to centre minus a 5 m car is 5 m,
//! NGSIM jams are tighter).

use crate::Error;
use serde::{Deserialize, Serialize};

/// IDM parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Idm {
    /// Maximum (comfort) acceleration a (m/s^2).
    pub accel_max: f64,
    /// Comfortable deceleration b (m/s^2).
    pub decel_comfort: f64,
    /// Desired time headway T (s).
    pub time_headway: f64,
    /// Jam gap s0, bumper to bumper (m).
    pub jam_gap: f64,
    /// Acceleration exponent delta.
    pub delta: f64,
}

impl Default for Idm {
    fn default() -> Self {
        Idm {
            accel_max: 3.0,
            decel_comfort: 5.0,
            time_headway: 1.5,
            jam_gap: 3.0,
            delta: 4.0,
        }
    }
}

impl Idm {
    /// Free-road term plus interaction with a leader `gap` metres ahead closing at `v - v_lead`.
    /// Pass `None` for an empty road ahead.
    pub fn accel(&self, v: f64, v_desired: f64, leader: Option<(f64, f64)>) -> f64 {
        let r = v / v_desired.max(0.1);
        // powi is several times faster than powf, and delta is an integer (4) unless configured.
        let free = 1.0
            - if self.delta == 4.0 {
                (r * r) * (r * r)
            } else {
                r.powf(self.delta)
            };
        let interaction = match leader {
            Some((gap, v_lead)) => {
                let dv = v - v_lead;
                let s_star = self.jam_gap
                    + (v * self.time_headway
                        + v * dv / (2.0 * (self.accel_max * self.decel_comfort).sqrt()))
                    .max(0.0);
                let g = gap.max(0.01);
                (s_star / g).powi(2)
            }
            None => 0.0,
        };
        self.accel_max * (free - interaction)
    }

    /// Validate parameters.
    pub fn validate(&self) -> crate::Result<()> {
        let pos = [
            ("accelMax", self.accel_max),
            ("decelComfort", self.decel_comfort),
            ("timeHeadway", self.time_headway),
            ("jamGap", self.jam_gap),
            ("delta", self.delta),
        ];
        for (name, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(
                    format!("idm.{name}"),
                    format!("must be a positive number, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn idm_basics() {
        let idm = Idm::default();
        assert!((idm.accel(0.0, 30.0, None) - 3.0).abs() < 1e-12);
        assert!(idm.accel(30.0, 30.0, None).abs() < 1e-12);
        // closing fast on a stopped car brakes hard
        assert!(idm.accel(20.0, 30.0, Some((20.0, 0.0))) < -5.0);
        // equilibrium gap at equal speeds gives ~zero acceleration
        let v: f64 = 20.0;
        let s_eq = (3.0 + v * 1.5) / (1.0 - (v / 30.0).powi(4)).sqrt();
        assert!(idm.accel(v, 30.0, Some((s_eq, v))).abs() < 1e-9);
    }
}

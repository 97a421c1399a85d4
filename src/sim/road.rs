//! Road geometry of the I-80 segment, in metres.
//!
//! Traffic flows towards +x. The y axis runs across the road from the left edge (y = 0) to the
//! right, so lane 1 (leftmost) is centred at y = 1.85 m and lane 6 at y = 20.35 m. Lane 7 is the
//! on-ramp on the right of lane 6; it exists from x = 0 to `ramp_end_m` and ends there, so its cars
//! must merge into lane 6 before that point.

use crate::Error;
use serde::{Deserialize, Serialize};

/// Number of through lanes (1..=6).
pub const THROUGH_LANES: u8 = 6;
/// Index of the on-ramp lane.
pub const RAMP_LANE: u8 = 7;
/// Number of lanes including the on-ramp.
pub const LANES: usize = 7;

/// Geometry of the highway segment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Road {
    /// Lane width (m).
    pub lane_width_m: f64,
    /// Length of the simulated segment (m).
    pub length_m: f64,
    /// Position where the on-ramp (lane 7) ends (m).
    pub ramp_end_m: f64,
}

impl Default for Road {
    fn default() -> Self {
        Road {
            lane_width_m: 3.7,
            length_m: 300.0,
            ramp_end_m: 180.0,
        }
    }
}

impl Road {
    /// Lateral position of the centre of `lane` (1-based).
    pub fn lane_center(&self, lane: u8) -> f64 {
        (lane as f64 - 0.5) * self.lane_width_m
    }

    /// Lane (1..=7) whose band contains lateral position `y`, clamped to the paved lanes.
    pub fn lane_at(&self, y: f64) -> u8 {
        // Truncation equals floor for the non-negative argument; the clamp handles the rest.
        let l = (y / self.lane_width_m + 1.0).max(0.0) as i64;
        l.clamp(1, LANES as i64) as u8
    }

    /// Whether `lane` exists at longitudinal position `x`.
    pub fn lane_exists(&self, lane: u8, x: f64) -> bool {
        match lane {
            1..=THROUGH_LANES => true,
            RAMP_LANE => x <= self.ramp_end_m,
            _ => false,
        }
    }

    /// Distance from `x` to the end of `lane` (infinite for through lanes).
    pub fn lane_end_distance(&self, lane: u8, x: f64) -> f64 {
        if lane == RAMP_LANE {
            self.ramp_end_m - x
        } else {
            f64::INFINITY
        }
    }

    /// Lateral position of the right edge of the pavement at `x`.
    pub fn right_edge(&self, x: f64) -> f64 {
        let lanes = if x <= self.ramp_end_m {
            LANES
        } else {
            THROUGH_LANES as usize
        };
        lanes as f64 * self.lane_width_m
    }

    /// Whether the point (x, y) lies on the pavement.
    pub fn on_road(&self, x: f64, y: f64) -> bool {
        y >= 0.0 && y <= self.right_edge(x)
    }

    /// Validate the geometry.
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.lane_width_m > 1.0 && self.lane_width_m < 10.0) {
            return Err(Error::config(
                "road.laneWidthM",
                format!("must be in (1, 10), got {}", self.lane_width_m),
            ));
        }
        if !(self.length_m >= 50.0 && self.length_m <= 5000.0) {
            return Err(Error::config(
                "road.lengthM",
                format!("must be in [50, 5000], got {}", self.length_m),
            ));
        }
        if !(self.ramp_end_m >= 0.0 && self.ramp_end_m <= self.length_m) {
            return Err(Error::config(
                "road.rampEndM",
                format!("must be in [0, lengthM], got {}", self.ramp_end_m),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_and_edges() {
        let r = Road::default();
        assert_eq!(r.lane_at(r.lane_center(1)), 1);
        assert_eq!(r.lane_at(r.lane_center(6)), 6);
        assert_eq!(r.lane_at(r.lane_center(7)), 7);
        assert_eq!(r.lane_at(-3.0), 1);
        assert!(r.on_road(10.0, 25.0)); // on the ramp
        assert!(!r.on_road(250.0, 25.0)); // ramp has ended
        assert!(!r.on_road(10.0, -0.1));
        assert!(r.lane_exists(7, 100.0) && !r.lane_exists(7, 200.0));
    }
}

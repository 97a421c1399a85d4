//! What a page draws of the world: the ego's state, every vehicle as a flat row and the road's
//! geometry, read from the core so that no client decodes observations.

use serde::{Deserialize, Serialize};

use super::road::{LANES, RAMP_LANE};
use super::world::World;

/// Floats per vehicle in a draw buffer: `[x, y, heading, length, width, flags]`.
pub const DRAW_STRIDE: usize = 6;

/// The names of a draw buffer's fields, in order ([`DRAW_STRIDE`] of them).
pub const DRAW_FIELDS: [&str; DRAW_STRIDE] = ["x", "y", "heading", "length", "width", "flags"];

/// The ego as a page shows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct EgoView {
    /// Position along the road (m), centre of the vehicle.
    pub x: f64,
    /// Position across the road from the left edge (m).
    pub y: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Heading relative to the road (rad, + right).
    pub heading: f64,
    /// Lane under the vehicle's centre (1 leftmost .. 6, 7 the on-ramp).
    pub lane: u8,
    /// The acceleration last applied (m/s^2).
    pub accel: f64,
    /// The steering angle last applied (rad).
    pub steering: f64,
}

impl EgoView {
    /// The ego (`vehicles[0]`) of `world`.
    pub fn of(world: &World) -> EgoView {
        let v = &world.vehicles[0];
        EgoView {
            x: v.x,
            y: v.y,
            speed: v.speed,
            heading: v.heading,
            lane: world.road.lane_at(v.y),
            accel: v.accel,
            steering: v.steering,
        }
    }
}

/// The road's geometry for drawing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct RoadView {
    /// Lane width (m).
    pub lane_width_m: f64,
    /// Length of the segment (m).
    pub length_m: f64,
    /// Where the on-ramp ends (m).
    pub ramp_end_m: f64,
    /// Lanes, the on-ramp included.
    pub lanes: usize,
    /// The on-ramp's lane number.
    pub ramp_lane: u8,
}

impl RoadView {
    /// The road of `world`.
    pub fn of(world: &World) -> RoadView {
        let r = &world.road;
        RoadView {
            lane_width_m: r.lane_width_m,
            length_m: r.length_m,
            ramp_end_m: r.ramp_end_m,
            lanes: LANES,
            ramp_lane: RAMP_LANE,
        }
    }
}

/// Write `[x, y, heading, length, width, flags]` for every vehicle of `world` to `out` (ego
/// first; flags as in [`super::world::flags`]).
pub fn draw_buffer(world: &World, out: &mut Vec<f32>) {
    out.clear();
    for (i, v) in world.vehicles.iter().enumerate() {
        out.extend_from_slice(&[
            v.x as f32,
            v.y as f32,
            v.heading as f32,
            v.length as f32,
            v.width as f32,
            world.flags(i) as f32,
        ]);
    }
}

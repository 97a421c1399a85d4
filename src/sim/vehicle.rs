//! Vehicles and the kinematic bicycle model (metres, seconds, radians).
//!
//! Positions are the vehicle's geometric centre. Heading 0 points along +x (down the road);
//! positive heading and positive steering turn towards +y, i.e. to the right, towards higher lane
//! numbers. The model is highway-env's: slip angle beta = atan(tan(delta) / 2) with the centre of
//! gravity halfway along the car, so the path curvature is kappa = sin(beta) / (L / 2).
//!
//! Integration is exact for controls held constant over a step: with a fixed steering angle the
//! curvature does not depend on speed, so the path over a step is a circular arc whose length is the
//! distance travelled under constant acceleration (stopping at zero speed, never reversing).

use serde::{Deserialize, Serialize};

/// Acceleration range of every vehicle's action (m/s^2); actions are clipped to it.
pub const ACCEL_RANGE: (f64, f64) = (-8.0, 4.0);
/// Steering-angle range of every vehicle's action (rad); actions are clipped to it.
pub const STEER_RANGE: (f64, f64) = (-0.5, 0.5);
/// Top speed (m/s); speed is clipped to [0, MAX_SPEED].
pub const MAX_SPEED: f64 = 45.0;
/// Length of an action vector: `[acceleration m/s^2, steering rad]`.
pub const ACTION_SIZE: usize = 2;

/// An action `[acceleration, steering]` from a client's values, refusing a wrong length or a
/// non-finite value (the simulator clips finite values to range itself).
///
/// # Errors
/// [`crate::Error::Data`]: `Shape` for other than 2 values, `NotFinite` for a NaN or infinity.
pub fn action_from(a: &[f32]) -> crate::Result<[f64; 2]> {
    if a.len() != ACTION_SIZE {
        return Err(crate::Error::data(
            crate::error::DataFault::Shape,
            format!(
                "action must have 2 values [acceleration, steering], got {}",
                a.len()
            ),
        ));
    }
    if let Some(k) = a.iter().position(|v| !v.is_finite()) {
        return Err(crate::Error::data(
            crate::error::DataFault::NotFinite,
            format!("action[{k}] is not a finite number ({})", a[k]),
        ));
    }
    Ok([a[0] as f64, a[1] as f64])
}

/// Vehicle class, as in NGSIM (1 motorcycle, 2 car, 3 truck).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum VehicleClass {
    /// Motorcycle.
    Motorcycle,
    /// Passenger car.
    #[default]
    Car,
    /// Truck or bus.
    Truck,
}

impl VehicleClass {
    /// NGSIM class code.
    pub fn code(self) -> u8 {
        match self {
            VehicleClass::Motorcycle => 1,
            VehicleClass::Car => 2,
            VehicleClass::Truck => 3,
        }
    }
    /// Class from an NGSIM code (anything unknown is a car).
    pub fn from_code(c: i64) -> Self {
        match c {
            1 => VehicleClass::Motorcycle,
            3 => VehicleClass::Truck,
            _ => VehicleClass::Car,
        }
    }
}

/// Kinematic state of a vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    /// Identifier (scene vehicle id for replayed cars).
    pub id: u32,
    /// Centre position along the road (m).
    pub x: f64,
    /// Centre position across the road (m).
    pub y: f64,
    /// Heading relative to the road direction (rad).
    pub heading: f64,
    /// Speed (m/s).
    pub speed: f64,
    /// Last applied acceleration (m/s^2).
    pub accel: f64,
    /// Last applied steering angle (rad).
    pub steering: f64,
    /// Length (m).
    pub length: f64,
    /// Width (m).
    pub width: f64,
    /// Vehicle class.
    pub class: VehicleClass,
}

impl Vehicle {
    /// A car of standard size at rest heading down the road.
    pub fn new(id: u32, x: f64, y: f64, speed: f64) -> Self {
        Vehicle {
            id,
            x,
            y,
            heading: 0.0,
            speed,
            accel: 0.0,
            steering: 0.0,
            length: 4.8,
            width: 1.9,
            class: VehicleClass::Car,
        }
    }

    /// Path curvature (1/m) for steering angle `delta`.
    pub fn curvature(&self, delta: f64) -> f64 {
        let beta = (delta.tan() / 2.0).atan();
        beta.sin() / (self.length / 2.0)
    }

    /// Slip angle of the velocity relative to the heading for steering angle `delta`.
    pub fn slip(delta: f64) -> f64 {
        (delta.tan() / 2.0).atan()
    }

    /// Advance by `dt` seconds under `accel` (m/s^2) and `steering` (rad), both clipped to range.
    pub fn step(&mut self, accel: f64, steering: f64, dt: f64) {
        let a = accel.clamp(ACCEL_RANGE.0, ACCEL_RANGE.1);
        let delta = steering.clamp(STEER_RANGE.0, STEER_RANGE.1);
        self.accel = a;
        self.steering = delta;
        let v0 = self.speed;
        // Distance travelled under constant acceleration, stopping at 0 and capped at MAX_SPEED.
        let (s, v1) = travel(v0, a, dt);
        let beta = Self::slip(delta);
        let kappa = beta.sin() / (self.length / 2.0);
        let dpsi = kappa * s;
        // Chord of a circular arc of length s turning by dpsi, in the direction of the mean course.
        let course = self.heading + beta;
        let half = 0.5 * dpsi;
        let chord = if half.abs() < 1e-9 {
            s
        } else {
            s * half.sin() / half
        };
        self.x += chord * (course + half).cos();
        self.y += chord * (course + half).sin();
        self.heading += dpsi;
        self.speed = v1;
    }

    /// The four corners of the footprint, counter-clockwise in (x, y).
    pub fn corners(&self) -> [(f64, f64); 4] {
        let (s, c) = self.heading.sin_cos();
        let (hl, hw) = (self.length / 2.0, self.width / 2.0);
        let p = |dl: f64, dw: f64| (self.x + dl * c - dw * s, self.y + dl * s + dw * c);
        [p(hl, hw), p(-hl, hw), p(-hl, -hw), p(hl, -hw)]
    }
}

/// Distance and final speed after `dt` s at constant acceleration `a` from speed `v0`,
/// with speed confined to [0, MAX_SPEED].
fn travel(v0: f64, a: f64, dt: f64) -> (f64, f64) {
    let v1 = v0 + a * dt;
    if v1 < 0.0 {
        let t = if a < 0.0 { -v0 / a } else { 0.0 };
        (0.5 * v0 * t, 0.0)
    } else if v1 > MAX_SPEED {
        let t = if a > 0.0 {
            ((MAX_SPEED - v0) / a).max(0.0)
        } else {
            0.0
        };
        (0.5 * (v0 + MAX_SPEED) * t + MAX_SPEED * (dt - t), MAX_SPEED)
    } else {
        (0.5 * (v0 + v1) * dt, v1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_motion_matches_closed_form() {
        let mut v = Vehicle::new(1, 0.0, 5.0, 10.0);
        let (a, dt) = (1.5, 0.1);
        for _ in 0..100 {
            v.step(a, 0.0, dt);
        }
        let t: f64 = 10.0;
        assert!(
            (v.x - (10.0 * t + 0.5 * a * t * t)).abs() < 1e-9,
            "x = {}",
            v.x
        );
        assert!((v.speed - (10.0 + a * t)).abs() < 1e-9);
        assert_eq!(v.y, 5.0);
        // braking to a stop never reverses
        let mut w = Vehicle::new(2, 0.0, 0.0, 4.0);
        for _ in 0..50 {
            w.step(-2.0, 0.0, dt);
        }
        assert!((w.x - 4.0).abs() < 1e-9 && w.speed == 0.0);
    }

    #[test]
    fn constant_steering_follows_a_circle() {
        let mut v = Vehicle::new(1, 0.0, 0.0, 8.0);
        let delta = 0.1;
        let beta = Vehicle::slip(delta);
        let radius = 1.0 / v.curvature(delta);
        // centre of the circle: perpendicular to the initial course, to the right (+y)
        let (cx, cy) = (-radius * beta.sin(), radius * beta.cos());
        for k in 1..=200 {
            v.step(0.0, delta, 0.1);
            let t = k as f64 * 0.1;
            let ang = beta - std::f64::consts::FRAC_PI_2 + 8.0 * t / radius;
            let (ex, ey) = (cx + radius * ang.cos(), cy + radius * ang.sin());
            assert!(
                (v.x - ex).abs() < 1e-8 && (v.y - ey).abs() < 1e-8,
                "t={t}: ({}, {}) vs ({ex}, {ey})",
                v.x,
                v.y
            );
            let r = ((v.x - cx).powi(2) + (v.y - cy).powi(2)).sqrt();
            assert!((r - radius).abs() < 1e-8);
        }
        assert!((v.heading - 8.0 * 20.0 / radius).abs() < 1e-9);
    }

    #[test]
    fn actions_are_clipped() {
        let mut v = Vehicle::new(1, 0.0, 0.0, 10.0);
        v.step(100.0, -9.0, 0.1);
        assert_eq!(v.accel, ACCEL_RANGE.1);
        assert_eq!(v.steering, STEER_RANGE.0);
    }
}

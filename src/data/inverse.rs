//! Inverse dynamics of the kinematic bicycle model: the actions `[acceleration, steering]` that
//! reproduce a recorded track of positions.
//!
//! The speed at a frame is the mean of the chords on either side over dt, which is exact under
//! constant acceleration, so replaying under constant acceleration travels each step's chord up to
//! a quarter of its second difference: that error telescopes, so the along-road drift over a whole
//! track stays at the millimetre level. Steering is solved per
//! step so that the model's chord direction equals the recorded one, so lateral errors do not
//! build up either. Tested: replaying inferred actions reproduces 13 s tracks within 0.5 m.

use crate::sim::scene::TrackPoint;
use crate::sim::vehicle::{Vehicle, STEER_RANGE};

/// Direction change of the chord over a step of arc length `s` with steering `delta`, relative to
/// the heading at the start of the step: beta + kappa * s / 2.
fn chord_angle(delta: f64, s: f64, length: f64) -> f64 {
    let beta = Vehicle::slip(delta);
    beta + beta.sin() / (0.5 * length) * s * 0.5
}

/// Solve chord_angle(delta) = target for delta (monotone in delta), clipped to the steering range.
fn solve_steering(target: f64, s: f64, length: f64) -> f64 {
    // Small-angle guess, then Newton steps with a numerical derivative.
    let mut d = (2.0 * target / (1.0 + s / length)).clamp(STEER_RANGE.0, STEER_RANGE.1);
    for _ in 0..4 {
        let f = chord_angle(d, s, length) - target;
        let h = 1e-6;
        let df = (chord_angle(d + h, s, length) - chord_angle(d - h, s, length)) / (2.0 * h);
        if df.abs() < 1e-12 {
            break;
        }
        d = (d - f / df).clamp(STEER_RANGE.0, STEER_RANGE.1);
    }
    d
}

/// Track points (speed, heading, actions) for centre positions `xs`, `ys` of a vehicle of
/// `length` sampled every `dt` seconds; `lanes` are the lane ids per frame.
pub fn infer_track(xs: &[f64], ys: &[f64], lanes: &[u8], length: f64, dt: f64) -> Vec<TrackPoint> {
    let n = xs.len();
    assert!(
        n == ys.len() && n == lanes.len() && n >= 2,
        "infer_track needs matching series of at least 2 points"
    );
    let chord: Vec<f64> = (0..n - 1)
        .map(|t| (xs[t + 1] - xs[t]).hypot(ys[t + 1] - ys[t]))
        .collect();
    let dir: Vec<f64> = (0..n - 1)
        .map(|t| (ys[t + 1] - ys[t]).atan2(xs[t + 1] - xs[t]))
        .collect();
    // Speed at frame t from the chords on either side: exact for constant acceleration, so the
    // replay's constant-acceleration travel matches each chord up to its second difference.
    let m = chord.len();
    let speed: Vec<f64> = (0..n)
        .map(|t| {
            let v = if m == 1 {
                chord[0]
            } else if t == 0 {
                (3.0 * chord[0] - chord[1]) / 2.0
            } else if t == n - 1 {
                (3.0 * chord[m - 1] - chord[m - 2]) / 2.0
            } else {
                (chord[t - 1] + chord[t]) / 2.0
            };
            (v / dt).max(0.0)
        })
        .collect();
    let mut points = Vec::with_capacity(n);
    let mut heading = dir[0];
    for t in 0..n {
        let (accel, steering) = if t + 1 < n {
            let a = (speed[t + 1] - speed[t]) / dt;
            // Arc length the replay will travel this step under constant acceleration.
            let s = 0.5 * (speed[t] + speed[t + 1]) * dt;
            let d = if chord[t] < 1e-6 {
                0.0
            } else {
                solve_steering(wrap(dir[t] - heading), s, length)
            };
            (a, d)
        } else {
            (0.0, 0.0)
        };
        points.push(TrackPoint {
            x: xs[t],
            y: ys[t],
            speed: speed[t],
            accel,
            heading,
            steering,
            lane: lanes[t],
        });
        if t + 1 < n {
            let s = 0.5 * (speed[t] + speed[t + 1]) * dt;
            let beta = Vehicle::slip(steering);
            heading += beta.sin() / (0.5 * length) * s;
        }
    }
    points
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// Replay a track's actions open-loop from its first point; returns the largest position error (m).
pub fn replay_error(points: &[TrackPoint], length: f64, dt: f64) -> f64 {
    let p0 = points[0];
    let mut v = Vehicle::new(0, p0.x, p0.y, p0.speed);
    v.heading = p0.heading;
    v.length = length;
    let mut worst: f64 = 0.0;
    for w in points.windows(2) {
        v.step(w[0].accel, w[0].steering, dt);
        worst = worst.max((v.x - w[1].x).hypot(v.y - w[1].y));
    }
    worst
}

/// Forward rolling mean: element t becomes the mean of t..t+w (shorter at the end).
pub fn forward_mean(v: &[f64], w: usize) -> Vec<f64> {
    let w = w.max(1);
    let n = v.len();
    let mut out = Vec::with_capacity(n);
    let mut sum: f64 = v[..w.min(n)].iter().sum();
    for t in 0..n {
        let hi = (t + w).min(n);
        out.push(sum / (hi - t) as f64);
        sum -= v[t];
        if t + w < n {
            sum += v[t + w];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_is_a_forward_mean() {
        assert_eq!(
            forward_mean(&[0.0, 3.0, 6.0, 9.0], 2),
            vec![1.5, 4.5, 7.5, 9.0]
        );
        assert_eq!(forward_mean(&[1.0, 2.0], 15), vec![1.5, 2.0]);
    }

    #[test]
    fn lane_change_track_round_trip() {
        // A vehicle changing lane while braking, produced by the model itself.
        let mut v = Vehicle::new(1, 0.0, 5.55, 25.0);
        let (mut xs, mut ys) = (vec![v.x], vec![v.y]);
        for t in 0..130 {
            let tt = t as f64 * 0.1;
            let steer = if (30..50).contains(&t) {
                0.004
            } else if (50..70).contains(&t) {
                -0.004
            } else {
                0.0
            };
            v.step(-1.0 + 0.5 * (tt * 0.7).sin(), steer, 0.1);
            xs.push(v.x);
            ys.push(v.y);
        }
        assert!(
            (v.y - 5.55).abs() > 1.0,
            "the track really changes lane: {}",
            v.y
        );
        let pts = infer_track(&xs, &ys, &vec![2; xs.len()], 4.8, 0.1);
        let err = replay_error(&pts, 4.8, 0.1);
        assert!(err < 0.5, "replay error {err} m");
        // recovered steering has the right shape
        assert!(pts[40].steering > 0.002 && pts[60].steering < -0.002);
    }
}

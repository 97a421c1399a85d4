//! Observation builders: what a policy sees of the world.
//!
//! `KinematicFeatures` is the default: a fixed-length vector of `OBS_SIZE` normalised features of
//! one vehicle (usually the ego). Index layout:
//!
//! | index | feature | scale |
//! |---|---|---|
//! | 0 | speed | / 30 m/s |
//! | 1 | heading relative to the road | x 10 (rad) |
//! | 2 | lateral offset from the lane centre, + right | / (lane width / 2) |
//! | 3..=9 | lane one-hot, lanes 1..=7 | 0/1 |
//! | 10 | distance from the left road edge to the left side | / road width |
//! | 11 | distance from the right side to the right road edge | / road width |
//! | 12 | distance to the end of the own lane (the on-ramp ends) | / 100 m, 1 if none within 100 m |
//! | 13.. | six neighbour slots of 4 features | see below |
//!
//! Neighbour slots, in order: ahead in the left lane, own lane, right lane; behind in the left,
//! own, right lane. Each slot is `[present, gap / range, relative speed / 30, lateral offset / lane
//! width]`: the gap is bumper to bumper, the relative speed is other minus self, the offset is
//! other minus self in y. An empty slot (no car within `range_m`, or no such lane) is `[0, 1, 0, 0]`.
//! A builder is a trait so that an occupancy-grid variant can be added beside this one. The
//! driving task's state appends the ego's lateral history and, on a benchmark of intents, route
//! features read from these slots (`task::highway_state`).

use super::road::{LANES, RAMP_LANE};
use super::world::World;

/// Length of the `KinematicFeatures` vector.
pub const OBS_SIZE: usize = 13 + 6 * 4;

/// The default sensing range for neighbours (m), which scales the slots' gaps.
pub const NEIGHBOUR_RANGE_M: f64 = 100.0;

/// Turns a world into a feature vector for one vehicle.
pub trait ObservationBuilder: Send + Sync {
    /// Number of features.
    fn size(&self) -> usize;
    /// Write the features of vehicle `i` into `out` (length `size()`).
    fn build(&self, w: &World, i: usize, out: &mut [f32]);
}

/// The kinematic feature vector documented above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicFeatures {
    /// Sensing range for neighbours (m).
    pub range_m: f64,
}

impl Default for KinematicFeatures {
    fn default() -> Self {
        KinematicFeatures {
            range_m: NEIGHBOUR_RANGE_M,
        }
    }
}

impl ObservationBuilder for KinematicFeatures {
    fn size(&self) -> usize {
        OBS_SIZE
    }

    fn build(&self, w: &World, i: usize, out: &mut [f32]) {
        assert_eq!(out.len(), OBS_SIZE, "observation buffer length");
        let v = &w.vehicles[i];
        let road = &w.road;
        let lane = road.lane_at(v.y);
        let road_w = LANES as f64 * road.lane_width_m;
        let half = 0.5 * v.width;
        out[0] = (v.speed / 30.0) as f32;
        out[1] = (v.heading * 10.0) as f32;
        out[2] = ((v.y - road.lane_center(lane)) / (0.5 * road.lane_width_m)) as f32;
        for l in 0..LANES {
            out[3 + l] = if l + 1 == lane as usize { 1.0 } else { 0.0 };
        }
        out[10] = ((v.y - half) / road_w) as f32;
        out[11] = ((road.right_edge(v.x) - v.y - half) / road_w) as f32;
        let end = road.lane_end_distance(lane, v.x);
        out[12] = (end / 100.0).clamp(-1.0, 1.0) as f32;
        let mut slot = 13;
        for ahead in [true, false] {
            for dl in [-1i16, 0, 1] {
                let l = lane as i16 + dl;
                let exists = l >= 1 && l <= RAMP_LANE as i16 && road.lane_exists(l as u8, v.x);
                let found = if !exists {
                    None
                } else if ahead {
                    w.leader_at(l as u8, v.x, v.length, i)
                } else {
                    w.follower_at(l as u8, v.x, v.length, i)
                };
                let s = &mut out[slot..slot + 4];
                match found {
                    Some((j, gap)) if gap < self.range_m => {
                        let o = &w.vehicles[j];
                        s[0] = 1.0;
                        s[1] = (gap / self.range_m).max(-0.5) as f32;
                        s[2] = ((o.speed - v.speed) / 30.0) as f32;
                        s[3] = ((o.y - v.y) / road.lane_width_m) as f32;
                    }
                    _ => s.copy_from_slice(&[0.0, 1.0, 0.0, 0.0]),
                }
                slot += 4;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::road::Road;
    use crate::sim::vehicle::Vehicle;
    use crate::sim::world::Driver;

    #[test]
    fn hand_built_scene() {
        let road = Road::default();
        let mut w = World::new(road.clone(), 0.1);
        let d = |l| Driver::ego(30.0, l);
        let mut ego = Vehicle::new(0, 100.0, road.lane_center(3) + 0.37, 20.0);
        ego.length = 5.0;
        ego.heading = 0.01;
        w.push(ego, d(3));
        w.has_ego = true;
        let mk = |id, x, lane: u8, speed| {
            let mut v = Vehicle::new(id, x, road.lane_center(lane), speed);
            v.length = 5.0;
            v
        };
        w.push(mk(1, 130.0, 3, 15.0), d(3)); // own lane ahead, gap 25
        w.push(mk(2, 80.0, 3, 25.0), d(3)); // own lane behind, gap 15
        w.push(mk(3, 160.0, 2, 30.0), d(2)); // left ahead, gap 55
        w.push(mk(4, 300.0, 4, 30.0), d(4)); // right ahead beyond range: empty slot
        w.reindex();
        let mut o = [0f32; OBS_SIZE];
        KinematicFeatures::default().build(&w, 0, &mut o);
        let close = |a: f32, b: f64| (a as f64 - b).abs() < 1e-5;
        assert!(close(o[0], 20.0 / 30.0));
        assert!(close(o[1], 0.1));
        assert!(close(o[2], 0.2));
        assert_eq!(&o[3..10], &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
        let road_w = 7.0 * 3.7;
        assert!(close(o[10], (2.5 * 3.7 + 0.37 - 0.95) / road_w));
        assert!(close(o[11], (7.0 * 3.7 - 2.5 * 3.7 - 0.37 - 0.95) / road_w)); // ramp present at x=100
        assert!(close(o[12], 1.0));
        // left ahead
        assert_eq!(o[13], 1.0);
        assert!(close(o[14], 0.55) && close(o[15], 10.0 / 30.0) && close(o[16], -1.1));
        // own ahead
        assert!(
            o[17] == 1.0 && close(o[18], 0.25) && close(o[19], -5.0 / 30.0) && close(o[20], -0.1)
        );
        // right ahead: out of range
        assert_eq!(&o[21..25], &[0.0, 1.0, 0.0, 0.0]);
        // left behind: none; own behind; right behind: none
        assert_eq!(&o[25..29], &[0.0, 1.0, 0.0, 0.0]);
        assert!(o[29] == 1.0 && close(o[30], 0.15) && close(o[31], 5.0 / 30.0));
        assert_eq!(&o[33..37], &[0.0, 1.0, 0.0, 0.0]);
    }
}

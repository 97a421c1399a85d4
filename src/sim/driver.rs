//! The driver logic shared by reactive traffic, the ego autopilot and the synthetic expert
//! generator, so that every recorded action is exactly what the simulator would do: IDM car
//! following, MOBIL lane changes and a lane-centre steering controller.

use serde::{Deserialize, Serialize};

use super::idm::Idm;
use super::mobil::{LaneChangeAccels, Mobil};
use super::road::{Road, RAMP_LANE, THROUGH_LANES};
use super::vehicle::Vehicle;
use super::world::World;

/// Time constant of the lateral position controller (s).
const TAU_LATERAL: f64 = 1.0;
/// Time constant of the heading controller (s).
const TAU_HEADING: f64 = 0.2;
/// Largest commanded lateral speed during a lane change (m/s).
const MAX_LATERAL_SPEED: f64 = 1.5;
/// Extra incentive (m/s^2) for a car on the on-ramp to merge into lane 6.
const RAMP_MERGE_BIAS: f64 = 0.5;

/// Longitudinal and lateral driver logic shared by traffic, autopilot and expert generation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct DriverModel {
    /// Car following.
    pub idm: Idm,
    /// Lane changes.
    pub mobil: Mobil,
}

impl DriverModel {
    fn idm_with(&self, v: &Vehicle, desired: f64, lead: Option<(usize, f64)>, w: &World) -> f64 {
        self.idm.accel(
            v.speed,
            desired,
            lead.map(|(j, gap)| (gap, w.vehicles[j].speed)),
        )
    }

    /// IDM acceleration of vehicle `i`: follows the nearest leader in any lane it occupies or is
    /// entering, and treats the end of the on-ramp as a stopped obstacle.
    pub fn accel(&self, w: &World, i: usize) -> f64 {
        let v = &w.vehicles[i];
        let d = &w.drivers[i];
        let (lo, hi) = w.lanes_covered(i);
        let mut best: Option<(f64, f64)> = None; // (gap, leader speed)
        let mut consider = |lane: u8| {
            if let Some((j, gap)) = w.leader_at(lane, v.x, v.length, i) {
                if best.is_none_or(|(g, _)| gap < g) {
                    best = Some((gap, w.vehicles[j].speed));
                }
            }
        };
        for l in lo..=hi {
            consider(l);
        }
        if !(lo..=hi).contains(&d.target_lane) {
            consider(d.target_lane);
        }
        // The end of the on-ramp is a stopped obstacle for as long as any part of the car is on it.
        if hi >= RAMP_LANE && v.x < w.road.ramp_end_m {
            let gap = w.road.ramp_end_m - v.x - 0.5 * v.length;
            if best.is_none_or(|(g, _)| gap < g) {
                best = Some((gap, 0.0));
            }
        }
        self.idm.accel(v.speed, d.desired_speed, best)
    }

    /// Steering angle (rad) that tracks the centre of the driver's target lane.
    pub fn steering(&self, road: &Road, v: &Vehicle, target_lane: u8) -> f64 {
        let lat_err = road.lane_center(target_lane) - v.y;
        let lat_speed = (lat_err / TAU_LATERAL).clamp(-MAX_LATERAL_SPEED, MAX_LATERAL_SPEED);
        let speed = v.speed.max(1.0);
        let heading_cmd = (lat_speed / speed).clamp(-1.0, 1.0).asin().clamp(-0.3, 0.3);
        let heading_rate = (heading_cmd - v.heading) / TAU_HEADING;
        let sin_beta = (heading_rate * 0.5 * v.length / speed).clamp(-1.0, 1.0);
        (2.0 * sin_beta.asin().tan()).atan()
    }

    /// MOBIL decision for vehicle `i`: the lane to change into, if any.
    pub fn decide_lane(&self, w: &World, i: usize) -> Option<u8> {
        let v = &w.vehicles[i];
        let d = &w.drivers[i];
        let cur = d.target_lane;
        if v.speed < self.mobil.min_speed || (v.y - w.road.lane_center(cur)).abs() > 0.3 {
            return None;
        }
        let own_now = self.accel(w, i);
        let old_lead = w.leader_at(cur, v.x, v.length, i);
        let old_foll = w.follower_at(cur, v.x, v.length, i);
        let (old_now, old_after) = match old_foll {
            Some((f, gap)) => {
                let fv = &w.vehicles[f];
                let fd = w.drivers[f].desired_speed;
                let now = self.idm.accel(fv.speed, fd, Some((gap, v.speed)));
                let after = match old_lead {
                    Some((l, lgap)) => self.idm_with(fv, fd, Some((l, lgap + gap + v.length)), w),
                    None => self.idm.accel(fv.speed, fd, None),
                };
                (now, after)
            }
            None => (0.0, 0.0),
        };
        let mut best: Option<(f64, u8)> = None;
        let candidates: &[i16] = if cur == RAMP_LANE { &[-1] } else { &[-1, 1] };
        for &dl in candidates {
            let lane = cur as i16 + dl;
            if lane < 1 || lane > THROUGH_LANES as i16 {
                continue;
            }
            let lane = lane as u8;
            let lead = w.leader_at(lane, v.x, v.length, i);
            let foll = w.follower_at(lane, v.x, v.length, i);
            let own_after = self.idm_with(v, d.desired_speed, lead, w);
            let (nf_now, nf_after) = match foll {
                Some((f, gap)) => {
                    let fv = &w.vehicles[f];
                    let fd = w.drivers[f].desired_speed;
                    let now = match lead {
                        Some((l, lgap)) => {
                            self.idm_with(fv, fd, Some((l, lgap + gap + v.length)), w)
                        }
                        None => self.idm.accel(fv.speed, fd, None),
                    };
                    (now, self.idm.accel(fv.speed, fd, Some((gap, v.speed))))
                }
                None => (0.0, 0.0),
            };
            // A physical gap is needed on both sides, whatever the accelerations say.
            if lead.is_some_and(|(_, g)| g < 1.0) || foll.is_some_and(|(_, g)| g < 1.0) {
                continue;
            }
            let a = LaneChangeAccels {
                own_now,
                own_after,
                new_follower_now: nf_now,
                new_follower_after: nf_after,
                old_follower_now: old_now,
                old_follower_after: old_after,
            };
            let bias = if cur == RAMP_LANE {
                RAMP_MERGE_BIAS
            } else {
                0.0
            };
            if let Some(g) = self.mobil.incentive(&a) {
                if g + bias > self.mobil.gain_threshold && best.is_none_or(|(bg, _)| g + bias > bg)
                {
                    best = Some((g + bias, lane));
                }
            }
        }
        best.map(|(_, l)| l)
    }

    /// Full driver step for vehicle `i`: maybe decide a lane change, then return
    /// `[acceleration, steering]`. Returns the lane change begun, if any.
    pub fn act(&self, w: &mut World, i: usize) -> ([f64; 2], Option<i8>) {
        let mut change = None;
        if w.time_s + 1e-9 >= w.drivers[i].next_decision_s {
            w.drivers[i].next_decision_s += self.mobil.decision_period_s;
            if let Some(lane) = self.decide_lane(w, i) {
                change = Some(if lane < w.drivers[i].target_lane {
                    -1
                } else {
                    1
                });
                w.drivers[i].target_lane = lane;
                w.index_insert(i, lane);
            }
        }
        let a = self.accel(w, i);
        let s = self.steering(&w.road, &w.vehicles[i], w.drivers[i].target_lane);
        ([a, s], change)
    }
}

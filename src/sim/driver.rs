//! The driver logic shared by reactive traffic, the ego autopilot and the synthetic expert
//! generator, so that every recorded action is exactly what the simulator would do: IDM car
//! following, MOBIL lane changes and a lane-centre steering controller.

use serde::{Deserialize, Serialize};

use super::idm::Idm;
use super::intent::IntentLaw;
use super::mobil::{LaneChangeAccels, Mobil};
use super::road::{Road, RAMP_LANE, THROUGH_LANES};
pub use super::variation::DriverVariation;
use super::vehicle::Vehicle;
use super::world::{Driver, World};

/// Time constant of the lateral position controller (s).
const TAU_LATERAL: f64 = 1.0;
/// Time constant of the heading controller (s).
const TAU_HEADING: f64 = 0.2;
/// Largest commanded lateral speed during a lane change (m/s).
const MAX_LATERAL_SPEED: f64 = 1.5;
/// Extra incentive (m/s^2) for a car on the on-ramp to merge into lane 6.
const RAMP_MERGE_BIAS: f64 = 0.5;
/// Length of the merge zone before the end of the on-ramp (m): the urge to merge grows from 0 at
/// its start to 1 at the ramp's end.
pub const MERGE_ZONE_M: f64 = 120.0;
/// Room (m) a car waiting at the end of the on-ramp keeps before it, to steer into lane 6.
const MERGE_ROOM_M: f64 = 15.0;
/// Incentive (m/s^2) added at full urge, so a car at the ramp's end takes any safe gap.
const MERGE_URGE_BIAS: f64 = 3.0;
/// Extra braking (m/s^2) a merging car may impose on its new follower at full urge.
const MERGE_URGE_BRAKING: f64 = 2.0;
/// Deepest braking (m/s^2) a lane-6 driver accepts to let a merging car in ahead of it, early
/// in the merge zone; `COURTESY_URGE_BRAKING` more for a car at the ramp's end.
const COURTESY_BRAKING: f64 = 1.5;
/// See `COURTESY_BRAKING`.
const COURTESY_URGE_BRAKING: f64 = 2.5;

/// Room a vehicle waiting at the ramp's end keeps before it: `MERGE_ROOM_M`, and three lengths
/// for a truck (which turns less).
/// The largest heading (rad) the lane-centre controller commands a vehicle of `length` m:
/// asin(2 / length), at most 0.3, so that its front swings at most about 1 m off its track.
fn max_heading(length: f64) -> f64 {
    let s = (2.0 / length.max(1.0)).min(1.0);
    // asin(0.2956) exceeds 0.3 by far more than asin's rounding error, so every car shorter than
    // 6.76 m gets 0.3 exactly, as asin(s).min(0.3) gives it, without the call.
    if s >= 0.2956 {
        0.3
    } else {
        s.asin().min(0.3)
    }
}

fn merge_room(v: &Vehicle) -> f64 {
    MERGE_ROOM_M.max(3.0 * v.length)
}

/// How strongly a car on the on-ramp must merge, from 0 (before the merge zone) to 1 (at the
/// ramp's end).
pub fn merge_urge(road: &Road, v: &Vehicle) -> f64 {
    let remaining = road.ramp_end_m - merge_room(v) - (v.x + 0.5 * v.length);
    (1.0 - remaining / MERGE_ZONE_M).clamp(0.0, 1.0)
}

/// One lane a driver may change into, as MOBIL sees it.
#[derive(Clone, Copy, Debug)]
pub(super) struct LaneOption {
    pub(super) lane: u8,
    pub(super) accels: LaneChangeAccels,
    /// The leader and the follower in that lane.
    pub(super) lead: Option<(usize, f64)>,
    pub(super) foll: Option<(usize, f64)>,
    /// No physical gap of 1 m on one side.
    pub(super) blocked: bool,
}

/// Longitudinal and lateral driver logic shared by traffic, autopilot and expert generation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct DriverModel {
    /// Car following.
    pub idm: Idm,
    /// Lane changes.
    pub mobil: Mobil,
    /// Latent intents (the `i80-intent` benchmark); none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub intent: Option<IntentLaw>,
}

impl DriverModel {
    /// The IDM of driver `d`: the shared parameters scaled by the driver's style.
    pub fn idm_for(&self, d: &Driver) -> Idm {
        Idm {
            accel_max: self.idm.accel_max * d.style.accel,
            time_headway: self.idm.time_headway * d.style.headway,
            jam_gap: self.idm.jam_gap * d.style.jam_gap,
            ..self.idm
        }
    }

    fn idm_with(
        &self,
        idm: &Idm,
        v: &Vehicle,
        d: f64,
        lead: Option<(usize, f64)>,
        w: &World,
    ) -> f64 {
        idm.accel(v.speed, d, lead.map(|(j, gap)| (gap, w.vehicles[j].speed)))
    }

    /// IDM acceleration of vehicle `i`: follows the nearest leader in any lane it occupies or is
    /// entering, treats the end of the on-ramp as a stopped obstacle, and in lane 6 beside the
    /// ramp yields to a car ahead that has to merge when stopping behind it takes gentle braking
    /// (harder the closer that car is to the ramp's end).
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
        // The end of the on-ramp is a stopped obstacle while the car is on it, until it has begun
        // merging and its centre has left the ramp (a long truck's rear still covers the ramp
        // then, and must not freeze it mid-merge).
        // A car that has not begun to merge stops `MERGE_ROOM_M` short of the end, so that it
        // keeps the room to steer into lane 6 from standstill.
        let on_ramp = d.target_lane == RAMP_LANE || w.road.lane_at(v.y) == RAMP_LANE;
        if hi >= RAMP_LANE && on_ramp && v.x < w.road.ramp_end_m {
            let stop = if d.target_lane == RAMP_LANE {
                w.road.ramp_end_m - merge_room(v)
            } else {
                w.road.ramp_end_m
            };
            let gap = (stop - v.x - 0.5 * v.length).max(0.0);
            if best.is_none_or(|(g, _)| gap < g) {
                best = Some((gap, 0.0));
            }
        }
        let idm = self.idm_for(d);
        let own = idm.accel(v.speed, d.desired_speed, best);
        if d.replayed {
            return own;
        }
        if d.target_lane == RAMP_LANE {
            // Gap seeking: in the merge zone a ramp car also adapts to the lane-6 car ahead of
            // it, where that takes gentle braking, so it arrives beside a gap at the stream's speed.
            if merge_urge(&w.road, v) > 0.0 {
                if let Some((j, gap)) = w.leader_at(THROUGH_LANES, v.x, v.length, i) {
                    let slot =
                        idm.accel(v.speed, d.desired_speed, Some((gap, w.vehicles[j].speed)));
                    if slot >= -COURTESY_BRAKING {
                        return own.min(slot);
                    }
                }
            }
            return own;
        }
        if !(lo..=hi).contains(&THROUGH_LANES) || hi >= RAMP_LANE {
            return own;
        }
        // Courtesy: a lane-6 driver opens a gap for the nearest ramp car ahead in the merge zone.
        match w.leader_at(RAMP_LANE, v.x, v.length, i) {
            Some((j, gap))
                if w.drivers[j].target_lane == RAMP_LANE
                    && merge_urge(&w.road, &w.vehicles[j]) > 0.0 =>
            {
                // The closer the ramp car is to its end, the harder a driver brakes for it.
                let budget =
                    COURTESY_BRAKING + COURTESY_URGE_BRAKING * merge_urge(&w.road, &w.vehicles[j]);
                // Only where stopping (or matching its speed) behind it takes gentle braking: a
                // driver already too close goes on, and the merging car takes the gap behind it.
                let vr = w.vehicles[j].speed;
                let room = (gap - idm.jam_gap).max(0.1);
                let need = (v.speed * v.speed - vr * vr).max(0.0) / (2.0 * room);
                if gap > idm.jam_gap && need <= budget {
                    let yield_to = idm.accel(v.speed, d.desired_speed, Some((gap, vr)));
                    own.min(yield_to.max(-(budget + COURTESY_BRAKING)))
                } else {
                    own
                }
            }
            _ => own,
        }
    }

    /// Steering angle (rad) that tracks the centre of the driver's target lane.
    pub fn steering(&self, road: &Road, v: &Vehicle, target_lane: u8) -> f64 {
        self.steering_to(v, road.lane_center(target_lane))
    }

    /// Steering angle (rad) that tracks the lateral position `y` (m).
    pub fn steering_to(&self, v: &Vehicle, y: f64) -> f64 {
        let lat_err = y - v.y;
        let lat_speed = (lat_err / TAU_LATERAL).clamp(-MAX_LATERAL_SPEED, MAX_LATERAL_SPEED);
        let speed = v.speed.max(1.0);
        // A long vehicle turns less, so that its front swings at most about 1 m off its track.
        let max_heading = max_heading(v.length);
        let heading_cmd = (lat_speed / speed)
            .clamp(-1.0, 1.0)
            .asin()
            .clamp(-max_heading, max_heading);
        let heading_rate = (heading_cmd - v.heading) / TAU_HEADING;
        let sin_beta = (heading_rate * 0.5 * v.length / speed).clamp(-1.0, 1.0);
        (2.0 * sin_beta.asin().tan()).atan()
    }

    /// MOBIL decision for vehicle `i`: the lane to change into, if any.
    pub fn decide_lane(&self, w: &World, i: usize) -> Option<u8> {
        self.decide(w, i).0
    }

    /// [`DriverModel::decide_lane`], with the vehicle's IDM acceleration in its current lanes when
    /// the decision computed it (what `accel` returns while no lane change begins).
    fn decide(&self, w: &World, i: usize) -> (Option<u8>, Option<f64>) {
        let v = &w.vehicles[i];
        let d = &w.drivers[i];
        let cur = d.target_lane;
        let urge = if cur == RAMP_LANE {
            merge_urge(&w.road, v)
        } else {
            0.0
        };
        // A car that must merge does so from standstill too.
        if (v.speed < self.mobil.min_speed && urge == 0.0)
            || (v.y - w.road.lane_center(cur)).abs() > 0.3
        {
            return (None, None);
        }
        let politeness = self.mobil.politeness + d.style.politeness;
        let max_braking = self.mobil.max_braking_imposed + MERGE_URGE_BRAKING * urge;
        let (own_now, options) = self.options(w, i);
        // An intent decides whether and where: a keeping (or arrived) driver needs a far larger
        // gain, a lateral one considers only its target lane, by gap acceptance.
        let intent = d.intent.zip(self.intent.as_ref());
        let threshold = match intent {
            Some((it, law)) if it.reached => self.mobil.gain_threshold + law.keep_threshold,
            _ => self.mobil.gain_threshold,
        };
        let mut best: Option<(f64, u8)> = None;
        for o in options.iter().flatten() {
            // A physical gap is needed on both sides, whatever the accelerations say.
            if o.blocked {
                continue;
            }
            let g = match intent.filter(|(it, _)| !it.reached) {
                Some((it, _)) if o.lane != it.lane => continue,
                Some((it, law)) => self.route_incentive(law, &it, o, w, i, politeness),
                None => {
                    let bias = if cur == RAMP_LANE {
                        RAMP_MERGE_BIAS + MERGE_URGE_BIAS * urge
                    } else {
                        0.0
                    };
                    self.mobil
                        .incentive_for(&o.accels, politeness, max_braking)
                        .map(|g| g + bias)
                }
            };
            if let Some(g) = g {
                if g > threshold && best.is_none_or(|(bg, _)| g > bg) {
                    best = Some((g, o.lane));
                }
            }
        }
        (best.map(|(_, l)| l), Some(own_now))
    }

    /// Vehicle `i`'s IDM acceleration now and, for each neighbouring lane it may change into (left,
    /// then right), the accelerations MOBIL weighs.
    pub(super) fn options(&self, w: &World, i: usize) -> (f64, [Option<LaneOption>; 2]) {
        let v = &w.vehicles[i];
        let d = &w.drivers[i];
        let cur = d.target_lane;
        let idm = self.idm_for(d);
        let own_now = self.accel(w, i);
        let old_lead = w.leader_at(cur, v.x, v.length, i);
        let old_foll = w.follower_at(cur, v.x, v.length, i);
        let (old_now, old_after) = match old_foll {
            Some((f, gap)) => {
                let fv = &w.vehicles[f];
                let fd = w.drivers[f].desired_speed;
                let fidm = self.idm_for(&w.drivers[f]);
                let now = fidm.accel(fv.speed, fd, Some((gap, v.speed)));
                let after = match old_lead {
                    Some((l, lgap)) => {
                        self.idm_with(&fidm, fv, fd, Some((l, lgap + gap + v.length)), w)
                    }
                    None => fidm.accel(fv.speed, fd, None),
                };
                (now, after)
            }
            None => (0.0, 0.0),
        };
        let mut out = [None, None];
        let candidates: &[i16] = if cur == RAMP_LANE { &[-1] } else { &[-1, 1] };
        for (k, &dl) in candidates.iter().enumerate() {
            let lane = cur as i16 + dl;
            if lane < 1 || lane > THROUGH_LANES as i16 {
                continue;
            }
            let lane = lane as u8;
            let lead = w.leader_at(lane, v.x, v.length, i);
            let foll = w.follower_at(lane, v.x, v.length, i);
            let own_after = self.idm_with(&idm, v, d.desired_speed, lead, w);
            let (nf_now, nf_after) = match foll {
                Some((f, gap)) => {
                    let fv = &w.vehicles[f];
                    let fd = w.drivers[f].desired_speed;
                    let fidm = self.idm_for(&w.drivers[f]);
                    let now = match lead {
                        Some((l, lgap)) => {
                            self.idm_with(&fidm, fv, fd, Some((l, lgap + gap + v.length)), w)
                        }
                        None => fidm.accel(fv.speed, fd, None),
                    };
                    (now, fidm.accel(fv.speed, fd, Some((gap, v.speed))))
                }
                None => (0.0, 0.0),
            };
            out[k] = Some(LaneOption {
                lane,
                lead,
                foll,
                accels: LaneChangeAccels {
                    own_now,
                    own_after,
                    new_follower_now: nf_now,
                    new_follower_after: nf_after,
                    old_follower_now: old_now,
                    old_follower_after: old_after,
                },
                blocked: lead.is_some_and(|(_, g)| g < 1.0) || foll.is_some_and(|(_, g)| g < 1.0),
            });
        }
        (own_now, out)
    }

    /// Vehicle `i`'s MOBIL incentives (m/s^2) toward its left and right lanes, safe or not
    /// (`None` where that lane does not exist): what an intent's draw weighs.
    pub fn incentives(&self, w: &World, i: usize) -> [Option<f64>; 2] {
        let politeness = self.mobil.politeness + w.drivers[i].style.politeness;
        self.options(w, i).1.map(|o| {
            o.and_then(|o| {
                self.mobil
                    .incentive_for(&o.accels, politeness, f64::INFINITY)
            })
        })
    }

    /// Full driver step for vehicle `i`: maybe decide a lane change, then return
    /// `[acceleration, steering]`. Returns the lane change begun, if any.
    pub fn act(&self, w: &mut World, i: usize) -> ([f64; 2], Option<i8>) {
        if let Some(law) = &self.intent {
            self.update_intent(law, w, i);
        }
        let mut change = None;
        let due = w.time_s + 1e-9 >= w.drivers[i].next_decision_s;
        if due {
            w.drivers[i].next_decision_s += self.mobil.decision_period_s;
        }
        // A car in the merge zone looks for its gap at every step.
        let d = &w.drivers[i];
        let urgent = (d.target_lane == RAMP_LANE
            && !d.replayed
            && merge_urge(&w.road, &w.vehicles[i]) > 0.0)
            // so does a driver with a lateral intent
            || (self.intent.is_some() && d.intent.is_some_and(|it| !it.reached));
        let mut own = None;
        if due || urgent {
            let (lane, own_now) = self.decide(w, i);
            own = own_now;
            if let Some(lane) = lane {
                own = None;
                change = Some(if lane < w.drivers[i].target_lane {
                    -1
                } else {
                    1
                });
                w.drivers[i].target_lane = lane;
                w.index_insert(i, lane);
            }
        }
        let a = own.unwrap_or_else(|| self.accel(w, i));
        let (v, d) = (&w.vehicles[i], &w.drivers[i]);
        let s = match (d.intent, &self.intent) {
            // Legibility: before its change a driver drifts toward its target lane.
            (Some(it), Some(law)) if !it.reached && d.target_lane != it.lane => {
                let y = w.road.lane_center(d.target_lane) + law.drift(&it);
                self.steering_to(v, y)
            }
            _ => self.steering(&w.road, v, d.target_lane),
        };
        ([a, s], change)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_heading_is_the_formula_without_its_call() {
        for k in 0..=4000 {
            let length = 0.5 + k as f64 * 0.005;
            let formula = (2.0 / length.max(1.0)).min(1.0).asin().min(0.3);
            assert_eq!(
                max_heading(length).to_bits(),
                formula.to_bits(),
                "length {length}"
            );
        }
    }
}

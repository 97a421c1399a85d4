//! The driver logic shared by reactive traffic, the ego autopilot and the synthetic expert
//! generator, so that every recorded action is exactly what the simulator would do: IDM car
//! following, MOBIL lane changes and a lane-centre steering controller.

use crate::Error;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::base::SimRng;
use super::idm::Idm;
use super::mobil::{LaneChangeAccels, Mobil};
use super::road::{Road, RAMP_LANE, THROUGH_LANES};
use super::vehicle::Vehicle;
use super::world::{Driver, Style, World};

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

/// How drivers differ: each reactive driver draws its style uniformly from these ranges when it
/// enters, and every applied action gets small Gaussian noise. The ranges span the driver-to-driver
/// spread of calibrated IDM parameters on trajectory data (desired time gaps of about 1-2 s, jam
/// gaps of 2-4 m, comfort accelerations of 1.5-3 m/s^2 around the defaults here) and MOBIL
/// politeness from selfish (0) to half-cooperative (0.5). All zero-width ranges and zero noise give
/// the single deterministic law of earlier versions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct DriverVariation {
    /// Range of the multiplier on the IDM time headway.
    pub headway: [f64; 2],
    /// Range of the multiplier on the IDM jam gap.
    pub jam_gap: [f64; 2],
    /// Range of the multiplier on the IDM comfort acceleration.
    pub accel: [f64; 2],
    /// Range of the politeness added to MOBIL's.
    pub politeness: [f64; 2],
    /// Standard deviation of the noise added to every applied acceleration (m/s^2).
    pub accel_noise: f64,
    /// Standard deviation of the noise added to every applied steering angle (rad).
    pub steering_noise: f64,
}

impl Default for DriverVariation {
    fn default() -> Self {
        DriverVariation {
            headway: [0.7, 1.3],
            jam_gap: [0.67, 1.33],
            accel: [0.5, 1.0],
            politeness: [0.0, 0.5],
            accel_noise: 0.1,
            steering_noise: 0.001,
        }
    }
}

impl DriverVariation {
    /// No variation: every driver follows the shared law exactly, without noise.
    pub fn none() -> Self {
        DriverVariation {
            headway: [1.0, 1.0],
            jam_gap: [1.0, 1.0],
            accel: [1.0, 1.0],
            politeness: [0.0, 0.0],
            accel_noise: 0.0,
            steering_noise: 0.0,
        }
    }

    /// Draw one driver's style.
    pub fn sample(&self, rng: &mut SimRng) -> Style {
        let mut draw = |[lo, hi]: [f64; 2]| {
            if hi > lo {
                rng.random_range(lo..=hi)
            } else {
                lo
            }
        };
        Style {
            headway: draw(self.headway),
            jam_gap: draw(self.jam_gap),
            accel: draw(self.accel),
            politeness: draw(self.politeness),
        }
    }

    /// `[acceleration, steering]` with this variation's noise added (unchanged without noise).
    pub fn perturb(&self, u: [f64; 2], rng: &mut SimRng) -> [f64; 2] {
        let mut out = u;
        if self.accel_noise > 0.0 {
            out[0] += self.accel_noise * rng.sample::<f64, _>(StandardNormal);
        }
        if self.steering_noise > 0.0 {
            out[1] += self.steering_noise * rng.sample::<f64, _>(StandardNormal);
        }
        out
    }

    /// Check every field; the message names it.
    pub fn validate(&self) -> crate::Result<()> {
        for (name, [lo, hi], max) in [
            ("headway", self.headway, 3.0),
            ("jamGap", self.jam_gap, 3.0),
            ("accel", self.accel, 3.0),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi && hi <= max) {
                return Err(Error::config(
                    format!("drivers.{name}"),
                    format!("must satisfy 0 < min <= max <= {max}, got [{lo}, {hi}]"),
                ));
            }
        }
        let [lo, hi] = self.politeness;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi && hi <= 1.0) {
            return Err(Error::config(
                "drivers.politeness",
                format!("must satisfy 0 <= min <= max <= 1, got [{lo}, {hi}]"),
            ));
        }
        if !(self.accel_noise.is_finite() && (0.0..=1.0).contains(&self.accel_noise)) {
            return Err(Error::config(
                "drivers.accelNoise",
                format!("must be in [0, 1] m/s^2, got {}", self.accel_noise),
            ));
        }
        if !(self.steering_noise.is_finite() && (0.0..=0.01).contains(&self.steering_noise)) {
            return Err(Error::config(
                "drivers.steeringNoise",
                format!("must be in [0, 0.01] rad, got {}", self.steering_noise),
            ));
        }
        Ok(())
    }
}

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
        let lat_err = road.lane_center(target_lane) - v.y;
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
        let idm = self.idm_for(d);
        let politeness = self.mobil.politeness + d.style.politeness;
        let max_braking = self.mobil.max_braking_imposed + MERGE_URGE_BRAKING * urge;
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
                RAMP_MERGE_BIAS + MERGE_URGE_BIAS * urge
            } else {
                0.0
            };
            if let Some(g) = self.mobil.incentive_for(&a, politeness, max_braking) {
                if g + bias > self.mobil.gain_threshold && best.is_none_or(|(bg, _)| g + bias > bg)
                {
                    best = Some((g + bias, lane));
                }
            }
        }
        (best.map(|(_, l)| l), Some(own_now))
    }

    /// Full driver step for vehicle `i`: maybe decide a lane change, then return
    /// `[acceleration, steering]`. Returns the lane change begun, if any.
    pub fn act(&self, w: &mut World, i: usize) -> ([f64; 2], Option<i8>) {
        let mut change = None;
        let due = w.time_s + 1e-9 >= w.drivers[i].next_decision_s;
        if due {
            w.drivers[i].next_decision_s += self.mobil.decision_period_s;
        }
        // A car in the merge zone looks for its gap at every step.
        let urgent = w.drivers[i].target_lane == RAMP_LANE
            && !w.drivers[i].replayed
            && merge_urge(&w.road, &w.vehicles[i]) > 0.0;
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
        let s = self.steering(&w.road, &w.vehicles[i], w.drivers[i].target_lane);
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
    use rand::SeedableRng;

    #[test]
    fn drivers_differ_within_their_ranges_and_none_is_the_shared_law() {
        let v = DriverVariation::default();
        let mut rng = SimRng::seed_from_u64(1);
        let styles: Vec<Style> = (0..200).map(|_| v.sample(&mut rng)).collect();
        for s in &styles {
            assert!((0.7..=1.3).contains(&s.headway) && (0.67..=1.33).contains(&s.jam_gap));
            assert!((0.5..=1.0).contains(&s.accel) && (0.0..=0.5).contains(&s.politeness));
        }
        let spread = |f: fn(&Style) -> f64| {
            let (lo, hi) = styles
                .iter()
                .map(f)
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            hi - lo
        };
        assert!(spread(|s| s.headway) > 0.5 && spread(|s| s.accel) > 0.4);
        let none = DriverVariation::none();
        assert_eq!(none.sample(&mut rng), Style::NEUTRAL);
        assert_eq!(none.perturb([1.0, 0.01], &mut rng), [1.0, 0.01]);
        assert_ne!(v.perturb([1.0, 0.01], &mut rng), [1.0, 0.01]);
        // a style changes the law: half the comfort acceleration, half the free-road pickup
        let model = DriverModel::default();
        let mut d = Driver::ego(30.0, 3);
        let full = model.idm_for(&d).accel(10.0, 30.0, None);
        d.style.accel = 0.5;
        assert!((model.idm_for(&d).accel(10.0, 30.0, None) - 0.5 * full).abs() < 1e-12);
        let bad = DriverVariation {
            headway: [1.2, 0.8],
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("drivers.headway"));
        let bad = DriverVariation {
            accel_noise: f64::NAN,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("accelNoise"));
    }
}

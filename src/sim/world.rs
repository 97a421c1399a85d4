//! The world state shared by every traffic model: road, vehicles, and a per-lane index.
//!
//! Each lane keeps the indices of the vehicles that occupy it sorted by x, so leader and follower
//! look-ups are binary searches instead of scans over every car. A vehicle is listed in every lane
//! its footprint overlaps and in the lane it is changing into, so followers react to a cut-in as soon
//! as it starts.

use super::collision::overlap;
use super::road::{Road, LANES};
use super::vehicle::Vehicle;

/// Per-vehicle driver state used by reactive traffic (ignored by replay).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Driver {
    /// Desired speed of the IDM (m/s).
    pub desired_speed: f64,
    /// Lane the driver steers towards.
    pub target_lane: u8,
    /// Simulation time of the next MOBIL decision (s).
    pub next_decision_s: f64,
    /// Whether this vehicle's motion is replayed from a scene.
    pub replayed: bool,
    /// How this driver departs from the shared law.
    pub style: Style,
    /// Its latent intent, once drawn (only under an [`IntentLaw`](super::intent::IntentLaw)).
    pub intent: Option<super::intent::Intent>,
}

/// One driver's departure from the shared IDM + MOBIL law: multipliers on the IDM's time
/// headway, jam gap and comfort acceleration, and an addition to MOBIL's politeness. Drivers
/// differ as NGSIM's do, so a skill is a distribution of behaviours, not one law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    /// Multiplier on the desired time headway.
    pub headway: f64,
    /// Multiplier on the jam gap.
    pub jam_gap: f64,
    /// Multiplier on the comfort acceleration.
    pub accel: f64,
    /// Added to the MOBIL politeness factor.
    pub politeness: f64,
}

impl Style {
    /// The shared law itself.
    pub const NEUTRAL: Style = Style {
        headway: 1.0,
        jam_gap: 1.0,
        accel: 1.0,
        politeness: 0.0,
    };
}

impl Default for Style {
    fn default() -> Self {
        Style::NEUTRAL
    }
}

impl Driver {
    /// The driver state of an ego that the autopilot may drive: `desired_speed` (m/s) in `lane`.
    pub fn ego(desired_speed: f64, lane: u8) -> Driver {
        Driver {
            desired_speed,
            target_lane: lane,
            next_decision_s: 0.0,
            replayed: false,
            style: Style::NEUTRAL,
            intent: None,
        }
    }
}

/// Bit flags describing a vehicle for drawing.
pub mod flags {
    /// The ego vehicle.
    pub const EGO: u32 = 1;
    /// Changing lane.
    pub const CHANGING_LANE: u32 = 2;
    /// Braking harder than 1 m/s^2.
    pub const BRAKING: u32 = 4;
    /// Motion replayed from a recorded scene.
    pub const REPLAYED: u32 = 8;
}

/// A neighbour found in a lane: its index and the bumper gap to it (m).
pub type Neighbour = (usize, f64);

/// Vehicles sorted by x within each lane, with their positions as of the last `reindex` beside
/// them (one contiguous array a lane, so that a neighbour search reads no vehicle it passes over).
#[derive(Clone, Debug, Default)]
pub struct LaneIndex {
    lanes: [Vec<u32>; LANES],
    xs: [Vec<f64>; LANES],
}

impl LaneIndex {
    /// Indices of the vehicles listed in `lane` (1-based), sorted by x.
    pub fn lane(&self, lane: u8) -> &[u32] {
        &self.lanes[(lane - 1) as usize]
    }
}

/// Road, vehicles and their lane index. When an ego vehicle exists it is `vehicles[0]`.
#[derive(Clone, Debug)]
pub struct World {
    /// Geometry.
    pub road: Road,
    /// Simulation step (s).
    pub dt: f64,
    /// Time since reset (s).
    pub time_s: f64,
    /// All vehicles; index 0 is the ego when `has_ego`.
    pub vehicles: Vec<Vehicle>,
    /// Driver state, parallel to `vehicles`.
    pub drivers: Vec<Driver>,
    /// Whether `vehicles[0]` is the ego.
    pub has_ego: bool,
    index: LaneIndex,
    /// Lanes covered by each vehicle's footprint, computed at `reindex` and `push`.
    covered: Vec<(u8, u8)>,
}

impl World {
    /// An empty world.
    pub fn new(road: Road, dt: f64) -> Self {
        World {
            road,
            dt,
            time_s: 0.0,
            vehicles: Vec::new(),
            drivers: Vec::new(),
            has_ego: false,
            index: LaneIndex::default(),
            covered: Vec::new(),
        }
    }

    /// Remove every vehicle.
    pub fn clear(&mut self) {
        self.vehicles.clear();
        self.drivers.clear();
        self.covered.clear();
        self.has_ego = false;
        self.time_s = 0.0;
    }

    /// Add a vehicle with its driver state; returns its index.
    pub fn push(&mut self, v: Vehicle, d: Driver) -> usize {
        self.vehicles.push(v);
        self.drivers.push(d);
        let i = self.vehicles.len() - 1;
        self.covered.truncate(i);
        self.covered.push(self.compute_covered(i));
        i
    }

    /// Remove the vehicles for which `keep` is false (the ego is always kept).
    pub fn retain(&mut self, mut keep: impl FnMut(&Vehicle, &Driver) -> bool) {
        let mut w = 0;
        for r in 0..self.vehicles.len() {
            if (r == 0 && self.has_ego) || keep(&self.vehicles[r], &self.drivers[r]) {
                self.vehicles.swap(w, r);
                self.drivers.swap(w, r);
                if r < self.covered.len() {
                    self.covered.swap(w, r);
                }
                w += 1;
            }
        }
        self.vehicles.truncate(w);
        self.drivers.truncate(w);
        self.covered.truncate(w);
    }

    /// The lane index (valid after `reindex`).
    pub fn index(&self) -> &LaneIndex {
        &self.index
    }

    /// Lanes (inclusive range) overlapped by the footprint of vehicle `i`, as of the last
    /// `reindex` (positions move only between reindexes).
    pub fn lanes_covered(&self, i: usize) -> (u8, u8) {
        self.covered[i]
    }

    fn compute_covered(&self, i: usize) -> (u8, u8) {
        let v = &self.vehicles[i];
        let (sin, cos) = small_sin_cos(v.heading);
        let half = 0.5 * (v.width * cos.abs() + v.length * sin.abs());
        // One division instead of two lane_at calls' worth: this runs for every car every step.
        let inv = 1.0 / self.road.lane_width_m;
        let lane =
            |y: f64| ((y * inv + 1.0).max(0.0) as i64).clamp(1, super::road::LANES as i64) as u8;
        (lane(v.y - half + 1e-6), lane(v.y + half - 1e-6))
    }

    /// Rebuild the per-lane sorted lists from the vehicles' positions.
    pub fn reindex(&mut self) {
        for l in self.index.lanes.iter_mut() {
            l.clear();
        }
        self.covered.clear();
        for i in 0..self.vehicles.len() {
            let c = self.compute_covered(i);
            self.covered.push(c);
            let (lo, hi) = c;
            for l in lo..=hi {
                self.index.lanes[(l - 1) as usize].push(i as u32);
            }
            let t = self.drivers[i].target_lane;
            if !(lo..=hi).contains(&t) && (1..=LANES as u8).contains(&t) {
                self.index.lanes[(t - 1) as usize].push(i as u32);
            }
        }
        let vs = &self.vehicles;
        for (l, xs) in self.index.lanes.iter_mut().zip(self.index.xs.iter_mut()) {
            // Lists are nearly sorted from the previous step, so this is close to linear.
            l.sort_by(|&a, &b| {
                key(vs, a)
                    .partial_cmp(&key(vs, b))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            xs.clear();
            xs.extend(l.iter().map(|&j| vs[j as usize].x));
        }
    }

    /// List vehicle `i` in `lane` as well (used when it starts a lane change mid-step).
    pub fn index_insert(&mut self, i: usize, lane: u8) {
        let vs = &self.vehicles;
        let k = (lane - 1) as usize;
        let list = &mut self.index.lanes[k];
        if list.contains(&(i as u32)) {
            return;
        }
        let key_i = key(vs, i as u32);
        let pos = list.partition_point(|&j| key(vs, j) < key_i);
        list.insert(pos, i as u32);
        self.index.xs[k].insert(pos, vs[i].x);
    }

    /// In tests and debug builds, that every listed position is the vehicle's current one: true
    /// from a `reindex` until the vehicles next move (a traffic step computes every driver's
    /// action before it moves any).
    fn check_current(&self, lane: u8) {
        if cfg!(any(test, debug_assertions)) {
            let k = (lane - 1) as usize;
            let current = self.index.lanes[k]
                .iter()
                .zip(&self.index.xs[k])
                .all(|(&j, &x)| self.vehicles[j as usize].x == x);
            assert!(
                current,
                "lane {lane}: a neighbour search after the vehicles moved"
            );
        }
    }

    /// Nearest vehicle ahead of position `x` in `lane`, other than `exclude`: (index, bumper gap from
    /// a vehicle of length `len` centred at `x`). The search reads the positions of the last
    /// `reindex` (debug builds check they are current); after the vehicles have moved, before the
    /// next `reindex`, use [`World::neighbours_moved`].
    pub fn leader_at(&self, lane: u8, x: f64, len: f64, exclude: usize) -> Option<(usize, f64)> {
        self.check_current(lane);
        let k = (lane - 1) as usize;
        self.leader_in(&self.index.lanes[k], &self.index.xs[k], x, len, exclude)
    }

    /// Nearest vehicle behind position `x` in `lane`, other than `exclude`: (index, bumper gap).
    /// Like [`World::leader_at`], it reads the positions of the last `reindex`.
    pub fn follower_at(&self, lane: u8, x: f64, len: f64, exclude: usize) -> Option<(usize, f64)> {
        self.check_current(lane);
        let k = (lane - 1) as usize;
        let end = self.index.xs[k].partition_point(|&xj| xj < x);
        self.first_other_behind(&self.index.lanes[k][..end], x, len, exclude)
    }

    /// [`World::leader_at`] and [`World::follower_at`] for vehicles that have moved since the last
    /// `reindex`: the order is the index's, the positions the vehicles' current ones.
    pub fn neighbours_moved(
        &self,
        lane: u8,
        x: f64,
        len: f64,
        exclude: usize,
    ) -> (Option<Neighbour>, Option<Neighbour>) {
        let list = self.index.lane(lane);
        let xs = self.positions(list);
        (
            self.leader_in(list, &xs, x, len, exclude),
            self.first_other_behind(&list[..xs.partition_point(|&xj| xj < x)], x, len, exclude),
        )
    }

    fn positions(&self, list: &[u32]) -> Vec<f64> {
        list.iter().map(|&j| self.vehicles[j as usize].x).collect()
    }

    /// The first of `list` (sorted, at positions `xs`) at or ahead of `x`, other than `exclude`.
    fn leader_in(
        &self,
        list: &[u32],
        xs: &[f64],
        x: f64,
        len: f64,
        exclude: usize,
    ) -> Option<(usize, f64)> {
        let mut s = xs.partition_point(|&xj| xj <= x);
        // Vehicles at exactly x (other than `exclude`) count as ahead: scan back over ties.
        while s > 0 && xs[s - 1] == x {
            s -= 1;
        }
        self.first_other(&list[s..], x, len, exclude)
    }

    fn first_other(&self, ahead: &[u32], x: f64, len: f64, exclude: usize) -> Option<(usize, f64)> {
        ahead
            .iter()
            .map(|&j| j as usize)
            .find(|&j| j != exclude)
            .map(|j| {
                let o = &self.vehicles[j];
                (j, o.x - x - 0.5 * (o.length + len))
            })
    }

    fn first_other_behind(
        &self,
        behind: &[u32],
        x: f64,
        len: f64,
        exclude: usize,
    ) -> Option<(usize, f64)> {
        behind
            .iter()
            .rev()
            .map(|&j| j as usize)
            .find(|&j| j != exclude)
            .map(|j| {
                let o = &self.vehicles[j];
                (j, x - o.x - 0.5 * (o.length + len))
            })
    }

    /// Whether vehicle `i` overlaps any other vehicle.
    pub fn collides(&self, i: usize) -> bool {
        let (lo, hi) = self.lanes_covered(i);
        let v = &self.vehicles[i];
        for l in lo..=hi {
            for &j in self.index.lane(l) {
                let o = &self.vehicles[j as usize];
                if j as usize != i
                    && (o.x - v.x).abs() < 0.5 * (o.length + v.length) + 1.0
                    && overlap(v, o)
                {
                    return true;
                }
            }
        }
        false
    }

    /// All colliding pairs (i < j), found lane by lane over neighbours in x.
    pub fn collisions(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for l in 1..=LANES as u8 {
            let list = self.index.lane(l);
            for (k, &a) in list.iter().enumerate() {
                let va = &self.vehicles[a as usize];
                for &b in &list[k + 1..] {
                    let vb = &self.vehicles[b as usize];
                    if vb.x - va.x > 0.5 * (va.length + vb.length) + 1.0 {
                        break;
                    }
                    if overlap(va, vb) {
                        let p = ((a.min(b)) as usize, (a.max(b)) as usize);
                        if !out.contains(&p) {
                            out.push(p);
                        }
                    }
                }
            }
        }
        out
    }

    /// Whether every corner of vehicle `i` is on the pavement.
    pub fn on_road(&self, i: usize) -> bool {
        self.vehicles[i]
            .corners()
            .iter()
            .all(|&(x, y)| self.road.on_road(x, y))
    }

    /// Drawing flags of vehicle `i`.
    pub fn flags(&self, i: usize) -> u32 {
        let v = &self.vehicles[i];
        let d = &self.drivers[i];
        let mut f = 0;
        if i == 0 && self.has_ego {
            f |= flags::EGO;
        }
        if d.target_lane != self.road.lane_at(v.y) || v.heading.abs() > 0.02 {
            f |= flags::CHANGING_LANE;
        }
        if v.accel < -1.0 {
            f |= flags::BRAKING;
        }
        if d.replayed {
            f |= flags::REPLAYED;
        }
        f
    }
}

/// sin and cos, by Taylor series for the small headings of highway driving (error < 2e-6 below
/// 0.3 rad); this runs for every vehicle every step, where libm's sincos dominated the profile.
fn small_sin_cos(h: f64) -> (f64, f64) {
    if h.abs() < 0.3 {
        let h2 = h * h;
        (
            h * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0)),
            1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0)),
        )
    } else {
        h.sin_cos()
    }
}

fn key(vs: &[Vehicle], i: u32) -> (f64, u32) {
    (vs[i as usize].x, i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn driver(lane: u8) -> Driver {
        Driver::ego(30.0, lane)
    }

    #[test]
    fn small_angle_series_is_accurate() {
        for k in -300..=300 {
            let h = k as f64 * 0.001;
            let (s, c) = small_sin_cos(h);
            assert!(
                (s - h.sin()).abs() < 2e-6 && (c - h.cos()).abs() < 2e-6,
                "{h}"
            );
        }
    }

    #[test]
    fn leader_and_follower_lookup() {
        let road = Road::default();
        let mut w = World::new(road.clone(), 0.1);
        for (k, x) in [10.0, 50.0, 30.0, 70.0].iter().enumerate() {
            w.push(
                Vehicle::new(k as u32, *x, road.lane_center(2), 20.0),
                driver(2),
            );
        }
        w.push(Vehicle::new(9, 40.0, road.lane_center(3), 20.0), driver(3));
        w.reindex();
        assert_eq!(w.index().lane(2), &[0, 2, 1, 3]);
        let (l, gap) = w.leader_at(2, 30.0, 4.8, 2).unwrap();
        assert_eq!(l, 1);
        assert!((gap - (20.0 - 4.8)).abs() < 1e-9);
        assert_eq!(w.follower_at(2, 30.0, 4.8, 2).unwrap().0, 0);
        assert_eq!(w.leader_at(3, 30.0, 4.8, 2).unwrap().0, 4);
        assert!(w.follower_at(3, 30.0, 4.8, 2).is_none());
        assert!(w.collisions().is_empty());
    }
}

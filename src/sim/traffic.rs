//! Traffic models behind one trait, and the reactive model: vehicles driven by the shared
//! [`DriverModel`] (IDM car following, MOBIL lane changes, lane-centre steering), spawning at the
//! upstream end and leaving at the downstream end.

use crate::Error;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::base::SimRng;
use super::driver::{DriverModel, DriverVariation};
use super::road::{Road, RAMP_LANE};
use super::vehicle::{Vehicle, VehicleClass};
use super::world::{Driver, World};

/// Which traffic model drives the non-ego vehicles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum TrafficMode {
    /// IDM + MOBIL traffic that reacts to the ego.
    #[default]
    Reactive,
    /// Every non-ego vehicle follows its recorded track.
    Replay,
}

/// Counters kept by a traffic model since its last reset.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TrafficStats {
    /// Lane changes to the left (towards lane 1) begun.
    pub lane_changes_left: u32,
    /// Lane changes to the right begun.
    pub lane_changes_right: u32,
    /// Vehicles spawned at the upstream end.
    pub spawned: u32,
    /// Vehicles that left at the downstream end.
    pub exited: u32,
}

/// A model that moves every non-ego vehicle of a world.
pub trait TrafficModel: Send {
    /// Fill `world` (which holds at most the ego) with this model's vehicles.
    fn populate(&mut self, world: &mut World, rng: &mut SimRng);
    /// Advance every non-ego vehicle by one step, deciding from the current state.
    fn step(&mut self, world: &mut World, rng: &mut SimRng);
    /// Which model this is.
    fn mode(&self) -> TrafficMode;
    /// Counters since the last `populate`.
    fn stats(&self) -> TrafficStats;
}

/// Configuration of reactive traffic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ReactiveConfig {
    /// Target density on each through lane (vehicles per km).
    pub density: f64,
    /// Target density on the on-ramp (vehicles per km).
    pub ramp_density: f64,
    /// Range of desired speeds of cars (m/s); trucks drive 15% slower.
    pub speed_range: [f64; 2],
    /// Share of trucks among spawned vehicles.
    pub truck_share: f64,
    /// Seconds simulated at reset before the episode starts, so traffic settles.
    pub warmup_s: f64,
    /// Driver logic.
    pub driver: DriverModel,
    /// How drivers differ from each other, and the noise on their actions.
    pub drivers: DriverVariation,
}

impl Default for ReactiveConfig {
    fn default() -> Self {
        ReactiveConfig {
            density: 25.0,
            ramp_density: 10.0,
            speed_range: [22.0, 32.0],
            truck_share: 0.06,
            warmup_s: 10.0,
            driver: DriverModel::default(),
            drivers: DriverVariation::default(),
        }
    }
}

impl ReactiveConfig {
    /// Validate every field.
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.density.is_finite() && self.density > 0.0 && self.density <= 150.0) {
            return Err(Error::config(
                "density",
                format!("must be in (0, 150] vehicles/km/lane, got {}", self.density),
            ));
        }
        if !(self.ramp_density.is_finite()
            && self.ramp_density >= 0.0
            && self.ramp_density <= 150.0)
        {
            return Err(Error::config(
                "rampDensity",
                format!("must be in [0, 150] vehicles/km, got {}", self.ramp_density),
            ));
        }
        let [lo, hi] = self.speed_range;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi && hi <= 40.0) {
            return Err(Error::config(
                "speedRange",
                format!("must satisfy 0 < min <= max <= 40 m/s, got [{lo}, {hi}]"),
            ));
        }
        if !(0.0..=1.0).contains(&self.truck_share) {
            return Err(Error::config(
                "truckShare",
                format!("must be in [0, 1], got {}", self.truck_share),
            ));
        }
        if !(self.warmup_s.is_finite() && (0.0..=600.0).contains(&self.warmup_s)) {
            return Err(Error::config(
                "warmupS",
                format!("must be in [0, 600], got {}", self.warmup_s),
            ));
        }
        self.driver.idm.validate()?;
        self.driver.mobil.validate()?;
        if let Some(law) = &self.driver.intent {
            law.validate()?;
        }
        self.drivers.validate()
    }
}

/// IDM + MOBIL traffic that spawns at the upstream end and leaves at the downstream end.
#[derive(Clone, Debug)]
pub struct ReactiveTraffic {
    /// Configuration.
    pub config: ReactiveConfig,
    next_id: u32,
    /// Per lane: free length needed at the entrance before the next spawn (m).
    spawn_gap: [f64; 7],
    stats: TrafficStats,
    controls: Vec<[f64; 2]>,
    applied: Vec<(u32, [f64; 2])>,
}

impl ReactiveTraffic {
    /// Reactive traffic with `config`.
    pub fn new(config: ReactiveConfig) -> Self {
        ReactiveTraffic {
            config,
            next_id: 1,
            spawn_gap: [0.0; 7],
            stats: TrafficStats::default(),
            controls: Vec::new(),
            applied: Vec::new(),
        }
    }

    fn lane_density(&self, lane: u8) -> f64 {
        if lane == RAMP_LANE {
            self.config.ramp_density
        } else {
            self.config.density
        }
    }

    fn draw_spacing(&self, lane: u8, rng: &mut SimRng) -> f64 {
        let k = self.lane_density(lane);
        if k <= 0.0 {
            return f64::INFINITY;
        }
        // Centre-to-centre spacing 1000/k, jittered; never below a jam gap plus a car.
        (1000.0 / k * rng.random_range(0.6..1.4)).max(self.config.driver.idm.jam_gap + 5.0)
    }

    /// Reactive traffic that takes over the vehicles already in `world` (no warm-up), e.g. a
    /// recorded scene's frame; new vehicles keep spawning upstream.
    pub fn adopting(config: ReactiveConfig, world: &World, rng: &mut SimRng) -> Self {
        let mut t = ReactiveTraffic::new(config);
        t.next_id = world
            .vehicles
            .iter()
            .map(|v| v.id)
            .max()
            .unwrap_or(0)
            .saturating_add(1);
        for lane in 1..=RAMP_LANE {
            t.spawn_gap[(lane - 1) as usize] = t.draw_spacing(lane, rng);
        }
        t
    }

    /// `(vehicle id, [acceleration, steering])` as applied (after clipping) in the last step.
    pub fn last_controls(&self) -> &[(u32, [f64; 2])] {
        &self.applied
    }

    fn new_vehicle(
        &mut self,
        x_rear: f64,
        lane: u8,
        road: &Road,
        rng: &mut SimRng,
    ) -> (Vehicle, Driver) {
        let truck = rng.random::<f64>() < self.config.truck_share;
        let [lo, hi] = self.config.speed_range;
        let mut desired = rng.random_range(lo..=hi);
        let mut v = Vehicle::new(self.next_id, 0.0, road.lane_center(lane), desired);
        self.next_id += 1;
        if truck {
            v.class = VehicleClass::Truck;
            v.length = rng.random_range(10.0..16.0);
            v.width = 2.5;
            desired *= 0.85;
        } else {
            v.length = rng.random_range(4.2..5.2);
            v.width = rng.random_range(1.7..2.0);
        }
        v.x = x_rear + 0.5 * v.length;
        v.speed = desired;
        let phase = rng.random_range(0.0..self.config.driver.mobil.decision_period_s);
        let style = self.config.drivers.sample(rng);
        (
            v,
            Driver {
                desired_speed: desired,
                target_lane: lane,
                next_decision_s: phase,
                replayed: false,
                style,
                intent: None,
            },
        )
    }

    /// Add a vehicle at rear position `x_rear` in `lane` if the IDM says it can enter safely.
    fn try_spawn(&mut self, w: &mut World, lane: u8, x_rear: f64, rng: &mut SimRng) -> bool {
        let (mut v, mut d) = self.new_vehicle(x_rear, lane, &w.road, rng);
        d.next_decision_s += w.time_s;
        if lane == RAMP_LANE && v.x + 0.5 * v.length > w.road.ramp_end_m - 20.0 {
            return false;
        }
        let (leader, follower) = w.neighbours_moved(lane, v.x, v.length, usize::MAX);
        if let Some((j, gap)) = leader {
            let lead = w.vehicles[j];
            v.speed = v.speed.min(lead.speed);
            // Enter only where the newcomer need not brake hard and would not hit anything behind.
            if gap < self.config.driver.idm.jam_gap
                || self
                    .config
                    .driver
                    .idm
                    .accel(v.speed, d.desired_speed, Some((gap, lead.speed)))
                    < -2.0
            {
                return false;
            }
        }
        if follower.is_some_and(|(_, g)| g < self.config.driver.idm.jam_gap + v.speed * 0.5) {
            return false;
        }
        let i = w.push(v, d);
        w.index_insert(i, lane);
        true
    }
}

impl TrafficModel for ReactiveTraffic {
    fn populate(&mut self, w: &mut World, rng: &mut SimRng) {
        self.stats = TrafficStats::default();
        self.next_id = 1;
        w.reindex();
        for lane in 1..=RAMP_LANE {
            let end = if lane == RAMP_LANE {
                w.road.ramp_end_m - 10.0
            } else {
                w.road.length_m
            };
            let mut x = end - rng.random_range(0.0..20.0);
            while x > 0.0 {
                if self.try_spawn(w, lane, x, rng) {
                    let i = w.vehicles.len() - 1;
                    // Start near the equilibrium speed for the spacing, as traffic would have it.
                    if let Some((j, gap)) =
                        w.leader_at(lane, w.vehicles[i].x, w.vehicles[i].length, i)
                    {
                        let idm = &self.config.driver.idm;
                        let v_eq = ((gap - idm.jam_gap) / idm.time_headway).max(0.0);
                        w.vehicles[i].speed =
                            w.vehicles[i].speed.min(v_eq).min(w.vehicles[j].speed + 2.0);
                    }
                    if lane == RAMP_LANE {
                        // A ramp car must be able to stop short of the ramp's end at a
                        // comfortable 3 m/s^2 (faster, one placed near the end overran it).
                        let v = &mut w.vehicles[i];
                        let room = (w.road.ramp_end_m - (v.x + 0.5 * v.length)).max(0.0);
                        v.speed = v.speed.min((2.0 * 3.0 * room).sqrt());
                    }
                }
                x -= self.draw_spacing(lane, rng);
            }
            self.spawn_gap[(lane - 1) as usize] = self.draw_spacing(lane, rng);
        }
        w.reindex();
        let steps = (self.config.warmup_s / w.dt).round() as usize;
        for _ in 0..steps {
            self.step(w, rng);
            w.time_s += w.dt;
            w.reindex();
        }
        self.stats = TrafficStats::default();
    }

    fn step(&mut self, w: &mut World, rng: &mut SimRng) {
        let n = w.vehicles.len();
        let first = usize::from(w.has_ego);
        self.controls.clear();
        self.controls.resize(n, [0.0, 0.0]);
        let driver = self.config.driver.clone();
        for i in first..n {
            let (u, change) = driver.act(w, i);
            self.controls[i] = self.config.drivers.perturb(u, rng);
            match change {
                Some(-1) => self.stats.lane_changes_left += 1,
                Some(_) => self.stats.lane_changes_right += 1,
                None => {}
            }
        }
        self.applied.clear();
        for i in first..n {
            let [a, s] = self.controls[i];
            let v = &mut w.vehicles[i];
            v.step(a, s, w.dt);
            self.applied.push((v.id, [v.accel, v.steering]));
        }
        let len = w.road.length_m;
        // Removing shifts indices, so the lane index must be rebuilt then; otherwise the index
        // from before this step's motion (read with current positions) is good enough to place
        // newcomers, and the caller reindexes after moving the ego anyway.
        if w.vehicles
            .iter()
            .skip(first)
            .any(|v| v.x - 0.5 * v.length > len)
        {
            let before = w.vehicles.len();
            w.retain(|v, _| v.x - 0.5 * v.length <= len);
            self.stats.exited += (before - w.vehicles.len()) as u32;
            w.reindex();
        }
        for lane in 1..=RAMP_LANE {
            let k = (lane - 1) as usize;
            let free = w.index().lane(lane).first().map_or(f64::INFINITY, |&j| {
                let v = &w.vehicles[j as usize];
                v.x - 0.5 * v.length
            });
            if free >= self.spawn_gap[k] && self.try_spawn(w, lane, 0.0, rng) {
                self.stats.spawned += 1;
                self.spawn_gap[k] = self.draw_spacing(lane, rng);
            }
        }
    }

    fn mode(&self) -> TrafficMode {
        TrafficMode::Reactive
    }

    fn stats(&self) -> TrafficStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::DT;
    use rand::SeedableRng;

    fn start(config: ReactiveConfig, road: Road, seed: u64) -> (World, ReactiveTraffic, SimRng) {
        let mut w = World::new(road, DT);
        let mut rng = SimRng::seed_from_u64(seed);
        let mut t = ReactiveTraffic::new(config);
        t.populate(&mut w, &mut rng);
        (w, t, rng)
    }

    /// One step of traffic, which must leave no two vehicles overlapping.
    fn advance(t: &mut ReactiveTraffic, w: &mut World, rng: &mut SimRng, what: &str) {
        t.step(w, rng);
        w.time_s += DT;
        w.reindex();
        let hits = w.collisions();
        assert!(
            hits.is_empty(),
            "{what}: collision at {:.1} s: {:?}",
            w.time_s,
            hits.iter()
                .map(|&(a, b)| (w.vehicles[a], w.drivers[a], w.vehicles[b], w.drivers[b]))
                .collect::<Vec<_>>()
        );
    }

    fn run(seed: u64, density: f64, seconds: f64) -> (TrafficStats, usize, World) {
        let config = ReactiveConfig {
            density,
            ..Default::default()
        };
        let (mut w, mut t, mut rng) = start(config, Road::default(), seed);
        let mut max_cars = 0;
        for _ in 0..(seconds / DT) as usize {
            advance(
                &mut t,
                &mut w,
                &mut rng,
                &format!("seed {seed} density {density}"),
            );
            max_cars = max_cars.max(w.vehicles.len());
        }
        (t.stats(), max_cars, w)
    }

    #[test]
    fn ten_minutes_of_traffic_without_collision() {
        for seed in 1..=3 {
            for density in [15.0, 30.0, 60.0] {
                let (stats, cars, w) = run(seed, density, 600.0);
                assert!(stats.spawned > 50, "traffic keeps flowing: {stats:?}");
                assert!(cars > 10, "traffic present");
                // every vehicle stays on the pavement
                for i in 0..w.vehicles.len() {
                    assert!(w.on_road(i), "vehicle off road: {:?}", w.vehicles[i]);
                }
            }
        }
    }

    #[test]
    fn drivers_with_intents_change_lanes_as_they_intend_without_collisions() {
        use crate::sim::intent::IntentLaw;
        let road = Road {
            lane_width_m: 3.7,
            length_m: 700.0,
            ramp_end_m: 213.0,
        };
        let (mut drawn, mut reached) = (0, 0);
        let mut wrong = std::collections::HashSet::new();
        for (seed, density) in [(1, 10.0), (2, 20.0), (3, 40.0)] {
            let config = ReactiveConfig {
                density,
                driver: DriverModel {
                    intent: Some(IntentLaw {
                        stream: seed,
                        ..Default::default()
                    }),
                    ..Default::default()
                },
                ..Default::default()
            };
            let (mut w, mut t, mut rng) = start(config, road.clone(), seed);
            let mut seen = std::collections::HashMap::<u32, (i8, u8)>::new();
            for _ in 0..1200 {
                advance(
                    &mut t,
                    &mut w,
                    &mut rng,
                    &format!("intents, density {density}"),
                );
                for (v, d) in w.vehicles.iter().zip(&w.drivers) {
                    let Some(it) = d.intent else { continue };
                    let (dir, from) = *seen
                        .entry(v.id)
                        .or_insert((it.direction, (it.lane as i16 - it.direction as i16) as u8));
                    // an intent never changes, and a driver never heads the other way
                    assert_eq!(it.direction, dir);
                    let lane = w.road.lane_at(v.y);
                    if (lane as i16 - from as i16) * (dir as i16) < 0 || (dir == 0 && lane != from)
                    {
                        wrong.insert((seed, v.id));
                    }
                    if it.reached && dir != 0 && w.road.lane_at(v.y) == it.lane {
                        reached += 1;
                    }
                }
            }
            drawn += seen.len();
        }
        assert!(drawn > 300, "{drawn} intents drawn");
        assert!(reached > 0);
        // keeping drivers keep (a threshold 4 m/s^2 higher lets almost none change)
        assert!(
            wrong.len() * 100 < drawn,
            "{} of {drawn} drove against their intent",
            wrong.len()
        );
    }

    /// Seconds each on-ramp car stood (slower than 1 m/s) within 30 m of the ramp's end, the
    /// largest over all cars, in `seconds` of I-80 traffic; and the merges seen.
    fn ramp_standing(seed: u64, density: f64, seconds: f64) -> (f64, u32) {
        let config = ReactiveConfig {
            density,
            ..Default::default()
        };
        let road = Road {
            lane_width_m: 3.7,
            length_m: 503.0,
            ramp_end_m: 213.0,
        };
        let (mut w, mut t, mut rng) = start(config, road, seed);
        let mut stood = std::collections::HashMap::<u32, f64>::new();
        let mut on_ramp = std::collections::HashSet::<u32>::new();
        let mut merged = 0;
        for _ in 0..(seconds / DT) as usize {
            advance(
                &mut t,
                &mut w,
                &mut rng,
                &format!("seed {seed} density {density}"),
            );
            let mut now = std::collections::HashSet::new();
            for (v, d) in w.vehicles.iter().zip(&w.drivers) {
                if d.target_lane == RAMP_LANE {
                    now.insert(v.id);
                    if v.speed < 1.0 && w.road.ramp_end_m - v.x < 30.0 {
                        *stood.entry(v.id).or_default() += DT;
                    }
                } else if on_ramp.contains(&v.id) {
                    merged += 1;
                }
            }
            on_ramp = now;
        }
        (stood.values().copied().fold(0.0, f64::max), merged)
    }

    #[test]
    fn ramp_cars_merge_instead_of_queueing() {
        // Before the forced-merge rule, cars queued at the ramp's end for the whole run.
        for seed in 1..=3 {
            for density in [15.0, 25.0, 40.0, 60.0] {
                let (stood, merged) = ramp_standing(seed, density, 300.0);
                assert!(
                    merged >= 30,
                    "seed {seed} density {density}: {merged} merges"
                );
                assert!(
                    stood <= 8.0,
                    "seed {seed} density {density}: a car stood {stood:.1} s at the ramp's end"
                );
            }
        }
    }

    #[test]
    fn mobil_changes_lanes_both_ways() {
        let (stats, _, _) = run(7, 30.0, 120.0);
        assert!(stats.lane_changes_left >= 5, "{stats:?}");
        assert!(stats.lane_changes_right >= 5, "{stats:?}");
    }

    #[test]
    fn seeds_are_deterministic_and_distinct() {
        let (_, _, a) = run(11, 30.0, 30.0);
        let (_, _, b) = run(11, 30.0, 30.0);
        let (_, _, c) = run(12, 30.0, 30.0);
        assert_eq!(a.vehicles, b.vehicles);
        assert_ne!(a.vehicles, c.vehicles);
    }
}

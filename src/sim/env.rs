//! The episode loop: reset, step, outcome, in the Gymnasium-like contract of highway-env.
//!
//! One `Env` owns a world, a traffic model, a seeded RNG and an observation builder. The ego is
//! `world.vehicles[0]`; its action is `[acceleration m/s^2, steering rad]`, clipped to
//! `vehicle::ACCEL_RANGE` and `vehicle::STEER_RANGE`. Everything random comes from the env's RNG,
//! so one seed always gives one trajectory.

use std::sync::Arc;

use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use super::base::{SimRng, DT};
use super::config::SimConfig;
use super::driver::DriverModel;
use super::observe::{KinematicFeatures, ObservationBuilder};
use super::replay::{ReplayStart, ReplayTraffic};
use super::scene::Track;
use super::traffic::{ReactiveTraffic, TrafficMode, TrafficModel, TrafficStats};
use super::vehicle::{Vehicle, VehicleClass};
use super::view::{draw_buffer, EgoView};
use super::world::{Driver, World};
use crate::error::Result;

/// How an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub enum Outcome {
    /// The ego's footprint overlapped another vehicle.
    Collided,
    /// A corner of the ego left the pavement.
    OffRoad,
    /// The ego's front passed the end of the segment.
    ReachedEnd,
    /// The step limit (or the demonstration's horizon) was reached.
    TimeLimit,
}

impl Outcome {
    /// Whether the outcome counts as a success: the ego reached the end of the segment (its
    /// destination) without collision or leaving the road; running out of time is a failure
    /// to arrive, though not a crash.
    pub fn success(self) -> bool {
        matches!(self, Outcome::ReachedEnd)
    }
}

/// What one step reports.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[cfg_attr(target_arch = "wasm32", tsify(missing_as_null))]
#[serde(rename_all = "camelCase")]
pub struct StepInfo {
    /// Whether the episode has ended.
    pub done: bool,
    /// The outcome, once done.
    pub outcome: Option<Outcome>,
    /// Ended by collision.
    pub collided: bool,
    /// Ended by leaving the road.
    pub off_road: bool,
    /// Ended at the destination (the end of the segment) without collision or leaving the road.
    pub success: bool,
    /// Distance travelled along the road since reset (m).
    pub distance_m: f64,
    /// Steps since reset.
    pub steps: u32,
}

/// A highway episode.
pub struct Env {
    config: SimConfig,
    world: World,
    traffic: Box<dyn TrafficModel>,
    rng: SimRng,
    observer: Box<dyn ObservationBuilder>,
    driver: DriverModel,
    start_x: f64,
    steps: u32,
    horizon: u32,
    /// Where the ego's front must reach (m): the road's end unless a start says otherwise.
    destination_m: f64,
    outcome: Option<Outcome>,
    recorder: Option<super::record::Recorder>,
}

impl Env {
    /// A validated env, reset with `config.seed`.
    ///
    /// # Errors
    /// [`crate::Error::Config`] for an invalid config, naming the field.
    pub fn new(config: SimConfig) -> Result<Env> {
        config.validate()?;
        let world = World::new(config.road.clone(), DT);
        let reactive = config.reactive();
        let mut env = Env {
            driver: reactive.driver.clone(),
            traffic: Box::new(ReactiveTraffic::new(reactive)),
            rng: SimRng::seed_from_u64(config.seed),
            observer: Box::new(KinematicFeatures::default()),
            world,
            start_x: 0.0,
            steps: 0,
            horizon: config.max_steps,
            destination_m: f64::INFINITY,
            outcome: None,
            recorder: None,
            config,
        };
        env.reset(None);
        Ok(env)
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Start a new episode of the configured mode; `seed` replaces the configured seed.
    pub fn reset(&mut self, seed: Option<u64>) {
        if let Some(s) = seed {
            self.config.seed = s;
        }
        self.rng = SimRng::seed_from_u64(self.config.seed);
        self.world.road = self.config.road.clone();
        match self.config.mode {
            TrafficMode::Reactive => {
                let mut traffic = ReactiveTraffic::new(self.config.reactive());
                self.world.clear();
                traffic.populate(&mut self.world, &mut self.rng);
                self.insert_ego();
                self.traffic = Box::new(traffic);
            }
            TrafficMode::Replay => {
                // Record reactive traffic with this seed, then let the ego take the place of the
                // recorded car nearest its configured start, replaying everybody else.
                let frames = self.config.max_steps + 1;
                let scene = Arc::new(super::record::record_reactive(
                    &self.config,
                    frames,
                    &mut self.rng,
                ));
                let (tx, ty) = (
                    self.config.ego_x,
                    self.config.road.lane_center(self.config.ego_lane),
                );
                let pick = scene
                    .active_at(0)
                    .map(|k| &scene.tracks[k])
                    .filter(|t| t.class == VehicleClass::Car)
                    .min_by(|a, b| {
                        let d = |t: &&Track| {
                            (t.points[0].x - tx).abs() + 10.0 * (t.points[0].y - ty).abs()
                        };
                        d(a).total_cmp(&d(b))
                    })
                    .map(|t| (t.id, t.vehicle_at(0).expect("track starts at 0")));
                let (id, ego) =
                    pick.unwrap_or((u32::MAX, Vehicle::new(0, tx, ty, self.config.ego_speed)));
                self.reset_replay(&ReplayStart {
                    scene: Arc::new(super::store::ReplayScene::whole(&scene)),
                    start_frame: 0,
                    ego,
                    exclude_id: Some(id),
                    horizon: self.config.max_steps,
                    destination_m: None,
                });
                return;
            }
        }
        self.begin(self.config.max_steps, None);
    }

    /// Start an episode that replays `start.scene` from `start.start_frame` with the ego placed as
    /// given and its recorded self left out; it lasts at most `start.horizon` steps.
    pub fn reset_replay(&mut self, start: &ReplayStart) {
        self.rng = SimRng::seed_from_u64(self.config.seed);
        self.world.clear();
        self.world.road = start.scene.road.clone();
        let mut replay =
            ReplayTraffic::new(start.scene.clone(), start.start_frame, start.exclude_id);
        let ego = start.ego;
        let lane = self.world.road.lane_at(ego.y);
        self.world
            .push(ego, Driver::ego(ego.speed.max(self.config.ego_speed), lane));
        self.world.has_ego = true;
        replay.populate(&mut self.world, &mut self.rng);
        self.world.reindex();
        self.traffic = Box::new(replay);
        self.begin(start.horizon, start.destination_m);
    }

    /// Like [`reset_replay`](Self::reset_replay), but the other vehicles start from the scene's
    /// frame and are then driven by reactive IDM + MOBIL traffic (which reacts to the ego) instead
    /// of their recordings. Their desired speed is their recorded speed plus 2 m/s, at least the
    /// configured minimum.
    pub fn reset_reactive(&mut self, start: &ReplayStart) {
        self.reset_replay(start);
        use rand::Rng;
        let period = self.config.mobil.decision_period_s;
        let min_speed = self.config.speed_range[0];
        for i in 1..self.world.vehicles.len() {
            let v = self.world.vehicles[i];
            let d = &mut self.world.drivers[i];
            d.replayed = false;
            d.desired_speed = (v.speed + 2.0).max(min_speed);
            d.target_lane = self.world.road.lane_at(v.y).min(super::road::RAMP_LANE);
            d.next_decision_s = self.rng.random_range(0.0..period);
            d.style = self.config.drivers.sample(&mut self.rng);
        }
        self.traffic = Box::new(ReactiveTraffic::adopting(
            self.config.reactive(),
            &self.world,
            &mut self.rng,
        ));
        self.world.reindex();
    }

    fn begin(&mut self, horizon: u32, destination_m: Option<f64>) {
        self.destination_m = destination_m.unwrap_or(self.world.road.length_m);
        self.recorder = None;
        self.world.time_s = 0.0;
        for d in self.world.drivers.iter_mut().filter(|d| !d.replayed) {
            d.next_decision_s = d
                .next_decision_s
                .rem_euclid(self.config.mobil.decision_period_s);
        }
        self.world.reindex();
        self.start_x = self.world.vehicles[0].x;
        self.steps = 0;
        self.horizon = horizon;
        self.outcome = None;
        self.check_outcome();
    }

    /// Put the ego at its configured start, clearing the space it needs.
    fn insert_ego(&mut self) {
        let road = &self.world.road;
        let y = road.lane_center(self.config.ego_lane);
        let mut ego = Vehicle::new(0, self.config.ego_x, y, self.config.ego_speed);
        let (x, half) = (ego.x, 0.5 * ego.length);
        // Remove cars that would overlap or sit within a short safety gap of the ego.
        let lw = road.lane_width_m;
        self.world.retain(|v, _| {
            !((v.y - y).abs() < lw * 0.9 && (v.x - x).abs() < half + 0.5 * v.length + 12.0)
        });
        self.world.reindex();
        if let Some((j, _)) = self
            .world
            .leader_at(self.config.ego_lane, x, ego.length, usize::MAX)
        {
            ego.speed = ego.speed.min(self.world.vehicles[j].speed + 1.0);
        }
        let d = Driver::ego(self.config.ego_speed, self.config.ego_lane);
        self.world.vehicles.insert(0, ego);
        self.world.drivers.insert(0, d);
        self.world.has_ego = true;
        self.world.reindex();
    }

    /// Advance one step with the ego action `[acceleration, steering]`. After the episode has
    /// ended the state no longer changes and the final info is returned again.
    pub fn step(&mut self, action: [f64; 2]) -> StepInfo {
        if self.outcome.is_none() {
            if let Some(r) = self.recorder.as_mut() {
                r.before(&self.world);
            }
            self.traffic.step(&mut self.world, &mut self.rng);
            self.world.vehicles[0].step(action[0], action[1], DT);
            self.world.time_s += DT;
            self.world.reindex();
            self.steps += 1;
            self.check_outcome();
            if let Some(r) = self.recorder.as_mut() {
                r.after(&self.world);
            }
        }
        self.info()
    }

    /// Record the episode from now on, every vehicle and the ego (a new recording each call).
    pub fn start_recording(&mut self) {
        self.recorder = Some(Default::default());
    }

    /// The recording so far (`None` unless recording), as a scene whose exact actions replay it.
    pub fn recording(&self) -> Option<super::scene::Scene> {
        self.recorder
            .as_ref()
            .map(|r| r.scene("recorded drive", &self.world.road))
    }

    /// Frames recorded so far (0 unless recording).
    pub fn recorded_frames(&self) -> u32 {
        self.recorder.as_ref().map_or(0, |r| r.frames())
    }

    fn check_outcome(&mut self) {
        let ego = &self.world.vehicles[0];
        self.outcome = if self.world.collides(0) {
            Some(Outcome::Collided)
        } else if !self.world.on_road(0) {
            Some(Outcome::OffRoad)
        } else if ego.x + 0.5 * ego.length >= self.destination_m {
            Some(Outcome::ReachedEnd)
        } else if self.steps >= self.horizon {
            Some(Outcome::TimeLimit)
        } else {
            None
        };
    }

    /// The current step report.
    pub fn info(&self) -> StepInfo {
        let o = self.outcome;
        StepInfo {
            done: o.is_some(),
            outcome: o,
            collided: o == Some(Outcome::Collided),
            off_road: o == Some(Outcome::OffRoad),
            success: o.is_some_and(Outcome::success),
            distance_m: self.world.vehicles[0].x - self.start_x,
            steps: self.steps,
        }
    }

    /// The action the built-in IDM + MOBIL driver would take for the ego now.
    pub fn autopilot_action(&mut self) -> [f64; 2] {
        self.driver.act(&mut self.world, 0).0
    }

    /// The action of the intent autopilot: the built-in driver with the intent `direction` (-1
    /// left, 0 keep, +1 right; toward no lane it keeps) given at the commit point of the
    /// configured intent law (`SimConfig::intent`), as the `i80-intent` experts drive. Without an
    /// intent law it is [`Env::autopilot_action`].
    pub fn intent_autopilot_action(&mut self, direction: i8) -> [f64; 2] {
        if let Some(law) = &self.driver.intent {
            self.driver
                .command_intent(law, &mut self.world, 0, direction);
        }
        self.driver.act(&mut self.world, 0).0
    }

    /// [`Env::intent_autopilot_action`] and the lane the autopilot then steers for (its own
    /// lane until it decides a change).
    pub fn intent_autopilot_decision(&mut self, direction: i8) -> ([f64; 2], u8) {
        let a = self.intent_autopilot_action(direction);
        (a, self.world.drivers[0].target_lane)
    }

    /// Make the ego's driver head for `lane` (its lane-change decision, as if it had made it):
    /// for asking the intent autopilot about a trajectory someone else drives, whose changes it
    /// should continue and whose lane it should take as its own. Lane 0 (none) is ignored.
    pub fn set_ego_target_lane(&mut self, lane: u8) {
        if !(1..=super::road::RAMP_LANE).contains(&lane) {
            return;
        }
        self.world.drivers[0].target_lane = lane;
        self.world.index_insert(0, lane);
    }

    /// The ego's intent, once given (by [`Env::intent_autopilot_action`]).
    pub fn ego_intent(&self) -> Option<super::intent::Intent> {
        self.world.drivers[0].intent
    }

    /// The action of a label-blind lane keeper for the ego: IDM car following in its lane and
    /// the lane-centre steering controller, never a lane change (a trivial baseline).
    pub fn lane_keeper_action(&self) -> [f64; 2] {
        let ego = &self.world.vehicles[0];
        let lane = self.world.road.lane_at(ego.y);
        [
            self.driver.accel(&self.world, 0),
            self.driver.steering(&self.world.road, ego, lane),
        ]
    }

    /// The steering angle (rad) of the built-in drivers' lane tracker toward the centre of
    /// `lane` for the ego now: how the experts and the autopilot steer a lane change (the onset
    /// head's lane-change primitive drives with it).
    pub fn tracker_steering(&self, lane: u8) -> f64 {
        self.driver
            .steering(&self.world.road, &self.world.vehicles[0], lane)
    }

    /// Length of the observation vector.
    pub fn observation_size(&self) -> usize {
        self.observer.size()
    }

    /// Write the ego's observation into `out`.
    pub fn observe(&self, out: &mut [f32]) {
        self.observer.build(&self.world, 0, out);
    }

    /// The ego's observation as a new vector.
    pub fn observation(&self) -> Vec<f32> {
        let mut o = vec![0.0; self.observer.size()];
        self.observe(&mut o);
        o
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The ego vehicle.
    pub fn ego(&self) -> &Vehicle {
        &self.world.vehicles[0]
    }

    /// Counters of the traffic model.
    pub fn traffic_stats(&self) -> TrafficStats {
        self.traffic.stats()
    }

    /// Which traffic model runs.
    pub fn mode(&self) -> TrafficMode {
        self.traffic.mode()
    }

    /// Append `[x, y, heading, length, width, flags]` for every vehicle to `out` (ego first).
    pub fn draw_buffer(&self, out: &mut Vec<f32>) {
        draw_buffer(&self.world, out);
    }

    /// The ego's position, speed and lane.
    pub fn ego_view(&self) -> EgoView {
        EgoView::of(&self.world)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    fn trajectory(config: SimConfig, steps: usize) -> Vec<(f64, f64, f64)> {
        let mut env = Env::new(config).unwrap();
        let mut out = Vec::new();
        for _ in 0..steps {
            let a = env.autopilot_action();
            let info = env.step(a);
            let e = env.ego();
            out.push((e.x, e.y, e.speed));
            if info.done {
                break;
            }
        }
        out
    }

    #[test]
    fn same_seed_same_trajectory_different_seed_differs() {
        let c = |seed| SimConfig {
            seed,
            ..Default::default()
        };
        assert_eq!(trajectory(c(5), 80), trajectory(c(5), 80));
        assert_ne!(trajectory(c(5), 80), trajectory(c(6), 80));
    }

    #[test]
    fn autopilot_episode_reaches_the_end() {
        for seed in 0..5 {
            let mut env = Env::new(SimConfig {
                seed,
                ..Default::default()
            })
            .unwrap();
            let mut info = env.info();
            while !info.done {
                let a = env.autopilot_action();
                info = env.step(a);
            }
            assert!(info.success, "seed {seed}: {info:?}");
            assert!(info.distance_m > 200.0);
        }
    }

    #[test]
    fn steering_off_the_road_is_detected() {
        let mut env = Env::new(SimConfig {
            ego_lane: 1,
            density: 1.0,
            ..Default::default()
        })
        .unwrap();
        let mut info = env.info();
        for _ in 0..100 {
            info = env.step([0.0, -0.05]);
            if info.done {
                break;
            }
        }
        assert!(info.off_road && !info.success, "{info:?}");
        // the final state is frozen
        let x = env.ego().x;
        env.step([3.0, 0.0]);
        assert_eq!(env.ego().x, x);
    }

    #[test]
    fn braking_to_a_stop_in_replayed_traffic_collides() {
        // Replayed followers do not react, so stopping dead in dense traffic gets the ego hit.
        let config = SimConfig {
            mode: TrafficMode::Replay,
            density: 60.0,
            ego_x: 150.0,
            max_steps: 300,
            ..Default::default()
        };
        let mut env = Env::new(config).unwrap();
        let mut info = env.info();
        for _ in 0..300 {
            info = env.step([-8.0, 0.0]);
            if info.done {
                break;
            }
        }
        assert!(info.collided, "{info:?}");
    }

    #[test]
    fn replay_mode_replays_a_recorded_scene() {
        let config = SimConfig {
            mode: TrafficMode::Replay,
            seed: 3,
            max_steps: 100,
            ..Default::default()
        };
        let mut env = Env::new(config.clone()).unwrap();
        assert_eq!(env.mode(), TrafficMode::Replay);
        assert!(env.world().vehicles.len() > 10);
        assert!(env.world().drivers[1..].iter().all(|d| d.replayed));
        let mut info = env.info();
        while !info.done {
            let a = env.autopilot_action();
            info = env.step(a);
        }
        assert!(info.done && info.steps <= 100);
    }

    #[test]
    fn invalid_configs_are_refused() {
        for c in [
            SimConfig {
                density: -1.0,
                ..Default::default()
            },
            SimConfig {
                ego_lane: 9,
                ..Default::default()
            },
            SimConfig {
                speed_range: [30.0, 20.0],
                ..Default::default()
            },
            SimConfig {
                max_steps: 0,
                ..Default::default()
            },
        ] {
            assert!(matches!(Env::new(c), Err(Error::Config { .. })));
        }
    }

    #[test]
    fn a_recording_holds_every_vehicle_and_replays_the_egos_drive_exactly() {
        let mut env = Env::new(SimConfig::default()).unwrap();
        assert!(env.recording().is_none());
        env.start_recording();
        let ego = env.ego().id;
        let mut n = 0;
        while !env.step(env.lane_keeper_action()).done && n < 200 {
            n += 1;
        }
        let scene = env.recording().unwrap();
        assert_eq!(env.recorded_frames() as usize, n + 1);
        let t = scene.track(ego).expect("the ego is recorded");
        assert_eq!(t.points.len(), n + 1);
        assert!(scene.tracks.len() > 20, "the traffic too");
        // replaying the recorded actions from the first point reproduces the drive
        let mut v = t.vehicle_at(t.first_frame).unwrap();
        for p in &t.points[..t.points.len() - 1] {
            v.step(p.accel, p.steering, DT);
        }
        let last = t.points.last().unwrap();
        assert!((last.x - t.points[0].x) > 10.0);
        assert!(
            (v.x - last.x).abs() < 1e-9 && (v.y - last.y).abs() < 1e-9,
            "{v:?} vs {last:?}"
        );
        env.reset(None);
        assert!(env.recording().is_none(), "a reset ends the recording");
    }
}

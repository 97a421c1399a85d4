//! Recording reactive traffic into a scene: every vehicle's state and its exact action per frame.

use super::base::{SimRng, DT};
use super::config::SimConfig;
use super::intent::IntentRecord;
use super::scene::{Scene, Track, TrackPoint};
use super::traffic::{ReactiveTraffic, TrafficModel};
use super::world::World;

/// Simulate reactive traffic (no ego) from `config` and record `frames` frames of it. Each point
/// holds the state at its frame and the action applied from that frame to the next, so replaying
/// the actions from any point reproduces the track exactly.
pub fn record_reactive(config: &SimConfig, frames: u32, rng: &mut SimRng) -> Scene {
    record_reactive_intents(config, frames, rng).0
}

/// [`record_reactive`], with every intent drawn during the recording (none without
/// `config.intent`), in the order drawn.
pub fn record_reactive_intents(
    config: &SimConfig,
    frames: u32,
    rng: &mut SimRng,
) -> (Scene, Vec<IntentRecord>) {
    let mut intents: Vec<IntentRecord> = Vec::new();
    let mut open = std::collections::HashMap::<u32, usize>::new();
    let mut world = World::new(config.road.clone(), DT);
    let mut traffic = ReactiveTraffic::new(config.reactive());
    traffic.populate(&mut world, rng);
    world.time_s = 0.0;
    for d in world.drivers.iter_mut() {
        d.next_decision_s = d.next_decision_s.rem_euclid(config.mobil.decision_period_s);
    }
    let mut rec = Recorder::default();
    for frame in 0..frames {
        rec.before(&world);
        traffic.step(&mut world, rng);
        if config.intent.is_some() {
            note_intents(&world, frame, &mut intents, &mut open);
        }
        world.time_s += world.dt;
        world.reindex();
        rec.record(&world, traffic.last_controls().iter().copied());
    }
    // A track's last point has no successor to move to: keep it only as a state.
    let scene = rec.into_scene(
        &format!("reactive traffic, density {}", config.density),
        &config.road,
    );
    (scene, intents)
}

/// Note the intents drawn, and the decisions taken, in the step from `frame`.
fn note_intents(
    world: &World,
    frame: u32,
    intents: &mut Vec<IntentRecord>,
    open: &mut std::collections::HashMap<u32, usize>,
) {
    for (v, d) in world.vehicles.iter().zip(&world.drivers) {
        let Some(it) = d.intent else { continue };
        let k = *open.entry(v.id).or_insert_with(|| {
            intents.push(IntentRecord {
                vehicle: v.id,
                direction: it.direction,
                from_lane: (it.lane as i16 - it.direction as i16) as u8,
                lane: it.lane,
                commit_frame: frame,
                decision_frame: None,
                probabilities: it.probabilities,
            });
            intents.len() - 1
        });
        let r = &mut intents[k];
        if r.direction != 0 && r.decision_frame.is_none() && d.target_lane == r.lane {
            r.decision_frame = Some(frame);
        }
    }
}

/// Records an episode as it runs (`Env::start_recording`): every vehicle's state at each frame
/// and the action it then applied, the ego included, into a scene like `record_reactive`'s.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    open: std::collections::HashMap<u32, Track>,
    done: Vec<Track>,
    before: Vec<(super::vehicle::Vehicle, u8)>,
    frame: u32,
}

impl Recorder {
    /// Note the world before a step.
    pub fn before(&mut self, world: &World) {
        self.before.clear();
        self.before
            .extend(world.vehicles.iter().map(|v| (*v, world.road.lane_at(v.y))));
    }

    /// Record the frame noted by `before`, with the actions the step applied (read from `world`
    /// after it).
    pub fn after(&mut self, world: &World) {
        let applied: Vec<(u32, [f64; 2])> = world
            .vehicles
            .iter()
            .map(|v| (v.id, [v.accel, v.steering]))
            .collect();
        self.record(world, applied);
    }

    /// Record the frame noted by `before` with the actions `applied` by id (vehicles that left the
    /// road during the step included); tracks of vehicles no longer in `world` end.
    fn record(&mut self, world: &World, applied: impl IntoIterator<Item = (u32, [f64; 2])>) {
        let applied: std::collections::HashMap<u32, [f64; 2]> = applied.into_iter().collect();
        for (v, lane) in self.before.drain(..) {
            let [accel, steering] = applied.get(&v.id).copied().unwrap_or([0.0, 0.0]);
            self.open
                .entry(v.id)
                .or_insert_with(|| Track {
                    id: v.id,
                    class: v.class,
                    length: v.length,
                    width: v.width,
                    first_frame: self.frame,
                    points: Vec::new(),
                })
                .points
                .push(TrackPoint {
                    x: v.x,
                    y: v.y,
                    speed: v.speed,
                    accel,
                    heading: v.heading,
                    steering,
                    lane,
                });
        }
        let alive: std::collections::HashSet<u32> = world.vehicles.iter().map(|v| v.id).collect();
        let ended: Vec<u32> = self
            .open
            .keys()
            .copied()
            .filter(|id| !alive.contains(id))
            .collect();
        for id in ended {
            self.done.extend(self.open.remove(&id));
        }
        self.frame += 1;
    }

    /// Frames recorded.
    pub fn frames(&self) -> u32 {
        self.frame
    }

    /// The recording so far as a scene on `road`.
    pub fn scene(&self, name: &str, road: &super::road::Road) -> Scene {
        self.clone().into_scene(name, road)
    }

    /// The recording as a scene on `road`, without copying its tracks.
    pub fn into_scene(mut self, name: &str, road: &super::road::Road) -> Scene {
        self.done.extend(self.open.into_values());
        Scene::new(name, DT, road.clone(), true, self.done)
    }
}

//! Recording reactive traffic into a scene: every vehicle's state and its exact action per frame.

use super::base::{SimRng, DT};
use super::config::SimConfig;
use super::scene::{Scene, Track, TrackPoint};
use super::traffic::{ReactiveTraffic, TrafficModel};
use super::world::World;

/// Simulate reactive traffic (no ego) from `config` and record `frames` frames of it. Each point
/// holds the state at its frame and the action applied from that frame to the next, so replaying
/// the actions from any point reproduces the track exactly.
pub fn record_reactive(config: &SimConfig, frames: u32, rng: &mut SimRng) -> Scene {
    let mut world = World::new(config.road.clone(), DT);
    let mut traffic = ReactiveTraffic::new(config.reactive());
    traffic.populate(&mut world, rng);
    world.time_s = 0.0;
    for d in world.drivers.iter_mut() {
        d.next_decision_s = d.next_decision_s.rem_euclid(config.mobil.decision_period_s);
    }
    let mut open: std::collections::HashMap<u32, Track> = std::collections::HashMap::new();
    let mut done: Vec<Track> = Vec::new();
    for f in 0..frames {
        let before: Vec<_> = world
            .vehicles
            .iter()
            .map(|v| (*v, world.road.lane_at(v.y)))
            .collect();
        traffic.step(&mut world, rng);
        world.time_s += world.dt;
        world.reindex();
        let applied: std::collections::HashMap<u32, [f64; 2]> =
            traffic.last_controls().iter().copied().collect();
        for (v, lane) in before {
            let [accel, steering] = applied.get(&v.id).copied().unwrap_or([0.0, 0.0]);
            let p = TrackPoint {
                x: v.x,
                y: v.y,
                speed: v.speed,
                accel,
                heading: v.heading,
                steering,
                lane,
            };
            open.entry(v.id)
                .or_insert_with(|| Track {
                    id: v.id,
                    class: v.class,
                    length: v.length,
                    width: v.width,
                    first_frame: f,
                    points: Vec::new(),
                })
                .points
                .push(p);
        }
        let alive: std::collections::HashSet<u32> = world.vehicles.iter().map(|v| v.id).collect();
        let ended: Vec<u32> = open
            .keys()
            .copied()
            .filter(|id| !alive.contains(id))
            .collect();
        for id in ended {
            done.extend(open.remove(&id));
        }
    }
    done.extend(open.into_values());
    // A track's last point has no successor to move to: keep it only as a state.
    Scene::new(
        format!("reactive traffic, density {}", config.density),
        world.dt,
        config.road.clone(),
        true,
        done,
    )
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
        let applied: std::collections::HashMap<u32, [f64; 2]> = world
            .vehicles
            .iter()
            .map(|v| (v.id, [v.accel, v.steering]))
            .collect();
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
        let ended: Vec<u32> = self
            .open
            .keys()
            .copied()
            .filter(|id| !applied.contains_key(id))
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
        let tracks = self
            .done
            .iter()
            .chain(self.open.values())
            .cloned()
            .collect();
        Scene::new(name, DT, road.clone(), true, tracks)
    }
}

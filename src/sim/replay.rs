//! Replay traffic: every non-ego vehicle follows its recorded track in a scene, frame by frame,
//! as in the I-80 replay simulator. Replayed cars do not react to the ego.

use std::sync::Arc;

use super::base::SimRng;
use super::store::ReplayScene;
use super::traffic::{TrafficMode, TrafficModel, TrafficStats};
use super::vehicle::Vehicle;
use super::world::{Driver, Style, World};

/// Where a replayed episode starts (a demonstration's start, or a recorded car's): the scene, its
/// first frame, the ego's state there, the recorded vehicle the ego replaces (left out of the
/// replay) and the episode's horizon in steps.
#[derive(Clone, Debug)]
pub struct ReplayStart {
    /// The recorded traffic, as replay keeps it.
    pub scene: Arc<ReplayScene>,
    /// The frame the episode starts at.
    pub start_frame: u32,
    /// The ego's state at that frame.
    pub ego: Vehicle,
    /// The recorded vehicle the ego takes the place of.
    pub exclude_id: Option<u32>,
    /// Steps until the episode ends by time limit.
    pub horizon: u32,
    /// Where the episode succeeds: the ego's front reaching this position along the road (m);
    /// `None` is the end of the road.
    pub destination_m: Option<f64>,
}

/// Plays a scene back from a start frame, leaving one vehicle (the ego's) out.
#[derive(Clone, Debug)]
pub struct ReplayTraffic {
    scene: Arc<ReplayScene>,
    start_frame: u32,
    frame: u32,
    exclude_id: Option<u32>,
}

impl ReplayTraffic {
    /// Replay `scene` from `start_frame`, without vehicle `exclude_id` (the ego's recorded self).
    pub fn new(scene: Arc<ReplayScene>, start_frame: u32, exclude_id: Option<u32>) -> Self {
        ReplayTraffic {
            scene,
            start_frame,
            frame: start_frame,
            exclude_id,
        }
    }

    /// The scene being replayed.
    pub fn scene(&self) -> &Arc<ReplayScene> {
        &self.scene
    }

    /// Current scene frame.
    pub fn frame(&self) -> u32 {
        self.frame
    }

    fn load_frame(&self, w: &mut World) {
        let keep = usize::from(w.has_ego);
        w.vehicles.truncate(keep);
        w.drivers.truncate(keep);
        let len = w.road.length_m;
        for v in self.scene.vehicles_at(self.frame) {
            if Some(v.id) == self.exclude_id {
                continue;
            }
            if v.x + 0.5 * v.length < 0.0 || v.x - 0.5 * v.length > len {
                continue;
            }
            let lane = w.road.lane_at(v.y);
            w.push(
                v,
                Driver {
                    desired_speed: v.speed,
                    target_lane: lane,
                    next_decision_s: f64::INFINITY,
                    replayed: true,
                    style: Style::NEUTRAL,
                    intent: None,
                },
            );
        }
    }
}

impl TrafficModel for ReplayTraffic {
    fn populate(&mut self, w: &mut World, _rng: &mut SimRng) {
        self.frame = self.start_frame;
        self.load_frame(w);
    }

    fn step(&mut self, w: &mut World, _rng: &mut SimRng) {
        self.frame += 1;
        self.load_frame(w);
    }

    fn mode(&self) -> TrafficMode {
        TrafficMode::Replay
    }

    fn stats(&self) -> TrafficStats {
        TrafficStats::default()
    }
}

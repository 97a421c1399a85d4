//! The environment of a [`HighwayTask`](super::HighwayTask): the simulator with the ego's
//! history, the manoeuvre of the onset head and the law's parts, and the realised-label rule.

use std::sync::Arc;

use super::super::highway_state::{LateralHistory, Manoeuvre, StateLayout};
use super::{EvalTraffic, LawPart};
use crate::data::DemoSet;
use crate::error::Result;
use crate::sim::{Env, Outcome};
use crate::task::{EnvStep, EpisodeEnd, Horizon, TaskEnv};

/// An environment of [`HighwayTask`](super::HighwayTask).
pub struct HighwayEnv {
    pub(super) set: Arc<DemoSet>,
    pub(super) traffic: EvalTraffic,
    pub(super) env: Env,
    pub(super) history: LateralHistory,
    pub(super) layout: StateLayout,
    pub(super) manoeuvre: Manoeuvre,
    pub(super) primitive: bool,
    pub(super) start_lane: i32,
    pub(super) law: Option<LawPart>,
    pub(super) direction: i8,
}

impl TaskEnv for HighwayEnv {
    fn reset(&mut self, episode: usize, horizon: Horizon) -> Result<()> {
        match horizon {
            Horizon::Demo => self.set.reset_env(&mut self.env, episode)?,
            Horizon::Evaluation => {
                let start = self.set.eval_start(episode)?;
                match self.traffic {
                    EvalTraffic::Replay => self.env.reset_replay(&start),
                    EvalTraffic::Reactive => self.env.reset_reactive(&start),
                }
            }
        }
        self.history.reset(&self.env);
        self.manoeuvre = Manoeuvre::default();
        self.start_lane = self.lane();
        self.direction = self.set.demos[episode].skill.index() as i8 - 1;
        Ok(())
    }

    fn state(&self, out: &mut [f32]) {
        self.history
            .state(&self.env, self.layout, self.manoeuvre.phase(), out);
    }

    /// With the onset head an event (`action[2]` begin left, `action[3]` begin right, above
    /// 0.5) begins a lane change, unless one is under way or the lane does not exist; with the
    /// primitive, a change under way is steered by the lane tracker (`action[1]` ignored).
    fn step(&mut self, action: &[f32]) -> EnvStep {
        let mut law = [0f32; 4];
        let action = match self.law {
            Some(part) => {
                let own = &mut law[..action.len()];
                own.copy_from_slice(action);
                part.apply(&mut self.env, self.direction, self.manoeuvre.active(), own);
                &law[..action.len()]
            }
            None => action,
        };
        let steer = if self.layout.phase {
            self.manoeuvre
                .before_step(&self.env, action, self.primitive)
        } else {
            f64::from(action[1])
        };
        let info = self.env.step([f64::from(action[0]), steer]);
        self.history.record(&self.env);
        let road = &self.env.config().road;
        self.manoeuvre.after_step(self.env.ego().y, road);
        let end = info.outcome.map(|o| match o {
            Outcome::TimeLimit => EpisodeEnd::Truncated,
            Outcome::Collided | Outcome::OffRoad | Outcome::ReachedEnd => EpisodeEnd::Terminated,
        });
        EnvStep {
            end,
            failed: info.collided || info.off_road,
            collided: info.collided,
            success: info.success,
            distance: info.distance_m,
        }
    }

    fn position(&self) -> (f64, f64) {
        let e = self.env.ego();
        (e.x, e.y)
    }

    fn realised_label(&self) -> Option<usize> {
        realised_label(self.start_lane, self.lane())
    }
}

/// The skill an episode did from lane `start` to lane `end` (lanes numbered from the left): 0
/// left, 1 keep, 2 right, `None` for more than one lane change. Every scorer uses this rule, and
/// the page reads it through `Simulator.realisedLabel`.
pub fn realised_label(start: i32, end: i32) -> Option<usize> {
    match end - start {
        -1 => Some(0),
        0 => Some(1),
        1 => Some(2),
        _ => None,
    }
}

impl HighwayEnv {
    fn lane(&self) -> i32 {
        self.env.ego_view().lane as i32
    }
    /// The simulator.
    pub fn env(&self) -> &Env {
        &self.env
    }
    /// The simulator, to ask its built-in drivers for an action.
    pub fn env_mut(&mut self) -> &mut Env {
        &mut self.env
    }
}

//! The interface the trainer runs against, and the highway task that implements it.
//!
//! A [`Task`] owns labelled expert episodes and makes environments that can be reset from any of
//! them; the trainer sees only flat `f32` states and actions, so a second task (the miniature RTS
//! game) plugs in beside [`HighwayTask`] without touching the algorithms.

use std::sync::Arc;

use crate::data::{DemoSet, Split};
use crate::error::{Error, Result};
use crate::sim::observe::OBS_SIZE;
use crate::sim::vehicle::{ACCEL_RANGE, STEER_RANGE};
use crate::sim::{Env, SimConfig};

/// Sizes and scales of a task.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TaskSpec {
    /// Task name, saved with models.
    pub name: String,
    /// Length of a state vector.
    pub state_size: usize,
    /// Length of an action vector.
    pub action_size: usize,
    /// Number of skill labels K.
    pub labels: usize,
    /// Networks see `action * action_scale` (so that actions are of order one) and the policy
    /// acts in those units.
    pub action_scale: Vec<f32>,
    /// Per dimension `[min, max]` of a raw action.
    pub action_range: Vec<[f32; 2]>,
}

impl TaskSpec {
    /// Raw actions (`n x action_size`, row-major) in the networks' scaled units.
    pub fn scale_actions(&self, raw: &[f32]) -> Vec<f32> {
        raw.iter()
            .enumerate()
            .map(|(i, x)| x * self.action_scale[i % self.action_size])
            .collect()
    }

    /// Dimension `d` of a scaled action as a raw action, clipped to the action range.
    pub fn raw_action(&self, d: usize, scaled: f32) -> f32 {
        (scaled / self.action_scale[d]).clamp(self.action_range[d][0], self.action_range[d][1])
    }
}

/// What one environment step reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvStep {
    /// The episode has ended.
    pub done: bool,
    /// It ended in failure (collision, off the road): no bootstrap from the last state.
    pub failed: bool,
    /// It ended by a collision.
    pub collided: bool,
    /// Progress measure since reset (for driving, metres along the road).
    pub distance: f64,
}

/// Per-step expert data of one split, flattened row-major.
#[derive(Clone, Debug, Default)]
pub struct ExpertData {
    /// `n x state_size` states (raw, not normalised).
    pub states: Vec<f32>,
    /// `n x action_size` actions (raw).
    pub actions: Vec<f32>,
    /// `n x action_size` previous actions (raw; zero at an episode's first step).
    pub prev_actions: Vec<f32>,
    /// Label of each step (the episode's label).
    pub labels: Vec<usize>,
    /// The episode (as `Task::episodes` lists it) each step belongs to.
    pub episode: Vec<usize>,
}

impl ExpertData {
    /// Number of steps.
    pub fn len(&self) -> usize {
        self.labels.len()
    }
    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }
}

/// One environment instance of a task.
pub trait TaskEnv {
    /// Start from expert episode `episode` (one of `Task::episodes`).
    fn reset(&mut self, episode: usize) -> Result<()>;
    /// Write the current state (length `state_size`).
    fn state(&self, out: &mut [f32]);
    /// Apply a raw action.
    fn step(&mut self, action: &[f32]) -> EnvStep;
    /// Position of the agent, for the position-distribution metric.
    fn position(&self) -> (f64, f64);
    /// The label the episode has realised so far, if the task can tell (for driving: the ego's
    /// lane relative to its start lane, -1 = left, 0 = keep, +1 = right).
    fn realised_label(&self) -> Option<usize>;
}

/// A labelled imitation task.
pub trait Task {
    /// Its environment type.
    type Env: TaskEnv;
    /// Sizes and scales.
    fn spec(&self) -> TaskSpec;
    /// Identity of the expert data (for driving, the demo set's checksum), saved with a model.
    fn fingerprint(&self) -> String;
    /// Episode indices of `split`.
    fn episodes(&self, split: Split) -> Vec<usize>;
    /// Label of episode `ep`.
    fn label(&self, ep: usize) -> usize;
    /// Steps of episode `ep`.
    fn horizon(&self, ep: usize) -> usize;
    /// Per-step expert data of `split`.
    fn expert(&self, split: Split) -> ExpertData;
    /// The expert's positions over episode `ep` (one per state).
    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)>;
    /// The expert's recorded action at step `t` of episode `ep`.
    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]);
    /// A new environment.
    fn make_env(&self) -> Result<Self::Env>;
}

/// Lags (steps) of the history features appended to the highway observation.
pub const HISTORY_LAGS: [usize; 6] = [5, 10, 20, 40, 80, 130];
/// Length of a highway state: the kinematic observation plus the history features.
pub const HIGHWAY_STATE_SIZE: usize = OBS_SIZE + HISTORY_LAGS.len();
/// Lane width used to scale the history features (m).
const HISTORY_SCALE_M: f32 = 3.7;

/// The history features of step `t` given the ego's lateral positions `ys[0..=t]` since the
/// episode start: `(y_t - y_{max(t - k, 0)}) / 3.7 m` for each lag k of [`HISTORY_LAGS`]. They
/// carry the recent lateral motion (the paper feeds its networks state sequences t-k..t), without
/// which the label of a step after a completed lane change cannot be told from the state.
pub fn history_features(ys: &[f32], t: usize, out: &mut [f32]) {
    for (o, &k) in out.iter_mut().zip(&HISTORY_LAGS) {
        *o = (ys[t] - ys[t.saturating_sub(k)]) / HISTORY_SCALE_M;
    }
}

/// The driving task: demonstrations of a [`DemoSet`] replayed in the highway simulator, states of
/// [`HIGHWAY_STATE_SIZE`] features, actions `[acceleration m/s^2, steering rad]`, three labels.
#[derive(Clone)]
pub struct HighwayTask {
    set: Arc<DemoSet>,
    sim: SimConfig,
}

impl HighwayTask {
    /// A task over `set`; the simulator uses its default configuration (replayed traffic).
    pub fn new(set: Arc<DemoSet>) -> Result<Self> {
        if set.demos.is_empty() {
            return Err(Error::Data("the demo set is empty".into()));
        }
        if set.obs_size() != OBS_SIZE {
            return Err(Error::Data(format!(
                "demonstrations have {} features per observation, the simulator {OBS_SIZE}",
                set.obs_size()
            )));
        }
        Ok(HighwayTask {
            set,
            sim: SimConfig::default(),
        })
    }

    /// The demonstrations.
    pub fn demos(&self) -> &Arc<DemoSet> {
        &self.set
    }
}

/// An environment of [`HighwayTask`].
pub struct HighwayEnv {
    set: Arc<DemoSet>,
    env: Env,
    ys: Vec<f32>,
    start_lane: i32,
}

impl TaskEnv for HighwayEnv {
    fn reset(&mut self, episode: usize) -> Result<()> {
        self.set.reset_env(&mut self.env, episode)?;
        self.ys.clear();
        self.ys.push(self.env.ego().y as f32);
        self.start_lane = self.lane();
        Ok(())
    }

    fn state(&self, out: &mut [f32]) {
        self.env.observe(&mut out[..OBS_SIZE]);
        history_features(&self.ys, self.ys.len() - 1, &mut out[OBS_SIZE..]);
    }

    fn step(&mut self, action: &[f32]) -> EnvStep {
        let info = self.env.step([action[0] as f64, action[1] as f64]);
        self.ys.push(self.env.ego().y as f32);
        EnvStep {
            done: info.done,
            failed: info.collided || info.off_road,
            collided: info.collided,
            distance: info.distance_m,
        }
    }

    fn position(&self) -> (f64, f64) {
        let e = self.env.ego();
        (e.x, e.y)
    }

    fn realised_label(&self) -> Option<usize> {
        match self.lane() - self.start_lane {
            -1 => Some(0),
            0 => Some(1),
            1 => Some(2),
            _ => None,
        }
    }
}

impl HighwayEnv {
    fn lane(&self) -> i32 {
        let w = self.env.world();
        w.road.lane_at(self.env.ego().y) as i32
    }
    /// The simulator.
    pub fn env(&self) -> &Env {
        &self.env
    }
}

impl Task for HighwayTask {
    type Env = HighwayEnv;

    fn spec(&self) -> TaskSpec {
        TaskSpec {
            name: "highway".into(),
            state_size: HIGHWAY_STATE_SIZE,
            action_size: 2,
            labels: 3,
            action_scale: crate::algo::supervised::ACTION_SCALE.to_vec(),
            action_range: vec![
                [ACCEL_RANGE.0 as f32, ACCEL_RANGE.1 as f32],
                [STEER_RANGE.0 as f32, STEER_RANGE.1 as f32],
            ],
        }
    }

    fn fingerprint(&self) -> String {
        self.set.checksum()
    }

    fn episodes(&self, split: Split) -> Vec<usize> {
        self.set.indices(split)
    }

    fn label(&self, ep: usize) -> usize {
        self.set.demos[ep].skill.index()
    }

    fn horizon(&self, ep: usize) -> usize {
        self.set.demos[ep].horizon() as usize
    }

    fn expert(&self, split: Split) -> ExpertData {
        let mut out = ExpertData::default();
        let mut h = [0f32; HISTORY_LAGS.len()];
        for i in self.set.indices(split) {
            let d = &self.set.demos[i];
            let ys: Vec<f32> = d.positions.chunks(2).map(|p| p[1]).collect();
            for t in 0..d.horizon() as usize {
                out.states
                    .extend_from_slice(&d.obs[t * OBS_SIZE..(t + 1) * OBS_SIZE]);
                history_features(&ys, t, &mut h);
                out.states.extend_from_slice(&h);
                out.actions.extend_from_slice(&d.actions[2 * t..2 * t + 2]);
                if t == 0 {
                    out.prev_actions.extend_from_slice(&[0.0, 0.0]);
                } else {
                    out.prev_actions
                        .extend_from_slice(&d.actions[2 * (t - 1)..2 * t]);
                }
                out.labels.push(d.skill.index());
                out.episode.push(i);
            }
        }
        out
    }

    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)> {
        let d = &self.set.demos[ep];
        d.positions
            .chunks(2)
            .map(|p| (p[0] as f64, p[1] as f64))
            .collect()
    }

    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]) {
        out.copy_from_slice(&self.set.demos[ep].actions[2 * t..2 * t + 2]);
    }

    fn make_env(&self) -> Result<HighwayEnv> {
        Ok(HighwayEnv {
            set: self.set.clone(),
            env: Env::new(self.sim.clone())?,
            ys: Vec::with_capacity(256),
            start_lane: 0,
        })
    }
}

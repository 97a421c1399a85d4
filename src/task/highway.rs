//! The driving task: demonstrations of a [`DemoSet`] replayed in the highway simulator.
//!
//! States are the simulator's 37 observation features followed by [`HISTORY_LAGS`]`.len()` history
//! features (the ego's lateral displacement over the last 5..130 steps, / 3.7 m); actions are
//! `[acceleration m/s^2, steering rad]`; labels are 0 left, 1 keep, 2 right.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{EnvStep, EpisodeEnd, ExpertData, Horizon, Task, TaskEnv, TaskSpec};
use crate::data::{DemoSet, Split};
use crate::error::{Error, Result};
use crate::sim::observe::OBS_SIZE;
use crate::sim::vehicle::{ACCEL_RANGE, STEER_RANGE};
use crate::sim::{Env, Outcome, SimConfig};

/// Scale of actions in the networks' units: acceleration / 3 m/s^2, steering / 0.02 rad.
pub const ACTION_SCALE: [f32; 2] = [1.0 / 3.0, 1.0 / 0.02];

/// Lags (steps) of the history features appended to the highway observation.
pub const HISTORY_LAGS: [usize; 6] = [5, 10, 20, 40, 80, 130];
/// Length of a highway state: the kinematic observation plus the history features.
pub const HIGHWAY_STATE_SIZE: usize = OBS_SIZE + HISTORY_LAGS.len();
/// History features on a benchmark of latent intents (`i80-intent`): the lags up to 40 steps
/// only. On 129-step windows the lags of 80 and 130 are the displacement since the start, a
/// copy in hindsight of the label, where the label is an intent rather than what was done.
pub const INTENT_HISTORY: usize = 4;

/// The number of history features of states on `set`: [`INTENT_HISTORY`] on a set of latent
/// intents, all of [`HISTORY_LAGS`] otherwise.
pub fn history_size(set: &DemoSet) -> usize {
    if set.demos.iter().any(|d| d.intent.is_some()) {
        INTENT_HISTORY
    } else {
        HISTORY_LAGS.len()
    }
}
/// Lane width used to scale the history features (m).
const HISTORY_SCALE_M: f32 = 3.7;

/// The history features of step `t` given the ego's lateral positions `ys[0..=t]` since the
/// episode start: `(y_t - y_{max(t - k, 0)}) / 3.7 m` for the first `out.len()` lags k of
/// [`HISTORY_LAGS`]. They
/// carry the recent lateral motion (the paper feeds its networks state sequences t-k..t), without
/// which the label of a step after a completed lane change cannot be told from the state.
pub fn history_features(ys: &[f32], t: usize, out: &mut [f32]) {
    for (o, &k) in out.iter_mut().zip(&HISTORY_LAGS) {
        *o = (ys[t] - ys[t.saturating_sub(k)]) / HISTORY_SCALE_M;
    }
}

/// The driving task: demonstrations of a [`DemoSet`] replayed in the highway simulator, states of
/// `37 + history` features (the history: all six lags, or four on `i80-intent`), actions `[acceleration m/s^2, steering rad]`, three labels.
#[derive(Clone)]
pub struct HighwayTask {
    set: Arc<DemoSet>,
    sim: SimConfig,
    history: usize,
    traffic: EvalTraffic,
}

/// The other cars of an evaluation episode (training always replays the demonstration's scene).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum EvalTraffic {
    /// They follow their recorded tracks (the paper's replay simulator); the recorded follower
    /// in the expert's target lane reacts from the expert's decision, which a policy can read.
    #[default]
    Replay,
    /// They start from the scene and then drive by the benchmark's own law (IDM + MOBIL, and on
    /// `i80-intent` intents of their own): nothing in them tells what the expert did.
    Reactive,
}

crate::choice::choice!(EvalTraffic { Replay => "replay", Reactive => "reactive" });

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
        // on a benchmark of intents, the other cars of reactive traffic and the intent autopilot
        // follow its law
        let sim = SimConfig {
            intent: set.intent_law.clone(),
            ..Default::default()
        };
        Ok(HighwayTask {
            history: history_size(&set),
            set,
            sim,
            traffic: EvalTraffic::Replay,
        })
    }

    /// The same task with evaluation episodes in `traffic`.
    pub fn with_traffic(mut self, traffic: EvalTraffic) -> Self {
        self.traffic = traffic;
        self
    }

    /// The same task with only the first `lags` history features of [`HISTORY_LAGS`] (an
    /// ablation: without the 80- and 130-step lags, on 129-step windows the displacement since
    /// the start); [`Error::Config`] if `lags` is more than the task has.
    pub fn with_history(mut self, lags: usize) -> Result<Self> {
        let have = self.history;
        if lags > have {
            let why = format!("{lags} lags asked; this benchmark's states have {have}");
            return Err(Error::config("history", why));
        }
        self.history = lags;
        Ok(self)
    }

    /// The number of history features of its states.
    pub fn history(&self) -> usize {
        self.history
    }

    /// The traffic of evaluation episodes.
    pub fn traffic(&self) -> EvalTraffic {
        self.traffic
    }

    /// The demonstrations.
    pub fn demos(&self) -> &Arc<DemoSet> {
        &self.set
    }
}

/// The ego's lateral positions since the episode's start, from which a state's history
/// features are built; one entry per state.
#[derive(Clone, Debug, Default)]
pub struct LateralHistory {
    ys: Vec<f32>,
}

impl LateralHistory {
    /// Start over at `env`'s current state (right after a reset).
    pub fn reset(&mut self, env: &Env) {
        self.ys.clear();
        self.ys.push(env.ego().y as f32);
    }

    /// Add `env`'s current state (after a step).
    pub fn record(&mut self, env: &Env) {
        self.ys.push(env.ego().y as f32);
    }

    /// States recorded since the reset.
    pub fn len(&self) -> usize {
        self.ys.len()
    }

    /// Whether nothing has been recorded.
    pub fn is_empty(&self) -> bool {
        self.ys.is_empty()
    }

    /// Write the state of `env` now (observation, then history features) into `out`: the
    /// observation and as many history features as `out` has room for.
    pub fn state(&self, env: &Env, out: &mut [f32]) {
        env.observe(&mut out[..OBS_SIZE]);
        history_features(&self.ys, self.ys.len() - 1, &mut out[OBS_SIZE..]);
    }
}

/// A state of `state_size` values from an observation and the ego's lateral positions y (m)
/// since the episode's start (the last one current), for clients that keep the history themselves.
pub fn state_from(
    observation: &[f32],
    lateral_positions: &[f32],
    state_size: usize,
) -> Result<Vec<f32>> {
    if !(OBS_SIZE..=HIGHWAY_STATE_SIZE).contains(&state_size) {
        return Err(Error::Data(format!(
            "a driving state has {OBS_SIZE} to {HIGHWAY_STATE_SIZE} values, not {state_size}"
        )));
    }
    if observation.len() != OBS_SIZE {
        return Err(Error::Data(format!(
            "observation must have {OBS_SIZE} values, got {}",
            observation.len()
        )));
    }
    if lateral_positions.is_empty() {
        return Err(Error::Data(
            "lateralPositions must hold at least the current y".into(),
        ));
    }
    let mut s = observation.to_vec();
    s.resize(state_size, 0.0);
    history_features(
        lateral_positions,
        lateral_positions.len() - 1,
        &mut s[OBS_SIZE..],
    );
    Ok(s)
}

/// Follows an episode of an [`Env`] that a client steps (a page, a keyboard driver), so that a
/// policy of this task can be asked for an action at every step: it keeps the lateral history and
/// reads the previous action from the ego.
#[derive(Clone, Debug)]
pub struct EpisodeTracker {
    history: LateralHistory,
    state_size: usize,
}

impl Default for EpisodeTracker {
    fn default() -> Self {
        EpisodeTracker::new(HIGHWAY_STATE_SIZE)
    }
}

/// What [`EpisodeTracker::observe`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Observed {
    /// The state (the tracker's state size).
    pub state: Vec<f32>,
    /// The action applied at the previous step (zero at an episode's first step).
    pub prev_action: [f32; 2],
    /// Whether this is the first step of a new episode.
    pub new_episode: bool,
}

impl EpisodeTracker {
    /// A tracker of states of `state_size` values (a model's, which its benchmark set).
    pub fn new(state_size: usize) -> Self {
        EpisodeTracker {
            history: LateralHistory::default(),
            state_size: state_size.clamp(OBS_SIZE, HIGHWAY_STATE_SIZE),
        }
    }

    /// The state of `env` now. Call it once per step (more calls without a step in between are
    /// harmless); an episode is new whenever `env` is at its step 0. An env stepped several times
    /// since the last call is an error, as its history is lost.
    pub fn observe(&mut self, env: &Env) -> Result<Observed> {
        let steps = env.info().steps as usize;
        let new_episode = steps == 0;
        if new_episode {
            self.history.reset(env);
        } else if steps == self.history.len() {
            self.history.record(env);
        } else if steps + 1 != self.history.len() {
            return Err(Error::Data(format!(
                "the simulator is at step {steps} but this episode was followed for {} steps: \
                 ask for an action at every step (or start a new episode)",
                self.history.len().saturating_sub(1)
            )));
        }
        let mut state = vec![0f32; self.state_size];
        self.history.state(env, &mut state);
        let e = env.ego();
        let prev_action = if new_episode {
            [0.0, 0.0]
        } else {
            [e.accel as f32, e.steering as f32]
        };
        Ok(Observed {
            state,
            prev_action,
            new_episode,
        })
    }
}

/// An environment of [`HighwayTask`].
pub struct HighwayEnv {
    set: Arc<DemoSet>,
    traffic: EvalTraffic,
    env: Env,
    history: LateralHistory,
    start_lane: i32,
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
        self.start_lane = self.lane();
        Ok(())
    }

    fn state(&self, out: &mut [f32]) {
        self.history.state(&self.env, out);
    }

    fn step(&mut self, action: &[f32]) -> EnvStep {
        let info = self.env.step([action[0] as f64, action[1] as f64]);
        self.history.record(&self.env);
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

impl Task for HighwayTask {
    type Env = HighwayEnv;

    fn spec(&self) -> TaskSpec {
        TaskSpec {
            name: "highway".into(),
            state_size: OBS_SIZE + self.history,
            action_size: 2,
            labels: 3,
            action_scale: ACTION_SCALE.to_vec(),
            action_range: vec![
                [ACCEL_RANGE.0 as f32, ACCEL_RANGE.1 as f32],
                [STEER_RANGE.0 as f32, STEER_RANGE.1 as f32],
            ],
            head: crate::task::Head::Gaussian,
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
        let mut h = vec![0f32; self.history];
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

    fn scene(&self, ep: usize) -> usize {
        self.set.demos[ep].scene
    }

    fn label_prior(&self, ep: usize) -> Option<Vec<f64>> {
        self.set.demos[ep]
            .intent
            .map(|it| it.probabilities.iter().map(|&p| f64::from(p)).collect())
    }

    fn crossing(&self, ep: usize) -> Option<usize> {
        let d = &self.set.demos[ep];
        d.event_frame
            .map(|f| f.saturating_sub(d.start_frame) as usize)
    }

    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]) {
        out.copy_from_slice(&self.set.demos[ep].actions[2 * t..2 * t + 2]);
    }

    fn make_env(&self) -> Result<HighwayEnv> {
        Ok(HighwayEnv {
            set: self.set.clone(),
            traffic: self.traffic,
            env: Env::new(self.sim.clone())?,
            history: LateralHistory::default(),
            start_lane: 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::{generate, Benchmark};

    #[test]
    fn states_on_i80_intent_stop_at_the_40_step_lag() {
        let mut config = Benchmark::I80Intent.config(1, None, None).unwrap();
        (
            config.per_skill,
            config.validation_per_skill,
            config.test_per_skill,
        ) = (3, 1, 1);
        let set = Arc::new(generate(&config, &mut |_, _| {}).unwrap());
        let task = HighwayTask::new(set.clone()).unwrap();
        assert_eq!(task.spec().state_size, OBS_SIZE + INTENT_HISTORY);
        let e = task.expert(Split::Train);
        assert_eq!(e.states.len(), e.labels.len() * (OBS_SIZE + INTENT_HISTORY));
        // the same features as the full history's first four
        let d = &set.demos[e.episode[0]];
        let ys: Vec<f32> = d.positions.chunks(2).map(|p| p[1]).collect();
        let mut full = [0f32; HISTORY_LAGS.len()];
        history_features(&ys, 0, &mut full);
        assert_eq!(
            &e.states[OBS_SIZE..OBS_SIZE + INTENT_HISTORY],
            &full[..INTENT_HISTORY]
        );
        let s = state_from(&d.obs[..OBS_SIZE], &ys[..60], OBS_SIZE + INTENT_HISTORY).unwrap();
        history_features(&ys, 59, &mut full);
        assert_eq!(&s[OBS_SIZE..], &full[..INTENT_HISTORY]);
        assert!(state_from(&d.obs[..OBS_SIZE], &ys, 50).is_err());
    }

    /// A reached destination, a collision and leaving the road end the episode in a terminal
    /// state; the demonstration's horizon and the evaluation's time limit only cut it.
    #[test]
    fn a_reached_destination_terminates_and_the_horizon_truncates() {
        let task = HighwayTask::new(crate::algo::tests::benchmark()).unwrap();
        let mut env = task.make_env().unwrap();
        let mut seen = Vec::new();
        for ep in task.episodes(Split::Test).into_iter().take(6) {
            for horizon in [Horizon::Evaluation, Horizon::Demo] {
                env.reset(ep, horizon).unwrap();
                let step = loop {
                    let a = env.env_mut().autopilot_action();
                    let step = env.step(&[a[0] as f32, a[1] as f32]);
                    if step.done() {
                        break step;
                    }
                };
                let outcome = env.env().info().outcome.unwrap();
                let want = if outcome == Outcome::TimeLimit {
                    EpisodeEnd::Truncated
                } else {
                    EpisodeEnd::Terminated
                };
                assert_eq!(
                    step.end,
                    Some(want),
                    "episode {ep} {horizon:?}: {outcome:?}"
                );
                seen.push(outcome);
            }
        }
        // the autopilot arrives within most demonstrations' horizons and is cut in the others
        for o in [Outcome::ReachedEnd, Outcome::TimeLimit] {
            assert!(seen.contains(&o), "no {o:?} among {seen:?}");
        }
    }
}

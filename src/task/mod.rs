//! Tasks: the interface the algorithms run against, and its implementations.
//!
//! A [`Task`] owns labelled expert episodes and makes environments that can be reset from any of
//! them; the algorithms see only flat `f32` states and actions, so the second task, Mini-RTS
//! ([`rts::RtsTask`], discrete actions), plugs in beside [`highway::HighwayTask`]. [`line::LineTask`] is
//! a tiny task for tests and for reading how a task is built.

pub mod highway;
pub mod highway_eval;
pub mod highway_state;
pub mod line;
pub mod rts;
pub mod tracker;

pub use highway::{EvalTraffic, HighwayTask, LawPart};
pub use highway_state::history_size;
pub use rts::RtsTask;

use crate::data::Split;
use crate::error::{DataFault, Result};

/// Which task a command or a trainer runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum TaskKind {
    /// The I-80 driving benchmark ([`HighwayTask`]).
    Driving,
    /// Mini-RTS ([`RtsTask`]).
    Rts,
}

crate::choice::choice!(TaskKind { Driving => "driving", Rts => "rts" });

/// The policy's distribution over a task's actions.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum Head {
    /// A diagonal Gaussian over the scaled action; the network outputs its mean (driving).
    #[default]
    Gaussian,
    /// One of `action_size` choices: an action is a one-hot vector, the network outputs the
    /// logits of a softmax over them.
    Categorical,
    /// `action_size` independent on/off flags: an action is a 0/1 vector, the network outputs
    /// one Bernoulli logit per flag (Mini-RTS's flag sets).
    Flags,
    /// A diagonal Gaussian over the first `action_size - 2` dimensions (driving: acceleration
    /// and steering) and an onset event, a choice of none, begin a lane change left or begin one
    /// right, one-hot in the last two dimensions (none is both 0). The network outputs the
    /// means, then the logits of left and right against none's 0; the event is masked to what
    /// the state and the label allow ([`TaskSpec::onset_mask`]; `HighwayTask::with_onset`).
    GaussianOnset,
}
crate::choice::choice!(Head {
    Gaussian => "gaussian",
    Categorical => "categorical",
    Flags => "flags",
    GaussianOnset => "gaussian-onset",
});

/// The action dimension the lane-change primitive steers ([`TaskSpec::primitive`]): the
/// driving task's steering.
pub const PRIMITIVE_DIM: usize = 1;

/// The event dimensions at the end of a [`Head::GaussianOnset`] action: begin left, begin right.
pub const ONSET_EVENTS: usize = 2;

/// Sizes and scales of a task.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase", from = "TaskSpecWire")]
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
    /// The policy's distribution.
    pub head: Head,
    /// With the onset head: whether a lane change, once begun, is steered by the simulator's
    /// lane tracker (the lane-change primitive) rather than by the policy. While it steers, the
    /// steering is not the policy's: its actions record 0 there, and its log-probability and
    /// behaviour cloning's error leave that dimension out ([`TaskSpec::primitive_steers`]).
    pub primitive: bool,
    /// The state indices the selector reads, with no previous action (a selector that sees only
    /// evidence of the situation, not of its own player); `None`, the paper's C(c | s, a_prev):
    /// the whole state and the previous action ([`TaskSpec::selector_mask`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selector_inputs: Option<Vec<usize>>,
}

impl TaskSpec {
    /// The selector's state mask, 1 where it reads a value and 0 where it does not (it reads no
    /// previous action then); `None` when it reads everything ([`TaskSpec::selector_inputs`]).
    pub fn selector_mask(&self) -> Option<Vec<f32>> {
        self.selector_inputs.as_ref().map(|keep| {
            let mut s = vec![0f32; self.state_size];
            for &i in keep {
                if let Some(v) = s.get_mut(i) {
                    *v = 1.0;
                }
            }
            s
        })
    }
}

/// A spec as model files hold it: files written before [`Head`] say `discrete: true` for the
/// categorical head.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase")]
struct TaskSpecWire {
    name: String,
    state_size: usize,
    action_size: usize,
    labels: usize,
    action_scale: Vec<f32>,
    action_range: Vec<[f32; 2]>,
    #[serde(default)]
    head: Option<Head>,
    #[serde(default)]
    discrete: bool,
    #[serde(default)]
    primitive: bool,
    #[serde(default)]
    selector_inputs: Option<Vec<usize>>,
}

impl From<TaskSpecWire> for TaskSpec {
    fn from(w: TaskSpecWire) -> Self {
        let legacy = if w.discrete {
            Head::Categorical
        } else {
            Head::Gaussian
        };
        TaskSpec {
            name: w.name,
            state_size: w.state_size,
            action_size: w.action_size,
            labels: w.labels,
            action_scale: w.action_scale,
            action_range: w.action_range,
            head: w.head.unwrap_or(legacy),
            primitive: w.primitive,
            selector_inputs: w.selector_inputs,
        }
    }
}

impl TaskSpec {
    /// Whether actions are choices or flags (0/1 vectors) rather than continuous (the onset
    /// head's actions are continuous, with an event beside).
    pub fn discrete(&self) -> bool {
        matches!(self.head, Head::Categorical | Head::Flags)
    }

    /// How many of the action's dimensions the Gaussian covers (all of a Gaussian head's, all but
    /// the event's of the onset head's, none of a discrete head's).
    pub fn gaussian_dims(&self) -> usize {
        match self.head {
            Head::Gaussian => self.action_size,
            Head::GaussianOnset => self.action_size.saturating_sub(ONSET_EVENTS),
            Head::Categorical | Head::Flags => 0,
        }
    }

    /// The onset events `[begin left, begin right]` a raw state allows a generator told `label`
    /// (`None`: unconditioned) on a task with [`Head::GaussianOnset`] (none on another): see
    /// `highway_state::onset_mask`.
    pub fn onset_mask(&self, state: &[f32], label: Option<usize>) -> [bool; 2] {
        if self.head != Head::GaussianOnset {
            return [false, false];
        }
        match highway_state::StateLayout::of_size(self.state_size, true) {
            Ok(layout) => highway_state::onset_mask(state, layout, label),
            Err(_) => [false, false],
        }
    }

    /// Every [`TaskSpec::onset_mask`] of raw states `raw` (`n x state_size`), one label per state:
    /// `n x 2`, 1 or 0.
    pub fn onset_masks(
        &self,
        raw: &[f32],
        labels: impl IntoIterator<Item = Option<usize>>,
    ) -> Vec<f32> {
        raw.chunks(self.state_size)
            .zip(labels)
            .flat_map(|(row, c)| self.onset_mask(row, c).map(|b| f32::from(u8::from(b))))
            .collect()
    }

    /// The index of the manoeuvre phase in a state: the last feature with [`Head::GaussianOnset`]
    /// (`highway_state::StateLayout::phase_index`), none otherwise.
    pub fn phase_index(&self) -> Option<usize> {
        (self.head == Head::GaussianOnset).then(|| self.state_size - 1)
    }

    /// Whether the lane-change primitive steers at a raw state (a task with
    /// [`TaskSpec::primitive`] whose manoeuvre phase is on); its steering is then not the
    /// policy's.
    pub fn primitive_steers(&self, state: &[f32]) -> bool {
        self.primitive && self.phase_index().is_some_and(|i| state[i] > 0.5)
    }

    /// The weights of the Gaussian's `g` dimensions in a row's log-probability and in behaviour
    /// cloning's error, `n x g` for raw states `states` (`n x state_size`): 1, except 0 on the
    /// steering where the primitive steers. Empty without the primitive (every weight 1).
    pub fn gaussian_weights(&self, states: &[f32]) -> Vec<f32> {
        if !self.primitive {
            return Vec::new();
        }
        let g = self.gaussian_dims();
        states
            .chunks(self.state_size)
            .flat_map(|s| {
                let off = self.primitive_steers(s);
                (0..g).map(move |d| if off && d == PRIMITIVE_DIM { 0.0 } else { 1.0 })
            })
            .collect()
    }

    /// Raw actions (`n x action_size`, row-major) in the networks' scaled units.
    pub fn scale_actions(&self, raw: &[f32]) -> Vec<f32> {
        raw.iter()
            .enumerate()
            .map(|(i, x)| x * self.action_scale[i % self.action_size])
            .collect()
    }

    /// The one-hot vector of choice `i` (length `action_size`), a discrete task's raw action.
    pub fn one_hot(&self, i: usize) -> Vec<f32> {
        let mut v = vec![0.0; self.action_size];
        v[i] = 1.0;
        v
    }

    /// Dimension `d` of a scaled action as a raw action, clipped to the action range.
    pub fn raw_action(&self, d: usize, scaled: f32) -> f32 {
        (scaled / self.action_scale[d]).clamp(self.action_range[d][0], self.action_range[d][1])
    }
}

/// Why an episode ended, which decides whether its return bootstraps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum EpisodeEnd {
    /// The task reached a terminal state (a game's end, won, lost or tied; a collision, leaving
    /// the road, a reached destination): nothing follows it, so the return does not bootstrap
    /// (or, with absorbing states, continues in the absorbing state that D judges).
    Terminated,
    /// The episode was cut with the task still running (the time limit, the demonstration's
    /// horizon): the return bootstraps from the state after the last step.
    Truncated,
}

/// What one environment step reports.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvStep {
    /// Why the episode ended, once it has (`None` while it runs).
    pub end: Option<EpisodeEnd>,
    /// It ended in failure (for driving a collision or leaving the road, for Mini-RTS a lost or
    /// tied game): what the outcome reward and the success counts read, not whether to bootstrap.
    pub failed: bool,
    /// It ended by a collision.
    pub collided: bool,
    /// It ended by reaching its goal (for driving, the destination), which is success.
    pub success: bool,
    /// Progress measure since reset (for driving, metres along the road).
    pub distance: f64,
}

impl EnvStep {
    /// Whether the episode has ended.
    pub fn done(&self) -> bool {
        self.end.is_some()
    }
}

/// How long an episode may run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Horizon {
    /// The demonstration's length: training rollouts, which the expert data covers.
    #[default]
    Demo,
    /// The evaluation time limit, in which an episode succeeds by reaching its goal.
    Evaluation,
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

    /// `other`'s steps after these (of the same task: the same state and action widths).
    pub fn extend(&mut self, other: ExpertData) {
        self.states.extend(other.states);
        self.actions.extend(other.actions);
        self.prev_actions.extend(other.prev_actions);
        self.labels.extend(other.labels);
        self.episode.extend(other.episode);
    }

    /// Refuse data that cannot be learned from: none at all, or a state or an action value
    /// that is not finite (named by its index).
    ///
    /// # Errors
    /// [`crate::Error::Data`] that says which.
    pub fn check(&self) -> crate::error::Result<()> {
        use crate::error::Error;
        if self.is_empty() {
            return Err(Error::data(
                DataFault::Empty,
                "the task has no training demonstrations",
            ));
        }
        for (what, values) in [("state", &self.states), ("action", &self.actions)] {
            if let Some(i) = values.iter().position(|x| !x.is_finite()) {
                return Err(Error::data(
                    DataFault::NotFinite,
                    format!("expert {what} value {i} is not finite ({})", values[i]),
                ));
            }
        }
        Ok(())
    }
}

/// One environment instance of a task.
pub trait TaskEnv {
    /// Start from expert episode `episode` (one of `Task::episodes`), to run for `horizon`.
    fn reset(&mut self, episode: usize, horizon: Horizon) -> Result<()>;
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
pub trait Task: Send + Sync {
    /// Its environment type.
    type Env: TaskEnv + Send;
    /// Sizes and scales.
    fn spec(&self) -> TaskSpec;
    /// Identity of the expert data (for driving, the demo set's checksum), saved with a model.
    fn fingerprint(&self) -> String;
    /// Episode indices of `split`.
    fn episodes(&self, split: Split) -> Vec<usize>;
    /// Label of episode `ep`.
    fn label(&self, ep: usize) -> usize;
    /// The scene of episode `ep`: episodes of one scene share their traffic (each its own by
    /// default).
    fn scene(&self, ep: usize) -> usize {
        ep
    }
    /// The distribution the label of episode `ep` was drawn from, where the benchmark knows it
    /// (`i80-intent`: the generator's p(c | s) at the commit point).
    fn label_prior(&self, _ep: usize) -> Option<Vec<f64>> {
        None
    }
    /// Steps of episode `ep`.
    fn horizon(&self, ep: usize) -> usize;
    /// Per-step expert data of `split`.
    fn expert(&self, split: Split) -> ExpertData;
    /// The expert data the selector learns from (its cross entropy R_E, its warm start and its
    /// temperature), where it differs from [`Task::expert`]: Mini-RTS's opponent-reading selector
    /// also learns from the crossed games, each opponent met by both experts. `None`: the
    /// selector learns from [`Task::expert`].
    fn selector_expert(&self, _split: Split) -> Option<ExpertData> {
        None
    }
    /// The expert's positions over episode `ep` (one per state).
    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)>;
    /// The expert's recorded action at step `t` of episode `ep`.
    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]);
    /// The step at which episode `ep`'s expert realises its label, if it does so at one step
    /// (for driving: the lane crossing of a lane change); a selector that is right only from then
    /// on reads the outcome rather than the intent.
    fn crossing(&self, _ep: usize) -> Option<usize> {
        None
    }
    /// How episode `ep`'s demonstration ended: a demonstration cut from a longer drive is
    /// truncated (the default); one that plays to the task's end (a whole Mini-RTS game) is
    /// terminated, and leads to the absorbing state that D sees among the expert's triples.
    fn expert_end(&self, _ep: usize) -> EpisodeEnd {
        EpisodeEnd::Truncated
    }
    /// A new environment.
    fn make_env(&self) -> Result<Self::Env>;
}

//! [`EpisodeTracker`]: the states of `task::highway_state` for clients that step a simulator
//! themselves (a page, a keyboard driver), with the onset head's manoeuvre phase and the
//! lane-change primitive's steering as the task's environment has them.

use super::highway_state::{LateralHistory, Manoeuvre, StateLayout};
use crate::error::{DataFault, Error, Result};
use crate::sim::Env;

/// Follows an episode of an [`Env`] that a client steps (a page, a keyboard driver), so that a
/// policy of this task can be asked for an action at every step: it keeps the lateral history and
/// reads the previous action from the ego.
#[derive(Clone, Debug)]
pub struct EpisodeTracker {
    history: LateralHistory,
    layout: StateLayout,
    manoeuvre: Manoeuvre,
    primitive: bool,
}

impl Default for EpisodeTracker {
    fn default() -> Self {
        EpisodeTracker::new(StateLayout::FULL)
    }
}

/// What [`EpisodeTracker::observe`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Observed {
    /// The state (the tracker's layout).
    pub state: Vec<f32>,
    /// The action applied at the previous step (zero at an episode's first step).
    pub prev_action: [f32; 2],
    /// Whether this is the first step of a new episode.
    pub new_episode: bool,
}

impl EpisodeTracker {
    /// A tracker of states laid out as `layout` (a model's, which its benchmark set:
    /// [`StateLayout::of_size`] of the model's state size).
    pub fn new(layout: StateLayout) -> Self {
        EpisodeTracker {
            history: LateralHistory::default(),
            layout,
            manoeuvre: Manoeuvre::default(),
            primitive: false,
        }
    }

    /// The same tracker for a model with the lane-change primitive (`TaskSpec::primitive`):
    /// [`EpisodeTracker::act`] then steers a change under way with the lane tracker.
    pub fn with_primitive(mut self, primitive: bool) -> Self {
        self.primitive = primitive;
        self
    }

    /// Tell the tracker the action about to be applied to `env`; the driving action
    /// `[acceleration, steering]` to apply. With the onset head, its event begins a lane change
    /// (as the task's environment does), which the next states' manoeuvre phase shows; with the
    /// primitive, a change under way is steered by the lane tracker, as the task's environment
    /// steers it.
    pub fn act(&mut self, env: &Env, action: &[f32]) -> [f32; 2] {
        if !self.layout.phase {
            return [action[0], action[1]];
        }
        let steer = self.manoeuvre.before_step(env, action, self.primitive);
        [action[0], steer as f32]
    }

    /// The state of `env` now. Call it once per step (more calls without a step in between are
    /// harmless); an episode is new whenever `env` is at its step 0. An env stepped several times
    /// since the last call is an error, as its history is lost.
    ///
    /// # Errors
    /// [`Error::Data`] of kind `Sequence` for an env stepped more than once since the last call.
    pub fn observe(&mut self, env: &Env) -> Result<Observed> {
        let steps = env.info().steps as usize;
        let new_episode = steps == 0;
        if new_episode {
            self.history.reset(env);
            self.manoeuvre = Manoeuvre::default();
        } else if steps == self.history.len() {
            self.history.record(env);
            self.manoeuvre.after_step(env.ego().y, &env.config().road);
        } else if steps + 1 != self.history.len() {
            return Err(Error::data(
                DataFault::Sequence,
                format!(
                    "the simulator is at step {steps} but this episode was followed for {} steps: \
                 ask for an action at every step (or start a new episode)",
                    self.history.len().saturating_sub(1)
                ),
            ));
        }
        let mut state = vec![0f32; self.layout.size()];
        self.history
            .state(env, self.layout, self.manoeuvre.phase(), &mut state);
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

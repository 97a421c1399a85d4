//! `Agent`: a trained model at deployment, exported to JavaScript. It follows a `Simulator`'s
//! episode (the state's history features, the previous action) and applies the deployment rule,
//! so a page only steps the simulator with the action it returns.

use wasm_bindgen::prelude::*;

use super::convert::decision_to_js;
use super::sim::Simulator;
use crate::algo::{self, Hysteresis};
use crate::error::Error;
use crate::task::highway::{EpisodeTracker, HIGHWAY_STATE_SIZE};

/// A frozen policy and selector with the deployment rule, from `Trainer.agent()` or
/// `Agent.load(bytes)`.
#[wasm_bindgen]
pub struct Agent {
    inner: algo::Agent,
    tracker: EpisodeTracker,
    rule: Hysteresis,
}

impl Agent {
    /// Wrap a core agent (Rust side).
    pub fn from_core(inner: algo::Agent) -> Agent {
        Agent {
            rule: inner.hysteresis(),
            inner,
            tracker: EpisodeTracker::default(),
        }
    }
}

/// Exported to JavaScript.
#[wasm_bindgen]
impl Agent {
    /// The agent of a model file (`Trainer.save()` bytes, or a `.bin` from the CLI); no
    /// demonstrations are needed. Truncated or corrupted bytes throw.
    pub fn load(bytes: &[u8]) -> Result<Agent, JsError> {
        let a = algo::Agent::from_model_file(bytes)?;
        if a.spec().name != "highway" {
            return Err(Error::Model(format!(
                "this is a model of task `{}`; an Agent drives a highway Simulator",
                a.spec().name
            ))
            .into());
        }
        Ok(Agent::from_core(a))
    }

    /// The action for `sim`'s ego now: the selector's label through the deployment rule
    /// (hysteresis), the generator's mean action for it. Call once per simulator step; an episode
    /// restarts whenever the simulator is at step 0.
    #[wasm_bindgen(unchecked_return_type = "AgentStep")]
    pub fn step(&mut self, sim: &Simulator) -> Result<JsValue, JsError> {
        let o = self.tracker.observe(sim.env())?;
        if o.new_episode {
            self.rule.reset();
        }
        let s = self.inner.step(&mut self.rule, &o.state, &o.prev_action)?;
        decision_to_js(&s.decision, Some(s.selected))
    }

    /// The selector's label and the generator's mean action for one state (`stateSize` values)
    /// and previous action, without the deployment rule; `label` drives the generator instead.
    #[wasm_bindgen(unchecked_return_type = "Decision")]
    pub fn act(
        &self,
        state: &[f32],
        prev_action: &[f32],
        label: Option<u32>,
    ) -> Result<JsValue, JsError> {
        let d = self
            .inner
            .act(state, prev_action, label.map(|l| l as usize))?;
        decision_to_js(&d, None)
    }

    /// Length of a state.
    #[wasm_bindgen(getter, js_name = stateSize)]
    pub fn state_size(&self) -> usize {
        HIGHWAY_STATE_SIZE
    }

    /// Whether a trained selector picks the label (`cgail`, `triple-gail`); without one the
    /// probabilities are uniform and the label means nothing.
    #[wasm_bindgen(getter, js_name = hasSelector)]
    pub fn has_selector(&self) -> bool {
        self.inner.has_selector()
    }

    /// The deployment rule: a new label is adopted after this many consecutive argmax steps.
    #[wasm_bindgen(getter, js_name = hysteresisSteps)]
    pub fn hysteresis_steps(&self) -> usize {
        self.rule.steps()
    }
}

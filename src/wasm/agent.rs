//! `Agent`: a trained model at deployment, exported to JavaScript. It follows a `Simulator`'s
//! episode (the state's history features, the previous action) and applies the deployment rule,
//! so a page only steps the simulator with the action it returns.

use wasm_bindgen::prelude::*;

use super::convert::{decision_to_js, from_js, to_js};
use super::data::DemoSet;
use super::rts::RtsGame;
use super::sim::Simulator;
use crate::algo::{self, Hysteresis};
use crate::error::{Error, ModelFault};
use crate::eval::measured::Measured;
use crate::eval::options::EvalOptions;
use crate::rts::rules::ActionSet;
use crate::task::highway_state::StateLayout;
use crate::task::tracker::EpisodeTracker;
use crate::task::HighwayTask;
use rand::Rng;

/// A frozen policy and selector with the deployment rule, from `Trainer.agent()` or
/// `Agent.load(bytes)`.
#[wasm_bindgen]
pub struct Agent {
    inner: algo::Agent,
    tracker: EpisodeTracker,
    rule: Hysteresis,
    prev: Vec<f32>,
    rng: crate::sim::SimRng,
}

impl Agent {
    /// Wrap a core agent (Rust side).
    pub fn from_core(inner: algo::Agent) -> Agent {
        Agent {
            rule: inner.hysteresis(),
            // a Mini-RTS model's tracker is never asked (it plays an RtsGame)
            tracker: EpisodeTracker::new(
                StateLayout::of_size(
                    inner.spec().state_size,
                    inner.spec().head == crate::task::Head::GaussianOnset,
                )
                .unwrap_or(StateLayout::FULL),
            )
            .with_primitive(inner.spec().primitive),
            inner,
            prev: Vec::new(),
            rng: rand::SeedableRng::seed_from_u64(0x0_5E7),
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
        if a.spec().name != "highway" && a.spec().name != "minirts" {
            return Err(Error::model(ModelFault::Mismatch, format!(
                "this is a model of task `{}`; an Agent drives a highway Simulator or plays an RtsGame",
                a.spec().name
            ))
            .into());
        }
        Ok(Agent::from_core(a))
    }

    /// The action for `sim`'s ego now: the selector's label through the deployment rule
    /// (hysteresis), the generator's mean action for it; with `command` (0 = left, 1 = keep,
    /// 2 = right) the generator is told that skill instead, while `label` still says what the
    /// selector chose. Call once per simulator step; an episode restarts whenever the simulator
    /// is at step 0.
    #[wasm_bindgen(unchecked_return_type = "AgentStep")]
    pub fn step(&mut self, sim: &Simulator, command: Option<u32>) -> Result<JsValue, JsError> {
        if self.inner.spec().discrete() {
            return Err(JsError::new(
                "this is a Mini-RTS model: it plays an RtsGame (agent.playRts(game))",
            ));
        }
        let o = self.tracker.observe(sim.env())?;
        if o.new_episode {
            self.rule.reset();
        }
        let command = command.map(|c| c as usize);
        let u = self.inner.has_onset().then(|| self.rng.random::<f32>());
        // the previous action as the selector saw it in training: with the onset head, the
        // driving action and the previous decision's event
        let mut prev = o.prev_action.to_vec();
        if self.inner.spec().primitive && !o.new_episode {
            // the steering the primitive drove is not the policy's: 0, as in training
            prev[1] = self.prev.get(1).copied().unwrap_or(0.0);
        }
        if self.inner.has_onset() {
            let last = self.prev.get(2..4).filter(|_| !o.new_episode);
            prev.extend(last.unwrap_or(&[0.0, 0.0]));
        }
        let mut s = self
            .inner
            .step_drawn(&mut self.rule, &o.state, &prev, command, u)?;
        // the onset head's event begins a lane change the tracker follows; the simulator gets
        // the driving action alone (with the primitive, its steering during a change)
        let drive = self.tracker.act(sim.env(), &s.decision.action);
        self.prev.clone_from(&s.decision.action);
        let onset = crate::task::highway_state::onset_direction(&s.decision.action);
        s.decision.action = drive.to_vec();
        let js = decision_to_js(&s.decision, Some(s.selected))?;
        let driven = command.unwrap_or(s.selected) as u32;
        js_sys::Reflect::set(&js, &"driven".into(), &driven.into())
            .map_err(|_| JsError::new("could not set `driven`"))?;
        js_sys::Reflect::set(&js, &"onset".into(), &i32::from(onset).into())
            .map_err(|_| JsError::new("could not set `onset`"))?;
        Ok(js)
    }

    /// Whether the generator acts on a label (so that a command changes what it does); GAIL's
    /// and BC's do not.
    #[wasm_bindgen(getter, js_name = isConditioned)]
    pub fn is_conditioned(&self) -> bool {
        self.inner.is_conditioned()
    }

    /// The selector's label and the generator's mean action for one state (`stateSize` values,
    /// see `Trainer.state`) and the previous action `[acceleration, steering]`, without the
    /// deployment rule; labels 0 = left, 1 = keep, 2 = right, and `label` drives the generator
    /// instead of the selector's argmax. On the RTS task: a state from `RtsGame.state()` (its
    /// first 810 values for a current-frame model), the previous action (9 values, zeros at the
    /// start), labels 0 = anti-SIMPLE, 1 = anti-HIT_N_RUN, and the action the 9 flags more likely
    /// on than off (a categorical model: the one-hot of the most likely action).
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

    /// One decision in `game` (a Mini-RTS model): the selector's label through the deployment
    /// rule, the generator's most likely flag set (or action), played for the next 50 ticks.
    /// Returns the decision (`action` the 9 flags, one-hot for a categorical model; `label`
    /// 0 = anti-SIMPLE, 1 = anti-HIT_N_RUN). A new game (tick 0) restarts the rule and the
    /// previous action.
    #[wasm_bindgen(js_name = playRts, unchecked_return_type = "AgentStep")]
    pub fn play_rts(&mut self, game: &mut RtsGame) -> Result<JsValue, JsError> {
        if !self.inner.spec().discrete() {
            return Err(JsError::new(
                "this is a driving model: it drives a Simulator (agent.step(sim))",
            ));
        }
        if game.tick() == 0 || self.prev.len() != self.inner.spec().action_size {
            self.rule.reset();
            self.prev = vec![0.0; self.inner.spec().action_size];
        }
        let state = game.state_of(self.inner.spec().state_size);
        let s = self.inner.step(&mut self.rule, &state, &self.prev)?;
        game.step_flags(u32::from(ActionSet::from_vector(&s.decision.action).0))?;
        self.prev.clone_from(&s.decision.action);
        decision_to_js(&s.decision, Some(s.selected))
    }

    /// The paper's metrics of this agent on `demos`' driving demonstrations, as
    /// `Trainer.evaluate` reports a model's (`options` the same: `split`, `episodes`, `deploy`,
    /// `sampleActions`, `traffic`, and on `i80-intent` `modes`, `commanded`, `phases`), for a
    /// model loaded from bytes. The demonstrations must be of the benchmark it was trained on.
    #[wasm_bindgen(unchecked_return_type = "EvalReport")]
    pub fn evaluate(
        &self,
        demos: &DemoSet,
        #[wasm_bindgen(unchecked_param_type = "EvalOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        let o: EvalOptions = from_js(options, "evaluate options")?;
        let set = demos.driving(
            "Agent.evaluate (a Mini-RTS model is measured by its Trainer's evaluateRts)",
        )?;
        let task = HighwayTask::new(set.clone())?;
        to_js(&task.measure(&self.inner, &o)?)
    }

    /// Length of a state.
    #[wasm_bindgen(getter, js_name = stateSize)]
    pub fn state_size(&self) -> usize {
        self.inner.spec().state_size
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

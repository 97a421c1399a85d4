//! `Trainer`: the Triple-GAIL trainer exported to JavaScript (Node and Workers).

use js_sys::Float32Array;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::agent::Agent;
use super::convert::{from_js, object_from_js, to_js};
use super::data::DemoSet;
use crate::algo::{self, TrainConfig};
use crate::data::rts_demo::RTS_STATE_SIZE;
use crate::data::Split;
use crate::eval::rts::{evaluate_rts, RtsDrive};
use crate::eval::rts_experiment::TEST_SEED;
use crate::eval::{evaluate_agent, Drive};
use crate::nn::Compute;
use crate::task::highway::{state_from, HIGHWAY_STATE_SIZE};
use crate::task::{HighwayTask, RtsTask};

/// Options of `Trainer.evaluate`; every field optional.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
struct EvalOptions {
    /// Episodes (cycling through the split); all of it once by default.
    episodes: Option<usize>,
    /// The split (test by default).
    split: Option<Split>,
    /// Drive the generator with each demonstration's own label.
    demo_labels: bool,
    /// Act with the marginal policy's mean instead of the selector's argmax label.
    mixture: bool,
}

/// Options of `Trainer.evaluate` on the RTS task; every field optional.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
struct RtsEvalOptions {
    /// Games per built-in AI.
    games: usize,
    /// Match seed (1 is the test games, 2 the validation games).
    seed: u64,
    /// Play each game with the true label (the opponent's) instead of the selector's.
    demo_labels: bool,
}

impl Default for RtsEvalOptions {
    fn default() -> Self {
        RtsEvalOptions {
            games: 100,
            seed: TEST_SEED,
            demo_labels: false,
        }
    }
}

/// The task a trainer works on.
enum Inner {
    Driving(Box<algo::Trainer<HighwayTask>>),
    Rts(Box<algo::Trainer<RtsTask>>),
}

/// Run `$e` with `$t` bound to the inner trainer, whichever its task.
macro_rules! each {
    ($self:expr, $t:ident => $e:expr) => {
        match &$self.inner {
            Inner::Driving($t) => $e,
            Inner::Rts($t) => $e,
        }
    };
}

/// Trains the selector, generator and discriminator on a `DemoSet` (driving) or on the Mini-RTS
/// demonstrations.
///
/// `new Trainer({ algorithm: 'triple-gail', preset: 'web', seed: 1, ... }, demoSet)`: the config is
/// the CLI's (camelCase); fields other than `preset` override the preset's values.
/// `new Trainer({ task: 'rts', ... }, DemoSet.minirts({ train: 40 }))`: the Mini-RTS task.
#[wasm_bindgen]
pub struct Trainer {
    inner: Inner,
}

/// Split `config` into the task (`task`: driving or rts), where the networks run (`compute`:
/// cpu or gpu) and the training config.
fn split_config(config: JsValue) -> Result<(bool, Compute, TrainConfig), JsError> {
    let mut v = object_from_js(config, "training config")?;
    let obj = v.as_object_mut().expect("an object");
    let compute = match obj.remove("compute") {
        None => Compute::Cpu,
        Some(serde_json::Value::String(c)) => c.parse()?,
        Some(c) => {
            return Err(JsError::new(&format!(
                "invalid training config: compute must be 'cpu' or 'gpu', got {c}"
            )))
        }
    };
    let rts = match obj.remove("task") {
        None => false,
        Some(serde_json::Value::String(t)) if t == "driving" => false,
        Some(serde_json::Value::String(t)) if t == "rts" => true,
        Some(t) => {
            return Err(JsError::new(&format!(
                "invalid training config: task must be 'driving' or 'rts', got {t}"
            )))
        }
    };
    Ok((rts, compute, TrainConfig::from_json(v)?))
}

#[wasm_bindgen]
impl Trainer {
    /// A fresh trainer for `demos` (networks initialised from the config's seed).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(
            unchecked_param_type = "(Overrides<TrainConfig> & { task?: 'driving' | 'rts', compute?: Compute }) | undefined"
        )]
        config: JsValue,
        demos: &DemoSet,
    ) -> Result<Trainer, JsError> {
        let (rts, compute, config) = split_config(config)?;
        let inner = match (rts, &demos.rts) {
            (true, Some(set)) => Inner::Rts(Box::new(algo::Trainer::new_on(
                RtsTask::new(set.clone()),
                config,
                compute,
            )?)),
            (false, None) => Inner::Driving(Box::new(algo::Trainer::new_on(
                HighwayTask::new(demos.inner.clone())?,
                config,
                compute,
            )?)),
            (true, None) => {
                return Err(JsError::new(
                    "task 'rts' needs Mini-RTS demonstrations: DemoSet.minirts()",
                ))
            }
            (false, Some(_)) => {
                return Err(JsError::new(
                    "these are Mini-RTS demonstrations: pass { task: 'rts' }",
                ))
            }
        };
        Ok(Trainer { inner })
    }

    /// Where the networks run: `'cpu'` or `'gpu'`.
    #[wasm_bindgen(getter, unchecked_return_type = "Compute")]
    pub fn compute(&self) -> String {
        each!(self, t => t.compute()).name().into()
    }

    /// The task: `'driving'` or `'rts'`.
    #[wasm_bindgen(getter)]
    pub fn task(&self) -> String {
        match self.inner {
            Inner::Driving(_) => "driving".into(),
            Inner::Rts(_) => "rts".into(),
        }
    }

    /// Run one iteration; returns its metrics.
    #[wasm_bindgen(unchecked_return_type = "IterationMetrics")]
    pub fn iterate(&mut self) -> Result<JsValue, JsError> {
        match &mut self.inner {
            Inner::Driving(t) => to_js(&t.iterate()?),
            Inner::Rts(t) => to_js(&t.iterate()?),
        }
    }

    /// The RTS task's measure of the current model: its win rates against both built-in AIs
    /// over fresh games (options `{ games: 100, seed: 1, demoLabels: false }`).
    #[wasm_bindgen(js_name = evaluateRts, unchecked_return_type = "RtsEvaluation")]
    pub fn evaluate_rts(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "RtsEvalOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        let Inner::Rts(t) = &self.inner else {
            return Err(JsError::new(
                "evaluateRts is for the RTS task; a driving trainer has evaluate()",
            ));
        };
        let o: RtsEvalOptions = from_js(options, "evaluateRts options")?;
        let drive = if o.demo_labels {
            RtsDrive::TrueLabel
        } else {
            RtsDrive::Selector
        };
        to_js(&evaluate_rts(&t.agent(), o.games, o.seed, drive)?)
    }

    /// The paper's metrics of the current model, on the test split by default (driving; an RTS
    /// trainer has `evaluateRts`).
    #[wasm_bindgen(unchecked_return_type = "EvalReport")]
    pub fn evaluate(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "EvalOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        let Inner::Driving(t) = &self.inner else {
            return Err(JsError::new(
                "evaluate is for the driving task; an RTS trainer has evaluateRts()",
            ));
        };
        let o: EvalOptions = from_js(options, "evaluate options")?;
        let report = evaluate_agent(
            &t.agent(),
            t.task(),
            o.split.unwrap_or(Split::Test),
            o.episodes,
            match (o.demo_labels, o.mixture) {
                (true, true) => {
                    return Err(JsError::new(
                        "evaluate options: demoLabels and mixture exclude each other",
                    ))
                }
                (true, false) => Drive::DemoLabel,
                (false, true) => Drive::Mixture,
                (false, false) => Drive::Selector,
            },
        )?;
        to_js(&report)
    }

    /// The selector's label and the generator's mean action for one state (`stateSize` values,
    /// see `Trainer.state`) and the previous action `[acceleration, steering]`; labels 0 = left,
    /// 1 = keep, 2 = right. With `label` the generator drives with that label instead of the
    /// selector's argmax. On the RTS task: a state from `RtsGame.state()`, the previous action
    /// one-hot (9 values, zeros at the start), labels 0 = anti-SIMPLE, 1 = anti-HIT_N_RUN, and the
    /// action the one-hot of the most likely of the 9 actions.
    #[wasm_bindgen(unchecked_return_type = "Decision")]
    pub fn act(
        &self,
        state: &[f32],
        prev_action: &[f32],
        label: Option<u32>,
    ) -> Result<JsValue, JsError> {
        self.agent().act(state, prev_action, label)
    }

    /// The current model, frozen for deployment (`agent.step(simulator)` drives with it).
    pub fn agent(&self) -> Agent {
        Agent::from_core(each!(self, t => t.agent()))
    }

    /// A state for `act` from a `Simulator.observation()` and the ego's lateral positions y (m)
    /// since the episode's start (the last one current): the observation followed by the
    /// lateral displacements over the last 5, 10, 20, 40, 80 and 130 steps, / 3.7 m.
    pub fn state(observation: &[f32], lateral_positions: &[f32]) -> Result<Float32Array, JsError> {
        Ok(Float32Array::from(
            &state_from(observation, lateral_positions)?[..],
        ))
    }

    /// Length of a state.
    #[wasm_bindgen(getter, js_name = stateSize)]
    pub fn state_size(&self) -> usize {
        match self.inner {
            Inner::Driving(_) => HIGHWAY_STATE_SIZE,
            Inner::Rts(_) => RTS_STATE_SIZE,
        }
    }

    /// Iterations done.
    #[wasm_bindgen(getter)]
    pub fn iteration(&self) -> usize {
        each!(self, t => t.iteration())
    }

    /// The full configuration (preset values filled in).
    #[wasm_bindgen(getter, unchecked_return_type = "Complete<TrainConfig>")]
    pub fn config(&self) -> Result<JsValue, JsError> {
        each!(self, t => to_js(t.config()))
    }

    /// The model file as bytes (config, normaliser, networks, optimiser states, checksum).
    pub fn save(&self) -> Result<Vec<u8>, JsError> {
        Ok(each!(self, t => t.save())?)
    }

    /// A trainer restored from `save()` bytes for the same demonstrations, its networks on
    /// `compute` (`'cpu'` by default); truncated or corrupted bytes throw.
    pub fn load(
        bytes: &[u8],
        demos: &DemoSet,
        #[wasm_bindgen(unchecked_optional_param_type = "Compute")] compute: Option<String>,
    ) -> Result<Trainer, JsError> {
        let compute: Compute = compute.as_deref().unwrap_or("cpu").parse()?;
        let inner = match &demos.rts {
            Some(set) => Inner::Rts(Box::new(algo::Trainer::load_on(
                RtsTask::new(set.clone()),
                bytes,
                compute,
            )?)),
            None => Inner::Driving(Box::new(algo::Trainer::load_on(
                HighwayTask::new(demos.inner.clone())?,
                bytes,
                compute,
            )?)),
        };
        Ok(Trainer { inner })
    }
}

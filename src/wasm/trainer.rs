//! `Trainer`: the Triple-GAIL trainer exported to JavaScript (Node and Workers).

use js_sys::Float32Array;
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::agent::Agent;
use super::convert::{from_js, object_from_js, to_js};
use super::data::DemoSet;
use crate::algo::{self, TrainConfig};
use crate::data::Split;
use crate::eval::{evaluate_agent, Drive};
use crate::task::highway::{state_from, HIGHWAY_STATE_SIZE};
use crate::task::HighwayTask;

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

/// Trains the selector, generator and discriminator on a `DemoSet`.
///
/// `new Trainer({ algorithm: 'triple-gail', preset: 'web', seed: 1, ... }, demoSet)`: the config is
/// the CLI's (camelCase); fields other than `preset` override the preset's values.
#[wasm_bindgen]
pub struct Trainer {
    inner: algo::Trainer<HighwayTask>,
}

#[wasm_bindgen]
impl Trainer {
    /// A fresh trainer for `demos` (networks initialised from the config's seed).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Overrides<TrainConfig> | undefined")]
        config: JsValue,
        demos: &DemoSet,
    ) -> Result<Trainer, JsError> {
        let config = TrainConfig::from_json(object_from_js(config, "training config")?)?;
        let task = HighwayTask::new(demos.inner.clone())?;
        Ok(Trainer {
            inner: algo::Trainer::new(task, config)?,
        })
    }

    /// Run one iteration; returns its metrics.
    #[wasm_bindgen(unchecked_return_type = "IterationMetrics")]
    pub fn iterate(&mut self) -> Result<JsValue, JsError> {
        to_js(&self.inner.iterate()?)
    }

    /// The paper's metrics of the current model, on the test split by default.
    #[wasm_bindgen(unchecked_return_type = "EvalReport")]
    pub fn evaluate(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "EvalOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        let o: EvalOptions = from_js(options, "evaluate options")?;
        let report = evaluate_agent(
            &self.inner.agent(),
            self.inner.task(),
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
    /// selector's argmax.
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
        Agent::from_core(self.inner.agent())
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
        HIGHWAY_STATE_SIZE
    }

    /// Iterations done.
    #[wasm_bindgen(getter)]
    pub fn iteration(&self) -> usize {
        self.inner.iteration()
    }

    /// The full configuration (preset values filled in).
    #[wasm_bindgen(getter, unchecked_return_type = "Complete<TrainConfig>")]
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.inner.config())
    }

    /// The model file as bytes (config, normaliser, networks, optimiser states, checksum).
    pub fn save(&self) -> Result<Vec<u8>, JsError> {
        Ok(self.inner.save()?)
    }

    /// A trainer restored from `save()` bytes for the same demonstrations; truncated or
    /// corrupted bytes throw.
    pub fn load(bytes: &[u8], demos: &DemoSet) -> Result<Trainer, JsError> {
        let task = HighwayTask::new(demos.inner.clone())?;
        Ok(Trainer {
            inner: algo::Trainer::load(task, bytes)?,
        })
    }
}

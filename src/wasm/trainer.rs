//! `Trainer`: the Triple-GAIL trainer exported to JavaScript (Node and Workers).

use js_sys::{Float32Array, Object, Reflect};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::data::DemoSet;
use super::{from_js, js_err, to_js};
use crate::algo::config::TrainConfig;
use crate::algo::task::{history_features, HighwayTask, HIGHWAY_STATE_SIZE, HISTORY_LAGS};
use crate::algo::trainer;
use crate::data::Split;
use crate::sim::observe::OBS_SIZE;

/// Options of `Trainer.evaluate`; every field optional.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
struct EvalOptions {
    /// Episodes (cycling through the split); all of it once by default.
    episodes: Option<usize>,
    /// "test" (default) or "train".
    split: Option<String>,
    /// Drive the generator with each demonstration's own label.
    demo_labels: bool,
}

/// Trains the selector, generator and discriminator on a `DemoSet`.
///
/// `new Trainer({ algorithm: 'triple-gail', preset: 'web', seed: 1, ... }, demoSet)`: the config is
/// the CLI's (camelCase); fields other than `preset` override the preset's values.
#[wasm_bindgen]
pub struct Trainer {
    inner: trainer::Trainer<HighwayTask>,
}

#[wasm_bindgen]
impl Trainer {
    /// A fresh trainer for `demos` (networks initialised from the config's seed).
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue, demos: &DemoSet) -> Result<Trainer, JsError> {
        // undefined or null is the default preset with no overrides
        let v = match from_js::<serde_json::Value>(config, "training config")? {
            serde_json::Value::Null => serde_json::json!({}),
            v => v,
        };
        let config = TrainConfig::from_json(v).map_err(js_err)?;
        let task = HighwayTask::new(demos.inner.clone()).map_err(js_err)?;
        Ok(Trainer {
            inner: trainer::Trainer::new(task, config).map_err(js_err)?,
        })
    }

    /// Run one iteration; returns its metrics as a plain object of numbers (`discLoss`,
    /// `selectorLoss`, `valueLoss`, `meanReward`, `policyKl`, `selectionAccuracy`, `envSteps`,
    /// `seconds`, ...).
    pub fn iterate(&mut self) -> Result<JsValue, JsError> {
        to_js(&self.inner.iterate().map_err(js_err)?)
    }

    /// The paper's metrics on the test split (options `{ episodes, split, demoLabels }`):
    /// `{ successRate, meanDistanceM, selectionAccuracy, klPerSkill: { left, keep, right },
    /// laneChangeCompletion, collisionRate, episodes, meanSteps }`.
    pub fn evaluate(&mut self, options: JsValue) -> Result<JsValue, JsError> {
        let o: EvalOptions = from_js(options, "evaluate options")?;
        let split = match o.split.as_deref() {
            None | Some("test") => Split::Test,
            Some("train") => Split::Train,
            Some(s) => {
                return Err(JsError::new(&format!(
                    "split must be \"train\" or \"test\", got \"{s}\""
                )))
            }
        };
        if o.episodes == Some(0) {
            return Err(JsError::new("episodes must be at least 1"));
        }
        to_js(
            &self
                .inner
                .evaluate_with(split, o.episodes, o.demo_labels)
                .map_err(js_err)?,
        )
    }

    /// The selector's label and the generator's mean action for one state (`stateSize` values,
    /// see `Trainer.state`) and the previous action `[acceleration, steering]`:
    /// `{ action: Float32Array, label, probabilities: Float32Array }`, labels 0 = left,
    /// 1 = keep, 2 = right. With `label` the generator drives with that label instead of the
    /// selector's argmax (for a deployment rule such as hysteresis, or a demonstration's label).
    pub fn act(
        &self,
        state: &[f32],
        prev_action: &[f32],
        label: Option<u32>,
    ) -> Result<JsValue, JsError> {
        let d = self
            .inner
            .act_with(state, prev_action, label.map(|l| l as usize))
            .map_err(js_err)?;
        let o = Object::new();
        let set = |k: &str, v: JsValue| Reflect::set(&o, &k.into(), &v).map(|_| ());
        set("action", Float32Array::from(&d.action[..]).into())
            .and_then(|_| set("label", JsValue::from(d.label as u32)))
            .and_then(|_| {
                set(
                    "probabilities",
                    Float32Array::from(&d.probabilities[..]).into(),
                )
            })
            .map_err(|_| JsError::new("cannot build the result object"))?;
        Ok(o.into())
    }

    /// A state for `act` from a `Simulator.observation()` and the ego's lateral positions y (m)
    /// since the episode's start (the last one current): the observation followed by the
    /// lateral displacements over the last 5, 10, 20, 40, 80 and 130 steps, / 3.7 m.
    pub fn state(observation: &[f32], lateral_positions: &[f32]) -> Result<Float32Array, JsError> {
        if observation.len() != OBS_SIZE {
            return Err(JsError::new(&format!(
                "observation must have {OBS_SIZE} values, got {}",
                observation.len()
            )));
        }
        if lateral_positions.is_empty() {
            return Err(JsError::new(
                "lateralPositions must hold at least the current y",
            ));
        }
        let mut s = observation.to_vec();
        let mut h = [0f32; HISTORY_LAGS.len()];
        history_features(lateral_positions, lateral_positions.len() - 1, &mut h);
        s.extend_from_slice(&h);
        Ok(Float32Array::from(&s[..]))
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
    #[wasm_bindgen(getter)]
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.inner.config())
    }

    /// The model file as bytes (config, normaliser, networks, checksum).
    pub fn save(&self) -> Result<Vec<u8>, JsError> {
        self.inner.save().map_err(js_err)
    }

    /// A trainer restored from `save()` bytes for the same demonstrations; truncated or
    /// corrupted bytes throw.
    pub fn load(bytes: &[u8], demos: &DemoSet) -> Result<Trainer, JsError> {
        let task = HighwayTask::new(demos.inner.clone()).map_err(js_err)?;
        Ok(Trainer {
            inner: trainer::Trainer::load(task, bytes).map_err(js_err)?,
        })
    }
}

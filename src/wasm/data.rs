//! `DemoSet`: demonstrations exported to JavaScript.

use std::sync::Arc;

use js_sys::{Float32Array, Uint32Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::convert::{from_js, from_value, object_from_js, to_js};
use crate::choice::Choice;
use crate::data::demo::IntentDemo;
use crate::data::ngsim::NgsimRecipe;
use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};
use crate::data::synthetic::{generate, SyntheticConfig};
use crate::data::{self, Split};
use crate::eval::benchmarks::{self, IntentOptions, BENCHMARKS};
use crate::eval::tasks::AnyDemos;

/// What `DemoSet.info` returns of one demonstration.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[cfg_attr(target_arch = "wasm32", tsify(missing_as_null))]
#[serde(rename_all = "camelCase")]
pub struct DemoInfo {
    /// "left", "keep" or "right".
    pub skill: String,
    /// Its label: 0 left, 1 keep, 2 right.
    pub label: usize,
    /// Its split.
    pub split: Split,
    /// Index of its scene.
    pub scene: usize,
    /// The demonstrating vehicle.
    pub vehicle: u32,
    /// First frame in the scene.
    pub start_frame: u32,
    /// Frames (states).
    pub frames: u32,
    /// Frame of the lane change, for lane-change demos.
    pub event_frame: Option<u32>,
    /// On `i80-intent` (whose label is the intent): what became of the intent.
    pub intent: Option<IntentDemo>,
}

/// Labelled demonstrations: driving demonstrations with their scenes, or (`DemoSet.minirts`)
/// Mini-RTS games.
#[wasm_bindgen]
pub struct DemoSet {
    pub(crate) inner: AnyDemos,
}

impl DemoSet {
    /// Wrap a core driving set (Rust side).
    pub fn from_core(inner: data::DemoSet) -> Self {
        DemoSet {
            inner: AnyDemos::Driving(Arc::new(inner)),
        }
    }
    /// The core demonstrations (Rust side).
    pub fn core(&self) -> &AnyDemos {
        &self.inner
    }
    /// The driving set, or an error naming `what` for Mini-RTS games.
    pub(crate) fn driving(&self, what: &str) -> Result<&Arc<data::DemoSet>, JsError> {
        Ok(self.inner.driving(what)?)
    }
    fn demo(&self, i: usize) -> Result<&data::Demo, JsError> {
        Ok(self.driving("DemoSet.info")?.get(i)?)
    }
}

/// Exported to JavaScript.
#[wasm_bindgen]
impl DemoSet {
    /// `DemoSet.synthetic(config?)`: the synthetic I-80 benchmark; `{ seed }` alone builds the
    /// published one (150 demonstrations, 50 per skill).
    pub fn synthetic(
        #[wasm_bindgen(unchecked_param_type = "Overrides<SyntheticConfig> | undefined")]
        config: JsValue,
    ) -> Result<DemoSet, JsError> {
        let config: SyntheticConfig = from_js(config, "DemoSet.synthetic config")?;
        Ok(DemoSet::from_core(generate(&config, &mut |_, _| {})?))
    }

    /// `DemoSet.intent({ seed, beta, kappa })`: the `i80-intent` benchmark (labels are the
    /// drivers' latent intents; `info(i).intent` says what became of each), by default the
    /// published one (seed 1, beta 1, kappa 0.5; about 2 s).
    pub fn intent(
        #[wasm_bindgen(unchecked_param_type = "IntentOptions | undefined")] options: JsValue,
    ) -> Result<DemoSet, JsError> {
        let o: IntentOptions = from_js(options, "DemoSet.intent options")?;
        Ok(DemoSet::from_core(generate(&o.config()?, &mut |_, _| {})?))
    }

    /// `DemoSet.benchmark({ benchmark, ...options })`: a benchmark by its name in
    /// `layout().benchmarks` (`'i80-synthetic'` by default, `'i80-intent'`, `'minirts'`), the
    /// other fields the options of its own builder (`DemoSet.synthetic`, `DemoSet.intent`,
    /// `DemoSet.minirts`); the set's `task` says which task it is for.
    pub fn benchmark(
        #[wasm_bindgen(unchecked_param_type = "BenchmarkOptions | undefined")] options: JsValue,
    ) -> Result<DemoSet, JsError> {
        let mut options = object_from_js(options, "DemoSet.benchmark options")?;
        let name = match options.as_object_mut().and_then(|o| o.remove("benchmark")) {
            None => BENCHMARKS[0].name.to_string(),
            Some(serde_json::Value::String(name)) => name,
            Some(_) => {
                return Err(JsError::new(
                    "DemoSet.benchmark: `benchmark` must be a benchmark's name",
                ))
            }
        };
        Ok(DemoSet {
            inner: benchmarks::build(&name, options)?,
        })
    }

    /// `DemoSet.fromBytes(bytes)`: a driving set from `toBytes()`'s bytes (for example posted
    /// by a Worker that built it); corrupted bytes throw an error saying so.
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(bytes: &[u8]) -> Result<DemoSet, JsError> {
        Ok(DemoSet::from_core(data::DemoSet::from_bytes(bytes)?))
    }

    /// The driving set as bytes, for `DemoSet.fromBytes` (a Mini-RTS set throws).
    #[wasm_bindgen(js_name = toBytes)]
    pub fn to_bytes(&self) -> Result<Vec<u8>, JsError> {
        let set = self.driving("toBytes (a Mini-RTS set is rebuilt with DemoSet.minirts)")?;
        Ok(set.to_bytes())
    }

    /// The demonstrations `indices` (each at most once) as a new set, with only their scenes.
    pub fn subset(&self, indices: &[u32]) -> Result<DemoSet, JsError> {
        let set = self.driving("subset")?;
        let idx: Vec<usize> = indices.iter().map(|&i| i as usize).collect();
        Ok(DemoSet::from_core(set.subset(&idx)?))
    }

    /// `DemoSet.fromNgsim(text, options?)`: demonstrations from the text of an NGSIM file (either
    /// form).
    #[wasm_bindgen(js_name = fromNgsim)]
    pub fn from_ngsim(
        text: &str,
        #[wasm_bindgen(unchecked_param_type = "Overrides<NgsimRecipe> | undefined")]
        options: JsValue,
    ) -> Result<DemoSet, JsError> {
        let recipe: NgsimRecipe = from_js(options, "fromNgsim options")?;
        Ok(DemoSet::from_core(recipe.demos(text, &recipe.name)?))
    }

    /// `DemoSet.minirts(config?)`: the Mini-RTS demonstrations (each targeted expert's games
    /// against its AI), generated from `{ seed, train, validation, test }` (games per label;
    /// every field optional, the committed `datasets/minirts` by default). Such a set has no
    /// driving demonstrations or scenes; it is for `new Trainer({ task: 'rts' }, set)`.
    pub fn minirts(
        #[wasm_bindgen(unchecked_param_type = "Overrides<RtsDemoConfig> | undefined")]
        config: JsValue,
    ) -> Result<DemoSet, JsError> {
        let config: RtsDemoConfig = from_js(config, "DemoSet.minirts config")?;
        Ok(DemoSet {
            inner: AnyDemos::Rts(Arc::new(RtsDemoSet::generate(&config)?)),
        })
    }

    /// The task these demonstrations are for: `'driving'` or `'rts'`.
    #[wasm_bindgen(getter, unchecked_return_type = "TaskKind")]
    pub fn task(&self) -> String {
        self.inner.kind().name().into()
    }

    /// Number of demonstrations (for Mini-RTS: games).
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.inner.len()
    }

    /// Bytes the driving set holds in wasm memory (its scenes and demonstrations; 0 for RTS).
    #[wasm_bindgen(getter, js_name = heapBytes)]
    pub fn heap_bytes(&self) -> usize {
        self.inner
            .driving("heapBytes")
            .map_or(0, |s| s.heap_bytes())
    }

    /// Number of scenes (0 for Mini-RTS games).
    #[wasm_bindgen(getter, js_name = sceneCount)]
    pub fn scene_count(&self) -> usize {
        self.inner
            .driving("sceneCount")
            .map_or(0, |s| s.scenes.len())
    }

    /// Counts per skill of one split, or of all demonstrations.
    #[wasm_bindgen(unchecked_return_type = "SkillCounts")]
    pub fn counts(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Split | undefined")] split: JsValue,
    ) -> Result<JsValue, JsError> {
        let split: Option<Split> = from_js(split, "split")?;
        to_js(&self.driving("counts")?.counts(split))
    }

    /// Indices of the demonstrations of a split.
    pub fn indices(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Split")] split: JsValue,
    ) -> Result<Uint32Array, JsError> {
        let s: Split = from_value(split, "split")?;
        let v: Vec<u32> = self
            .driving("indices")?
            .indices(s)
            .into_iter()
            .map(|i| i as u32)
            .collect();
        Ok(Uint32Array::from(&v[..]))
    }

    /// Summary of demonstration `index`.
    #[wasm_bindgen(unchecked_return_type = "DemoInfo")]
    pub fn info(&self, index: usize) -> Result<JsValue, JsError> {
        let d = self.demo(index)?;
        to_js(&DemoInfo {
            skill: d.skill.name().into(),
            label: d.skill.index(),
            split: d.split,
            scene: d.scene,
            vehicle: d.vehicle,
            start_frame: d.start_frame,
            frames: d.frames,
            event_frame: d.event_frame,
            intent: d.intent,
        })
    }

    /// The demonstration's recorded ego track for drawing: `Float32Array` of (x, y) pairs (m).
    pub fn track(&self, index: usize) -> Result<Float32Array, JsError> {
        Ok(Float32Array::from(&self.demo(index)?.positions[..]))
    }

    /// Its observations, `frames x observationSize`, row-major.
    pub fn observations(&self, index: usize) -> Result<Float32Array, JsError> {
        Ok(Float32Array::from(&self.demo(index)?.obs[..]))
    }

    /// Its actions, `frames x 2` `[acceleration, steering]`.
    pub fn actions(&self, index: usize) -> Result<Float32Array, JsError> {
        Ok(Float32Array::from(&self.demo(index)?.actions[..]))
    }

    /// SHA-256 over the demonstrations (hex), as the checksum.txt of each dataset in datasets/
    /// records it.
    pub fn checksum(&self) -> String {
        self.inner.checksum()
    }
}

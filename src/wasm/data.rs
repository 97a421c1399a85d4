//! `DemoSet`: demonstrations exported to JavaScript.

use std::sync::Arc;

use js_sys::{Float32Array, Uint32Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::{from_js, js_err, to_js};
use crate::data::demo::from_scene;
use crate::data::label::LabelRules;
use crate::data::ngsim::{read_ngsim, LoadOptions};
use crate::data::synthetic::{generate, SyntheticConfig};
use crate::data::{self, Split};
use crate::sim::road::Road;

/// Options of `DemoSet.fromNgsim`; every field optional.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
struct NgsimOptions {
    location: Option<String>,
    smoothing_frames: usize,
    min_rows: usize,
    road: Road,
    test_share: f64,
    rules: LabelRules,
    name: String,
}

impl Default for NgsimOptions {
    fn default() -> Self {
        let l = LoadOptions::default();
        NgsimOptions {
            location: None,
            smoothing_frames: l.smoothing_frames,
            min_rows: l.min_rows,
            road: l.road,
            test_share: 1.0 / 3.0,
            rules: LabelRules::default(),
            name: "ngsim".into(),
        }
    }
}

fn split_of(s: Option<String>) -> Result<Option<Split>, JsError> {
    match s.as_deref() {
        None => Ok(None),
        Some("train") => Ok(Some(Split::Train)),
        Some("test") => Ok(Some(Split::Test)),
        Some(o) => Err(JsError::new(&format!(
            "split must be \"train\" or \"test\", got \"{o}\""
        ))),
    }
}

/// Labelled demonstrations with their scenes.
#[wasm_bindgen]
pub struct DemoSet {
    pub(crate) inner: Arc<data::DemoSet>,
}

impl DemoSet {
    /// Wrap a core set (Rust side).
    pub fn from_core(inner: data::DemoSet) -> Self {
        DemoSet {
            inner: Arc::new(inner),
        }
    }
    /// The core set (Rust side).
    pub fn core(&self) -> &Arc<data::DemoSet> {
        &self.inner
    }
    fn demo(&self, i: usize) -> Result<&data::Demo, JsError> {
        self.inner.get(i).map_err(js_err)
    }
}

/// Exported to JavaScript.
#[wasm_bindgen]
impl DemoSet {
    /// `DemoSet.synthetic(config?)`: the synthetic I-80 benchmark; `{ seed }` alone builds the
    /// published one (150 demonstrations, 50 per skill). Other fields: `perSkill`, `testPerSkill`,
    /// `densities`, `sceneSeconds`, `maxPerScene`, `maxScenes`, `speedRange`, `road`, `rules`.
    pub fn synthetic(config: JsValue) -> Result<DemoSet, JsError> {
        let config: SyntheticConfig = from_js(config, "DemoSet.synthetic config")?;
        let set = generate(&config, &mut |_, _| {}).map_err(js_err)?;
        Ok(DemoSet::from_core(set))
    }

    /// `DemoSet.fromNgsim(text, options?)`: demonstrations from the text of an NGSIM file (either
    /// form). Options: `location`, `smoothingFrames`, `minRows`, `road`, `testShare`, `rules`, `name`.
    #[wasm_bindgen(js_name = fromNgsim)]
    pub fn from_ngsim(text: &str, options: JsValue) -> Result<DemoSet, JsError> {
        let o: NgsimOptions = from_js(options, "fromNgsim options")?;
        let load = LoadOptions {
            location: o.location,
            smoothing_frames: o.smoothing_frames,
            min_rows: o.min_rows,
            road: o.road,
        };
        let scene = read_ngsim(text, &o.name, &load).map_err(js_err)?;
        let set = from_scene(scene, &o.rules, o.test_share).map_err(js_err)?;
        Ok(DemoSet::from_core(set))
    }

    /// Number of demonstrations.
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> usize {
        self.inner.demos.len()
    }

    /// Number of scenes.
    #[wasm_bindgen(getter, js_name = sceneCount)]
    pub fn scene_count(&self) -> usize {
        self.inner.scenes.len()
    }

    /// Counts per skill `{ left, keep, right }`, of one split ("train" | "test") or all.
    pub fn counts(&self, split: Option<String>) -> Result<JsValue, JsError> {
        to_js(&self.inner.counts(split_of(split)?))
    }

    /// Indices of the demonstrations of a split.
    pub fn indices(&self, split: String) -> Result<Uint32Array, JsError> {
        let s = split_of(Some(split))?.expect("given");
        let v: Vec<u32> = self
            .inner
            .indices(s)
            .into_iter()
            .map(|i| i as u32)
            .collect();
        Ok(Uint32Array::from(&v[..]))
    }

    /// Summary of demonstration `index`: `{ skill, label, split, scene, vehicle, startFrame,
    /// frames, eventFrame }` (label 0 left, 1 keep, 2 right).
    pub fn info(&self, index: usize) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Info<'a> {
            skill: &'a str,
            label: usize,
            split: Split,
            scene: usize,
            vehicle: u32,
            start_frame: u32,
            frames: u32,
            event_frame: Option<u32>,
        }
        let d = self.demo(index)?;
        to_js(&Info {
            skill: d.skill.name(),
            label: d.skill.index(),
            split: d.split,
            scene: d.scene,
            vehicle: d.vehicle,
            start_frame: d.start_frame,
            frames: d.frames,
            event_frame: d.event_frame,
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

    /// SHA-256 over the demonstrations (hex), as the checksum.txt of each dataset in datasets/ records it.
    pub fn checksum(&self) -> String {
        self.inner.checksum()
    }
}

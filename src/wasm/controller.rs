//! `DemoSet.evaluateController`: the rows that learn nothing, and on `i80-intent` their modes.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::convert::{from_js, to_js};
use super::data::DemoSet;
use crate::data::Split;
use crate::eval::modes::{mode_report, ModeReport};
use crate::eval::{evaluate_controller_with, Controller, EvalReport, LabelSource};
use crate::task::HighwayTask;

/// `DemoSet.evaluateController(options)`: which controller, on what.
#[derive(Clone, Debug, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ControllerOptions {
    /// The controller (`"autopilot"` by default).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub controller: Controller,
    /// The intent autopilot's label: `"true"` (default) or `"sampled"` from p(c | s).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub label: LabelSource,
    /// The split (`"test"` by default).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub split: Split,
    /// Episodes, cycling through the split (all of it once by default).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub episodes: Option<usize>,
    /// On `i80-intent`: also measure the controller's modes against the counterfactual experts
    /// on the split's starts in lanes 2-5, with this many deployments per start.
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub modes: Option<usize>,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            controller: Controller::Autopilot,
            label: LabelSource::True,
            split: Split::Test,
            episodes: None,
            modes: None,
        }
    }
}

/// What `DemoSet.evaluateController` returns.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct ControllerEvaluation {
    /// The controller's evaluation, as `Trainer.evaluate` reports a model's.
    pub report: EvalReport,
    /// Its modes, when `modes` was asked for.
    pub modes: Option<ModeReport>,
}

/// Exported to JavaScript.
#[wasm_bindgen]
impl DemoSet {
    /// Evaluate a controller that learns nothing on these driving demonstrations (`options`:
    /// `controller`, `label`, `split`, `episodes`, `modes`): the zero, keep and label-blind
    /// autopilot rows, and on `i80-intent` the intent autopilot with its true or a sampled
    /// label, with its `modeTv` against the counterfactual experts when `modes` is given.
    #[wasm_bindgen(js_name = evaluateController, unchecked_return_type = "ControllerEvaluation")]
    pub fn evaluate_controller(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        let o: ControllerOptions = from_js(options, "evaluateController options")?;
        let set = self.driving("evaluateController (Mini-RTS has its own built-in AIs)")?;
        let task = HighwayTask::new(set.clone())?;
        let report = evaluate_controller_with(&task, o.controller, o.label, o.split, o.episodes)?;
        let modes = match o.modes {
            Some(k) => Some(mode_report(&task, o.controller, o.label, o.split, true, k)?),
            None => None,
        };
        to_js(&ControllerEvaluation { report, modes })
    }
}

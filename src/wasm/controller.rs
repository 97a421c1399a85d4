//! `DemoSet.evaluateController`: the rows that learn nothing, and on `i80-intent` their modes
//! and commanded runs.

use serde::Deserialize;
use wasm_bindgen::prelude::*;

use super::convert::{from_js, to_js};
use super::data::DemoSet;
use crate::data::Split;
use crate::eval::commanded::controller_commanded;
use crate::eval::modes::{measured_episodes, mode_report, Counterfactual};
use crate::eval::phases::phase_report;
use crate::eval::{evaluate_controller_with, Controller, LabelSource};
use crate::task::{EvalTraffic, HighwayTask};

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
    /// On `i80-intent`: command each feasible label from each such start (`controllability`
    /// and the rest of `commanded`; a label-blind controller ignores the command).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub commanded: bool,
    /// On `i80-intent`: selection by phase of the law's p(c | s) and of the hindsight rule.
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub phases: bool,
    /// The other cars: `"replay"` (default) or `"reactive"`.
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub traffic: EvalTraffic,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            controller: Controller::Autopilot,
            label: LabelSource::True,
            split: Split::Test,
            episodes: None,
            modes: None,
            commanded: false,
            phases: false,
            traffic: EvalTraffic::Replay,
        }
    }
}

/// Exported to JavaScript.
#[wasm_bindgen]
impl DemoSet {
    /// Evaluate a controller that learns nothing on these driving demonstrations (`options`:
    /// `controller`, `label`, `split`, `episodes`, `modes`, `commanded`, `phases`, `traffic`): the zero,
    /// keep and label-blind autopilot rows, and on `i80-intent` the intent autopilot with its
    /// true or a sampled label, with its `modes` against the counterfactual experts and its
    /// `commanded` report when asked for, and the phases of the law and the hindsight rule. The
    /// report is `Trainer.evaluate`'s.
    #[wasm_bindgen(js_name = evaluateController, unchecked_return_type = "EvalReport")]
    pub fn evaluate_controller(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsError> {
        let o: ControllerOptions = from_js(options, "evaluateController options")?;
        let set = self.driving("evaluateController (Mini-RTS has its own built-in AIs)")?;
        let task = HighwayTask::new(set.clone())?.with_traffic(o.traffic);
        let mut report =
            evaluate_controller_with(&task, o.controller, o.label, o.split, o.episodes)?;
        if let Some(k) = o.modes {
            report.modes = Some(Box::new(mode_report(
                &task,
                o.controller,
                o.label,
                o.split,
                true,
                k,
            )?));
        }
        if o.commanded {
            let cf = Counterfactual::new(&task, &measured_episodes(&task, o.split, true)?)?;
            report.commanded = Some(Box::new(controller_commanded(&task, &cf, o.controller)?));
        }
        if o.phases {
            let eps = measured_episodes(&task, o.split, true)?;
            report.phases = Some(Box::new(phase_report(&task, o.split, &eps, None)));
        }
        to_js(&report)
    }
}

//! `DemoSet.evaluateController`: the rows that learn nothing, and on `i80-intent` their modes
//! and commanded runs.

use wasm_bindgen::prelude::*;

use super::convert::{from_js, to_js};
use super::data::DemoSet;
use crate::eval::controller_report::ControllerOptions;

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
        to_js(&o.evaluate(set)?)
    }
}

//! A controller that learns nothing, evaluated as one report: its metrics and, on `i80-intent`,
//! its modes against the counterfactual experts, its commanded runs and the phases of the law,
//! as `eval --controller` (the CLI) and `DemoSet.evaluateController` (the package) ask for them.

use std::sync::Arc;

use serde::Deserialize;

use super::commanded::controller_commanded;
use super::evaluate::evaluate_controller_with;
use super::metrics::EvalReport;
use super::modes::{measured_episodes, mode_report, Counterfactual};
use super::phases::phase_report;
use super::tasks::AnyDemos;
use super::{Controller, LabelSource};
use crate::data::{DemoSet, Split};
use crate::error::Result;
use crate::task::{EvalTraffic, HighwayTask};

/// Which controller, on what (`DemoSet.evaluateController`'s options, `eval --controller`'s).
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

impl ControllerOptions {
    /// [`ControllerOptions::evaluate`] on demonstrations of either task, as an edge loads them:
    /// the controllers drive, so Mini-RTS games are refused.
    ///
    /// # Errors
    /// [`crate::Error::Config`] for Mini-RTS demonstrations; otherwise as
    /// [`ControllerOptions::evaluate`].
    pub fn evaluate_any(&self, demos: &AnyDemos) -> Result<EvalReport> {
        self.evaluate(demos.driving(
            "a controller's evaluation (the expert, the autopilots; on Mini-RTS the rows that \
             learn nothing are the built-in and scripted players of `rts play`, and eval needs \
             --model)",
        )?)
    }

    /// The controller's report on the driving demonstrations `set`: the metrics, and the modes,
    /// commanded runs and phases where these options ask for them.
    ///
    /// # Errors
    /// [`crate::Error::Config`] for a bad episode count, [`crate::Error::Data`] for the intent
    /// autopilot, the modes, the commanded runs or the phases on a set without an intent law.
    pub fn evaluate(&self, set: &Arc<DemoSet>) -> Result<EvalReport> {
        let task = HighwayTask::new(set.clone())?.with_traffic(self.traffic);
        let (c, label, split) = (self.controller, self.label, self.split);
        let mut report = evaluate_controller_with(&task, c, label, split, self.episodes)?;
        if let Some(k) = self.modes {
            report.modes = Some(Box::new(mode_report(&task, c, label, split, true, k)?));
        }
        if self.commanded {
            let cf = Counterfactual::new(&task, &measured_episodes(&task, split, true)?)?;
            report.commanded = Some(Box::new(controller_commanded(&task, &cf, c)?));
        }
        if self.phases {
            let eps = measured_episodes(&task, split, true)?;
            report.phases = Some(Box::new(phase_report(&task, split, &eps, None)));
        }
        Ok(report)
    }
}

//! Evaluation behind the task: [`Measured`] says how a model is measured on a task and what it
//! reports (one report type per task, chosen by the task), from one [`EvalOptions`] for every
//! task; [`Summary`] is what a report reduces to on a learning curve.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::evaluate::{evaluate_agent, evaluate_traced, Drive, Trace};
use super::metrics::EvalReport;
use super::rts::{evaluate_rts, RtsDrive, RtsEvaluation, TEST_SEED, VALIDATION_SEED};
use crate::algo::Agent;
use crate::data::Split;
use crate::error::{Error, Result};
use crate::task::{HighwayTask, RtsTask, Task};

/// Mini-RTS games per built-in AI of an evaluation that names no number.
pub const RTS_DEFAULT_GAMES: usize = 100;

/// How a model is evaluated, on either task (`Trainer.evaluate` in JS, `triple-gail eval`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct EvalOptions {
    /// The split (test by default). Driving evaluates the split's demonstrations; Mini-RTS plays
    /// fresh games of the split's match seed (test 1, validation 2; it has no training games).
    pub split: Option<Split>,
    /// Driving: episodes, cycling through the split's demonstrations (all of them once by
    /// default). Mini-RTS: games per built-in AI ([`RTS_DEFAULT_GAMES`] by default).
    pub episodes: Option<usize>,
    /// Drive the generator with each episode's true label (the paper's "+label" rows).
    pub demo_labels: bool,
    /// Act with the mean of the marginal policy sum_c C(c|s) pi(a|s,c) (driving only).
    pub mixture: bool,
}

impl EvalOptions {
    /// The split, test by default.
    pub fn split(&self) -> Split {
        self.split.unwrap_or(Split::Test)
    }

    /// The driving deployment these options ask for.
    ///
    /// # Errors
    /// [`Error::Config`] when both `demoLabels` and `mixture` are set.
    pub fn drive(&self) -> Result<Drive> {
        match (self.demo_labels, self.mixture) {
            (true, true) => Err(Error::config(
                "demoLabels and mixture",
                "exclude each other",
            )),
            (true, false) => Ok(Drive::DemoLabel),
            (false, true) => Ok(Drive::Mixture),
            (false, false) => Ok(Drive::Selector),
        }
    }
}

/// What a report of a task reduces to on a learning curve.
pub trait Summary {
    /// The task's success measure (driving: skill success; Mini-RTS: mean win rate).
    fn skill_success(&self) -> f64;
    /// Per-step selection accuracy (what a model without a selector reports is dropped from
    /// curves).
    fn selection_accuracy(&self) -> Option<f64>;
}

impl Summary for EvalReport {
    fn skill_success(&self) -> f64 {
        self.skill_success_rate
    }
    fn selection_accuracy(&self) -> Option<f64> {
        self.selection_accuracy
    }
}

impl Summary for RtsEvaluation {
    fn skill_success(&self) -> f64 {
        (self.vs_simple.report.win_rate + self.vs_hit_n_run.report.win_rate) / 2.0
    }
    fn selection_accuracy(&self) -> Option<f64> {
        Some((self.vs_simple.selection_accuracy + self.vs_hit_n_run.selection_accuracy) / 2.0)
    }
}

/// A task's evaluation: how a model is measured on it, and its report.
pub trait Measured: Task + Clone {
    /// What an evaluation reports.
    type Report: Summary + Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned;

    /// Evaluate `agent` as `options` say.
    ///
    /// # Errors
    /// [`Error::Config`] for options the task cannot honour or a model of another task.
    fn measure(&self, agent: &Agent, options: &EvalOptions) -> Result<Self::Report> {
        Ok(self.measure_traced(agent, options, false)?.0)
    }

    /// [`Measured::measure`], with the episodes traced for figures where `traced` and the task
    /// has them.
    ///
    /// # Errors
    /// As [`Measured::measure`].
    fn measure_traced(
        &self,
        agent: &Agent,
        options: &EvalOptions,
        traced: bool,
    ) -> Result<(Self::Report, Option<Vec<Trace>>)>;
}

impl Measured for HighwayTask {
    type Report = EvalReport;

    fn measure_traced(
        &self,
        agent: &Agent,
        o: &EvalOptions,
        traced: bool,
    ) -> Result<(EvalReport, Option<Vec<Trace>>)> {
        let drive = o.drive()?;
        if traced {
            let (r, t) = evaluate_traced(agent, self, o.split(), o.episodes, drive)?;
            Ok((r, Some(t)))
        } else {
            Ok((
                evaluate_agent(agent, self, o.split(), o.episodes, drive)?,
                None,
            ))
        }
    }
}

impl Measured for RtsTask {
    type Report = RtsEvaluation;

    fn measure_traced(
        &self,
        agent: &Agent,
        o: &EvalOptions,
        _traced: bool,
    ) -> Result<(RtsEvaluation, Option<Vec<Trace>>)> {
        let seed =
            match o.split() {
                Split::Test => TEST_SEED,
                Split::Validation => VALIDATION_SEED,
                Split::Train => return Err(Error::config(
                    "split",
                    "must be test or validation on Mini-RTS (it plays fresh games of their seeds)",
                )),
            };
        let drive =
            match o.drive()? {
                Drive::Selector => RtsDrive::Selector,
                Drive::DemoLabel => RtsDrive::TrueLabel,
                Drive::Mixture => return Err(Error::config(
                    "mixture",
                    "is a driving deployment (Mini-RTS plays the selector's label or the true one)",
                )),
            };
        let games = o.episodes.unwrap_or(RTS_DEFAULT_GAMES);
        Ok((evaluate_rts(agent, games, seed, drive)?, None))
    }
}

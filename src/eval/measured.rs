//! Evaluation behind the task: [`Measured`] says how a model is measured on a task and what it
//! reports (one report type per task, chosen by the task), from one [`EvalOptions`] for every
//! task; [`Summary`] is what a report reduces to on a learning curve.

use std::collections::BTreeMap;

use serde::de::DeserializeOwned;
use serde::Serialize;

use super::commanded::commanded_report;
use super::commanded_traces::commanded_traces;
use super::deploy::{deploy, Deployment, Drive};
use super::deployments::{
    intent_deployment, DeploymentKey, EXPERIMENT_MODES, INTENT_DEPLOYMENTS, NO_HYSTERESIS,
};
use super::evaluate::{evaluate_deployed, traces, Trace};
use super::metrics::{episode_scores, EvalReport};
use super::modes::{measured_episodes, modes, Counterfactual};
use super::phases::phase_report;
use super::rts::{evaluate_rts, match_seed, RtsDrive, RtsEvaluation};
use crate::algo::Agent;
use crate::choice::Choice;
use crate::error::{Error, Result};
use crate::task::rts::RtsInput;
use crate::task::EvalTraffic;
use crate::task::{HighwayTask, RtsTask, Task};

use super::options::{EvalOptions, RTS_DEFAULT_GAMES};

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

    /// The deployments an experiment's run measures beside its test evaluation, by name (none
    /// by default; on `i80-intent` see [`super::deployments::INTENT_DEPLOYMENTS`]).
    ///
    /// # Errors
    /// As [`Measured::measure`].
    fn deployments(&self, _agent: &Agent) -> Result<BTreeMap<DeploymentKey, Self::Report>> {
        Ok(BTreeMap::new())
    }

    /// For a figure: per label, the test episodes of `agent` commanded that label from the
    /// benchmark's starts where it is feasible (`i80-intent` and a conditioned generator; none
    /// otherwise), at most [`COMMANDED_TRACES`](super::commanded_traces::COMMANDED_TRACES) a label, every fourth point.
    ///
    /// # Errors
    /// As [`Measured::measure`].
    fn commanded_traces(&self, _agent: &Agent) -> Result<Option<Vec<Vec<Trace>>>> {
        Ok(None)
    }

    /// The number of history features of the task's states, where it has them (driving).
    fn history_lags(&self) -> Option<usize> {
        None
    }

    /// The same task with only the first `lags` of its history features (driving).
    ///
    /// # Errors
    /// [`Error::Config`] on a task without history features or with fewer.
    fn with_history(&self, lags: usize) -> Result<Self> {
        let _ = lags;
        Err(Error::config(
            "history",
            "applies to driving, whose states carry history features",
        ))
    }

    /// The same task with the onset head (driving on `i80-intent`), with the lane-change
    /// primitive if `primitive`.
    ///
    /// # Errors
    /// [`Error::Config`] on a task without one; as the task for demonstrations that do not
    /// record the experts' decisions.
    fn with_onset(&self, primitive: bool) -> Result<Self> {
        let _ = primitive;
        Err(Error::config(
            "variant",
            "the onset head applies to driving on i80-intent",
        ))
    }

    /// The same task with another policy head and state memory (Mini-RTS).
    ///
    /// # Errors
    /// [`Error::Config`] on any other task.
    fn with_rts_input(&self, input: RtsInput) -> Result<Self> {
        let _ = input;
        Err(Error::config(
            "variant",
            "the policy head and memory choices apply to Mini-RTS",
        ))
    }
}

impl Measured for HighwayTask {
    type Report = EvalReport;

    fn measure_traced(
        &self,
        agent: &Agent,
        o: &EvalOptions,
        traced: bool,
    ) -> Result<(EvalReport, Option<Vec<Trace>>)> {
        let task = self.clone().with_traffic(o.traffic).with_law(o.law)?;
        let d = Deployment {
            drive: o.drive()?,
            sample_actions: o.sample_actions,
            draw: 1,
            command: None,
        };
        let (mut report, deployed) = evaluate_deployed(agent, &task, o.split(), o.episodes, &d)?;
        if o.per_episode {
            report.per_episode = Some(episode_scores(&task, &deployed.results));
        }
        if o.intent_measures() {
            intent_measures(agent, &task, o, &d, &mut report)?;
        }
        if agent.has_onset() {
            report.onset = Some(super::onset::onset_diagnostics(agent, &task, o.split())?);
        }
        Ok((report, traced.then(|| traces(&deployed))))
    }

    fn deployments(&self, agent: &Agent) -> Result<BTreeMap<DeploymentKey, EvalReport>> {
        let mut out = BTreeMap::new();
        if agent.has_selector() {
            // the deployment rule's ablation: the selector's raw argmax at every step
            let o = EvalOptions {
                per_episode: true,
                modes: self
                    .demos()
                    .intent_law
                    .is_some()
                    .then_some(EXPERIMENT_MODES),
                ..Default::default()
            };
            out.insert(NO_HYSTERESIS, self.measure(&agent.with_hysteresis(1), &o)?);
        }
        if self.demos().intent_law.is_none() {
            return Ok(out);
        }
        for key in INTENT_DEPLOYMENTS {
            if let Some(o) = intent_deployment(key, agent) {
                out.insert(key, self.measure(agent, &o)?);
            }
        }
        Ok(out)
    }

    fn commanded_traces(&self, agent: &Agent) -> Result<Option<Vec<Vec<Trace>>>> {
        commanded_traces(self, agent)
    }

    fn history_lags(&self) -> Option<usize> {
        Some(self.history())
    }

    fn with_history(&self, lags: usize) -> Result<Self> {
        self.clone().with_history(lags)
    }

    fn with_onset(&self, primitive: bool) -> Result<Self> {
        if primitive {
            self.clone().with_primitive()
        } else {
            self.clone().with_onset()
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
        let seed = match_seed(o.split())?;
        let law = o.law.is_some();
        if o.sample_actions || o.traffic != EvalTraffic::Replay || o.intent_measures() || law {
            return Err(Error::config(
                "sampleActions, traffic, law, modes, commanded and phases",
                "are driving options (Mini-RTS plays the selector's label or the true one)",
            ));
        }
        let drive = match o.drive()? {
            Drive::Selector => RtsDrive::Selector,
            Drive::DemoLabel => RtsDrive::TrueLabel,
            d => {
                return Err(Error::config(
                    "deploy",
                    format!(
                        "'{}' is a driving deployment (Mini-RTS plays the selector's label or the true one)",
                        d.name()
                    ),
                ))
            }
        };
        let games = o.episodes.unwrap_or(RTS_DEFAULT_GAMES);
        let mut e = evaluate_rts(agent, games, seed, drive)?;
        if drive == RtsDrive::Selector {
            e.demo_selection = super::rts_selection::demo_selection(agent, self, o.split())?;
        }
        if drive == RtsDrive::TrueLabel || !agent.is_conditioned() {
            e.flag_accuracy = Some(super::rts_selection::flag_accuracy(agent, self, o.split())?);
        }
        Ok((e, None))
    }

    fn with_rts_input(&self, input: RtsInput) -> Result<Self> {
        Ok(self.with(input))
    }
}

/// The `i80-intent` measures `o` asks for, of `agent` deployed as `d`, into `report`: on the
/// split's starts in lanes 2-5 (the first `o.episodes` of them, if given).
fn intent_measures(
    agent: &Agent,
    task: &HighwayTask,
    o: &EvalOptions,
    d: &Deployment,
    report: &mut EvalReport,
) -> Result<()> {
    let split = o.split();
    let mut eps = measured_episodes(task, split, true)?;
    if let Some(n) = o.episodes {
        eps.truncate(n.max(1));
    }
    if o.phases && !agent.has_selector() {
        return Err(Error::config(
            "phases",
            "scores a selector; this model has none (gail, bc)",
        ));
    }
    // the counterfactual experts (three runs from every start) only where a measure reads them
    let cf = if o.modes.is_some() || o.commanded {
        Some(Counterfactual::new(task, &eps)?)
    } else {
        None
    };
    if let (Some(k), Some(cf)) = (o.modes, &cf) {
        let m = modes(cf, k, d.is_stochastic(), |draw, eps| {
            Ok(deploy(agent, task, eps, &Deployment { draw, ..*d })?.results)
        })?;
        report.modes = Some(Box::new(m));
    }
    if let Some(cf) = cf.as_ref().filter(|_| o.commanded) {
        let c = commanded_report(task, cf, |c, eps| {
            let run = Deployment {
                command: Some(c),
                ..*d
            };
            Ok(deploy(agent, task, eps, &run)?.results)
        })?;
        report.commanded = Some(Box::new(c));
    }
    if o.phases {
        let closed = deploy(agent, task, &eps, d)?;
        report.phases = Some(Box::new(phase_report(
            task,
            split,
            &eps,
            Some((agent, &closed)),
        )));
    }
    Ok(())
}

//! The tasks by kind: the one place that knows which tasks exist. The edges (the wasm boundary,
//! the CLI) hold an [`AnyDemos`] and an [`AnyTrainer`] and never branch on the task; each task's
//! evaluation sits behind [`Measured`] (`eval::measured`), and `experiment::grid::run` is the one
//! experiment runner of Tables I-III (its runs of either task are `experiment::tasks::AnyRun`).
//!
//! A new task implements `Task` (in `task/`) and `Measured`, and is registered once: a variant
//! of [`crate::task::TaskKind`], then of [`AnyDemos`], [`AnyTrainer`] and [`AnyReport`] in this
//! file, and of `AnyRun` in `experiment::tasks`.

use std::sync::Arc;

use serde::Serialize;

use super::measured::Measured;
use super::metrics::EvalReport;
use super::options::EvalOptions;
use super::rts::RtsEvaluation;
use crate::algo::checkpoint::ModelFile;
use crate::algo::{Agent, IterationMetrics, TrainConfig, Trainer};
use crate::data::benchmark;
use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};
use crate::data::synthetic::{generate, SyntheticConfig};
use crate::data::{DemoSet, Split};
use crate::error::{Error, Result};
use crate::nn::Compute;
use crate::task::rts::RtsInput;
use crate::task::{HighwayTask, RtsTask, Task, TaskKind};

/// A task's demonstrations, whichever the task.
#[derive(Clone, Debug)]
pub enum AnyDemos {
    /// Driving demonstrations with their scenes.
    Driving(Arc<DemoSet>),
    /// The Mini-RTS experts' games.
    Rts(Arc<RtsDemoSet>),
}

/// Run `$e` with `$t` bound to the value of either task held by the `Any*` enum `$v`.
macro_rules! each {
    ($any:ident, $v:expr, $t:ident => $e:expr) => {
        match $v {
            $any::Driving($t) => $e,
            $any::Rts($t) => $e,
        }
    };
}

impl AnyDemos {
    /// The default demonstrations of `kind` with `seed`: the synthetic I-80 benchmark, or the
    /// Mini-RTS experts' games.
    ///
    /// # Errors
    /// [`Error::Config`] for an invalid default config (none is).
    pub fn generate(kind: TaskKind, seed: u64) -> Result<Self> {
        Ok(match kind {
            TaskKind::Driving => AnyDemos::Driving(Arc::new(generate(
                &SyntheticConfig {
                    seed,
                    ..Default::default()
                },
                &mut |_, _| {},
            )?)),
            TaskKind::Rts => AnyDemos::Rts(Arc::new(RtsDemoSet::generate(&RtsDemoConfig {
                seed,
                ..Default::default()
            })?)),
        })
    }

    /// The demonstrations of `kind` a folder records (`data::benchmark`), checksum-checked.
    ///
    /// # Errors
    /// As [`benchmark::read`] and [`benchmark::read_rts`].
    pub fn read(kind: TaskKind, dir: &std::path::Path) -> Result<Self> {
        Ok(match kind {
            TaskKind::Driving => AnyDemos::Driving(Arc::new(benchmark::read(dir)?)),
            TaskKind::Rts => AnyDemos::Rts(Arc::new(benchmark::read_rts(dir)?)),
        })
    }

    /// Their task.
    pub fn kind(&self) -> TaskKind {
        match self {
            AnyDemos::Driving(_) => TaskKind::Driving,
            AnyDemos::Rts(_) => TaskKind::Rts,
        }
    }

    /// Number of demonstrations (Mini-RTS: games).
    pub fn len(&self) -> usize {
        each!(AnyDemos, self, s => s.demos.len())
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// SHA-256 over the demonstrations (hex), as a dataset's checksum.txt records it.
    pub fn checksum(&self) -> String {
        each!(AnyDemos, self, s => s.checksum())
    }

    /// The driving set.
    ///
    /// # Errors
    /// [`Error::Config`] for Mini-RTS demonstrations, naming `what` needs driving ones.
    pub fn driving(&self, what: &str) -> Result<&Arc<DemoSet>> {
        match self {
            AnyDemos::Driving(s) => Ok(s),
            AnyDemos::Rts(_) => Err(Error::config(
                what,
                "needs driving demonstrations, not Mini-RTS games",
            )),
        }
    }

    /// `agent` evaluated on their task as `options` say.
    ///
    /// # Errors
    /// As [`Measured::measure`].
    pub fn evaluate(&self, agent: &Agent, options: &EvalOptions) -> Result<AnyReport> {
        Ok(match self {
            AnyDemos::Driving(s) => AnyReport::Driving(
                // the task as the model was trained on it (its head and its states)
                HighwayTask::new(s.clone())?
                    .for_spec(agent.spec())?
                    .measure(agent, options)?,
            ),
            AnyDemos::Rts(s) => AnyReport::Rts(
                // the task as the model was trained on it (its head and its states)
                RtsTask::with_input(s.clone(), RtsInput::of_spec(agent.spec()))
                    .measure(agent, options)?,
            ),
        })
    }

    /// The Mini-RTS games.
    ///
    /// # Errors
    /// [`Error::Config`] for driving demonstrations, naming `what` needs Mini-RTS games.
    pub fn rts(&self, what: &str) -> Result<&Arc<RtsDemoSet>> {
        match self {
            AnyDemos::Rts(s) => Ok(s),
            AnyDemos::Driving(_) => Err(Error::config(
                what,
                "needs Mini-RTS games (DemoSet.minirts, `rts demos`), not driving demonstrations",
            )),
        }
    }
}

/// What a trainer's task is made with besides its demonstrations: Mini-RTS's policy head and
/// memory, and driving's onset head.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TaskOptions {
    /// Mini-RTS: the head and the state's memory.
    pub rts: RtsInput,
    /// Driving: the onset head (`HighwayTask::with_onset`).
    pub onset: bool,
    /// Driving: the onset head with the lane-change primitive (`HighwayTask::with_primitive`;
    /// implies `onset`).
    pub primitive: bool,
}

/// Mini-RTS games per built-in AI of [`AnyTrainer::run_end_options`].
pub const RUN_END_GAMES: usize = 50;
/// `i80-intent` test episodes of [`AnyTrainer::run_end_options`].
pub const RUN_END_EPISODES: usize = 60;

/// A short run's closing evaluation ([`AnyTrainer::evaluate_run_end`]): the split it read and
/// the report.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct RunEnd {
    /// The split evaluated.
    pub split: Split,
    /// The report (`EvalReport` for driving, `RtsEvaluation` for Mini-RTS).
    pub report: AnyReport,
    /// Mini-RTS: the matched experts' win rates on the same games, `[against SIMPLE, against
    /// HIT_N_RUN]`, deciding as often as the model (`eval::rts::matched_experts`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub experts: Option<[f64; 2]>,
}

/// A trainer of either task.
pub enum AnyTrainer {
    /// On driving demonstrations.
    Driving(Box<Trainer<HighwayTask>>),
    /// On the Mini-RTS games.
    Rts(Box<Trainer<RtsTask>>),
}

/// A report of either task.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(untagged)]
pub enum AnyReport {
    /// Driving.
    Driving(EvalReport),
    /// Mini-RTS.
    Rts(RtsEvaluation),
}

impl crate::algo::Iterate for AnyTrainer {
    fn iterate(&mut self) -> Result<IterationMetrics> {
        AnyTrainer::iterate(self)
    }
    fn iteration(&self) -> usize {
        AnyTrainer::iteration(self)
    }
}

impl AnyTrainer {
    /// A fresh trainer on `demos`, its networks on `compute`, with the task's `options`.
    ///
    /// # Errors
    /// [`Error::Config`] for an invalid config or compute; [`Error::Data`] for the onset head
    /// on demonstrations that do not record the experts' decisions.
    pub fn new(
        demos: &AnyDemos,
        config: TrainConfig,
        compute: Compute,
        options: TaskOptions,
    ) -> Result<Self> {
        Ok(match demos {
            AnyDemos::Driving(s) => {
                let task = HighwayTask::new(s.clone())?;
                let task = if options.primitive {
                    task.with_primitive()?
                } else if options.onset {
                    task.with_onset()?
                } else {
                    task
                };
                AnyTrainer::Driving(Box::new(Trainer::new_on(task, config, compute)?))
            }
            AnyDemos::Rts(s) => {
                options.rts.validate()?;
                AnyTrainer::Rts(Box::new(Trainer::new_on(
                    RtsTask::with_input(s.clone(), options.rts),
                    config,
                    compute,
                )?))
            }
        })
    }

    /// A trainer restored from a model file for the same demonstrations.
    ///
    /// # Errors
    /// [`Error::Model`] for bytes that are not a model file of these demonstrations' task.
    pub fn load(demos: &AnyDemos, bytes: &[u8], compute: Compute) -> Result<Self> {
        Ok(match demos {
            AnyDemos::Driving(s) => AnyTrainer::Driving(Box::new(Trainer::load_on(
                HighwayTask::new(s.clone())?.for_spec(&ModelFile::read(bytes)?.header.spec)?,
                bytes,
                compute,
            )?)),
            AnyDemos::Rts(s) => AnyTrainer::Rts(Box::new(Trainer::load_on(
                RtsTask::with_input(
                    s.clone(),
                    RtsInput::of_spec(&ModelFile::read(bytes)?.header.spec),
                ),
                bytes,
                compute,
            )?)),
        })
    }

    /// Its task.
    pub fn kind(&self) -> TaskKind {
        match self {
            AnyTrainer::Driving(_) => TaskKind::Driving,
            AnyTrainer::Rts(_) => TaskKind::Rts,
        }
    }

    /// One iteration of Algorithm 1.
    ///
    /// # Errors
    /// [`Error::Numeric`] naming the iteration for a non-finite value.
    pub fn iterate(&mut self) -> Result<IterationMetrics> {
        each!(AnyTrainer, self, t => t.iterate())
    }

    /// The current model, evaluated as `options` say.
    ///
    /// # Errors
    /// As [`Measured::measure`].
    pub fn evaluate(&self, options: &EvalOptions) -> Result<AnyReport> {
        Ok(match self {
            AnyTrainer::Driving(t) => AnyReport::Driving(t.task().measure(&t.agent(), options)?),
            AnyTrainer::Rts(t) => AnyReport::Rts(t.task().measure(&t.agent(), options)?),
        })
    }

    /// The evaluation a short run ends with (the page's, after its last iteration): on
    /// Mini-RTS [`RUN_END_GAMES`] validation games against each built-in AI; on a set with an
    /// intent law the first [`RUN_END_EPISODES`] test episodes with the executed skills against
    /// the experts' (`modes`, one deployment per start) and every feasible label commanded from
    /// each start (`commanded`: how far a command is obeyed); on other driving sets the test split,
    /// or the training split of a set without test demonstrations (a recorded drive).
    pub fn run_end_options(&self) -> EvalOptions {
        match self {
            AnyTrainer::Rts(_) => EvalOptions {
                split: Some(Split::Validation),
                episodes: Some(RUN_END_GAMES),
                ..Default::default()
            },
            AnyTrainer::Driving(t) if t.task().demos().intent_law.is_some() => EvalOptions {
                split: Some(Split::Test),
                episodes: Some(RUN_END_EPISODES),
                modes: Some(1),
                commanded: true,
                ..Default::default()
            },
            AnyTrainer::Driving(t) => {
                let none = t.task().episodes(Split::Test).is_empty();
                EvalOptions {
                    split: Some(if none { Split::Train } else { Split::Test }),
                    ..Default::default()
                }
            }
        }
    }

    /// [`AnyTrainer::run_end_options`]' evaluation of the current model, with its split (and on
    /// Mini-RTS the matched experts' win rates on the same games).
    ///
    /// # Errors
    /// As [`AnyTrainer::evaluate`].
    pub fn evaluate_run_end(&self) -> Result<RunEnd> {
        let options = self.run_end_options();
        let experts = match self {
            AnyTrainer::Rts(_) => {
                let seed = super::rts::match_seed(options.split())?;
                Some(super::rts::matched_experts(RUN_END_GAMES, seed)?)
            }
            AnyTrainer::Driving(_) => None,
        };
        Ok(RunEnd {
            split: options.split(),
            report: self.evaluate(&options)?,
            experts,
        })
    }

    /// The reference lines of the live charts: what learns nothing on the trainer's validation
    /// data (`eval::references`).
    ///
    /// # Errors
    /// As the Mini-RTS games' replay.
    pub fn references(&self) -> Result<Vec<super::references::Reference>> {
        Ok(match self {
            AnyTrainer::Driving(t) => super::references::driving_references(t.task()),
            AnyTrainer::Rts(t) => super::references::rts_references(t.task())?,
        })
    }

    /// The current model, frozen.
    pub fn agent(&self) -> Agent {
        each!(AnyTrainer, self, t => t.agent())
    }

    /// The model file.
    ///
    /// # Errors
    /// [`Error::Model`] if a network cannot be serialised.
    pub fn save(&self) -> Result<Vec<u8>> {
        each!(AnyTrainer, self, t => t.save())
    }

    /// The full configuration.
    pub fn config(&self) -> &TrainConfig {
        each!(AnyTrainer, self, t => t.config())
    }

    /// Iterations done.
    pub fn iteration(&self) -> usize {
        each!(AnyTrainer, self, t => t.iteration())
    }

    /// Where the networks run.
    pub fn compute(&self) -> Compute {
        each!(AnyTrainer, self, t => t.compute())
    }

    /// Length of a state.
    pub fn state_size(&self) -> usize {
        each!(AnyTrainer, self, t => t.spec().state_size)
    }
}

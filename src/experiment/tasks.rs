//! The grid's runs of either task: [`AnyRun`], and [`AnyDemos::run`], one grid run on a set of
//! demonstrations of any kind.

use serde::Serialize;

use super::grid::{run, GridSettings, Run, RunOptions, Variant};
use crate::error::{Error, Result};
use crate::eval::metrics::EvalReport;
use crate::eval::rts::RtsEvaluation;
use crate::eval::tasks::AnyDemos;
use crate::task::{HighwayTask, RtsTask};

impl AnyDemos {
    /// Refuse, before any run starts, the `games` a grid run on them cannot play: on Mini-RTS at
    /// least one test game per AI (driving runs read no game count).
    ///
    /// # Errors
    /// [`Error::Config`] naming `--games`.
    pub fn check_games(&self, games: usize) -> Result<()> {
        match self {
            AnyDemos::Rts(_) if games == 0 => Err(Error::config("--games", "must be at least 1")),
            _ => Ok(()),
        }
    }

    /// Train and evaluate one grid run on them (see [`run`]): on driving, the whole test split
    /// (its episodes traced where `traces`); on Mini-RTS, `games` test games per AI and a tenth
    /// of them (at least 50) of validation games for each learning-curve point.
    ///
    /// # Errors
    /// As [`run`].
    pub fn run(
        &self,
        grid: &GridSettings,
        variant: &Variant,
        seed: u64,
        games: usize,
        traces: bool,
    ) -> Result<AnyRun> {
        Ok(match self {
            AnyDemos::Driving(s) => {
                let o = RunOptions {
                    traces,
                    ..Default::default()
                };
                AnyRun::Driving(run(&HighwayTask::new(s.clone())?, grid, variant, seed, &o)?)
            }
            AnyDemos::Rts(s) => {
                let o = RunOptions {
                    test_episodes: Some(games),
                    curve_episodes: Some((games / 10).max(50)),
                    traces: false,
                };
                AnyRun::Rts(run(&RtsTask::new(s.clone()), grid, variant, seed, &o)?)
            }
        })
    }
}

/// A run of either task, as its JSON file holds it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AnyRun {
    /// Driving (Tables I and II).
    Driving(Run<EvalReport>),
    /// Mini-RTS (Table III).
    Rts(Run<RtsEvaluation>),
}

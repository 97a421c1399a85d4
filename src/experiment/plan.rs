//! What an experiment's grid runs on a set of demonstrations: by default the task's own
//! variants, on driving only those the benchmark can hold, and the folder made ready for it.

use std::path::PathBuf;

use super::folder::{BenchmarkRecord, ExperimentDir};
use super::grid::{variants, ABSORBING};
use super::records::baselines;
use super::rts::{scripted_rows, RTS_VARIANTS};
use crate::error::Result;
use crate::eval::tasks::AnyDemos;
use crate::task::{history_size, HighwayTask};

/// The variants a grid on `demos` runs when none are named: on Mini-RTS Table III's
/// ([`RTS_VARIANTS`]); on driving every driving variant (not DAC's absorbing states, which
/// `termination.md` measures apart), those that cut the history only where the benchmark has
/// more, the onset head only where the demonstrations record the experts' decisions.
pub fn default_variants(demos: &AnyDemos) -> Vec<String> {
    match demos {
        AnyDemos::Rts(_) => RTS_VARIANTS.iter().map(|v| v.to_string()).collect(),
        AnyDemos::Driving(set) => {
            let lags = history_size(set);
            let decisions = set.demos.iter().all(|d| d.intent.is_some());
            variants()
                .into_iter()
                .filter(|v| v.name != ABSORBING && v.rts.is_none())
                .filter(|v| v.history.is_none_or(|h| h < lags) && (decisions || !v.onset))
                .map(|v| v.name.to_string())
                .collect()
        }
    }
}

/// Make the folder `dir` ready for a grid on `demos`: its directories, the rows that learn
/// nothing written once (driving's `baselines.json`, Mini-RTS's `scripted.json` of `games`
/// games per AI over `seeds` seeds), and for driving the benchmark shared as bytes, whose
/// directory it returns (the runs read it instead of rebuilding the benchmark).
///
/// # Errors
/// [`crate::Error::File`] if the folder cannot be written; as the rows' evaluations.
pub fn prepare(
    dir: &ExperimentDir,
    demos: &AnyDemos,
    (games, seeds): (usize, u64),
) -> Result<Option<PathBuf>> {
    dir.create()?;
    match demos {
        AnyDemos::Rts(_) => {
            let f = dir.file("scripted.json");
            if !f.exists() {
                dir.write_json(&f, &scripted_rows(games, seeds)?)?;
            }
            Ok(None)
        }
        AnyDemos::Driving(set) => {
            let shared = dir.share_benchmark(set)?;
            dir.write_json(&dir.file("benchmark.json"), &BenchmarkRecord::of(set))?;
            let f = dir.file("baselines.json");
            if !f.exists() {
                dir.write_json(&f, &baselines(&HighwayTask::new(set.clone())?)?)?;
            }
            Ok(Some(shared))
        }
    }
}

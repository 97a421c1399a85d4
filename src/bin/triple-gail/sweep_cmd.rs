//! `sweep`: the beta sweep's table and figure from experiment directories.

use std::path::Path;

use triple_gail::experiment::records::{Baselines, RunRecord};
use triple_gail::report::sweep::{sweep_figure, sweep_table, SweepPoint};
use triple_gail::{Error, Result};

use crate::experiment_cmd::read_runs;

/// Read every `LABEL=DIR` (its runs of seeds 1..=`seeds` and its rows that learn nothing) and
/// write `out/beta-sweep.md` and `out/beta-sweep.svg`.
pub fn sweep(points: &[String], seeds: u64, out: &Path) -> Result<()> {
    let mut read = Vec::new();
    for p in points {
        let (label, dir) = p
            .split_once('=')
            .ok_or_else(|| Error::config("sweep", format!("a point is LABEL=DIR, got \"{p}\"")))?;
        let dir = Path::new(dir);
        let runs: Vec<RunRecord> = read_runs(dir)?
            .into_iter()
            .filter(|r: &RunRecord| r.seed <= seeds)
            .collect();
        if runs.is_empty() {
            return Err(Error::Data(format!(
                "{}: no runs of seeds 1..={seeds}",
                dir.display()
            )));
        }
        let file = dir.join("baselines.json");
        let text = std::fs::read_to_string(&file).map_err(|e| Error::file(&file, e))?;
        let base: Baselines = serde_json::from_str(&text)
            .map_err(|e| Error::Data(format!("{}: {e}", file.display())))?;
        read.push(SweepPoint {
            label: label.to_string(),
            runs,
            base,
        });
    }
    std::fs::create_dir_all(out).map_err(|e| Error::file(out, e))?;
    let table = sweep_table(&read);
    for (name, text) in [
        ("beta-sweep.md", table.clone()),
        ("beta-sweep.svg", sweep_figure(&read)),
    ] {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| Error::file(&p, e))?;
    }
    println!("{table}");
    Ok(())
}

//! `sweep`: the beta sweep's table and figure from experiment directories.

use std::path::Path;

use triple_gail::experiment::folder::ExperimentDir;
use triple_gail::report::sweep::{sweep_figure, sweep_table, SweepPoint};
use triple_gail::{Error, Result};

/// Read every point, `DIR` (labelled by the beta its folder records) or `LABEL=DIR` (its
/// runs of seeds 1..=`seeds` and its rows that learn nothing), and write `out/beta-sweep.md`
/// and `out/beta-sweep.svg`.
pub fn sweep(points: &[String], seeds: u64, out: &Path) -> Result<()> {
    let mut read = Vec::new();
    for p in points {
        let (label, dir) = match p.split_once('=') {
            Some((label, dir)) => (label.to_string(), ExperimentDir::new(dir)),
            None => {
                let dir = ExperimentDir::new(p);
                (dir.benchmark()?.beta_label(), dir)
            }
        };
        read.push(SweepPoint::read(&label, &dir, seeds)?);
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

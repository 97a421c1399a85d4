//! An experiment's folder, written and read by the core for both edges:
//!
//! | path | what |
//! |---|---|
//! | `runs/VARIANT-sSEED.json` | one run's record (`grid::Run`), written whole or not at all |
//! | `logs/VARIANT-sSEED.log` | a run's process log (the CLI's process pool) |
//! | `baselines.json` | driving: the rows that learn nothing (`records::Baselines`) |
//! | `scripted.json` | Mini-RTS: the scripted rows (`rts::ScriptedRow`) |
//! | `benchmark-CHECKSUM/` | the driving benchmark shared as bytes with the grid's runs |
//! | `benchmark.json` | driving: which benchmark the grid ran on, with its intent law ([`BenchmarkRecord`]) |
//!
//! and beside them the tables and figures `report` renders from the run files.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::data::DemoSet;
use crate::error::{DataFault, Error, Result};
use crate::sim::intent::IntentLaw;

/// Which driving benchmark an experiment folder's grid ran on (`benchmark.json`): its name,
/// checksum and, on a benchmark of latent intents, the intent law its drivers followed, so that
/// a reader (the beta sweep) need not be told its beta.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct BenchmarkRecord {
    /// The set's name.
    pub name: String,
    /// Its checksum (the runs' `fingerprint`).
    pub checksum: String,
    /// Its intent law (`i80-intent`); `None` on a benchmark without intents.
    pub intent_law: Option<IntentLaw>,
}

impl BenchmarkRecord {
    /// The record of `set`.
    pub fn of(set: &DemoSet) -> Self {
        BenchmarkRecord {
            name: set.name.clone(),
            checksum: set.checksum(),
            intent_law: set.intent_law.clone(),
        }
    }

    /// Its tick on the beta sweep's axis: the intent law's beta ("0", "1", "0.5"), or
    /// "synthetic" for a benchmark without intents (the large-beta end).
    pub fn beta_label(&self) -> String {
        self.intent_law
            .as_ref()
            .map_or_else(|| "synthetic".to_string(), |l| format!("{}", l.beta))
    }
}

/// An experiment's folder ([the layout above](self)).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExperimentDir {
    root: PathBuf,
}

fn io(p: &Path, e: std::io::Error) -> Error {
    Error::file(p, e)
}

/// Write `bytes` to `path` through a temporary name beside it, so that a reader never sees a
/// half-written file (runs and shards started at once).
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_os_string());
    let mut tmp_name = name;
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

impl ExperimentDir {
    /// The folder at `root` (nothing is created until [`create`](Self::create)).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        ExperimentDir { root: root.into() }
    }

    /// Its path.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Make `runs/` and `logs/`.
    ///
    /// # Errors
    /// [`Error::File`] if a directory cannot be made.
    pub fn create(&self) -> Result<()> {
        for d in [self.root.join("runs"), self.root.join("logs")] {
            std::fs::create_dir_all(&d).map_err(|e| io(&d, e))?;
        }
        Ok(())
    }

    /// The record of `variant`'s run of `seed`.
    pub fn run_file(&self, variant: &str, seed: u64) -> PathBuf {
        self.root
            .join("runs")
            .join(format!("{variant}-s{seed}.json"))
    }

    /// The log of `variant`'s run of `seed`.
    pub fn log_file(&self, variant: &str, seed: u64) -> PathBuf {
        self.root
            .join("logs")
            .join(format!("{variant}-s{seed}.log"))
    }

    /// The file `name` in the folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// Write `value` as the JSON file at `path`, whole or not at all.
    ///
    /// # Errors
    /// [`Error::File`] if it cannot be written.
    pub fn write_json<T: Serialize>(&self, path: &Path, value: &T) -> Result<()> {
        let bytes = serde_json::to_vec(value)
            .map_err(|e| Error::data(DataFault::Malformed, e.to_string()))?;
        write_atomic(path, &bytes)
    }

    /// Write the text file `name` (a table or a figure).
    ///
    /// # Errors
    /// [`Error::File`] if it cannot be written.
    pub fn write_text(&self, name: &str, text: &str) -> Result<()> {
        let p = self.file(name);
        std::fs::write(&p, text).map_err(|e| io(&p, e))
    }

    /// Read the JSON file `name`.
    ///
    /// # Errors
    /// [`Error::File`] if it cannot be read, [`Error::Data`] naming it if it does not parse.
    pub fn read_json<T: DeserializeOwned>(&self, name: &str) -> Result<T> {
        let p = self.file(name);
        let text = std::fs::read_to_string(&p).map_err(|e| io(&p, e))?;
        serde_json::from_str(&text)
            .map_err(|e| Error::data(DataFault::Malformed, format!("{}: {e}", p.display())))
    }

    /// Every run file under `runs/`, in name order.
    ///
    /// # Errors
    /// [`Error::File`] if the folder or a file cannot be read, [`Error::Data`] naming the file
    /// that does not parse.
    pub fn read_runs<T: DeserializeOwned>(&self) -> Result<Vec<T>> {
        let dir = self.root.join("runs");
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| io(&dir, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        entries.sort();
        entries
            .iter()
            .map(|p| {
                let text = std::fs::read_to_string(p).map_err(|e| io(p, e))?;
                serde_json::from_str(&text)
                    .map_err(|e| Error::data(DataFault::Malformed, format!("{}: {e}", p.display())))
            })
            .collect()
    }

    /// The benchmark this folder's grid ran on (`benchmark.json`, which the grid's `prepare`
    /// writes beside the runs).
    ///
    /// # Errors
    /// [`Error::Data`] for a folder without one (made before it was recorded): it says to give
    /// the point's label by hand; as [`read_json`](Self::read_json) for an unreadable one.
    pub fn benchmark(&self) -> Result<BenchmarkRecord> {
        if !self.file("benchmark.json").exists() {
            return Err(Error::data(
                DataFault::Missing,
                format!(
                    "{}: no benchmark.json (an experiment folder records its benchmark from this \
                 version on): give the point as LABEL=DIR",
                    self.root.display()
                ),
            ));
        }
        self.read_json("benchmark.json")
    }

    /// The driving benchmark `set` as a directory in the folder that holds its demonstrations as
    /// bytes (`benchmark-CHECKSUM/`, as `demos --bytes` writes and `--demos DIR` reads), so that
    /// the grid's runs read it in a fraction of a second instead of each rebuilding it (about 7 s
    /// a run); a file already there with the same bytes is left alone.
    ///
    /// # Errors
    /// [`Error::File`] if it cannot be written.
    pub fn share_benchmark(&self, set: &DemoSet) -> Result<PathBuf> {
        let sum = set.checksum();
        let dir = self
            .root
            .join(format!("benchmark-{}", &sum[..16.min(sum.len())]));
        std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
        for (name, bytes) in [
            ("demos.bin", set.to_bytes()),
            ("checksum.txt", format!("{sum}\n").into_bytes()),
        ] {
            let p = dir.join(name);
            if !std::fs::read(&p).is_ok_and(|b| b == bytes) {
                write_atomic(&p, &bytes)?;
            }
        }
        Ok(dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_benchmark_record_names_its_beta() {
        let mut law = IntentLaw::default();
        let rec = |intent_law| BenchmarkRecord {
            name: "b".into(),
            checksum: "c".into(),
            intent_law,
        };
        assert_eq!(rec(None).beta_label(), "synthetic");
        assert_eq!(rec(Some(law.clone())).beta_label(), "1");
        for (beta, label) in [(0.0, "0"), (3.0, "3"), (0.5, "0.5")] {
            law.beta = beta;
            assert_eq!(rec(Some(law.clone())).beta_label(), label);
        }
        let json = serde_json::to_string(&rec(Some(law))).unwrap();
        assert!(json.contains(r#""intentLaw":{"beta":0.5"#), "{json}");
    }

    #[test]
    fn runs_are_written_whole_and_read_back_in_name_order_and_bad_files_are_named() {
        let root = std::env::temp_dir().join(format!("tg-folder-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let dir = ExperimentDir::new(&root);
        dir.create().unwrap();
        dir.write_json(&dir.run_file("gail", 2), &serde_json::json!({"seed": 2}))
            .unwrap();
        dir.write_json(&dir.run_file("bc", 1), &serde_json::json!({"seed": 1}))
            .unwrap();
        let runs: Vec<serde_json::Value> = dir.read_runs().unwrap();
        assert_eq!(
            runs,
            [
                serde_json::json!({"seed": 1}),
                serde_json::json!({"seed": 2})
            ]
        );
        // no temporary file is left beside them
        let left = std::fs::read_dir(root.join("runs")).unwrap().count();
        assert_eq!(left, 2);
        std::fs::write(dir.run_file("cgail", 1), "{not json").unwrap();
        let err = dir
            .read_runs::<serde_json::Value>()
            .unwrap_err()
            .to_string();
        assert!(err.contains("cgail-s1.json"), "{err}");
        let err = dir
            .read_json::<serde_json::Value>("baselines.json")
            .unwrap_err();
        assert!(err.to_string().contains("baselines.json"), "{err}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}

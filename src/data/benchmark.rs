//! Benchmark folders: the recipe of a driving benchmark and the folder that records it (what
//! `datasets/i80-synthetic/` holds and `triple-gail demos --out DIR` writes).
//!
//! A folder holds its recipe (`config.json` for the synthetic benchmark, `ngsim.json` for one cut
//! from NGSIM files), `demos.csv` (an index of the demonstrations), `checksum.txt` (the set's
//! [`DemoSet::checksum`]) and optionally `demos.bin` (the set as checked bytes, which [`read`]
//! takes instead of rebuilding it) and `scene-NNN.csv` (each scene's kept traffic as NGSIM CSV).
//! Whatever it is read from, the set must match the recorded checksum. A Mini-RTS folder
//! (`datasets/minirts/`) holds the same three files, its `config.json` an [`RtsDemoConfig`]
//! ([`write_rts_folder`], [`read_rts`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::demo::DemoSet;
use super::ngsim::NgsimRecipe;
use super::ngsim_csv::write_csv;
use super::rts_demo::{RtsDemoConfig, RtsDemoSet};
use super::synthetic::{generate, SyntheticConfig};
use crate::choice::Choice;
use crate::error::{DataFault, Error, Result};

/// `ngsim.json`: the files of a benchmark cut from NGSIM data, one time period (scene) each, and
/// how they are cut.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct NgsimFiles {
    /// The files, as absolute paths.
    pub files: Vec<PathBuf>,
    /// How each is cut (its time split by the recipe's shares).
    pub recipe: NgsimRecipe,
}

/// How a benchmark's demonstrations are built.
#[derive(Clone, Debug)]
pub enum Recipe {
    /// The synthetic I-80 benchmark (`config.json`).
    Synthetic(SyntheticConfig),
    /// Demonstrations cut from NGSIM files (`ngsim.json`).
    Ngsim(NgsimFiles),
}

impl Recipe {
    /// The name of the recipe's file in a folder.
    pub fn file_name(&self) -> &'static str {
        match self {
            Recipe::Synthetic(_) => "config.json",
            Recipe::Ngsim(_) => "ngsim.json",
        }
    }

    /// Build the demonstrations; `progress` receives a fraction done and a message.
    ///
    /// # Errors
    /// [`Error::Config`] for an invalid recipe, [`Error::File`] for a file that cannot be read,
    /// [`Error::Data`] for one that does not parse.
    pub fn build(&self, progress: &mut dyn FnMut(f64, &str)) -> Result<DemoSet> {
        match self {
            Recipe::Synthetic(c) => generate(c, progress),
            Recipe::Ngsim(n) => {
                let mut sets = Vec::new();
                let mut empty = Vec::new();
                for (k, f) in n.files.iter().enumerate() {
                    progress(k as f64 / n.files.len() as f64, "reading NGSIM files");
                    let text = std::fs::read_to_string(f).map_err(|e| Error::file(f, e))?;
                    let name = f.display().to_string();
                    match n
                        .recipe
                        .demos_or_reason(&text, &name)
                        .map_err(|e| Error::data(DataFault::Malformed, format!("{name}: {e}")))?
                    {
                        Ok(set) => sets.push(set),
                        // a file too short for any window is fine beside others
                        Err(why) => {
                            progress((k + 1) as f64 / n.files.len() as f64, &why);
                            empty.push(why);
                        }
                    }
                }
                if sets.is_empty() {
                    return Err(Error::data(DataFault::Empty, empty.join("; ")));
                }
                Ok(DemoSet::merge(&n.recipe.name, sets))
            }
        }
    }

    fn to_json(&self) -> String {
        let v = match self {
            Recipe::Synthetic(c) => serde_json::to_string_pretty(c),
            Recipe::Ngsim(n) => serde_json::to_string_pretty(n),
        };
        v.expect("a recipe serialises") + "\n"
    }

    /// The recipe a folder records.
    ///
    /// # Errors
    /// [`Error::File`] when the folder has neither recipe file, [`Error::Config`] for one that
    /// does not parse.
    pub fn read(dir: &Path) -> Result<Recipe> {
        let parse = |name: &str, e: serde_json::Error| {
            Error::config(
                dir.join(name).display().to_string(),
                format!("is invalid: {e}"),
            )
        };
        let ngsim = dir.join("ngsim.json");
        if ngsim.exists() {
            let text = read_text(&ngsim)?;
            let n = serde_json::from_str(&text).map_err(|e| parse("ngsim.json", e))?;
            return Ok(Recipe::Ngsim(n));
        }
        let text = read_text(&dir.join("config.json"))?;
        let c = serde_json::from_str(&text).map_err(|e| parse("config.json", e))?;
        Ok(Recipe::Synthetic(c))
    }
}

fn read_text(p: &Path) -> Result<String> {
    std::fs::read_to_string(p).map_err(|e| Error::file(p, e))
}

fn write(p: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    std::fs::write(p, bytes).map_err(|e| Error::file(p, e))
}

/// What a folder holds beyond its recipe, index and checksum.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extras {
    /// Every scene's kept traffic as an NGSIM CSV file (`scene-NNN.csv`).
    pub scenes: bool,
    /// The demonstrations themselves as checked bytes (`demos.bin`), which [`read`] takes
    /// instead of rebuilding them.
    pub bytes: bool,
}

/// The index of a set's demonstrations, `demos.csv`: one row each (index, split, skill, scene,
/// vehicle, start frame, frames and the lane change's frame, empty for lane keeping). A set of
/// latent intents (`i80-intent`), whose skill is the intent, adds what became of it: the realised
/// skill, the start lane, the commit and decision frames (the decision empty where none came in
/// the window), the destination (m) and p(c | s) at the commit point.
pub fn index_csv(set: &DemoSet) -> String {
    let intents = set.demos.iter().any(|d| d.intent.is_some());
    let mut csv = String::from("index,split,skill,scene,vehicle,start_frame,frames,event_frame");
    if intents {
        csv.push_str(
            ",realised,start_lane,commit_frame,decision_frame,destination_m,p_left,p_keep,p_right",
        );
    }
    csv.push('\n');
    let opt = |f: Option<u32>| f.map_or(String::new(), |f| f.to_string());
    for (i, d) in set.demos.iter().enumerate() {
        csv.push_str(&format!(
            "{i},{},{},{},{},{},{},{}",
            d.split.name(),
            d.skill.name(),
            d.scene,
            d.vehicle,
            d.start_frame,
            d.frames,
            opt(d.event_frame)
        ));
        if let Some(it) = d.intent.filter(|_| intents) {
            let [l, k, r] = it.probabilities;
            csv.push_str(&format!(
                ",{},{},{},{},{:.3},{l:.6},{k:.6},{r:.6}",
                it.realised.name(),
                it.start_lane,
                it.commit_frame,
                opt(it.decision_frame),
                it.destination_m
            ));
        }
        csv.push('\n');
    }
    csv
}

/// Write the folder of `set`, built by `recipe`, into `dir` (created if missing).
///
/// # Errors
/// [`Error::File`] for a file that cannot be written.
pub fn write_folder(dir: &Path, recipe: &Recipe, set: &DemoSet, extras: Extras) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, e))?;
    write(&dir.join(recipe.file_name()), recipe.to_json())?;
    write(&dir.join("demos.csv"), index_csv(set))?;
    write(&dir.join("checksum.txt"), format!("{}\n", set.checksum()))?;
    if extras.bytes {
        write(&dir.join("demos.bin"), set.to_bytes())?;
    }
    if extras.scenes {
        for (k, s) in set.scenes.iter().enumerate() {
            let csv = write_csv(&s.to_scene(), "synthetic-i80");
            write(&dir.join(format!("scene-{k:03}.csv")), csv)?;
        }
    }
    Ok(())
}

/// The demonstrations of the folder `dir`: read from its `demos.bin` if it has one, else rebuilt
/// from its recipe; either way checked against its `checksum.txt`.
///
/// # Errors
/// [`Error::File`] for a missing or unreadable file, [`Error::Config`] for a recipe that does
/// not parse, [`Error::Data`] for corrupted bytes or a set whose checksum is not the recorded one.
pub fn read(dir: &Path) -> Result<DemoSet> {
    let bin = dir.join("demos.bin");
    let set = if bin.exists() {
        let bytes = std::fs::read(&bin).map_err(|e| Error::file(&bin, e))?;
        DemoSet::from_bytes(&bytes)
            .map_err(|e| Error::data(DataFault::Malformed, format!("{}: {e}", bin.display())))?
    } else {
        Recipe::read(dir)?.build(&mut |_, _| {})?
    };
    check(dir, set.checksum())?;
    Ok(set)
}

fn check(dir: &Path, got: String) -> Result<()> {
    let want = read_text(&dir.join("checksum.txt"))?;
    if got != want.trim() {
        return Err(Error::data(
            DataFault::Checksum,
            format!(
                "{}: the demonstrations' checksum {got} is not the recorded {}",
                dir.display(),
                want.trim()
            ),
        ));
    }
    Ok(())
}

/// Write the Mini-RTS folder of `set`, generated from `config`, into `dir`.
///
/// # Errors
/// [`Error::File`] for a file that cannot be written.
pub fn write_rts_folder(dir: &Path, config: &RtsDemoConfig, set: &RtsDemoSet) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, e))?;
    let json = serde_json::to_string_pretty(config).expect("a config serialises") + "\n";
    write(&dir.join("config.json"), json)?;
    write(&dir.join("demos.csv"), set.index_csv())?;
    write(&dir.join("checksum.txt"), format!("{}\n", set.checksum()))
}

/// The Mini-RTS games of the folder `dir`, regenerated from its `config.json` and checked
/// against its `checksum.txt`.
///
/// # Errors
/// [`Error::File`] for a missing file, [`Error::Config`] for a config that does not parse,
/// [`Error::Data`] for a set whose checksum is not the recorded one.
pub fn read_rts(dir: &Path) -> Result<RtsDemoSet> {
    let p = dir.join("config.json");
    let text = read_text(&p)?;
    let config: RtsDemoConfig = serde_json::from_str(&text)
        .map_err(|e| Error::config(p.display().to_string(), format!("is invalid: {e}")))?;
    let set = RtsDemoSet::generate(&config)?;
    check(dir, set.checksum())?;
    Ok(set)
}

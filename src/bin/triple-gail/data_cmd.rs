//! `inspect` and `demos`: the data commands.

use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use triple_gail::data::benchmark::{write_folder, Extras, NgsimFiles, Recipe};
use triple_gail::data::label::{track_changes, windows, LabelRules, Skill};
use triple_gail::data::ngsim::{read_ngsim, NgsimRecipe};
use triple_gail::data::ngsim_csv::write_csv;
use triple_gail::data::synthetic::{generate, SyntheticConfig};
use triple_gail::data::{DemoSet, SkillCounts, Split};
use triple_gail::error::DataFault;
use triple_gail::eval::tasks::AnyDemos;
use triple_gail::sim::{Env, SimConfig};
use triple_gail::task::TaskKind;
use triple_gail::{Error, Result};

/// Left / right counts.
#[derive(Debug, Serialize)]
pub struct LeftRight {
    left: usize,
    right: usize,
}

/// What `inspect --json` prints.
#[derive(Debug, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Inspection {
    vehicles: usize,
    rows: usize,
    frames: u32,
    duration_s: f64,
    mean_speed_mps: f64,
    lane_changes: LeftRight,
    windows: SkillCounts,
}

/// Summarise an NGSIM file.
pub fn inspect(file: &Path, location: Option<String>) -> Result<Inspection> {
    let text = std::fs::read_to_string(file).map_err(|e| Error::file(file, e))?;
    let name = file.display().to_string();
    let scene = read_ngsim(
        &text,
        &name,
        &NgsimRecipe {
            location,
            ..Default::default()
        },
    )
    .map_err(|e| Error::data(DataFault::Malformed, format!("{name}: {e}")))?;
    let rules = LabelRules::default();
    let mut lc = LeftRight { left: 0, right: 0 };
    let mut w = SkillCounts::default();
    for t in &scene.tracks {
        for e in track_changes(t, &rules) {
            match e.skill() {
                Skill::Left => lc.left += 1,
                _ => lc.right += 1,
            }
        }
        for win in windows(t, &rules, scene.road.length_m) {
            match win.skill {
                Skill::Left => w.left += 1,
                Skill::Keep => w.keep += 1,
                Skill::Right => w.right += 1,
            }
        }
    }
    let rows = scene.rows();
    let speed: f64 = scene
        .tracks
        .iter()
        .flat_map(|t| t.points.iter().map(|p| p.speed))
        .sum();
    let frames = scene.last_frame() - scene.first_frame() + 1;
    Ok(Inspection {
        vehicles: scene.tracks.len(),
        rows,
        frames,
        duration_s: frames as f64 * scene.dt,
        mean_speed_mps: speed / rows as f64,
        lane_changes: lc,
        windows: w,
    })
}

/// What `demos --json` prints.
#[derive(Debug, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct DemosReport {
    demos: usize,
    per_skill: SkillCounts,
    frames: usize,
    train: SkillCounts,
    validation: SkillCounts,
    test: SkillCounts,
    scenes: usize,
    /// What the set holds in memory (`DemoSet::heap_bytes`).
    heap_bytes: usize,
    expert_replay_success: f64,
    checksum: String,
}

/// Build the benchmark, check it by expert replay, and optionally write it out.
pub fn demos(
    config: SyntheticConfig,
    out: Option<&Path>,
    extras: Extras,
    show_progress: bool,
) -> Result<DemosReport> {
    let bar = if show_progress {
        ProgressBar::new(1000)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent}% {msg}").expect("valid template"),
    );
    let set = generate(&config, &mut |f, msg| {
        bar.set_position((f * 1000.0) as u64);
        bar.set_message(msg.to_string());
    })?;
    bar.finish_and_clear();
    report_of(set, out, &Recipe::Synthetic(config), extras)
}

fn report_of(
    set: DemoSet,
    out: Option<&Path>,
    recipe: &Recipe,
    extras: Extras,
) -> Result<DemosReport> {
    let mut env = Env::new(SimConfig::default())?;
    let success = set.expert_replay_success(&mut env)?;
    let report = DemosReport {
        demos: set.demos.len(),
        per_skill: set.counts(None),
        frames: set.frames(),
        train: set.counts(Some(Split::Train)),
        validation: set.counts(Some(Split::Validation)),
        test: set.counts(Some(Split::Test)),
        scenes: set.scenes.len(),
        heap_bytes: set.heap_bytes(),
        expert_replay_success: success,
        checksum: set.checksum(),
    };
    if let Some(dir) = out {
        write_folder(dir, recipe, &set, extras)?;
    }
    Ok(report)
}

/// `demos --ngsim FILE...`: a benchmark directory from real trajectory files, with the same
/// labelling rules and splits by time within each period.
pub fn ngsim_demos(bench: NgsimFiles, out: Option<&Path>, extras: Extras) -> Result<DemosReport> {
    let mut bench = bench;
    bench.files = bench
        .files
        .iter()
        .map(|f| f.canonicalize().map_err(|e| Error::file(f, e)))
        .collect::<Result<_>>()?;
    let recipe = Recipe::Ngsim(bench);
    // a file left out (no window fits in it) is said on stderr
    let set = recipe.build(&mut |_, msg| {
        if msg.starts_with("no demonstrations") {
            eprintln!("{msg}");
        }
    })?;
    if set.demos.is_empty() {
        return Err(Error::data(
            DataFault::Empty,
            "the files hold no labelled window (see `inspect`)",
        ));
    }
    report_of(set, out, &recipe, extras)
}

/// Record a reactive-traffic scene on the I-80 road and write it as NGSIM CSV.
pub fn scene(seed: u64, seconds: f64, density: f64, out: &Path) -> Result<()> {
    if !(1.0..=3600.0).contains(&seconds) {
        return Err(Error::config(
            "--seconds",
            format!("must be in [1, 3600], got {seconds}"),
        ));
    }
    let config = SimConfig {
        seed,
        density,
        road: triple_gail::data::ngsim::i80_road(),
        warmup_s: 20.0,
        ..Default::default()
    };
    config.validate()?;
    let mut rng = <triple_gail::sim::SimRng as rand::SeedableRng>::seed_from_u64(seed);
    let scene = triple_gail::sim::record::record_reactive(
        &config,
        (seconds * 10.0).round() as u32,
        &mut rng,
    );
    std::fs::write(out, write_csv(&scene, "synthetic-i80"))?;
    Ok(())
}

/// Where a command's demonstrations come from: the synthetic benchmark of a seed, or a benchmark
/// directory (`--demos DIR`).
#[derive(Clone, Debug)]
pub enum DemoSource {
    /// `SyntheticConfig` of this seed.
    Synthetic(u64),
    /// A directory written by `demos --out` (synthetic or `--ngsim`).
    Dir(std::path::PathBuf),
}

impl DemoSource {
    /// `--demos DIR` if given, else `--demos-seed`.
    pub fn new(dir: Option<std::path::PathBuf>, seed: u64) -> Self {
        dir.map_or(DemoSource::Synthetic(seed), DemoSource::Dir)
    }

    /// The demonstrations of `kind`.
    pub fn load_any(&self, kind: TaskKind) -> Result<AnyDemos> {
        match self {
            DemoSource::Synthetic(seed) => AnyDemos::generate(kind, *seed),
            DemoSource::Dir(d) => AnyDemos::read(kind, d),
        }
    }

    /// The command-line arguments that name this source (for child processes).
    pub fn args(&self) -> Vec<std::ffi::OsString> {
        match self {
            DemoSource::Synthetic(s) => vec!["--demos-seed".into(), s.to_string().into()],
            DemoSource::Dir(d) => vec!["--demos".into(), d.clone().into_os_string()],
        }
    }
}

/// `sim`: one reactive episode with the ego on the built-in autopilot; its final report.
pub fn autopilot_episode(seed: u64, density: f64) -> Result<triple_gail::sim::StepInfo> {
    let mut env = triple_gail::sim::Env::new(triple_gail::sim::SimConfig {
        seed,
        density,
        ..Default::default()
    })?;
    let mut info = env.info();
    while !info.done {
        let a = env.autopilot_action();
        info = env.step(a);
    }
    Ok(info)
}

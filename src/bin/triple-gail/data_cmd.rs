//! `inspect` and `demos`: the data commands.

use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use triple_gail::data::cut::from_scene;
use triple_gail::data::label::{track_changes, windows, LabelRules, Skill};
use triple_gail::data::ngsim::{read_ngsim, write_csv, LoadOptions};
use triple_gail::data::synthetic::{generate, SyntheticConfig};
use triple_gail::data::{DemoSet, SkillCounts, Split};
use triple_gail::sim::{Env, SimConfig};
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
    let text = std::fs::read_to_string(file)
        .map_err(|e| Error::Data(format!("{}: {e}", file.display())))?;
    let name = file.display().to_string();
    let scene = read_ngsim(
        &text,
        &name,
        &LoadOptions {
            location,
            ..Default::default()
        },
    )
    .map_err(|e| Error::Data(format!("{name}: {e}")))?;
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

/// What a benchmark directory holds beyond its config, index and checksum.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extras {
    /// Every scene's kept traffic as an NGSIM CSV file.
    pub scenes: bool,
    /// The demonstrations themselves as checked bytes (`demos.bin`, what `DemoSet::to_bytes`
    /// writes), which [`load_demos`] reads instead of rebuilding them.
    pub bytes: bool,
}

/// Build the benchmark, check it by expert replay, and optionally write it out.
pub fn demos(
    seed: u64,
    out: Option<&Path>,
    extras: Extras,
    show_progress: bool,
) -> Result<DemosReport> {
    let config = SyntheticConfig {
        seed,
        ..Default::default()
    };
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
    report_of(set, out, ("config.json", &config), extras)
}

fn report_of<C: Serialize>(
    set: DemoSet,
    out: Option<&Path>,
    config: (&str, &C),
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
        write_dataset(dir, config, &set, &report, extras)?;
    }
    Ok(report)
}

/// How a benchmark directory built from NGSIM files (`demos --ngsim`) is rebuilt: `ngsim.json`.
#[derive(Clone, Debug, serde::Deserialize, Serialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct NgsimBenchmark {
    /// The files, one time period (scene) each, as absolute paths.
    pub files: Vec<std::path::PathBuf>,
    /// The `Location` kept from files that hold several.
    pub location: Option<String>,
    /// Share of each period's time (before the test share) held out for validation.
    pub validation_share: f64,
    /// Share of each period's time (at its end) held out for testing.
    pub test_share: f64,
    /// Labelling rules.
    pub rules: LabelRules,
}

impl NgsimBenchmark {
    /// Read the files and cut their demonstrations, each period split by time.
    pub fn build(&self) -> Result<DemoSet> {
        let mut sets = Vec::new();
        for f in &self.files {
            let text = std::fs::read_to_string(f)
                .map_err(|e| Error::Data(format!("{}: {e}", f.display())))?;
            let name = f.display().to_string();
            let opts = LoadOptions {
                location: self.location.clone(),
                ..Default::default()
            };
            let scene =
                read_ngsim(&text, &name, &opts).map_err(|e| Error::Data(format!("{name}: {e}")))?;
            sets.push(from_scene(
                scene,
                &self.rules,
                self.validation_share,
                self.test_share,
            )?);
        }
        Ok(DemoSet::merge("ngsim", sets))
    }
}

/// `demos --ngsim FILE...`: a benchmark directory from real trajectory files, with the same
/// labelling rules and splits by time within each period.
pub fn ngsim_demos(
    bench: NgsimBenchmark,
    out: Option<&Path>,
    extras: Extras,
) -> Result<DemosReport> {
    let mut bench = bench;
    bench.files = bench
        .files
        .iter()
        .map(|f| {
            f.canonicalize()
                .map_err(|e| Error::Data(format!("{}: {e}", f.display())))
        })
        .collect::<Result<_>>()?;
    let set = bench.build()?;
    if set.demos.is_empty() {
        return Err(Error::Data(
            "the files hold no labelled window (see `inspect`)".into(),
        ));
    }
    report_of(set, out, ("ngsim.json", &bench), extras)
}

/// The demonstrations of a benchmark directory (`demos --out DIR`, synthetic or from NGSIM
/// files): read from its `demos.bin` if it has one (`demos --bytes`), else rebuilt from its
/// config; either way checked against its checksum.
pub fn load_demos(dir: &Path) -> Result<DemoSet> {
    let read = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p).map_err(|e| Error::Data(format!("{}: {e}", p.display())))
    };
    let parse =
        |name: &str, text: &str| Error::Config(format!("{}: {text}", dir.join(name).display()));
    let bin = dir.join("demos.bin");
    let set = if bin.exists() {
        let bytes =
            std::fs::read(&bin).map_err(|e| Error::Data(format!("{}: {e}", bin.display())))?;
        DemoSet::from_bytes(&bytes).map_err(|e| Error::Data(format!("{}: {e}", bin.display())))?
    } else if dir.join("ngsim.json").exists() {
        let b: NgsimBenchmark = serde_json::from_str(&read("ngsim.json")?)
            .map_err(|e| parse("ngsim.json", &e.to_string()))?;
        b.build()?
    } else {
        let c: SyntheticConfig = serde_json::from_str(&read("config.json")?)
            .map_err(|e| parse("config.json", &e.to_string()))?;
        generate(&c, &mut |_, _| {})?
    };
    let want = read("checksum.txt")?;
    if set.checksum() != want.trim() {
        return Err(Error::Data(format!(
            "{}: the rebuilt demonstrations' checksum {} is not the recorded {}",
            dir.display(),
            set.checksum(),
            want.trim()
        )));
    }
    Ok(set)
}

fn write_dataset<C: Serialize>(
    dir: &Path,
    (config_name, config): (&str, &C),
    set: &DemoSet,
    report: &DemosReport,
    extras: Extras,
) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join(config_name),
        serde_json::to_string_pretty(config).expect("serializable") + "\n",
    )?;
    let mut csv = String::from("index,split,skill,scene,vehicle,start_frame,frames,event_frame\n");
    for (i, d) in set.demos.iter().enumerate() {
        let split = match d.split {
            Split::Train => "train",
            Split::Validation => "validation",
            Split::Test => "test",
        };
        let ev = d.event_frame.map_or(String::new(), |f| f.to_string());
        csv.push_str(&format!(
            "{i},{split},{},{},{},{},{},{ev}\n",
            d.skill.name(),
            d.scene,
            d.vehicle,
            d.start_frame,
            d.frames
        ));
    }
    std::fs::write(dir.join("demos.csv"), csv)?;
    std::fs::write(dir.join("checksum.txt"), format!("{}\n", report.checksum))?;
    if extras.bytes {
        std::fs::write(dir.join("demos.bin"), set.to_bytes())?;
    }
    if extras.scenes {
        for (k, s) in set.scenes.iter().enumerate() {
            std::fs::write(
                dir.join(format!("scene-{k:03}.csv")),
                write_csv(&s.to_scene(), "synthetic-i80"),
            )?;
        }
    }
    Ok(())
}

/// Record a reactive-traffic scene on the I-80 road and write it as NGSIM CSV.
pub fn scene(seed: u64, seconds: f64, density: f64, out: &Path) -> Result<()> {
    if !(1.0..=3600.0).contains(&seconds) {
        return Err(Error::Config(format!(
            "--seconds must be in [1, 3600], got {seconds}"
        )));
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

    /// The demonstrations.
    pub fn load(&self) -> Result<DemoSet> {
        match self {
            DemoSource::Synthetic(seed) => generate(
                &SyntheticConfig {
                    seed: *seed,
                    ..Default::default()
                },
                &mut |_, _| {},
            ),
            DemoSource::Dir(d) => load_demos(d),
        }
    }

    /// The driving task over them.
    pub fn task(&self) -> Result<triple_gail::task::HighwayTask> {
        triple_gail::task::HighwayTask::new(std::sync::Arc::new(self.load()?))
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

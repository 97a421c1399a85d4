//! `inspect` and `demos`: the data commands.

use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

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
        for win in windows(t, &rules) {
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
    expert_replay_success: f64,
    checksum: String,
}

/// Build the benchmark, check it by expert replay, and optionally write it out.
pub fn demos(
    seed: u64,
    out: Option<&Path>,
    scenes: bool,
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
        expert_replay_success: success,
        checksum: set.checksum(),
    };
    if let Some(dir) = out {
        write_dataset(dir, &config, &set, &report, scenes)?;
    }
    Ok(report)
}

fn write_dataset(
    dir: &Path,
    config: &SyntheticConfig,
    set: &DemoSet,
    report: &DemosReport,
    scenes: bool,
) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(
        dir.join("config.json"),
        serde_json::to_string_pretty(config).expect("serializable") + "\n",
    )?;
    let mut csv = String::from("index,split,skill,scene,vehicle,start_frame,frames,event_frame\n");
    for (i, d) in set.demos.iter().enumerate() {
        let split = if d.split == Split::Train {
            "train"
        } else {
            "test"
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
    if scenes {
        for (k, s) in set.scenes.iter().enumerate() {
            std::fs::write(
                dir.join(format!("scene-{k:03}.csv")),
                write_csv(s, "synthetic-i80"),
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

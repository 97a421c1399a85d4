//! `rts play` and `bench rts`.

use clap::Subcommand;
use serde::Serialize;

use std::path::Path;

use triple_gail::data::rts_demo::{RtsDemoConfig, RtsDemoSet, RtsSplitSummary};
use triple_gail::eval::rts::{matched_experts, AgentPlayer, TEST_SEED};
use triple_gail::eval::rts_bounds::{mismatched_experts, selection_bounds};
use triple_gail::report::rts_bounds::bounds_table;
use triple_gail::rts::arena::{builtin_player, run_match, MatchReport};
use triple_gail::rts::Player;
use triple_gail::Result;

use crate::args::print;

#[derive(Subcommand)]
pub enum RtsWhat {
    /// Play games between two players and report player a's win rate (ties excluded).
    Play {
        /// Player a: simple, hit-n-run, instructions-simple, instructions-hit-n-run, expert-simple,
        /// expert-hit-n-run (any with @TICKS to change its frame skip), or model:PATH.
        #[arg(long)]
        a: String,
        /// Player b, as a.
        #[arg(long)]
        b: String,
        /// Games (a plays each side in turn).
        #[arg(long, default_value_t = 100)]
        games: usize,
        /// Seed of the match.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// What selection can buy the generators of trained models: each constant label, a fogged
    /// oracle, the true label revealed from decision 10, 20 or 40, the true label and the
    /// model's own selector, over fresh test games, beside the experts matched and mismatched;
    /// one model per seed, the table over them.
    Bounds {
        /// Model files (`train --task rts`), one per seed.
        #[arg(long, required = true, num_args = 1..)]
        model: Vec<std::path::PathBuf>,
        /// Test games per AI and row.
        #[arg(long, default_value_t = 1000)]
        games: usize,
        /// Validation games per AI on which each model's better constant label is chosen.
        #[arg(long, default_value_t = 200)]
        validation_games: usize,
        /// Print JSON (every model's rows) instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Record the targeted experts' games against their targets (datasets/minirts).
    Demos {
        /// Seed of the set.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Training games per label.
        #[arg(long, default_value_t = 200)]
        train: usize,
        /// Validation games per label.
        #[arg(long, default_value_t = 20)]
        validation: usize,
        /// Test games per label.
        #[arg(long, default_value_t = 40)]
        test: usize,
        /// Write config.json, demos.csv and checksum.txt here.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Run an `rts` subcommand.
pub fn run(what: RtsWhat) -> Result<()> {
    match what {
        RtsWhat::Play {
            a,
            b,
            games,
            seed,
            json,
        } => print(&play(&a, &b, games, seed)?, json),
        RtsWhat::Bounds {
            model,
            games,
            validation_games,
            json,
        } => {
            let mut all = Vec::new();
            for m in &model {
                let agent = crate::train_cmd::load_agent(m)?;
                all.push(selection_bounds(&agent, games, validation_games)?);
            }
            if json {
                print(&all, true);
            } else {
                let matched = matched_experts(games, TEST_SEED)?;
                let mismatched = mismatched_experts(games, TEST_SEED)?;
                println!("{}", bounds_table(&all, matched, mismatched));
            }
        }
        RtsWhat::Demos {
            seed,
            train,
            validation,
            test,
            out,
            json,
        } => {
            let config = RtsDemoConfig {
                seed,
                train,
                validation,
                test,
            };
            print(&demos(&config, out.as_deref())?, json)
        }
    }
    Ok(())
}

/// What `rts demos` prints.
#[derive(Debug, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RtsDemosReport {
    /// SHA-256 of the set.
    pub checksum: String,
    /// Per split and label: games, the expert's win rate, decisions.
    pub splits: Vec<RtsSplitSummary>,
}

/// `rts demos`: generate the set of `config`, writing it under `out` if given.
pub fn demos(config: &RtsDemoConfig, out: Option<&Path>) -> Result<RtsDemosReport> {
    let set = RtsDemoSet::generate(config)?;
    let report = RtsDemosReport {
        checksum: set.checksum(),
        splits: set.summary(),
    };
    if let Some(dir) = out {
        triple_gail::data::benchmark::write_rts_folder(dir, config, &set)?;
    }
    Ok(report)
}

/// A factory of fresh players named `name`: a scripted player, or `model:PATH` (a model trained
/// with `--task rts`, its selector choosing the label).
fn factory(name: &str) -> Result<Box<dyn FnMut() -> Box<dyn Player>>> {
    if let Some(path) = name.strip_prefix("model:") {
        let agent = std::rc::Rc::new(crate::train_cmd::load_agent(Path::new(path))?);
        if !agent.spec().discrete() {
            return Err(triple_gail::Error::config(
                path,
                format!("is a model of task `{}`, not minirts", agent.spec().name),
            ));
        }
        return Ok(Box::new(move || {
            Box::new(AgentPlayer::new(agent.clone(), None)) as Box<dyn Player>
        }));
    }
    builtin_player(name)?;
    let name = name.to_string();
    Ok(Box::new(move || {
        builtin_player(&name).expect("checked above")
    }))
}

/// `rts play --a A --b B`.
pub fn play(a: &str, b: &str, games: usize, seed: u64) -> Result<MatchReport> {
    run_match(&mut *factory(a)?, &mut *factory(b)?, games, seed)
}

/// What `bench rts` prints.
#[derive(Debug, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RtsBench {
    /// Engine ticks per second (whole games, decisions included, one core).
    pub ticks_per_s: f64,
    /// Games played.
    pub games: usize,
    /// Mean game length (ticks).
    pub mean_ticks: f64,
    /// ELF's reported Mini-RTS speed (frames per second per core), for the ratio.
    pub elf_frames_per_s: f64,
    /// `ticksPerS / elfFramesPerS`.
    pub ratio_to_elf: f64,
}

/// `bench rts`: SIMPLE against HIT_N_RUN.
pub fn bench(games: usize) -> Result<RtsBench> {
    let r = play("simple", "hit-n-run", games, 1)?;
    let elf = 40_000.0;
    Ok(RtsBench {
        ticks_per_s: r.ticks_per_s,
        games: r.games,
        mean_ticks: r.mean_ticks,
        elf_frames_per_s: elf,
        ratio_to_elf: r.ticks_per_s / elf,
    })
}

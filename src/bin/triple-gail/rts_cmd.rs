//! `rts play` and `bench rts`.

use clap::Subcommand;
use serde::Serialize;

use triple_gail::rts::arena::{builtin_player, run_match, MatchReport};
use triple_gail::rts::Player;
use triple_gail::Result;

use crate::args::print;

#[derive(Subcommand)]
pub enum RtsWhat {
    /// Play games between two players and report player a's win rate (ties excluded).
    Play {
        /// Player a: simple, hit-n-run, expert-simple, expert-hit-n-run or model:PATH.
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
    }
    Ok(())
}

/// A factory of fresh players named `name`.
fn factory(name: &str) -> Result<impl FnMut() -> Box<dyn Player>> {
    builtin_player(name)?;
    let name = name.to_string();
    Ok(move || builtin_player(&name).expect("checked above"))
}

/// `rts play --a A --b B`.
pub fn play(a: &str, b: &str, games: usize, seed: u64) -> Result<MatchReport> {
    run_match(&mut factory(a)?, &mut factory(b)?, games, seed)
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

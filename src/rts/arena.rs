//! Matches of many games between two players, with win rates as ELF counts them (ties excluded)
//! and the engine's speed in ticks per second.

use serde::{Deserialize, Serialize};

use super::ai::{play, BuiltIn, Player, Script};
use super::expert::Expert;
use super::game::{Game, Outcome};
use crate::error::{Error, Result};

/// The result of a match, from player a's side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct MatchReport {
    /// Games played.
    pub games: usize,
    /// Games a won.
    pub wins: usize,
    /// Games a lost.
    pub losses: usize,
    /// Games without a winner (both bases fell at once, or 30,000 ticks).
    pub ties: usize,
    /// wins / (wins + losses), as ELF reports it (0 when every game tied).
    pub win_rate: f64,
    /// Mean game length (ticks).
    pub mean_ticks: f64,
    /// Engine ticks per wall-clock second over the match (decisions included).
    pub ticks_per_s: f64,
}

/// The seed of game `k` of a match seeded `seed`.
pub fn game_seed(seed: u64, k: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(k as u64)
}

/// Play `games` games between `a` and `b` (fresh players from the factories for every game); a
/// plays side 0 in even games and side 1 in odd ones, so neither side's start decides.
pub fn run_match(
    a: &mut dyn FnMut() -> Box<dyn Player>,
    b: &mut dyn FnMut() -> Box<dyn Player>,
    games: usize,
    seed: u64,
) -> Result<MatchReport> {
    Ok(run_match_outcomes(a, b, games, seed)?.0)
}

/// [`run_match`], with every game's outcome from a's side (+1 a win, -1 a loss, 0 a tie), in
/// game order: game `k` of two matches of the same seed starts the same, so matches of two
/// players can be compared game by game.
pub fn run_match_outcomes(
    a: &mut dyn FnMut() -> Box<dyn Player>,
    b: &mut dyn FnMut() -> Box<dyn Player>,
    games: usize,
    seed: u64,
) -> Result<(MatchReport, Vec<i8>)> {
    if games == 0 {
        return Err(Error::config("games", "must be at least 1"));
    }
    let mut outcomes = Vec::with_capacity(games);
    let (mut wins, mut losses, mut ties, mut ticks) = (0, 0, 0, 0u64);
    let t0 = web_time::Instant::now();
    for k in 0..games {
        let mut g = Game::new(game_seed(seed, k));
        let (mut pa, mut pb) = (a(), b());
        let side = (k % 2) as u8;
        let outcome = if side == 0 {
            play(&mut g, [pa.as_mut(), pb.as_mut()])
        } else {
            play(&mut g, [pb.as_mut(), pa.as_mut()])
        };
        ticks += g.tick as u64;
        let o = match outcome {
            Outcome::Win(p) if p == side => 1,
            Outcome::Win(_) => -1,
            Outcome::Tie => 0,
        };
        match o {
            1 => wins += 1,
            -1 => losses += 1,
            _ => ties += 1,
        }
        outcomes.push(o);
    }
    let secs = t0.elapsed().as_secs_f64().max(1e-9);
    let report = MatchReport {
        games,
        wins,
        losses,
        ties,
        win_rate: if wins + losses > 0 {
            wins as f64 / (wins + losses) as f64
        } else {
            0.0
        },
        mean_ticks: ticks as f64 / games as f64,
        ticks_per_s: ticks as f64 / secs,
    };
    Ok((report, outcomes))
}

/// The scripted players' names, as [`builtin_player`] takes them.
pub const PLAYER_NAMES: [&str; 6] = [
    "simple",
    "hit-n-run",
    "instructions-simple",
    "instructions-hit-n-run",
    "expert-simple",
    "expert-hit-n-run",
];

/// A scripted player by name: the built-in AIs `simple` and `hit-n-run`, the instruction experts
/// `instructions-simple` and `instructions-hit-n-run` (flag sets every 20 ticks), and the
/// single-action experts `expert-simple` and `expert-hit-n-run` (one action every 50 ticks). A
/// suffix `@N` makes any of them decide every N ticks instead (`simple@50`).
pub fn builtin_player(name: &str) -> Result<Box<dyn Player>> {
    if let Some((base, fs)) = name.split_once('@') {
        let fs: u32 = fs.parse().ok().filter(|&f| f > 0).ok_or_else(|| {
            Error::config(
                "player",
                format!("`{name}`: the frame skip after @ must be a whole number of ticks >= 1"),
            )
        })?;
        return Ok(Box::new(EveryTicks {
            inner: builtin_player(base)?,
            frame_skip: fs,
        }));
    }
    match name {
        "instructions-simple" => return Ok(Box::new(Script::anti_simple())),
        "instructions-hit-n-run" => return Ok(Box::new(Script::anti_hit_n_run())),
        "expert-simple" => return Ok(Box::new(Expert::anti_simple())),
        "expert-hit-n-run" => return Ok(Box::new(Expert::anti_hit_n_run())),
        _ => {}
    }
    BuiltIn::parse(name)
        .map(|b| Box::new(b) as Box<dyn Player>)
        .ok_or_else(|| {
            Error::config(
                "player",
                format!(
                    "`{name}` is unknown: expected one of {} (optionally @TICKS), or model:PATH",
                    PLAYER_NAMES.join(", ")
                ),
            )
        })
}

/// A player deciding every `frame_skip` ticks instead of its own (a sensitivity check: the
/// built-in AIs at the agent's 50).
pub struct EveryTicks {
    /// The player.
    pub inner: Box<dyn Player>,
    /// Its new frame skip.
    pub frame_skip: u32,
}

impl Player for EveryTicks {
    fn decide(&mut self, game: &Game, me: u8) -> super::rules::ActionSet {
        self.inner.decide(game, me)
    }

    fn frame_skip(&self) -> u32 {
        self.frame_skip
    }
}

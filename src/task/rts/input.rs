//! What the Mini-RTS task's networks see: the policy's head, the state's parts (the current
//! frame, the memory, a game clock) and what the selector reads of them.

use serde::{Deserialize, Serialize};

use crate::data::rts_demo::RTS_STATE_SIZE;
use crate::error::{Error, Result};
use crate::rts::features::FRAME_SIZE;
use crate::task::{Head, TaskSpec};

/// What the RTS task's networks see and emit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct RtsInput {
    /// The policy's head: `flags` (the 9-flag sets) or `categorical` (the primary flag alone).
    pub head: Head,
    /// Whether the state carries the player's memory of the game (else the current frame only:
    /// the compact observation and the own unit counts).
    pub memory: bool,
    /// What the selector reads: `paper`, C(c | s, a_prev) on the whole state and the previous
    /// action; `opponent`, only evidence of the opponent (a departure from the paper).
    pub selector: RtsSelector,
    /// Whether the state ends with a game clock (the decision / 100, capped at 1; [`clock`]),
    /// which every player sees (an opponent-reading selector among its few inputs). It needs
    /// the memory.
    pub clock: bool,
}

impl Default for RtsInput {
    fn default() -> Self {
        RtsInput {
            head: Head::Flags,
            memory: true,
            selector: RtsSelector::Paper,
            clock: false,
        }
    }
}

/// What a Mini-RTS selector reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum RtsSelector {
    /// The paper's C(c | s, a_prev): the whole state and the previous action, which hold the
    /// player's own script (its workers, its units, its flags) as well as the opponent.
    #[default]
    Paper,
    /// Evidence of the opponent alone: the memory's enemy-troop sightings and its hits from out
    /// of sight ([`OPPONENT_FIELDS`]) and the game clock if the state has one
    /// ([`RtsInput::clock`]), with no previous action; trained on the matched and the crossed
    /// games (both experts against each AI, labelled by the opponent). It needs the memory.
    Opponent,
}
crate::choice::choice!(RtsSelector { Paper => "paper", Opponent => "opponent" });

/// The memory fields (`rts::memory::MEMORY_FIELDS`) an opponent-reading selector sees: the
/// enemy troops' sightings (0-9) and the hits from out of sight (12, 13); not whether the enemy
/// barracks or base were seen (10, 11), which the player's own raids decide.
pub const OPPONENT_FIELDS: [usize; 12] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 13];

/// Decisions that the game clock spans (it reads `decision / CLOCK_DECISIONS`, capped at 1).
pub const CLOCK_DECISIONS: f32 = 100.0;

/// The game clock at decision `t` (see [`RtsInput::clock`]).
pub fn clock(t: usize) -> f32 {
    (t as f32 / CLOCK_DECISIONS).min(1.0)
}

impl RtsInput {
    /// The input a model of `spec` was trained with (a flag or categorical head; memory when its
    /// states are the full length).
    pub fn of_spec(spec: &TaskSpec) -> RtsInput {
        let opponent = spec.selector_inputs.is_some();
        RtsInput {
            head: if spec.head == Head::Categorical {
                Head::Categorical
            } else {
                Head::Flags
            },
            memory: spec.state_size >= RTS_STATE_SIZE,
            selector: if opponent {
                RtsSelector::Opponent
            } else {
                RtsSelector::Paper
            },
            clock: spec.state_size > RTS_STATE_SIZE,
        }
    }

    /// Refuse an input that cannot be built: an opponent-reading selector or a clock without
    /// the memory.
    ///
    /// # Errors
    /// A [`Error::Config`] that says why.
    pub fn validate(&self) -> Result<()> {
        if self.memory {
            return Ok(());
        }
        if self.selector == RtsSelector::Opponent {
            return Err(Error::config(
                "selector",
                "an opponent-reading selector reads the memory of the game: it needs the memory \
                 (drop --current-frame)",
            ));
        }
        if self.clock {
            return Err(Error::config(
                "clock",
                "the game clock follows the memory in the state: it needs the memory (drop \
                 --current-frame)",
            ));
        }
        Ok(())
    }

    /// The state length of this input: the current frame, then the memory if it has one, then
    /// the clock if it has one.
    pub fn state_size(&self) -> usize {
        state_size(self.memory) + usize::from(self.clock)
    }

    /// The state indices an opponent-reading selector sees (the [`OPPONENT_FIELDS`] of the
    /// memory, and the clock if the state has one); `None` for the paper's selector.
    pub fn selector_inputs(&self) -> Option<Vec<usize>> {
        (self.selector == RtsSelector::Opponent).then(|| {
            OPPONENT_FIELDS
                .iter()
                .map(|&f| FRAME_SIZE + f)
                .chain(self.clock.then_some(RTS_STATE_SIZE))
                .collect()
        })
    }
}

/// Lay a decision's full state (`full`: the current frame and the memory, length
/// [`RTS_STATE_SIZE`]) out as a state of `out.len()` values: the current frame alone
/// ([`FRAME_SIZE`]), with the memory ([`RTS_STATE_SIZE`]), or with the memory and the game
/// clock at decision `decision` (one more).
pub fn lay_out(full: &[f32], decision: usize, out: &mut [f32]) {
    let n = out.len().min(full.len());
    out[..n].copy_from_slice(&full[..n]);
    if out.len() > RTS_STATE_SIZE {
        out[RTS_STATE_SIZE] = clock(decision);
    }
}

/// The state length for a memory choice.
pub fn state_size(memory: bool) -> usize {
    if memory {
        RTS_STATE_SIZE
    } else {
        FRAME_SIZE
    }
}

//! Mini-RTS, the paper's second task: ELF's `game_MC` rebuilt (see `../shared/MINIRTS.md` for the
//! sourced rules): a 20x20 open map, six unit types, gathering, building, combat with bullets,
//! Manhattan fog of war, the 9 global actions and their rule layer, and the built-in AIs SIMPLE and
//! HIT_N_RUN. Pure and deterministic for a seed; it imports nothing else of the crate.

pub mod ai;
pub mod arena;
pub mod combat;
pub mod expert;
pub mod features;
pub mod fog;
pub mod game;
pub mod map;
pub mod memory;
pub mod orders;
pub mod rules;
pub mod tick;
pub mod units;

#[cfg(test)]
mod tests;

pub use ai::{play, BuiltIn, Player, Script};
pub use game::{Game, Outcome};
pub use rules::{Action, ActionSet};
pub use units::Kind;

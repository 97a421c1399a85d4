//! Triple-GAIL: multi-modal imitation learning of driving skills, with a highway replay
//! simulator, natively and in WebAssembly.
//!
//! The layers, each importing only those above it in this list (see ARCHITECTURE.md):
//! [`sim`] (the world), [`rts`] (Mini-RTS, the second task's game) and [`data`] (demonstrations),
//! [`nn`] (burn modules), [`task`] (what the algorithms run against), [`algo`] (Algorithm 1 and
//! its baselines), [`eval`] (measuring one model: metrics, evaluations, benchmarks),
//! [`experiment`] (the grid and its run records), [`report`] (tables, figures and the sweep from
//! run records), and [`wasm`], the only wasm-bindgen code. The native CLI is
//! `src/bin/triple-gail`.

#![warn(missing_docs)]

pub mod algo;
pub mod choice;
pub mod data;
pub mod error;
pub mod eval;
pub mod experiment;
pub mod nn;
pub mod report;
pub mod rts;
pub mod sim;
pub mod task;
pub mod wasm;

pub use error::{Error, Result};

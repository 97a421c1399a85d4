//! Triple-GAIL: multi-modal imitation learning of driving skills, with a highway replay
//! simulator, natively and in WebAssembly.
//!
//! The core (`sim`, `data`, `nn`, `algo`, `eval`) has no wasm dependency; `wasm` is the only
//! wasm-bindgen code. `algo::trainer::Trainer` runs the paper's Algorithm 1 against any
//! `algo::task::Task`; `algo::task::HighwayTask` is the driving task.

#![warn(missing_docs)]

pub mod algo;
pub mod bench;
pub mod data;
pub mod error;
pub mod eval;
pub mod nn;
pub mod sim;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::{Error, Result};

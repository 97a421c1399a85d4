//! Data: NGSIM files, inverse dynamics, skill labels, demonstrations and the synthetic I-80
//! benchmark. Real and synthetic data go through one pipeline: scene (`sim::scene`) -> labelled
//! windows -> demonstrations and the compact replay store of their traffic (`cut`).

pub mod benchmark;
pub mod cut;
pub mod demo;
pub mod demo_file;
pub mod intent;
pub mod inverse;
pub mod label;
pub mod ngsim;
pub mod ngsim_csv;
pub mod rts_demo;
pub mod synthetic;

pub use demo::{Demo, DemoSet, SkillCounts, Split};
pub use label::{LabelRules, Skill};

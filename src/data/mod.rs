//! Data: scenes (trajectory tables), NGSIM files, skill labels, demonstrations and the synthetic
//! I-80 benchmark. Real and synthetic data go through one pipeline: scene -> windows -> demos.

pub mod demo;
pub mod inverse;
pub mod label;
pub mod ngsim;
pub mod scene;
pub mod synthetic;

pub use demo::{Demo, DemoSet, SkillCounts, Split};
pub use label::{LabelRules, Skill};
pub use scene::{Scene, Track, TrackPoint};

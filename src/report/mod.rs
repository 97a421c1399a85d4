//! Reports of experiment runs: statistics (t intervals, paired differences), Tables I-III and the
//! `i80-intent` tables, the differences tables, the figures and the beta sweep, and an
//! experiment folder rendered whole (`render`). They read run records (`experiment`) and make
//! Markdown and SVG; of the models they measure nothing (only the experts' own panels are drawn
//! from the benchmark).

pub mod differences;
pub mod figures;
pub mod intent_tables;
pub mod render;
pub mod rts_bounds;
pub mod rts_tables;
pub mod stats;
pub mod sweep;
pub mod tables;

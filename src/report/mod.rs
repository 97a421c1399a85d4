//! Reports of experiment runs: statistics (t intervals, paired differences), Tables I-III and the
//! `i80-intent` tables, the differences tables, the figures and the beta sweep. They read run
//! records (`experiment`) and make Markdown and SVG; they measure nothing themselves.

pub mod differences;
pub mod figures;
pub mod intent_tables;
pub mod rts_tables;
pub mod stats;
pub mod sweep;
pub mod tables;

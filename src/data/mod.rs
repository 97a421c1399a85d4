//! Data: scenes (trajectory tables), NGSIM files, skill labels, demonstrations.

pub mod scene;

//! Evaluation: the per-skill position KL divergence and the paper's metrics.

pub mod kl;
pub mod metrics;

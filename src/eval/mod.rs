//! Evaluation: the paper's metrics. So far the per-skill position KL divergence.

pub mod kl;

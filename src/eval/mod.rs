//! Evaluation: the paper's metrics, the per-skill position KL divergence, the evaluation of a
//! deployed agent or of the expert, and the throughput benchmarks.

pub mod bench;
pub mod evaluate;
pub mod kl;
pub mod metrics;

pub use evaluate::{evaluate_agent, evaluate_expert, selection_accuracy};
pub use metrics::{EvalReport, PerSkill};

#[cfg(test)]
mod tests;

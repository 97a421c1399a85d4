//! Measuring one model on one task: the paper's metrics, the per-skill position KL divergence,
//! the evaluation of a deployed agent, of the expert or of a controller that learns nothing
//! (modes, commanded runs, phases, Mini-RTS games), the tasks by kind, and the throughput
//! benchmarks. The experiment grid (`experiment`) and its tables (`report`) sit above.

pub mod bench;
pub mod benchmarks;
pub mod commanded;
pub mod commanded_traces;
pub mod controller_report;
pub mod controllers;
pub mod deploy;
pub mod deployments;
pub mod evaluate;
pub mod kl;
pub mod measured;
pub mod metrics;
pub mod modes;
pub mod onset;
pub mod options;
pub mod phases;
pub mod references;
pub mod rts;
pub mod rts_bounds;
pub mod rts_selection;
pub mod skills;
pub mod tasks;

pub use controllers::{Controller, LabelSource};
pub use deploy::{Deployment, Drive};
pub use evaluate::{
    evaluate_agent, evaluate_controller, evaluate_controller_with, evaluate_deployed,
    evaluate_expert, evaluate_traced, expert_traces, label_rule_accuracy, selection_accuracy,
    Trace,
};
pub use metrics::{EvalReport, PerSkill, SelectionAccuracy};

#[cfg(test)]
mod intent_tests;
#[cfg(test)]
mod tests;

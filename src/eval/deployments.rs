//! The deployments an experiment's run measures beside its test evaluation, by name: the
//! deployment rule's ablation, and on `i80-intent` the stochastic deployments and reactive
//! traffic.

use super::deploy::Drive;
use super::options::EvalOptions;
use crate::algo::Agent;
use crate::task::EvalTraffic;

/// The deployment every driving run with a selector also measures: the selector's argmax at
/// every step, without the deployment rule's hysteresis (its ablation).
pub const NO_HYSTERESIS: &str = "no-hysteresis";

/// Deployments per start of the modes an experiment measures on `i80-intent`.
pub const EXPERIMENT_MODES: usize = 10;

/// The deployments an experiment's run measures on `i80-intent` beside its test evaluation, by
/// name ([`intent_deployment`] gives each one's options): `argmax` with every measure (again in
/// reactive traffic), `sample-commit` for a selector, `prior` for a conditioned generator,
/// `sampled` (draws of the Gaussian policy) for an unconditioned one; the stochastic two also in
/// reactive traffic (`-reactive`).
pub const INTENT_DEPLOYMENTS: [&str; 7] = [
    "argmax",
    "argmax-reactive",
    "sample-commit",
    "sample-commit-reactive",
    "prior",
    "sampled",
    "sampled-reactive",
];

/// The options of the `i80-intent` deployment `name` for `agent`, if it applies to it.
pub fn intent_deployment(name: &str, agent: &Agent) -> Option<EvalOptions> {
    let base = EvalOptions {
        modes: Some(EXPERIMENT_MODES),
        ..Default::default()
    };
    match name {
        "argmax" => Some(EvalOptions {
            commanded: agent.is_conditioned(),
            phases: agent.has_selector(),
            ..base
        }),
        "argmax-reactive" => Some(EvalOptions {
            commanded: agent.is_conditioned(),
            traffic: EvalTraffic::Reactive,
            ..base
        }),
        "sample-commit" => agent.has_selector().then_some(EvalOptions {
            deploy: Some(Drive::SampleCommit),
            ..base
        }),
        "sample-commit-reactive" => agent.has_selector().then_some(EvalOptions {
            deploy: Some(Drive::SampleCommit),
            traffic: EvalTraffic::Reactive,
            ..base
        }),
        "prior" => agent.is_conditioned().then_some(EvalOptions {
            deploy: Some(Drive::Prior),
            ..base
        }),
        "sampled" => (!agent.is_conditioned()).then_some(EvalOptions {
            sample_actions: true,
            ..base
        }),
        "sampled-reactive" => (!agent.is_conditioned()).then_some(EvalOptions {
            sample_actions: true,
            traffic: EvalTraffic::Reactive,
            ..base
        }),
        _ => None,
    }
}

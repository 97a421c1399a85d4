//! The deployments an experiment's run measures beside its test evaluation, each a typed
//! [`DeploymentKey`] (a rule and the traffic) that run files write by its name: the deployment
//! rule's ablation, and on `i80-intent` the stochastic deployments and reactive traffic.

use std::cmp::Ordering;
use std::collections::BTreeMap;
use std::fmt;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::deploy::Drive;
use super::options::EvalOptions;
use crate::algo::Agent;
use crate::task::EvalTraffic;

/// How a model's labels and actions are chosen in one of an experiment's deployments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rule {
    /// The selector's argmax with the deployment rule's hysteresis (the test evaluation's).
    Argmax,
    /// The selector's raw argmax at every step (the hysteresis' ablation).
    NoHysteresis,
    /// A label drawn from the selector at the start and held unless it puts more than 0.9 on
    /// another (a selector's stochastic deployment).
    SampleCommit,
    /// Labels drawn from the law's p(c | s) and held (a conditioned generator's).
    Prior,
    /// Draws of the Gaussian policy (an unconditioned generator's stochastic deployment).
    Sampled,
}

impl Rule {
    /// The rule's name in run files.
    pub fn name(self) -> &'static str {
        match self {
            Rule::Argmax => "argmax",
            Rule::NoHysteresis => "no-hysteresis",
            Rule::SampleCommit => "sample-commit",
            Rule::Prior => "prior",
            Rule::Sampled => "sampled",
        }
    }

    const ALL: [Rule; 5] = [
        Rule::Argmax,
        Rule::NoHysteresis,
        Rule::SampleCommit,
        Rule::Prior,
        Rule::Sampled,
    ];
}

/// One of an experiment's deployments of a model: its rule in `traffic`. A run file names it
/// `rule` in replayed traffic and `rule-reactive` in reactive traffic (`sample-commit-reactive`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DeploymentKey {
    /// How labels and actions are chosen.
    pub rule: Rule,
    /// The other cars.
    pub traffic: EvalTraffic,
}

/// The deployment every driving run with a selector also measures: the selector's argmax at
/// every step, without the deployment rule's hysteresis (its ablation).
pub const NO_HYSTERESIS: DeploymentKey = DeploymentKey::replay(Rule::NoHysteresis);
/// The argmax deployment with every measure (`i80-intent`).
pub const ARGMAX: DeploymentKey = DeploymentKey::replay(Rule::Argmax);

/// Deployments per start of the modes an experiment measures on `i80-intent`.
pub const EXPERIMENT_MODES: usize = 10;

/// The deployments an experiment's run measures on `i80-intent` beside its test evaluation
/// ([`intent_deployment`] gives each one's options): `argmax` with every measure (again in
/// reactive traffic), `sample-commit` for a selector, `prior` for a conditioned generator,
/// `sampled` (draws of the Gaussian policy) for an unconditioned one; the stochastic two also in
/// reactive traffic.
pub const INTENT_DEPLOYMENTS: [DeploymentKey; 7] = [
    ARGMAX,
    DeploymentKey::reactive(Rule::Argmax),
    DeploymentKey::replay(Rule::SampleCommit),
    DeploymentKey::reactive(Rule::SampleCommit),
    DeploymentKey::replay(Rule::Prior),
    DeploymentKey::replay(Rule::Sampled),
    DeploymentKey::reactive(Rule::Sampled),
];

impl DeploymentKey {
    /// `rule` in the recording's replayed traffic.
    pub const fn replay(rule: Rule) -> Self {
        DeploymentKey {
            rule,
            traffic: EvalTraffic::Replay,
        }
    }

    /// `rule` in reactive traffic.
    pub const fn reactive(rule: Rule) -> Self {
        DeploymentKey {
            rule,
            traffic: EvalTraffic::Reactive,
        }
    }

    /// The same rule in `traffic`.
    pub const fn in_traffic(self, traffic: EvalTraffic) -> Self {
        DeploymentKey { traffic, ..self }
    }

    /// Its name in run files.
    pub fn name(&self) -> String {
        match self.traffic {
            EvalTraffic::Replay => self.rule.name().to_string(),
            EvalTraffic::Reactive => format!("{}-reactive", self.rule.name()),
        }
    }

    /// The deployment a run file names `name`, if any.
    pub fn parse(name: &str) -> Option<Self> {
        let (rule, traffic) = match name.strip_suffix("-reactive") {
            Some(r) => (r, EvalTraffic::Reactive),
            None => (name, EvalTraffic::Replay),
        };
        let rule = Rule::ALL.into_iter().find(|r| r.name() == rule)?;
        Some(DeploymentKey { rule, traffic })
    }

    /// A run's stochastic deployment in `traffic` among `deployments`: a selector's
    /// sample-commit, or an unconditioned generator's draws of its policy (whichever the model's
    /// abilities gave it, see [`intent_deployment`]).
    pub fn stochastic<R>(
        deployments: &BTreeMap<DeploymentKey, R>,
        traffic: EvalTraffic,
    ) -> Option<Self> {
        [Rule::SampleCommit, Rule::Sampled]
            .into_iter()
            .map(|r| DeploymentKey { rule: r, traffic })
            .find(|k| deployments.contains_key(k))
    }
}

impl fmt::Display for DeploymentKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

/// By name, so that run files keep their keys' order.
impl Ord for DeploymentKey {
    fn cmp(&self, other: &Self) -> Ordering {
        self.name().cmp(&other.name())
    }
}

impl PartialOrd for DeploymentKey {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Serialize for DeploymentKey {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

impl<'de> Deserialize<'de> for DeploymentKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        DeploymentKey::parse(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown deployment '{name}': a rule of {} (with -reactive in reactive traffic)",
                Rule::ALL.map(Rule::name).join(", ")
            ))
        })
    }
}

/// The options of the `i80-intent` deployment `key` for `agent`, if it applies to it.
pub fn intent_deployment(key: DeploymentKey, agent: &Agent) -> Option<EvalOptions> {
    let base = EvalOptions {
        modes: Some(EXPERIMENT_MODES),
        traffic: key.traffic,
        ..Default::default()
    };
    let replay = key.traffic == EvalTraffic::Replay;
    match key.rule {
        Rule::Argmax => Some(EvalOptions {
            commanded: agent.is_conditioned(),
            phases: replay && agent.has_selector(),
            ..base
        }),
        Rule::SampleCommit => agent.has_selector().then_some(EvalOptions {
            deploy: Some(Drive::SampleCommit),
            ..base
        }),
        Rule::Prior => agent.is_conditioned().then_some(EvalOptions {
            deploy: Some(Drive::Prior),
            ..base
        }),
        Rule::Sampled => (!agent.is_conditioned()).then_some(EvalOptions {
            sample_actions: true,
            ..base
        }),
        Rule::NoHysteresis => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_read_back_from_their_names_and_unknown_names_are_refused() {
        for k in INTENT_DEPLOYMENTS.into_iter().chain([NO_HYSTERESIS]) {
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{}\"", k.name()));
            assert_eq!(serde_json::from_str::<DeploymentKey>(&json).unwrap(), k);
        }
        assert_eq!(
            DeploymentKey::parse("sample-commit-reactive"),
            Some(DeploymentKey::reactive(Rule::SampleCommit))
        );
        let err = serde_json::from_str::<DeploymentKey>("\"argmin\"").unwrap_err();
        assert!(
            err.to_string().contains("unknown deployment 'argmin'"),
            "{err}"
        );
        // as map keys, in the names' order (as run files have always had them)
        let map: BTreeMap<DeploymentKey, u8> = INTENT_DEPLOYMENTS.map(|k| (k, 0)).into();
        let text = serde_json::to_string(&map).unwrap();
        assert!(
            text.starts_with("{\"argmax\":0,\"argmax-reactive\":0,\"prior\":0,"),
            "{text}"
        );
        let back: BTreeMap<DeploymentKey, u8> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, map);
        assert_eq!(
            DeploymentKey::stochastic(&map, EvalTraffic::Reactive),
            Some(DeploymentKey::reactive(Rule::SampleCommit))
        );
    }
}

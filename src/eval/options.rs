//! How a model is evaluated, on either task: one set of options for `Trainer.evaluate` in JS and
//! `triple-gail eval`, and the driving deployment they ask for.

use serde::{Deserialize, Serialize};

use super::deploy::Drive;
use crate::choice::Choice;
use crate::data::Split;
use crate::error::{Error, Result};
use crate::task::{EvalTraffic, LawPart};

/// Mini-RTS games per built-in AI of an evaluation that names no number.
pub const RTS_DEFAULT_GAMES: usize = 100;

/// How a model is evaluated, on either task (`Trainer.evaluate` in JS, `triple-gail eval`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct EvalOptions {
    /// The split (test by default). Driving evaluates the split's demonstrations; Mini-RTS plays
    /// fresh games of the split's match seed (test 1, validation 2; it has no training games).
    pub split: Option<Split>,
    /// Driving: episodes, cycling through the split's demonstrations (all of them once by
    /// default). Mini-RTS: games per built-in AI ([`RTS_DEFAULT_GAMES`] by default).
    pub episodes: Option<usize>,
    /// Drive the generator with each episode's true label (the paper's "+label" rows).
    pub demo_labels: bool,
    /// Act with the mean of the marginal policy sum_c C(c|s) pi(a|s,c) (driving only).
    pub mixture: bool,
    /// Driving: where the generator's label comes from (`argmax` by default; `demoLabels` and
    /// `mixture` are the same as `demo-label` and `mixture` here).
    pub deploy: Option<Drive>,
    /// Driving: act with draws from the generator's Gaussian policy instead of its mean.
    pub sample_actions: bool,
    /// Driving: the other cars of the evaluation episodes (`replay` by default).
    pub traffic: EvalTraffic,
    /// `i80-intent`, a diagnostic: the part of the model's action the experts' law takes over
    /// (`onset`, `acceleration` or `both`; none by default).
    pub law: Option<LawPart>,
    /// `i80-intent`: measure the deployment's skills against the counterfactual experts on the
    /// split's starts in lanes 2-5 (`modeTv`, blending), with this many deployments per start.
    pub modes: Option<usize>,
    /// `i80-intent`: command every feasible label from every such start (`controllability`,
    /// `klPerCommandedSkill`, crossing times).
    pub commanded: bool,
    /// `i80-intent`: the selector's accuracy, NLL and calibration by phase, teacher-forced and
    /// closed-loop, beside the law's.
    pub phases: bool,
    /// Driving: every episode's outcome in the report (`perEpisode`), for statistics over test
    /// scenes (Mini-RTS ignores it).
    pub per_episode: bool,
}

impl EvalOptions {
    /// The split, test by default.
    pub fn split(&self) -> Split {
        self.split.unwrap_or(Split::Test)
    }

    /// The driving deployment these options ask for.
    ///
    /// # Errors
    /// [`Error::Config`] when `demoLabels` and `mixture` are both set, or `deploy` asks for
    /// another deployment than they do.
    pub fn drive(&self) -> Result<Drive> {
        let flags = match (self.demo_labels, self.mixture) {
            (true, true) => {
                return Err(Error::config(
                    "demoLabels and mixture",
                    "exclude each other",
                ))
            }
            (true, false) => Some(Drive::DemoLabel),
            (false, true) => Some(Drive::Mixture),
            (false, false) => None,
        };
        match (flags, self.deploy) {
            (Some(f), Some(d)) if f != d => Err(Error::config(
                "deploy",
                format!(
                    "is '{}' but {} asks for '{}'",
                    d.name(),
                    if f == Drive::Mixture {
                        "mixture"
                    } else {
                        "demoLabels"
                    },
                    f.name()
                ),
            )),
            (f, d) => Ok(d.or(f).unwrap_or_default()),
        }
    }

    /// Whether any of the `i80-intent` measures is asked for.
    pub fn intent_measures(&self) -> bool {
        self.modes.is_some() || self.commanded || self.phases
    }
}

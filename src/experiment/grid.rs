//! The experiment's grid: its variants (the rows of Tables I-III), how a run is configured, and
//! [`run`], the one runner that trains a variant with a seed on any [`Measured`] task and
//! evaluates it (learning curve on validation data, then test data with the selected and the
//! true label).

use std::collections::BTreeMap;
use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};
use web_time::Instant;

use crate::algo::{train, Preset, Step, TrainConfig, Trainer};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::eval::deployments::DeploymentKey;
use crate::eval::evaluate::Trace;
use crate::eval::measured::{Measured, Summary};
use crate::eval::options::EvalOptions;
use crate::nn::Compute;
use crate::task::rts::{RtsInput, RtsSelector};
use crate::task::Head;

/// A row of the grid: a name and the config overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Its name in the tables and file names.
    pub name: &'static str,
    /// Overrides of the preset.
    pub overrides: serde_json::Value,
    /// Driving: only this many of the task's history features ([`Measured::with_history`];
    /// the task's own by default).
    pub history: Option<usize>,
    /// Mini-RTS: the policy head and the state's memory ([`Measured::with_rts_input`]; flags
    /// and memory by default). A variant that sets it runs on Mini-RTS only.
    pub rts: Option<RtsInput>,
    /// Driving: the onset head ([`Measured::with_onset`]); a variant that sets it runs only on
    /// a benchmark whose demonstrations record the experts' decisions (`i80-intent`).
    pub onset: bool,
    /// Driving, with the onset head: the lane-change primitive steers a change once begun
    /// (`HighwayTask::with_primitive`).
    pub primitive: bool,
}

/// Every trained variant of the experiment, in the tables' order: the four algorithms, BC with
/// the true label, both ablations, the adversarial methods without warm start, Triple-GAIL
/// without its selector's warm start alone, Triple-GAIL without the history lags of 80
/// and 130 steps (where the task has them), and on Mini-RTS the categorical head on the primary
/// flag (BC and Triple-GAIL), Triple-GAIL on the current frame alone (no memory), and the
/// diagnosis `trpo-win-reward`: the same warm start and TRPO, rewarded by the games' results
/// instead of a discriminator, over whole games; on `i80-intent` the five rows with the onset
/// head (`-onset`: BC, BC+label, GAIL, CGAIL, Triple-GAIL) and four with the onset head and the
/// lane-change primitive (`-primitive`: GAIL, BC+label, CGAIL, Triple-GAIL). [`ABSORBING`] is listed for
/// `--variants` only.
pub fn variants() -> Vec<Variant> {
    use serde_json::json;
    let v = |name, overrides| Variant {
        name,
        overrides,
        history: None,
        rts: None,
        onset: false,
        primitive: false,
    };
    let onset = |name, overrides| Variant {
        onset: true,
        ..v(name, overrides)
    };
    let primitive = |name, overrides| Variant {
        primitive: true,
        ..onset(name, overrides)
    };
    let categorical = RtsInput {
        head: Head::Categorical,
        memory: true,
        selector: RtsSelector::Paper,
        clock: false,
    };
    vec![
        v("bc", json!({"algorithm": "bc"})),
        v("bc+label", json!({"algorithm": "bc", "conditioned": true})),
        v("gail", json!({"algorithm": "gail"})),
        v("cgail", json!({"algorithm": "cgail"})),
        v("triple-gail", json!({"algorithm": "triple-gail"})),
        v(
            "triple-gail-no-re",
            json!({"algorithm": "triple-gail", "lambdaE": 0.0, "selectorWarmEpochs": 0}),
        ),
        v(
            "triple-gail-no-rg",
            json!({"algorithm": "triple-gail", "lambdaG": {"max": 0.0}}),
        ),
        v("gail-no-warm", json!({"algorithm": "gail", "bcEpochs": 0})),
        v(
            "cgail-no-warm",
            json!({"algorithm": "cgail", "bcEpochs": 0}),
        ),
        v(
            "triple-gail-no-warm",
            json!({"algorithm": "triple-gail", "bcEpochs": 0, "selectorWarmEpochs": 0}),
        ),
        v(
            "triple-gail-no-selector-warm",
            json!({"algorithm": "triple-gail", "selectorWarmEpochs": 0}),
        ),
        v(
            ABSORBING,
            json!({"algorithm": "triple-gail", "absorbing": true}),
        ),
        onset("bc-onset", json!({"algorithm": "bc"})),
        onset(
            "bc+label-onset",
            json!({"algorithm": "bc", "conditioned": true}),
        ),
        onset("gail-onset", json!({"algorithm": "gail"})),
        onset("cgail-onset", json!({"algorithm": "cgail"})),
        onset("triple-gail-onset", json!({"algorithm": "triple-gail"})),
        primitive("gail-primitive", json!({"algorithm": "gail"})),
        primitive(
            "bc+label-primitive",
            json!({"algorithm": "bc", "conditioned": true}),
        ),
        primitive("cgail-primitive", json!({"algorithm": "cgail"})),
        primitive("triple-gail-primitive", json!({"algorithm": "triple-gail"})),
        Variant {
            history: Some(4),
            ..v(SHORT_LAGS, json!({"algorithm": "triple-gail"}))
        },
        Variant {
            rts: Some(categorical),
            ..v("bc-categorical", json!({"algorithm": "bc"}))
        },
        Variant {
            rts: Some(categorical),
            ..v(
                "triple-gail-categorical",
                json!({"algorithm": "triple-gail"}),
            )
        },
        Variant {
            rts: Some(RtsInput {
                head: Head::Flags,
                memory: false,
                selector: RtsSelector::Paper,
                clock: false,
            }),
            ..v(
                "triple-gail-current-frame",
                json!({"algorithm": "triple-gail"}),
            )
        },
        Variant {
            // a departure from the paper: the selector reads only evidence of the opponent and
            // learns from the matched and crossed games; R_G off (on the generator's own games
            // the player is the label, which would teach it the player again)
            rts: Some(RtsInput {
                selector: RtsSelector::Opponent,
                ..RtsInput::default()
            }),
            ..v(
                OPPONENT_SELECTOR,
                json!({"algorithm": "triple-gail", "lambdaG": {"max": 0.0}}),
            )
        },
        Variant {
            // the default input: it only marks the diagnosis as Mini-RTS's
            rts: Some(RtsInput::default()),
            ..v(
                "trpo-win-reward",
                json!({"algorithm": "gail", "reward": "environment"}),
            )
        },
    ]
}

/// Triple-GAIL on Mini-RTS with the opponent-reading selector (`task::rts::RtsSelector::Opponent`,
/// without R_G): a departure from the paper's C(c | s, a_prev), whose row in Table III is an
/// ablation of it.
pub const OPPONENT_SELECTOR: &str = "triple-gail-opponent";

/// Triple-GAIL with absorbing states (DAC's treatment of an episode's terminal end): the
/// switch's measurement, run by name (`--variants`), not in the default grid.
pub const ABSORBING: &str = "triple-gail-absorbing";

/// The variant without the history lags of 80 and 130 steps. It is the same as `triple-gail`
/// on a task that has no more than four lags (`i80-intent`), so an experiment runs it only
/// where the task has more ([`Measured::history_lags`]).
pub const SHORT_LAGS: &str = "triple-gail-short-lags";

/// The variant called `name`.
pub fn variant(name: &str) -> Result<Variant> {
    variants()
        .into_iter()
        .find(|v| v.name == name)
        .ok_or_else(|| {
            let names: Vec<_> = variants().iter().map(|v| v.name).collect();
            Error::config(
                "variant",
                format!("`{name}` is unknown (one of {})", names.join(", ")),
            )
        })
}

/// A validation point of a learning curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CurvePoint {
    /// Iterations done.
    pub iteration: usize,
    /// Skill success on the validation split.
    pub skill_success: f64,
    /// Per-step selection accuracy (argmax) on the validation split (absent without a selector).
    pub selection_accuracy: Option<f64>,
    /// The size of the selector's adversarial signal at this iteration
    /// (`IterationMetrics::selector_signal_spread`; Triple-GAIL only, whose selector learns from
    /// it, and absent in runs made before it was logged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selector_signal: Option<f64>,
    /// The discriminator's accuracy in this iteration's update (adversarial runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_accuracy: Option<f64>,
    /// The within-label standard deviation of the generator's reward in this iteration
    /// (`IterationMetrics::reward_std`; adversarial runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reward_std: Option<f64>,
}

/// How a grid's runs are made: the preset, and optionally fewer (or more) iterations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSettings {
    /// The preset every variant starts from.
    pub preset: Preset,
    /// Overrides the preset's iterations.
    pub iterations: Option<usize>,
    /// Validation points of the learning curve every this many iterations.
    pub curve_every: usize,
    /// Where the networks run. Not part of a run's identity: run files are named by variant and
    /// seed, so a resumed grid keeps the runs already made, on either backend.
    pub compute: Compute,
}

/// The preset's config with the variant's overrides and `seed`.
pub fn run_config(grid: &GridSettings, variant: &Variant, seed: u64) -> Result<TrainConfig> {
    let mut over = variant.overrides.clone();
    over["preset"] = serde_json::to_value(grid.preset).expect("a preset serialises");
    over["seed"] = seed.into();
    if let Some(n) = grid.iterations {
        over["iterations"] = n.into();
    }
    TrainConfig::from_json(over)
}

/// One trained and evaluated run of a grid, on a task whose evaluation reports `R`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Run<R> {
    /// The variant.
    pub variant: String,
    /// The training seed.
    pub seed: u64,
    /// The full config.
    pub config: TrainConfig,
    /// Fingerprint of the demonstrations.
    pub fingerprint: String,
    /// Wall time of training and evaluation (s).
    pub seconds: f64,
    /// The test evaluation, labels from the model's own selector (or none).
    pub test: R,
    /// The test evaluation with the true label (conditioned models only).
    pub test_label: Option<R>,
    /// The validation measure ([`Summary`]) over training.
    pub curve: Vec<CurvePoint>,
    /// The test episodes for figures (driving, where asked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traces: Option<Vec<Trace>>,
    /// The task's further deployments of the model on the test split
    /// ([`Measured::deployments`]; on `i80-intent` with the benchmark's measures), written by
    /// their names.
    #[serde(default = "BTreeMap::new", skip_serializing_if = "BTreeMap::is_empty")]
    pub deployments: BTreeMap<DeploymentKey, R>,
    /// Per label, test episodes commanded that label, for the commanded Figure 2
    /// ([`Measured::commanded_traces`]; where traces are kept, on `i80-intent`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub commanded_traces: Option<Vec<Vec<Trace>>>,
}

/// Which of a run's test evaluations a table row reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// The test evaluation, labels from the model's own selector (or none).
    Selected,
    /// The test evaluation with the true label (conditioned runs only).
    TrueLabel,
    /// One of the run's further deployments ([`Run::deployments`]).
    Deployment(DeploymentKey),
}

/// The test reports of `variant`'s runs at `at` (runs without that evaluation are left out).
pub fn reports_of<'a, R>(runs: &'a [Run<R>], variant: &str, at: At) -> Vec<&'a R> {
    runs.iter()
        .filter(|r| r.variant == variant)
        .filter_map(|r| match at {
            At::Selected => Some(&r.test),
            At::TrueLabel => r.test_label.as_ref(),
            At::Deployment(d) => r.deployments.get(&d),
        })
        .collect()
}

/// How a grid's run is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Episodes of the final test evaluation ([`EvalOptions::episodes`]; its default if `None`).
    pub test_episodes: Option<usize>,
    /// Episodes of each learning-curve point on the validation split.
    pub curve_episodes: Option<usize>,
    /// Keep the test episodes' traces (for Figure 2).
    pub traces: bool,
}

/// Train `variant` with `seed` on `task`, measuring on validation data every `grid.curve_every`
/// iterations and on test data at the end (also with the true label where the generator is
/// conditioned).
///
/// # Errors
/// [`Error::Config`] for an invalid variant config, [`Error::Numeric`] for a failed iteration.
pub fn run<T: Measured>(
    task: &T,
    grid: &GridSettings,
    variant: &Variant,
    seed: u64,
    o: &RunOptions,
) -> Result<Run<T::Report>> {
    let t0 = Instant::now();
    let config = run_config(grid, variant, seed)?;
    let task = &match variant.history {
        Some(lags) => task.with_history(lags)?,
        None => task.clone(),
    };
    let task = &match variant.rts {
        Some(input) => task.with_rts_input(input)?,
        None => task.clone(),
    };
    let task = &if variant.onset {
        task.with_onset(variant.primitive)?
    } else {
        task.clone()
    };
    let mut t = Trainer::new_on(task.clone(), config.clone(), grid.compute)?;
    let curve_options = EvalOptions {
        split: Some(Split::Validation),
        episodes: o.curve_episodes,
        ..Default::default()
    };
    let adversarial = config.algorithm != crate::algo::Algorithm::Bc;
    let mut curve = Vec::new();
    let mut point = |t: &Trainer<T>, step: &Step<'_>| -> Result<ControlFlow<()>> {
        if step.every(grid.curve_every.max(1)) {
            let (m, agent) = (step.metrics, t.agent());
            let r = task.measure(&agent, &curve_options)?;
            curve.push(CurvePoint {
                iteration: step.iteration,
                skill_success: r.skill_success(),
                selection_accuracy: r.selection_accuracy().filter(|_| agent.has_selector()),
                selector_signal: agent.has_selector().then_some(m.selector_signal_spread),
                d_accuracy: adversarial.then_some(m.d_accuracy),
                reward_std: adversarial.then_some(m.reward_std),
            });
        }
        Ok(ControlFlow::Continue(()))
    };
    train(&mut t, config.iterations, &mut point)?;
    let agent = t.agent();
    let test_options = EvalOptions {
        episodes: o.test_episodes,
        per_episode: true,
        ..Default::default()
    };
    let (test, traces) = task.measure_traced(&agent, &test_options, o.traces)?;
    let label_options = EvalOptions {
        demo_labels: true,
        ..test_options
    };
    let test_label = agent
        .is_conditioned()
        .then(|| task.measure(&agent, &label_options))
        .transpose()?;
    let deployments = task.deployments(&agent)?;
    let commanded_traces = if o.traces {
        task.commanded_traces(&agent)?
    } else {
        None
    };
    Ok(Run {
        variant: variant.name.into(),
        seed,
        config,
        fingerprint: task.fingerprint(),
        seconds: t0.elapsed().as_secs_f64(),
        test,
        test_label,
        curve,
        traces,
        deployments,
        commanded_traces,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variant_makes_a_valid_config() {
        let grid = GridSettings {
            preset: Preset::Quick,
            iterations: Some(7),
            curve_every: 1,
            compute: crate::nn::Compute::Cpu,
        };
        for v in variants() {
            let c = run_config(&grid, &v, 3).unwrap();
            assert_eq!((c.seed, c.iterations), (3, 7), "{}", v.name);
        }
        let no_re = run_config(&grid, &variant("triple-gail-no-re").unwrap(), 1).unwrap();
        assert_eq!((no_re.lambda_e, no_re.selector_warm_epochs), (0.0, 0));
        assert!(variant("nope")
            .unwrap_err()
            .to_string()
            .contains("triple-gail"));
        let alone = run_config(&grid, &variant("triple-gail-no-selector-warm").unwrap(), 1);
        let alone = alone.unwrap();
        assert_eq!(alone.selector_warm_epochs, 0);
        assert!(alone.bc_epochs > 0, "the generator keeps its warm start");
    }

    #[test]
    fn the_short_lags_variant_drops_the_two_longest_lags() {
        use crate::data::synthetic::{generate, Benchmark};
        use crate::task::{HighwayTask, Task};
        let mut config = Benchmark::I80Synthetic.config(1, None, None).unwrap();
        (
            config.per_skill,
            config.validation_per_skill,
            config.test_per_skill,
        ) = (2, 1, 1);
        let set = std::sync::Arc::new(generate(&config, &mut |_, _| {}).unwrap());
        let task = HighwayTask::new(set).unwrap();
        let v = variant(SHORT_LAGS).unwrap();
        let short = Measured::with_history(&task, v.history.unwrap()).unwrap();
        assert_eq!(task.spec().state_size - short.spec().state_size, 2);
        let (full, cut) = (task.expert(Split::Train), short.expert(Split::Train));
        let (n, m) = (task.spec().state_size, short.spec().state_size);
        assert_eq!(
            &full.states[..m],
            &cut.states[..m],
            "the same first features"
        );
        assert_eq!(full.states.len() / n, cut.states.len() / m);
        let more = Measured::with_history(&task, 7).err().unwrap().to_string();
        assert!(
            more.contains("7 lags asked; this benchmark's states have 6"),
            "{more}"
        );
    }
}

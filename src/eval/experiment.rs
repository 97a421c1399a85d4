//! The paper's experiment as a grid: every algorithm variant of Tables I and II trained over
//! several seeds, each run evaluated on the test split (with the selected label and, where the
//! generator is conditioned, with the true label), beside the rows a benchmark gives for free.
//!
//! One run is one [`RunRecord`] (a JSON file); [`table1`] and [`table2`] render any set of them
//! as Markdown with mean +- std over seeds and the paper's own numbers beside, so a grid can be
//! run in pieces, resumed, or merged from several machines.

use serde::{Deserialize, Serialize};
use web_time::Instant;

use super::evaluate::{evaluate_agent, evaluate_traced, Drive, Trace};
use super::metrics::{EvalReport, SelectionAccuracy};
use crate::algo::{Preset, TrainConfig, Trainer};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::nn::Compute;
use crate::task::Task;

/// A row of the grid: a name and the config overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Its name in the tables and file names.
    pub name: &'static str,
    /// Overrides of the preset.
    pub overrides: serde_json::Value,
}

/// Every trained variant of the experiment, in the tables' order: the four algorithms, BC with
/// the true label, both ablations, and the adversarial methods without warm start.
pub fn variants() -> Vec<Variant> {
    use serde_json::json;
    let v = |name, overrides| Variant { name, overrides };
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
    ]
}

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
}

/// One trained and evaluated run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RunRecord {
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
    /// The test split, labels from the model's own selector (or none).
    pub test: EvalReport,
    /// The test split with the true label driving the generator (conditioned models only).
    pub test_label: Option<EvalReport>,
    /// Validation skill success and selection accuracy over training.
    pub curve: Vec<CurvePoint>,
    /// The test episodes for Figure 2 (the first seed only).
    pub traces: Option<Vec<Trace>>,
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

/// Train `config` on `task`, with a learning-curve point from `point` (given the trainer and the
/// iterations done) every `curve_every` iterations and at the end.
pub fn train_with_curve<T: Task + Clone>(
    task: &T,
    (config, compute): (&TrainConfig, Compute),
    curve_every: usize,
    progress: &mut dyn FnMut(usize, usize),
    point: &mut dyn FnMut(&Trainer<T>, usize) -> Result<CurvePoint>,
) -> Result<(Trainer<T>, Vec<CurvePoint>)> {
    let mut t = Trainer::new_on(task.clone(), config.clone(), compute)?;
    let n = config.iterations;
    let mut curve = Vec::new();
    for i in 0..n {
        t.iterate()?;
        progress(i + 1, n);
        if (i + 1) % curve_every.max(1) == 0 || i + 1 == n {
            curve.push(point(&t, i + 1)?);
        }
    }
    Ok((t, curve))
}

/// Train `variant` with `seed` on `task`, evaluating on the validation split every
/// `grid.curve_every` iterations and on the test split at the end; `traces` keeps the test
/// episodes.
pub fn run<T: Task + Clone>(
    task: &T,
    grid: &GridSettings,
    variant: &Variant,
    seed: u64,
    traces: bool,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunRecord> {
    let t0 = Instant::now();
    let config = run_config(grid, variant, seed)?;
    let (t, curve) = train_with_curve(
        task,
        (&config, grid.compute),
        grid.curve_every,
        progress,
        &mut |t, i| {
            let r = evaluate_agent(&t.agent(), task, Split::Validation, None, Drive::Selector)?;
            Ok(CurvePoint {
                iteration: i,
                skill_success: r.skill_success_rate,
                selection_accuracy: r.selection_accuracy,
            })
        },
    )?;
    let agent = t.agent();
    let (test, trace) = evaluate_traced(&agent, task, Split::Test, None, Drive::Selector)?;
    let test_label = agent
        .is_conditioned()
        .then(|| evaluate_agent(&agent, task, Split::Test, None, Drive::DemoLabel))
        .transpose()?;
    Ok(RunRecord {
        variant: variant.name.into(),
        seed,
        config,
        fingerprint: task.fingerprint(),
        seconds: t0.elapsed().as_secs_f64(),
        test,
        test_label,
        curve,
        traces: traces.then_some(trace),
    })
}

/// The rows that learn nothing, measured once (they have no seed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Baselines {
    /// Constant speed, zero steering.
    pub zero: EvalReport,
    /// The label-blind IDM lane keeper.
    pub keep: EvalReport,
    /// The label-blind IDM + MOBIL autopilot (the synthetic experts' own law).
    pub autopilot: EvalReport,
    /// The expert replaying its actions.
    pub expert: EvalReport,
    /// The rule that reads the label from the lateral displacement so far.
    pub label_rule: SelectionAccuracy,
}

/// Mean and sample standard deviation.
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

fn cell(v: &[f64], scale: f64, digits: usize) -> String {
    if v.is_empty() {
        return "-".into();
    }
    let (m, s) = mean_std(v);
    format!("{:.*} ± {:.*}", digits, m * scale, digits, s * scale)
}

/// Table I's rows: (row name, variant, with the true label), the paper's numbers (success %,
/// mean distance m, KL left / keep / right) where it has the row.
const TABLE1: [(&str, &str, bool, Option<&str>); 13] = [
    (
        "BC",
        "bc",
        false,
        Some("6.8 ± 3.2; 81.7 ± 3.1; 3827 / 4008 / 2581"),
    ),
    ("BC+label", "bc+label", true, None),
    (
        "GAIL",
        "gail",
        false,
        Some("73.9 ± 1.3; 168.4 ± 5.2; 1764 / 1893 / 606"),
    ),
    (
        "CGAIL",
        "cgail",
        false,
        Some("65.5 ± 0.9; 149.8 ± 7.2; 1297 / 1892 / 977"),
    ),
    (
        "Triple-GAIL",
        "triple-gail",
        false,
        Some("80.9 ± 1.2; 179.6 ± 3.6; 447 / 685 / 392"),
    ),
    ("CGAIL+label", "cgail", true, None),
    ("Triple-GAIL+label", "triple-gail", true, None),
    ("Triple-GAIL \\ R_E", "triple-gail-no-re", false, None),
    ("Triple-GAIL \\ R_G", "triple-gail-no-rg", false, None),
    ("GAIL, no warm start", "gail-no-warm", false, None),
    ("CGAIL, no warm start", "cgail-no-warm", false, None),
    (
        "Triple-GAIL, no warm start",
        "triple-gail-no-warm",
        false,
        None,
    ),
    (
        "Triple-GAIL+label, no warm start",
        "triple-gail-no-warm",
        true,
        None,
    ),
];

fn reports<'a>(runs: &'a [RunRecord], variant: &str, label: bool) -> Vec<&'a EvalReport> {
    runs.iter()
        .filter(|r| r.variant == variant)
        .filter_map(|r| {
            if label {
                r.test_label.as_ref()
            } else {
                Some(&r.test)
            }
        })
        .collect()
}

fn table1_row(name: &str, rs: &[&EvalReport], seeds: &str, paper: &str) -> String {
    let f = |g: &dyn Fn(&EvalReport) -> f64| rs.iter().map(|r| g(r)).collect::<Vec<_>>();
    format!(
        "| {name} | {seeds} | {} | {} | {} | {} | {} | {} | {paper} |\n",
        cell(&f(&|r| r.skill_success_rate), 100.0, 1),
        cell(&f(&|r| r.success_rate), 100.0, 1),
        cell(&f(&|r| r.mean_distance_m), 1.0, 1),
        cell(&f(&|r| r.kl_per_skill.left), 1.0, 2),
        cell(&f(&|r| r.kl_per_skill.keep), 1.0, 2),
        cell(&f(&|r| r.kl_per_skill.right), 1.0, 2),
    )
}

/// Table I as Markdown: skill success, success, mean distance and per-skill KL, mean ± std over
/// the runs' seeds, then the trivial rows and the expert.
pub fn table1(runs: &[RunRecord], base: &Baselines) -> String {
    let mut s = String::from(
        "| algorithm | seeds | skill success (%) | success (%) | mean distance (m) | KL left | KL keep | KL right | paper: success %; distance m; KL left / keep / right |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, variant, label, paper) in TABLE1 {
        let rs = reports(runs, variant, label);
        if rs.is_empty() {
            continue;
        }
        s += &table1_row(name, &rs, &rs.len().to_string(), paper.unwrap_or(""));
    }
    for (name, r, paper) in [
        ("zero controller (no learning)", &base.zero, ""),
        ("IDM lane keeper (no learning)", &base.keep, ""),
        (
            "IDM + MOBIL autopilot (the experts' law)",
            &base.autopilot,
            "",
        ),
        ("expert replay", &base.expert, "100; 210 ± 2.1; 0 / 0 / 0"),
    ] {
        s += &table1_row(name, &[r], "-", paper);
    }
    s
}

/// Table II as Markdown: the selection accuracies (argmax, with hysteresis, before the
/// crossing), mean ± std over seeds, the paper's argmax figure beside, and the label rule.
pub fn table2(runs: &[RunRecord], base: &Baselines) -> String {
    let mut s = String::from(
        "| algorithm | seeds | accuracy (%) | with hysteresis (%) | before the crossing (%) | paper (%) |\n|---|---|---|---|---|---|\n",
    );
    for (name, variant, paper) in [
        ("CGAIL", "cgail", "83.2"),
        ("Triple-GAIL", "triple-gail", "90.7"),
        ("Triple-GAIL \\ R_E", "triple-gail-no-re", "69.6"),
        ("Triple-GAIL \\ R_G", "triple-gail-no-rg", "81.3"),
        ("CGAIL, no warm start", "cgail-no-warm", ""),
        ("Triple-GAIL, no warm start", "triple-gail-no-warm", ""),
    ] {
        let rs = reports(runs, variant, false);
        if rs.is_empty() {
            continue;
        }
        let f = |g: &dyn Fn(&EvalReport) -> Option<f64>| {
            rs.iter().filter_map(|r| g(r)).collect::<Vec<_>>()
        };
        s += &format!(
            "| {name} | {} | {} | {} | {} | {paper} |\n",
            rs.len(),
            cell(&f(&|r| r.selection_accuracy), 100.0, 1),
            cell(&f(&|r| r.selection_accuracy_hysteresis), 100.0, 1),
            cell(&f(&|r| r.selection_accuracy_pre_crossing), 100.0, 1),
        );
    }
    let l = &base.label_rule;
    s += &format!(
        "| rule: sign of the lateral displacement so far (no learning) | - | {:.1} | {:.1} | {:.1} | |\n",
        100.0 * l.raw,
        100.0 * l.hysteresis,
        100.0 * l.pre_crossing
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_sample_std() {
        let (m, s) = mean_std(&[1.0, 2.0, 3.0, 4.0]);
        assert!((m - 2.5).abs() < 1e-12 && (s - 1.290_994_448_735_805_6).abs() < 1e-12);
        assert_eq!(mean_std(&[3.0]), (3.0, 0.0));
        assert_eq!(cell(&[0.5, 0.7], 100.0, 1), "60.0 ± 14.1");
        assert_eq!(cell(&[], 1.0, 1), "-");
    }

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
    }
}

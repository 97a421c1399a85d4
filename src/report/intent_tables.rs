//! The tables of the experiment on `i80-intent`: every model's deployments (modes,
//! controllability, selection before the decision) beside the rows that learn nothing
//! (`experiment::records::intent_baselines`), their phases, and their differences.

use super::differences::difference_cell;
use super::stats::{difference, estimate, paired_difference};
use super::tables::cell;
use crate::eval::deployments::{DeploymentKey, Rule, ARGMAX, INTENT_DEPLOYMENTS, NO_HYSTERESIS};
use crate::eval::metrics::EvalReport;
use crate::eval::phases::{PhaseReport, PhaseScore, SelectionByPhase};
use crate::experiment::records::{Baselines, RunRecord, INTENT_ROWS};
use crate::task::EvalTraffic;

/// The `i80-intent` table as Markdown: per variant and deployment, skill success, success,
/// `modeTv`, the abort rate, controllability (left / keep / right, and the smallest) and the
/// selector's accuracy before the decision (teacher-forced / closed-loop), each the mean over
/// seeds with its 95% t interval where it varies; then the rows that learn nothing.
pub fn intent_table(runs: &[RunRecord], base: &Baselines) -> String {
    let mut s = String::from(
        "| model | deployment | seeds | skill success (%) | success (%) | modeTv | abort (%) | controllability L / K / R | min | selection before the decision, TF / CL (%) |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut names: Vec<&str> = Vec::new();
    for r in runs {
        if !r.deployments.is_empty() && !names.contains(&r.variant.as_str()) {
            names.push(&r.variant);
        }
    }
    let row = |model: &str, dep: &str, rs: &[&EvalReport], seeds: &str| -> String {
        let f = |g: &dyn Fn(&EvalReport) -> Option<f64>| {
            rs.iter().filter_map(|r| g(r)).collect::<Vec<_>>()
        };
        let c = |g: &dyn Fn(&EvalReport) -> Option<f64>, scale, digits| {
            cell(&f(g), scale, digits, false)
        };
        let ctl = |g: fn(&crate::eval::commanded::Controllability) -> Option<f64>| {
            let v = f(&|r| r.commanded.as_ref().and_then(|c| g(&c.controllability)));
            estimate(&v).map_or("-".into(), |e| format!("{:.2}", e.mean))
        };
        format!(
            "| {model} | {dep} | {seeds} | {} | {} | {} | {} | {} / {} / {} | {} | {} / {} |\n",
            c(&|r| Some(r.skill_success_rate), 100.0, 1),
            c(&|r| Some(r.success_rate), 100.0, 1),
            c(&|r| r.modes.as_ref().map(|m| m.mode_tv), 1.0, 3),
            c(&|r| r.modes.as_ref().map(|m| m.abort_rate), 100.0, 1),
            ctl(|c| c.left),
            ctl(|c| c.keep),
            ctl(|c| c.right),
            c(
                &|r| r.commanded.as_ref().and_then(|c| c.controllability.min),
                1.0,
                2
            ),
            c(
                &|r| r
                    .phases
                    .as_ref()
                    .and_then(|p| p.teacher_forced)
                    .map(|t| t.before_decision.accuracy),
                100.0,
                1
            ),
            c(
                &|r| r
                    .phases
                    .as_ref()
                    .and_then(|p| p.closed_loop)
                    .map(|t| t.before_decision.accuracy),
                100.0,
                1
            ),
        )
    };
    for v in names {
        for dep in INTENT_DEPLOYMENTS.into_iter().chain([NO_HYSTERESIS]) {
            let rs: Vec<&EvalReport> = runs
                .iter()
                .filter(|r| r.variant == v)
                .filter_map(|r| r.deployments.get(&dep))
                .collect();
            if !rs.is_empty() {
                s += &row(v, &dep.name(), &rs, &rs.len().to_string());
            }
        }
    }
    for traffic in ["", ", reactive"] {
        for (name, ..) in INTENT_ROWS {
            if let Some(r) = base.intent.get(&format!("{name}{traffic}")) {
                s += &row(&format!("{name}{traffic}"), "(learns nothing)", &[r], "-");
            }
        }
    }
    s
}

/// Table II on `i80-intent` as Markdown: per model with a selector (its `argmax` deployment),
/// the accuracy and NLL of its labels in each phase (before the expert's decision, from the
/// decision to the crossing, after it), teacher-forced on the expert's states and closed-loop
/// on its own rollouts, mean over seeds with a 95% t interval; then the law's p(c | s) (the
/// ceiling of a selector that sees the state) and the hindsight rule, which learn nothing.
pub fn intent_table2(runs: &[RunRecord], base: &Baselines) -> String {
    type Phase = fn(&SelectionByPhase) -> PhaseScore;
    type Loop = fn(&PhaseReport) -> Option<SelectionByPhase>;
    const PHASES: [(&str, Phase); 3] = [
        ("before the decision", |p| p.before_decision),
        ("decision to crossing", |p| p.decision_to_crossing),
        ("after the crossing", |p| p.after_crossing),
    ];
    let mut s = String::from("| model | seeds |");
    for (name, _) in PHASES {
        s += &format!(" {name}: accuracy TF / CL (%) | NLL TF / CL |");
    }
    s += "\n|---|---|";
    s += &"---|---|".repeat(PHASES.len());
    s += "\n";
    let mut names: Vec<&str> = Vec::new();
    for r in runs {
        let has = r
            .deployments
            .get(&ARGMAX)
            .is_some_and(|d| d.phases.is_some());
        if has && !names.contains(&r.variant.as_str()) {
            names.push(&r.variant);
        }
    }
    for v in names {
        let ps: Vec<&PhaseReport> = runs
            .iter()
            .filter(|r| r.variant == v)
            .filter_map(|r| r.deployments.get(&ARGMAX)?.phases.as_deref())
            .collect();
        s += &format!("| {v} | {} |", ps.len());
        for (_, phase) in PHASES {
            let of = |loop_: Loop, m: fn(&PhaseScore) -> f64, scale: f64, digits: usize| {
                let xs: Vec<f64> = ps
                    .iter()
                    .filter_map(|p| loop_(p))
                    .map(|p| m(&phase(&p)))
                    .collect();
                cell(&xs, scale, digits, false)
            };
            let (tf, cl): (Loop, Loop) = (|p| p.teacher_forced, |p| p.closed_loop);
            s += &format!(
                " {} / {} | {} / {} |",
                of(tf, |x| x.accuracy, 100.0, 1),
                of(cl, |x| x.accuracy, 100.0, 1),
                of(tf, |x| x.nll, 1.0, 2),
                of(cl, |x| x.nll, 1.0, 2),
            );
        }
        s += "\n";
    }
    let free = runs
        .iter()
        .find_map(|r| r.deployments.get(&ARGMAX)?.phases.as_deref().copied())
        .or_else(|| {
            base.intent
                .get("zero")
                .and_then(|r| r.phases.as_deref().copied())
        });
    if let Some(p) = free {
        for (name, by) in [
            (
                "the law's p(c | s), on the expert's states (learns nothing)",
                p.law,
            ),
            (
                "hindsight rule: sign of the displacement so far (learns nothing)",
                p.hindsight_rule,
            ),
        ] {
            s += &format!("| {name} | - |");
            for (_, phase) in PHASES {
                let x = phase(&by);
                s += &format!(" {:.1} | {:.2} |", 100.0 * x.accuracy, x.nll);
            }
            s += "\n";
        }
    }
    s
}

/// The `i80-intent` differences as Markdown, A minus B over seeds: `modeTv` and the smallest
/// controllability of the `argmax` deployment, and `modeTv` of each model's stochastic
/// deployment (sample-commit for a selector, draws of the policy for GAIL); bold where the 95%
/// bootstrap interval excludes 0.
pub fn intent_differences(runs: &[RunRecord]) -> String {
    const SAMPLE_COMMIT: DeploymentKey = DeploymentKey::replay(Rule::SampleCommit);
    const PRIOR: DeploymentKey = DeploymentKey::replay(Rule::Prior);
    // a variant's runs, each read at the deployment `dep` picks for it
    type Pick = dyn Fn(&RunRecord) -> Option<DeploymentKey>;
    let per_seed = |v: &str, dep: &Pick, g: fn(&EvalReport) -> Option<f64>| -> Vec<Vec<f64>> {
        runs.iter()
            .filter(|r| r.variant == v)
            .filter_map(|r| r.deployments.get(&dep(r)?).and_then(g))
            .map(|x| vec![x])
            .collect()
    };
    let at = |k: DeploymentKey| move |_: &RunRecord| Some(k);
    let tv: fn(&EvalReport) -> Option<f64> = |r| r.modes.as_ref().map(|m| m.mode_tv);
    let ctl: fn(&EvalReport) -> Option<f64> =
        |r| r.commanded.as_ref().and_then(|c| c.controllability.min);
    let mut s = String::from(
        "| difference (A - B) | seeds (A / B) | modeTv, argmax | modeTv, A stochastic - B stochastic | controllability min, argmax |\n|---|---|---|---|---|\n",
    );
    // in the replayed traffic of the recording, then in reactive traffic (rows ", reactive")
    for (traffic, tag) in [
        (EvalTraffic::Replay, ""),
        (EvalTraffic::Reactive, ", reactive"),
    ] {
        for (k, (name, a, b)) in [
            ("Triple-GAIL - GAIL", "triple-gail", "gail"),
            ("Triple-GAIL - CGAIL", "triple-gail", "cgail"),
            ("CGAIL - GAIL", "cgail", "gail"),
            (
                "Triple-GAIL - GAIL, onset head",
                "triple-gail-onset",
                "gail-onset",
            ),
            (
                "Triple-GAIL - CGAIL, onset head",
                "triple-gail-onset",
                "cgail-onset",
            ),
            ("CGAIL - GAIL, onset head", "cgail-onset", "gail-onset"),
        ]
        .iter()
        .enumerate()
        {
            let argmax = at(ARGMAX.in_traffic(traffic));
            let (ta, tb) = (per_seed(a, &argmax, tv), per_seed(b, &argmax, tv));
            if ta.is_empty() || tb.is_empty() {
                continue;
            }
            let seed = 100 + k as u64;
            // each model's own stochastic deployment: its selector's sample-commit, or draws
            // of an unconditioned policy
            let stochastic =
                move |r: &RunRecord| DeploymentKey::stochastic(&r.deployments, traffic);
            let d1 = difference(&ta, &tb, &[], seed);
            let d2 = difference(
                &per_seed(a, &stochastic, tv),
                &per_seed(b, &stochastic, tv),
                &[],
                seed,
            );
            let d3 = difference(
                &per_seed(a, &argmax, ctl),
                &per_seed(b, &argmax, ctl),
                &[],
                seed,
            );
            s += &format!(
                "| {name}{tag} | {} / {} | {} | {} | {} |\n",
                ta.len(),
                tb.len(),
                difference_cell(d1, 1.0, 3),
                difference_cell(d2, 1.0, 3),
                difference_cell(d3, 1.0, 2)
            );
        }
    }
    // the ablations against Triple-GAIL, argmax
    for (k, (name, a)) in [
        ("Triple-GAIL \\ R_E - Triple-GAIL", "triple-gail-no-re"),
        ("Triple-GAIL \\ R_G - Triple-GAIL", "triple-gail-no-rg"),
        (
            "Triple-GAIL, no selector warm start - Triple-GAIL",
            "triple-gail-no-selector-warm",
        ),
        (
            "Triple-GAIL, no warm start - Triple-GAIL",
            "triple-gail-no-warm",
        ),
    ]
    .iter()
    .enumerate()
    {
        let (ta, tb) = (
            per_seed(a, &at(ARGMAX), tv),
            per_seed("triple-gail", &at(ARGMAX), tv),
        );
        if ta.is_empty() || tb.is_empty() {
            continue;
        }
        let seed = 300 + k as u64;
        let d1 = difference(&ta, &tb, &[], seed);
        let d3 = difference(
            &per_seed(a, &at(ARGMAX), ctl),
            &per_seed("triple-gail", &at(ARGMAX), ctl),
            &[],
            seed,
        );
        s += &format!(
            "| {name} | {} / {} | {} | - | {} |\n",
            ta.len(),
            tb.len(),
            difference_cell(d1, 1.0, 3),
            difference_cell(d3, 1.0, 2)
        );
    }
    // within a model: what its selector adds over labels drawn from the law, and what the
    // deployment rule's hysteresis does
    for (k, (name, v, a, b)) in [
        (
            "Triple-GAIL: sample-commit - prior",
            "triple-gail",
            SAMPLE_COMMIT,
            PRIOR,
        ),
        (
            "CGAIL: sample-commit - prior",
            "cgail",
            SAMPLE_COMMIT,
            PRIOR,
        ),
        (
            "Triple-GAIL: no hysteresis - argmax",
            "triple-gail",
            NO_HYSTERESIS,
            ARGMAX,
        ),
        (
            "CGAIL: no hysteresis - argmax",
            "cgail",
            NO_HYSTERESIS,
            ARGMAX,
        ),
    ]
    .iter()
    .enumerate()
    {
        // two deployments of the same runs: paired, run by run
        let both: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.variant == *v)
            .filter_map(|r| Some((tv(r.deployments.get(a)?)?, tv(r.deployments.get(b)?)?)))
            .collect();
        if both.is_empty() {
            continue;
        }
        let ta: Vec<Vec<f64>> = both.iter().map(|p| vec![p.0]).collect();
        let tb: Vec<Vec<f64>> = both.iter().map(|p| vec![p.1]).collect();
        let d = paired_difference(&ta, &tb, &[], 200 + k as u64);
        s += &format!(
            "| {name} (modeTv) | {} / {} | - | {} | - |\n",
            ta.len(),
            tb.len(),
            difference_cell(d, 1.0, 3)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::records::{baselines_of, run_with};
    use std::collections::BTreeMap;

    /// A run of `variant` whose `i80-intent` deployments have `modeTv` `tv` (argmax and its
    /// stochastic deployment) and controllability `ctl`.
    fn intent_run(variant: &str, seed: u64, tv: f64, ctl: f64) -> RunRecord {
        let mut r = run_with(variant, seed, None);
        let report = |tv: f64| {
            let mut x = r.test.clone();
            x.modes = Some(Box::new(crate::eval::modes::ModeReport {
                mode_tv: tv,
                ..Default::default()
            }));
            x.commanded = Some(Box::new(crate::eval::commanded::CommandedReport {
                controllability: crate::eval::commanded::Controllability {
                    min: Some(ctl),
                    ..Default::default()
                },
                ..Default::default()
            }));
            x
        };
        // an unconditioned generator's is its sampled actions, a selector's sample-commit
        let stochastic = if variant == "gail" {
            Rule::Sampled
        } else {
            Rule::SampleCommit
        };
        r.deployments.insert(ARGMAX, report(tv));
        let replay = DeploymentKey::replay(stochastic);
        r.deployments.insert(replay, report(tv - 0.05));
        r.deployments
            .insert(DeploymentKey::reactive(Rule::Argmax), report(tv + 0.02));
        r.deployments
            .insert(DeploymentKey::reactive(stochastic), report(tv - 0.03));
        r
    }

    #[test]
    fn the_intent_tables_read_the_deployments() {
        let mut runs = Vec::new();
        // seed-to-seed spread; CGAIL's is the same values in another order (the same mean)
        let j = |seed: u64| ((seed * 3) % 8) as f64 * 0.01;
        for seed in 1..=8 {
            runs.push(intent_run("triple-gail", seed, 0.30 + j(seed), 0.5));
            runs.push(intent_run("gail", seed, 0.45 + j(seed), 0.5));
            runs.push(intent_run("cgail", seed, 0.30 + j(9 - seed), 0.5));
        }
        let d = intent_differences(&runs);
        let row = |name: &str| {
            d.lines()
                .find(|l| l.starts_with(&format!("| {name} |")))
                .unwrap()
                .to_string()
        };
        assert!(row("Triple-GAIL - GAIL").contains("| **-0.150"), "{d}");
        assert!(!row("Triple-GAIL - CGAIL").contains("**"), "{d}");
        // the same comparisons in reactive traffic, argmax and stochastic deployments
        let reactive = row("Triple-GAIL - GAIL, reactive");
        assert_eq!(reactive.matches("| **-0.150").count(), 2, "{d}");
        assert!(!row("Triple-GAIL - CGAIL, reactive").contains("**"), "{d}");
        let base = baselines_of(
            &runs[0].test,
            [("keep, reactive".to_string(), runs[0].test.clone())].into(),
        );
        let t = intent_table(&runs, &base);
        assert!(
            t.contains("| triple-gail | argmax | 8 |")
                && t.contains("| gail | sampled | 8 |")
                && t.contains("| cgail | sample-commit-reactive | 8 |"),
            "{t}"
        );
        assert!(
            t.contains("| keep, reactive | (learns nothing) | - |"),
            "{t}"
        );
    }

    #[test]
    fn table_two_by_phases_reads_both_loops_and_puts_the_law_beside() {
        let score = |accuracy: f64| PhaseScore {
            steps: 10,
            accuracy,
            nll: 1.0 - accuracy,
            calibration_error: 0.0,
        };
        let by = |a: f64| SelectionByPhase {
            before_decision: score(a),
            decision_to_crossing: score(a + 0.1),
            after_crossing: score(a + 0.2),
        };
        let mut runs = Vec::new();
        for seed in 1..=3 {
            let mut r = intent_run("triple-gail", seed, 0.3, 0.5);
            let argmax = r.deployments.get_mut(&ARGMAX).unwrap();
            argmax.phases = Some(Box::new(PhaseReport {
                teacher_forced: Some(by(0.5)),
                closed_loop: Some(by(0.4)),
                law: by(0.6),
                hindsight_rule: by(0.3),
            }));
            runs.push(r);
        }
        runs.push(intent_run("gail", 1, 0.4, 0.5));
        let base = baselines_of(&runs[0].test, BTreeMap::new());
        let t = intent_table2(&runs, &base);
        // every seed the same: the mean without an interval; TF before CL in every phase
        assert!(
            t.contains("| triple-gail | 3 | 50.0 [50.0, 50.0] / 40.0 [40.0, 40.0] | 0.50 [0.50, 0.50] / 0.60 [0.60, 0.60] | 60.0"),
            "{t}"
        );
        assert!(!t.contains("| gail |"), "GAIL has no selector: {t}");
        assert!(t.contains("| the law's p(c | s), on the expert's states (learns nothing) | - | 60.0 | 0.40 | 70.0 | 0.30 | 80.0 | 0.20 |"), "{t}");
    }
}

//! Tables I and II: the driving grid's runs (`experiment::grid::run` trains every variant over
//! several seeds and evaluates each on the test split, with the selected label and, where the
//! generator is conditioned, with the true label), beside the rows a benchmark gives for free.
//!
//! One run is one [`RunRecord`] (a JSON file); [`table1`] and [`table2`] render any set of them
//! as Markdown with the mean and 95% interval over seeds and the paper's own numbers beside,
//! `differences.rs` the paired differences, so a grid can be
//! run in pieces, resumed, or merged from several machines.

use super::stats::estimate;
use crate::eval::deployments::NO_HYSTERESIS;
use crate::eval::metrics::EvalReport;
use crate::experiment::grid::{reports_of, At, SHORT_LAGS};
use crate::experiment::records::{Baselines, RunRecord};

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

/// A table cell: the mean over seeds and its 95% t interval, and the median where `median`.
pub(crate) fn cell(v: &[f64], scale: f64, digits: usize, median: bool) -> String {
    let Some(e) = estimate(v) else {
        return "-".into();
    };
    let f = |x: f64| format!("{:.*}", digits, x * scale);
    if e.n == 1 {
        return f(e.mean);
    }
    let mut c = format!("{} [{}, {}]", f(e.mean), f(e.low), f(e.high));
    if median {
        c += &format!(" (median {})", f(e.median));
    }
    c
}

/// Table I's rows: (row name, variant, which evaluation), the paper's numbers (success %,
/// mean distance m, KL left / keep / right) where it has the row; the onset head's and the
/// lane-change primitive's rows (`i80-intent`) after the paper's.
const TABLE1: [(&str, &str, At, Option<&str>); 29] = [
    (
        "BC",
        "bc",
        At::Selected,
        Some("6.8 ± 3.2; 81.7 ± 3.1; 3827 / 4008 / 2581"),
    ),
    ("BC+label", "bc+label", At::TrueLabel, None),
    (
        "GAIL",
        "gail",
        At::Selected,
        Some("73.9 ± 1.3; 168.4 ± 5.2; 1764 / 1893 / 606"),
    ),
    (
        "CGAIL",
        "cgail",
        At::Selected,
        Some("65.5 ± 0.9; 149.8 ± 7.2; 1297 / 1892 / 977"),
    ),
    (
        "Triple-GAIL",
        "triple-gail",
        At::Selected,
        Some("80.9 ± 1.2; 179.6 ± 3.6; 447 / 685 / 392"),
    ),
    ("CGAIL+label", "cgail", At::TrueLabel, None),
    ("Triple-GAIL+label", "triple-gail", At::TrueLabel, None),
    (
        "Triple-GAIL \\ R_E",
        "triple-gail-no-re",
        At::Selected,
        None,
    ),
    (
        "Triple-GAIL \\ R_G",
        "triple-gail-no-rg",
        At::Selected,
        None,
    ),
    ("GAIL, no warm start", "gail-no-warm", At::Selected, None),
    ("CGAIL, no warm start", "cgail-no-warm", At::Selected, None),
    (
        "Triple-GAIL, no warm start",
        "triple-gail-no-warm",
        At::Selected,
        None,
    ),
    (
        "Triple-GAIL+label, no warm start",
        "triple-gail-no-warm",
        At::TrueLabel,
        None,
    ),
    (
        "Triple-GAIL, no selector warm start",
        "triple-gail-no-selector-warm",
        At::Selected,
        None,
    ),
    (
        "Triple-GAIL, no hysteresis",
        "triple-gail",
        At::Deployment(NO_HYSTERESIS),
        None,
    ),
    (
        "Triple-GAIL, lags up to 40 steps",
        SHORT_LAGS,
        At::Selected,
        None,
    ),
    ("BC, onset head", "bc-onset", At::Selected, None),
    (
        "BC+label, onset head",
        "bc+label-onset",
        At::TrueLabel,
        None,
    ),
    ("GAIL, onset head", "gail-onset", At::Selected, None),
    ("CGAIL, onset head", "cgail-onset", At::Selected, None),
    (
        "Triple-GAIL, onset head",
        "triple-gail-onset",
        At::Selected,
        None,
    ),
    (
        "CGAIL+label, onset head",
        "cgail-onset",
        At::TrueLabel,
        None,
    ),
    (
        "Triple-GAIL+label, onset head",
        "triple-gail-onset",
        At::TrueLabel,
        None,
    ),
    ("GAIL, primitive", "gail-primitive", At::Selected, None),
    (
        "BC+label, primitive",
        "bc+label-primitive",
        At::TrueLabel,
        None,
    ),
    ("CGAIL, primitive", "cgail-primitive", At::Selected, None),
    (
        "Triple-GAIL, primitive",
        "triple-gail-primitive",
        At::Selected,
        None,
    ),
    (
        "CGAIL+label, primitive",
        "cgail-primitive",
        At::TrueLabel,
        None,
    ),
    (
        "Triple-GAIL+label, primitive",
        "triple-gail-primitive",
        At::TrueLabel,
        None,
    ),
];

fn table1_row(name: &str, rs: &[&EvalReport], seeds: &str, paper: &str) -> String {
    let f = |g: &dyn Fn(&EvalReport) -> f64| rs.iter().map(|r| g(r)).collect::<Vec<_>>();
    format!(
        "| {name} | {seeds} | {} | {} | {} | {} | {} | {} | {paper} |\n",
        cell(&f(&|r| r.skill_success_rate), 100.0, 1, true),
        cell(&f(&|r| r.success_rate), 100.0, 1, false),
        cell(&f(&|r| r.mean_distance_m), 1.0, 1, false),
        cell(&f(&|r| r.kl_per_skill.left), 1.0, 2, false),
        cell(&f(&|r| r.kl_per_skill.keep), 1.0, 2, false),
        cell(&f(&|r| r.kl_per_skill.right), 1.0, 2, false),
    )
}

/// Table I as Markdown: skill success, success, mean distance and per-skill KL, each the mean
/// over the runs' seeds with its 95% t interval (skill success also its median), then the trivial
/// rows and the expert.
pub fn table1(runs: &[RunRecord], base: &Baselines) -> String {
    let mut s = String::from(
        "| algorithm | seeds | skill success (%) | success (%) | mean distance (m) | KL left | KL keep | KL right | paper: success %; distance m; KL left / keep / right |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, variant, label, paper) in TABLE1 {
        let rs = reports_of(runs, variant, label);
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
/// crossing), mean and 95% t interval over seeds, the paper's argmax figure beside, and the
/// label rule.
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
        (
            "Triple-GAIL, no selector warm start",
            "triple-gail-no-selector-warm",
            "",
        ),
        ("Triple-GAIL, lags up to 40 steps", SHORT_LAGS, ""),
    ] {
        let rs = reports_of(runs, variant, At::Selected);
        if rs.is_empty() {
            continue;
        }
        let f = |g: &dyn Fn(&EvalReport) -> Option<f64>| {
            rs.iter().filter_map(|r| g(r)).collect::<Vec<_>>()
        };
        s += &format!(
            "| {name} | {} | {} | {} | {} | {paper} |\n",
            rs.len(),
            cell(&f(&|r| r.selection_accuracy), 100.0, 1, false),
            cell(&f(&|r| r.selection_accuracy_hysteresis), 100.0, 1, false),
            cell(&f(&|r| r.selection_accuracy_pre_crossing), 100.0, 1, false),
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
        // t with 1 degree of freedom: 12.706 * 0.1414 / sqrt 2 = 1.27
        assert_eq!(
            cell(&[0.5, 0.7], 100.0, 1, true),
            "60.0 [-67.1, 187.1] (median 60.0)"
        );
        assert_eq!(cell(&[0.5], 100.0, 1, false), "50.0");
        assert_eq!(cell(&[], 1.0, 1, false), "-");
    }
}

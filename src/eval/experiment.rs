//! Tables I and II: the driving grid's runs (`eval::grid::run` trains every variant over several
//! seeds and evaluates each on the test split, with the selected label and, where the generator
//! is conditioned, with the true label), beside the rows a benchmark gives for free.
//!
//! One run is one [`RunRecord`] (a JSON file); [`table1`] and [`table2`] render any set of them
//! as Markdown with mean +- std over seeds and the paper's own numbers beside, so a grid can be
//! run in pieces, resumed, or merged from several machines.

use serde::{Deserialize, Serialize};

use super::grid::reports_of;
pub use super::grid::{run_config, variant, variants, CurvePoint, GridSettings, Variant};
use super::metrics::{EvalReport, SelectionAccuracy};

/// One trained and evaluated driving run (a JSON file of the grid).
pub type RunRecord = super::grid::Run<EvalReport>;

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
        let rs = reports_of(runs, variant, false);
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
}

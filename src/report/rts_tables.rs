//! Table III's Markdown, computed from the run files: win rates with their 95% t intervals over
//! seeds (over match seeds for the scripted rows), selection reported per opponent and balanced
//! beside the rows that learn nothing, and paired differences between methods with intervals from
//! a bootstrap that resamples the training seeds and the test games together (every model plays
//! the same test games, game `k` of each match starting the same).

use super::differences::{difference_cell, Side, TG};
use super::stats::difference;
use super::tables::cell;
use crate::eval::rts::{RtsEvaluation, RtsMatch};
use crate::eval::rts_selection::SelectionRow;
use crate::experiment::grid::{reports_of, At};
use crate::experiment::rts::{RtsRunRecord, ScriptedRow};

/// Table III's trained rows: (row name, variant, with the true label), the paper's numbers.
const TABLE3: [(&str, &str, bool, &str); 14] = [
    ("BC", "bc", false, "42.7 ± 5.6 / 31.5 ± 3.8"),
    ("BC+label", "bc+label", true, "-"),
    ("GAIL", "gail", false, "60.4 ± 7.2 / 52.4 ± 6.4"),
    ("CGAIL", "cgail", false, "67.5 ± 5.6 / 60.5 ± 6.3"),
    (
        "Triple-GAIL",
        "triple-gail",
        false,
        "73.9 ± 3.2 / 68.3 ± 5.6",
    ),
    ("Triple-GAIL \\R_E", "triple-gail-no-re", false, "-"),
    ("Triple-GAIL \\R_G", "triple-gail-no-rg", false, "-"),
    ("CGAIL+label", "cgail", true, "69.5 ± 6.9 / 62.7 ± 7.3"),
    (
        "Triple-GAIL+label",
        "triple-gail",
        true,
        "78.9 ± 3.2 / 76.3 ± 6.6",
    ),
    (
        "BC, categorical head (primary flag)",
        "bc-categorical",
        false,
        "-",
    ),
    (
        "Triple-GAIL, categorical head",
        "triple-gail-categorical",
        false,
        "-",
    ),
    (
        "Triple-GAIL, current frame (no memory)",
        "triple-gail-current-frame",
        false,
        "-",
    ),
    (
        "TRPO on the win reward from BC (diagnosis)",
        "trpo-win-reward",
        false,
        "-",
    ),
    (
        "Triple-GAIL, opponent selector (a departure: reads only the opponent, no R_G)",
        "triple-gail-opponent",
        false,
        "-",
    ),
];

/// The differences: (row, A, B).
const DIFFERENCES: [(&str, Side, Side); 13] = [
    ("Triple-GAIL - BC", TG, ("bc", At::Selected)),
    ("Triple-GAIL - GAIL", TG, ("gail", At::Selected)),
    ("Triple-GAIL - CGAIL", TG, ("cgail", At::Selected)),
    (
        "\\R_E - Triple-GAIL",
        ("triple-gail-no-re", At::Selected),
        TG,
    ),
    (
        "\\R_G - Triple-GAIL",
        ("triple-gail-no-rg", At::Selected),
        TG,
    ),
    (
        "categorical - flags (Triple-GAIL)",
        ("triple-gail-categorical", At::Selected),
        TG,
    ),
    (
        "categorical - flags (BC)",
        ("bc-categorical", At::Selected),
        ("bc", At::Selected),
    ),
    (
        "current frame - memory (Triple-GAIL)",
        ("triple-gail-current-frame", At::Selected),
        TG,
    ),
    (
        "TRPO on the win reward - BC",
        ("trpo-win-reward", At::Selected),
        ("bc", At::Selected),
    ),
    (
        "BC+label - BC (what the label is worth)",
        ("bc+label", At::TrueLabel),
        ("bc", At::Selected),
    ),
    (
        "opponent selector - the paper's (Triple-GAIL)",
        ("triple-gail-opponent", At::Selected),
        TG,
    ),
    (
        "opponent selector - the paper's, both without R_G",
        ("triple-gail-opponent", At::Selected),
        ("triple-gail-no-rg", At::Selected),
    ),
    (
        "Triple-GAIL, opponent selector - BC",
        ("triple-gail-opponent", At::Selected),
        ("bc", At::Selected),
    ),
];

fn has_selector(runs: &[RtsRunRecord], variant: &str) -> bool {
    runs.iter()
        .any(|r| r.variant == variant && r.config.has_selector())
}

/// The balanced selection accuracy of an evaluation in the model's own games.
fn balanced(e: &RtsEvaluation) -> f64 {
    (e.vs_simple.selection_accuracy + e.vs_hit_n_run.selection_accuracy) / 2.0
}

/// Table III as Markdown: win % (ties excluded, as ELF counts) against each AI, mean [95% t
/// interval] over seeds; the selector's balanced accuracy in the model's own games and on the
/// expert's test games (teacher-forced); the paper's numbers.
pub fn table3(runs: &[RtsRunRecord], scripted: &[ScriptedRow]) -> String {
    let mut s = String::from(
        "| Algorithm | vs SIMPLE | vs HIT_N_RUN | selection, own games (balanced) | selection, experts' games (balanced) | seeds | paper (vs S / vs H) |\n|---|---|---|---|---|---|---|\n",
    );
    for (row, variant, label, paper) in TABLE3 {
        let of = reports_of(
            runs,
            variant,
            if label { At::TrueLabel } else { At::Selected },
        );
        if of.is_empty() {
            continue;
        }
        let win = |f: fn(&RtsEvaluation) -> &RtsMatch| {
            let v: Vec<f64> = of.iter().map(|e| f(e).report.win_rate).collect();
            cell(&v, 100.0, 1, false)
        };
        let (own, demo) = if label || !has_selector(runs, variant) {
            ("-".to_string(), "-".to_string())
        } else {
            let own: Vec<f64> = of.iter().map(|e| balanced(e)).collect();
            let demo: Vec<f64> = of
                .iter()
                .filter_map(|e| e.demo_selection)
                .map(|d| (d.with_prev[0] + d.with_prev[1]) / 2.0)
                .collect();
            (cell(&own, 100.0, 1, false), cell(&demo, 100.0, 1, false))
        };
        s += &format!(
            "| {row} | {} | {} | {own} | {demo} | {} | {paper} |\n",
            win(|e| &e.vs_simple),
            win(|e| &e.vs_hit_n_run),
            of.len(),
        );
    }
    for r in scripted {
        let paper = match r.name.as_str() {
            "Expert matched" => "95.2 ± 1.7 / 90.6 ± 4.9",
            "Expert mismatched" => "38.2 ± 4.5 / 54.3 ± 5.9",
            _ => "-",
        };
        s += &format!(
            "| {} | {} | {} | - | - | {} matches | {paper} |\n",
            r.name,
            cell(&r.vs_simple, 100.0, 1, false),
            cell(&r.vs_hit_n_run, 100.0, 1, false),
            r.vs_simple.len()
        );
    }
    s
}

/// Where the crossed rows are scored: each AI met by the other label's expert.
const CROSSED: &str = "crossed test games (each AI met by the other expert)";

/// Selection as Markdown: per opponent and balanced, the rows that learn nothing on the expert's
/// test games and on the crossed ones (`crossed`, each AI met by the other expert; empty to
/// leave them out), then every learned selector on the same games (teacher-forced, with and
/// without the previous action, and on the crossed games where its runs measured them) and in
/// its own games, mean [95% t interval] over seeds.
pub fn selection_table(
    runs: &[RtsRunRecord],
    baselines: &[SelectionRow],
    crossed: &[SelectionRow],
) -> String {
    let mut s = String::from(
        "| selector | where | vs SIMPLE | vs HIT_N_RUN | balanced | seeds |\n|---|---|---|---|---|---|\n",
    );
    let rows = baselines
        .iter()
        .map(|b| (b, "experts' test games"))
        .chain(crossed.iter().map(|b| (b, CROSSED)));
    for (b, place) in rows {
        s += &format!(
            "| {} (learns nothing) | {place} | {:.1} | {:.1} | {:.1} | - |\n",
            b.name,
            100.0 * b.per_label[0],
            100.0 * b.per_label[1],
            100.0 * b.balanced()
        );
    }
    for (row, variant, label, _) in TABLE3 {
        if label || !has_selector(runs, variant) {
            continue;
        }
        let of = reports_of(runs, variant, At::Selected);
        let demo: Vec<_> = of.iter().filter_map(|e| e.demo_selection).collect();
        let c = |v: Vec<f64>| cell(&v, 100.0, 1, false);
        type Pick = fn(&crate::eval::rts::DemoSelection) -> [f64; 2];
        let picks: [(&str, Pick); 2] = [
            ("experts' test games", |d| d.with_prev),
            ("experts' test games, previous action zeroed", |d| {
                d.without_prev
            }),
        ];
        let crossed_demo: Vec<[f64; 2]> = demo.iter().filter_map(|d| d.crossed).collect();
        for (place, pick) in picks {
            if demo.is_empty() {
                continue;
            }
            s += &format!(
                "| {row} | {place} | {} | {} | {} | {} |\n",
                c(demo.iter().map(|d| pick(d)[0]).collect()),
                c(demo.iter().map(|d| pick(d)[1]).collect()),
                c(demo
                    .iter()
                    .map(|d| (pick(d)[0] + pick(d)[1]) / 2.0)
                    .collect()),
                demo.len()
            );
        }
        if !crossed_demo.is_empty() {
            let x = &crossed_demo;
            s += &format!(
                "| {row} | {CROSSED} | {} | {} | {} | {} |\n",
                c(x.iter().map(|v| v[0]).collect()),
                c(x.iter().map(|v| v[1]).collect()),
                c(x.iter().map(|v| (v[0] + v[1]) / 2.0).collect()),
                x.len()
            );
        }
        s += &format!(
            "| {row} | its own test games | {} | {} | {} | {} |\n",
            c(of.iter().map(|e| e.vs_simple.selection_accuracy).collect()),
            c(of.iter()
                .map(|e| e.vs_hit_n_run.selection_accuracy)
                .collect()),
            c(of.iter().map(|e| balanced(e)).collect()),
            of.len()
        );
    }
    s
}

/// Per seed, the per-game scores of `variant` evaluated `at` against one AI (win 1, tie 1/2,
/// loss 0).
fn scores(
    runs: &[RtsRunRecord],
    (variant, at): (&str, At),
    f: fn(&RtsEvaluation) -> &RtsMatch,
) -> Vec<Vec<f64>> {
    reports_of(runs, variant, at)
        .iter()
        .map(|e| {
            f(e).outcomes
                .iter()
                .map(|&o| (f64::from(o) + 1.0) / 2.0)
                .collect()
        })
        .collect()
}

/// The paired differences as Markdown, A minus B in percentage points of the game score (win 1,
/// tie 1/2, loss 0; ties are rare, so this is the win rate within a fraction of a point),
/// against each AI and over both, with 95% intervals of a bootstrap over seeds and test games;
/// and the balanced selection accuracy in the model's own games (over seeds). Bold where the
/// interval excludes 0; the rest are not resolved at the row's seeds.
pub fn rts_differences(runs: &[RtsRunRecord]) -> String {
    let mut s = String::from(
        "| difference (A - B) | seeds (A / B) | vs SIMPLE | vs HIT_N_RUN | both AIs | balanced selection, own games |\n|---|---|---|---|---|---|\n",
    );
    for (k, (row, a, b)) in DIFFERENCES.iter().enumerate() {
        let (ra, rb) = (reports_of(runs, a.0, a.1), reports_of(runs, b.0, b.1));
        if ra.is_empty() || rb.is_empty() {
            continue;
        }
        let seed = 0x7ab1e3 + k as u64;
        let complete = ra
            .iter()
            .chain(&rb)
            .all(|e| !e.vs_simple.outcomes.is_empty() && !e.vs_hit_n_run.outcomes.is_empty());
        if !complete {
            // runs made before per-game outcomes were kept
            continue;
        }
        let per = |f: fn(&RtsEvaluation) -> &RtsMatch| {
            let (sa, sb) = (scores(runs, *a, f), scores(runs, *b, f));
            let games = sa.first().map_or(0, Vec::len);
            let scenes: Vec<usize> = (0..games).collect();
            difference(&sa, &sb, &scenes, seed)
        };
        let both = {
            // each seed's games against both AIs, side by side
            let join = |v: (&str, At)| -> Vec<Vec<f64>> {
                scores(runs, v, |e| &e.vs_simple)
                    .into_iter()
                    .zip(scores(runs, v, |e| &e.vs_hit_n_run))
                    .map(|(mut x, y)| {
                        x.extend(y);
                        x
                    })
                    .collect()
            };
            let (sa, sb) = (join(*a), join(*b));
            let scenes: Vec<usize> = (0..sa.first().map_or(0, Vec::len)).collect();
            difference(&sa, &sb, &scenes, seed + 1)
        };
        let selected = |v: (&str, At)| v.1 == At::Selected && has_selector(runs, v.0);
        let sel = if selected(*a) && selected(*b) {
            let v = |r: &[&RtsEvaluation]| -> Vec<Vec<f64>> {
                r.iter().map(|e| vec![balanced(e)]).collect()
            };
            difference_cell(difference(&v(&ra), &v(&rb), &[], seed + 2), 100.0, 1)
        } else {
            "-".into()
        };
        s += &format!(
            "| {row} | {} / {} | {} | {} | {} | {sel} |\n",
            ra.len(),
            rb.len(),
            difference_cell(per(|e| &e.vs_simple), 100.0, 1),
            difference_cell(per(|e| &e.vs_hit_n_run), 100.0, 1),
            difference_cell(both, 100.0, 1),
        );
    }
    s
}

/// Why the adversarial phase does or does not help, as Markdown: per adversarial variant, the
/// discriminator's accuracy and the reward's within-label spread at the first and the last
/// learning-curve point, and the validation win rate (mean of both AIs) at the first point
/// (iteration 10 of the experiment's curves: ten adversarial iterations after the warm start, not
/// the warm start itself) and at the last, with the change over seeds (paired, run by run).
pub fn diagnosis_table(runs: &[RtsRunRecord]) -> String {
    let mut s = String::from(
        "| variant | D accuracy (first / last) | reward std (first / last) | validation win rate (first / last) | last - first | seeds |\n|---|---|---|---|---|---|\n",
    );
    for (row, variant, label, _) in TABLE3 {
        let of: Vec<&RtsRunRecord> = runs
            .iter()
            .filter(|r| r.variant == variant && r.curve.len() > 1)
            .collect();
        if label || of.is_empty() || of.iter().all(|r| r.curve[0].d_accuracy.is_none()) {
            continue;
        }
        let at =
            |f: fn(&crate::experiment::grid::CurvePoint) -> Option<f64>, last: bool| -> Vec<f64> {
                of.iter()
                    .filter_map(|r| {
                        f(if last {
                            r.curve.last()?
                        } else {
                            r.curve.first()?
                        })
                    })
                    .collect()
            };
        let pair = |f: fn(&crate::experiment::grid::CurvePoint) -> Option<f64>,
                    scale: f64,
                    digits: usize| {
            format!(
                "{} / {}",
                cell(&at(f, false), scale, digits, false),
                cell(&at(f, true), scale, digits, false)
            )
        };
        let (first, last): (Vec<Vec<f64>>, Vec<Vec<f64>>) = of
            .iter()
            .map(|r| {
                (
                    vec![r.curve[0].skill_success],
                    vec![r.curve.last().expect("two points").skill_success],
                )
            })
            .unzip();
        let change = super::stats::paired_difference(&last, &first, &[], 0x0d1a6);
        s += &format!(
            "| {row} | {} | {} | {} | {} | {} |\n",
            pair(|p| p.d_accuracy, 100.0, 1),
            pair(|p| p.reward_std, 1.0, 3),
            pair(|p| Some(p.skill_success), 100.0, 1),
            difference_cell(change, 100.0, 1),
            of.len()
        );
    }
    s
}

//! The paired differences of Tables I and II that the README may state: each with its 95%
//! interval from a bootstrap over seeds and test scenes (`stats`), in bold where it excludes 0.

/// One driving run of the grid.
use super::stats::{difference, paired_difference, Difference};
use crate::eval::deployments::NO_HYSTERESIS;
use crate::eval::metrics::{EpisodeScore, EvalReport};
use crate::experiment::grid::{reports_of, At, SHORT_LAGS};
use crate::experiment::records::RunRecord;

/// One side of a difference: a variant and which of its test evaluations it reads.
pub(crate) type Side = (&'static str, At);

/// The paired differences the README may state: (row, A, B), A minus B.
const DIFFERENCES: [(&str, Side, Side); 16] = [
    ("Triple-GAIL - GAIL", TG, ("gail", At::Selected)),
    ("Triple-GAIL - CGAIL", TG, ("cgail", At::Selected)),
    ("Triple-GAIL - BC", TG, ("bc", At::Selected)),
    (
        "CGAIL - GAIL",
        ("cgail", At::Selected),
        ("gail", At::Selected),
    ),
    (
        "Triple-GAIL \\ R_E - Triple-GAIL",
        ("triple-gail-no-re", At::Selected),
        TG,
    ),
    (
        "Triple-GAIL \\ R_G - Triple-GAIL",
        ("triple-gail-no-rg", At::Selected),
        TG,
    ),
    (
        "Triple-GAIL, no selector warm start - Triple-GAIL",
        ("triple-gail-no-selector-warm", At::Selected),
        TG,
    ),
    (
        "Triple-GAIL, no hysteresis - Triple-GAIL",
        ("triple-gail", At::Deployment(NO_HYSTERESIS)),
        TG,
    ),
    (
        "Triple-GAIL, lags up to 40 steps - Triple-GAIL",
        (SHORT_LAGS, At::Selected),
        TG,
    ),
    (
        "GAIL - GAIL, no warm start",
        ("gail", At::Selected),
        ("gail-no-warm", At::Selected),
    ),
    (
        "Triple-GAIL - Triple-GAIL, no warm start",
        TG,
        ("triple-gail-no-warm", At::Selected),
    ),
    (
        "Triple-GAIL - GAIL, onset head",
        ("triple-gail-onset", At::Selected),
        ("gail-onset", At::Selected),
    ),
    (
        "Triple-GAIL - CGAIL, onset head",
        ("triple-gail-onset", At::Selected),
        ("cgail-onset", At::Selected),
    ),
    (
        "Triple-GAIL - BC, onset head",
        ("triple-gail-onset", At::Selected),
        ("bc-onset", At::Selected),
    ),
    (
        "Triple-GAIL+label - BC+label, onset head",
        ("triple-gail-onset", At::TrueLabel),
        ("bc+label-onset", At::TrueLabel),
    ),
    (
        "Triple-GAIL+label - CGAIL+label, onset head",
        ("triple-gail-onset", At::TrueLabel),
        ("cgail-onset", At::TrueLabel),
    ),
];

/// Triple-GAIL's own test evaluation (deployed with its own selector).
pub(crate) const TG: Side = ("triple-gail", At::Selected);

/// A measure of the differences table: its column, its per-episode value (where episodes can
/// be resampled), its per-run value, and its scale.
struct Measure {
    name: &'static str,
    episode: Option<fn(&EpisodeScore) -> f64>,
    run: fn(&EvalReport) -> f64,
    scale: f64,
    digits: usize,
}

const MEASURES: [Measure; 5] = [
    Measure {
        name: "skill success (points)",
        episode: Some(|e| f64::from(u8::from(e.skill_success))),
        run: |r| r.skill_success_rate,
        scale: 100.0,
        digits: 1,
    },
    Measure {
        name: "success (points)",
        episode: Some(|e| f64::from(u8::from(e.success))),
        run: |r| r.success_rate,
        scale: 100.0,
        digits: 1,
    },
    Measure {
        name: "keep completion (points)",
        episode: None,
        run: |r| r.lane_change_completion.keep,
        scale: 100.0,
        digits: 1,
    },
    Measure {
        name: "KL left",
        episode: None,
        run: |r| r.kl_per_skill.left,
        scale: 1.0,
        digits: 2,
    },
    Measure {
        name: "KL right",
        episode: None,
        run: |r| r.kl_per_skill.right,
        scale: 1.0,
        digits: 2,
    },
];

/// Per run of `variant`, its per-episode values of `m` (or, for a measure of the whole run or a
/// run without per-episode outcomes, its value as one), and the episodes' scenes when every run
/// has them.
fn values_of(
    runs: &[RunRecord],
    (variant, at): Side,
    m: &Measure,
) -> (Vec<Vec<f64>>, Option<Vec<usize>>) {
    let rs = reports_of(runs, variant, at);
    let full = m.episode.is_some() && rs.iter().all(|r| r.per_episode.is_some());
    let values = rs
        .iter()
        .map(|r| match (&r.per_episode, m.episode) {
            (Some(p), Some(f)) if full => p.iter().map(f).collect(),
            _ => vec![(m.run)(r)],
        })
        .collect();
    let scenes = rs
        .first()
        .and_then(|r| r.per_episode.as_ref())
        .map(|p| p.iter().map(|e| e.scene).collect::<Vec<_>>());
    (values, scenes.filter(|_| full))
}

/// Whether run `r` has the evaluation `at`.
fn has(r: &RunRecord, at: At) -> bool {
    match at {
        At::Selected => true,
        At::TrueLabel => r.test_label.is_some(),
        At::Deployment(d) => r.deployments.contains_key(&d),
    }
}

/// A difference cell: A - B with its 95% interval, in bold where the interval excludes 0.
pub(crate) fn difference_cell(d: Option<Difference>, scale: f64, digits: usize) -> String {
    let Some(d) = d else {
        return "-".into();
    };
    let c = format!(
        "{:+.*} [{:+.*}, {:+.*}]",
        digits,
        d.mean * scale,
        digits,
        d.low * scale,
        digits,
        d.high * scale
    );
    if d.resolved() {
        format!("**{c}**")
    } else {
        c
    }
}

/// The paired differences as Markdown, A minus B: skill success and success with 95% bootstrap
/// intervals over seeds and test scenes together (seeds alone for runs made before per-episode
/// outcomes were kept), keep completion and the lane changes' KL over seeds. A difference whose
/// interval excludes 0 is in bold; the others are not resolved at the row's seeds. A row of two
/// evaluations of the same runs (a deployment against the test evaluation) is paired run by run.
pub fn differences(runs: &[RunRecord]) -> String {
    let mut s = String::from("| difference (A - B) | seeds (A / B) | resampled |");
    for m in &MEASURES {
        s += &format!(" {} |", m.name);
    }
    s += "\n|---|---|---|";
    s += &"---|".repeat(MEASURES.len());
    s += "\n";
    for (k, (name, a, b)) in DIFFERENCES.iter().enumerate() {
        let (na, nb) = (
            reports_of(runs, a.0, a.1).len(),
            reports_of(runs, b.0, b.1).len(),
        );
        if na == 0 || nb == 0 {
            continue;
        }
        let mut cells = String::new();
        let mut scenes_resampled = false;
        for m in &MEASURES {
            let d = if a.0 == b.0 {
                // two evaluations of the same runs: paired, run by run
                let both: Vec<RunRecord> = runs
                    .iter()
                    .filter(|r| r.variant == a.0 && [a.1, b.1].iter().all(|&at| has(r, at)))
                    .cloned()
                    .collect();
                let (va, sa) = values_of(&both, *a, m);
                let (vb, sb) = values_of(&both, *b, m);
                let scenes = sa.filter(|x| sb.as_ref() == Some(x)).unwrap_or_default();
                paired_difference(&va, &vb, &scenes, k as u64 + 1)
            } else {
                let (va, sa) = values_of(runs, *a, m);
                let (vb, sb) = values_of(runs, *b, m);
                let scenes = match (sa, sb) {
                    (Some(x), Some(y)) if x == y => x,
                    _ => Vec::new(),
                };
                difference(&va, &vb, &scenes, k as u64 + 1)
            };
            scenes_resampled |= d.is_some_and(|d| d.scenes_resampled);
            cells += &format!(" {} |", difference_cell(d, m.scale, m.digits));
        }
        let resampled = if scenes_resampled {
            "seeds, test scenes"
        } else {
            "seeds"
        };
        s += &format!("| {name} | {na} / {nb} | {resampled} |{cells}\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::records::run_with;

    #[test]
    fn differences_resolve_only_what_their_interval_separates() {
        // Triple-GAIL does the skill in 80% of the episodes, GAIL in 50%, CGAIL as Triple-GAIL
        let pattern = |p: f64, seed: u64| -> Vec<bool> {
            (0..120)
                .map(|e| crate::sim::base::unit(crate::sim::base::splitmix(seed, e)) < p)
                .collect()
        };
        let mut runs = Vec::new();
        for seed in 1..=10 {
            runs.push(run_with("triple-gail", seed, Some(&pattern(0.8, seed))));
            runs.push(run_with("gail", seed, Some(&pattern(0.5, 100 + seed))));
            runs.push(run_with("cgail", seed, Some(&pattern(0.8, 200 + seed))));
        }
        let t = differences(&runs);
        let row = |name: &str| {
            t.lines()
                .find(|l| l.starts_with(&format!("| {name} |")))
                .unwrap()
                .to_string()
        };
        let cells = |r: &str| {
            r.split('|')
                .map(|c| c.trim().to_string())
                .collect::<Vec<_>>()
        };
        let vs_gail = cells(&row("Triple-GAIL - GAIL"));
        assert_eq!(vs_gail[2..4], ["10 / 10", "seeds, test scenes"], "{t}");
        assert!(vs_gail[4].starts_with("**+"), "skill success resolved: {t}");
        let vs_cgail = cells(&row("Triple-GAIL - CGAIL"));
        assert!(!vs_cgail[4].starts_with("**"), "not resolved: {t}");
        // the same success everywhere: a zero difference, not resolved
        assert_eq!(vs_gail[5], "+0.0 [+0.0, +0.0]", "{t}");
        // no BC runs: no row
        assert!(!t.contains("Triple-GAIL - BC"), "{t}");
        // runs without per-episode outcomes are compared over seeds alone
        let old: Vec<RunRecord> = (1..=5)
            .flat_map(|s| [run_with("triple-gail", s, None), run_with("gail", s, None)])
            .collect();
        let t = differences(&old);
        assert!(t.contains("| 5 / 5 | seeds |") && !t.contains("**"), "{t}");
        // the onset head's runs have rows of their own, read the same way
        let onset: Vec<RunRecord> = (1..=10)
            .flat_map(|s| {
                [
                    run_with("triple-gail-onset", s, Some(&pattern(0.8, s))),
                    run_with("gail-onset", s, Some(&pattern(0.5, 100 + s))),
                ]
            })
            .collect();
        let t = differences(&onset);
        assert!(
            t.lines().any(|l| l.starts_with(
                "| Triple-GAIL - GAIL, onset head | 10 / 10 | seeds, test scenes | **+"
            )),
            "{t}"
        );
        assert!(!t.contains("| Triple-GAIL - GAIL |"), "{t}");
    }
}

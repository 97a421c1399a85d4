//! The table of what selection can buy a Mini-RTS generator (`eval::rts_bounds`), over the
//! models of several seeds: each row's mean win rate with its 95% t interval, the experts
//! matched and mismatched beside them, and the bound itself, the fogged oracle minus the best
//! constant label, paired seed by seed.

use super::stats::estimate;
use super::tables::cell;
use crate::eval::rts::LabelPlan;
use crate::eval::rts_bounds::SelectionBounds;

/// The bound rows of `models` (one [`SelectionBounds`] per seed, rows in the same order) as
/// Markdown, then the experts facing their own target (`matched`) and the other AI
/// (`mismatched`), `[anti-SIMPLE, anti-HIT_N_RUN]`, and the line that states the bound.
pub fn bounds_table(models: &[SelectionBounds], matched: [f64; 2], mismatched: [f64; 2]) -> String {
    let mut s = String::from(
        "| labels | seeds | win rate, mean of both AIs (%) | vs SIMPLE (%) | vs HIT_N_RUN (%) | labels naming the opponent (%) |\n|---|---|---|---|---|---|\n",
    );
    let Some(first) = models.first() else {
        return s;
    };
    let col = |i: usize, f: fn(&crate::eval::rts_bounds::BoundRow) -> f64| -> Vec<f64> {
        models.iter().filter_map(|m| m.rows.get(i)).map(f).collect()
    };
    for (i, r) in first.rows.iter().enumerate() {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.name,
            models.len(),
            cell(&col(i, |r| r.mean), 100.0, 1, false),
            cell(&col(i, |r| r.vs_simple), 100.0, 1, false),
            cell(&col(i, |r| r.vs_hit_n_run), 100.0, 1, false),
            cell(&col(i, |r| r.selection_accuracy), 100.0, 1, false),
        );
    }
    for (name, w) in [
        (
            "the experts, each against its own target (matched)",
            matched,
        ),
        (
            "the experts, each against the other AI (mismatched)",
            mismatched,
        ),
    ] {
        s += &format!(
            "| {name} | - | {:.1} | {:.1} | {:.1} | - |\n",
            50.0 * (w[0] + w[1]),
            100.0 * w[0],
            100.0 * w[1]
        );
    }
    // the bound: the fogged oracle against the better constant label, seed by seed (each
    // model's constant chosen on its validation games)
    let mean_of = |m: &SelectionBounds, pick: &dyn Fn(&LabelPlan) -> bool| {
        m.rows.iter().find(|r| pick(&r.plan)).map(|r| r.mean)
    };
    let oracle = |p: &LabelPlan| matches!(p, LabelPlan::FoggedOracle { .. });
    if first.rows.iter().any(|r| oracle(&r.plan)) {
        let gain: Vec<f64> = models
            .iter()
            .filter_map(|m| {
                let best = |p: &LabelPlan| {
                    *p == LabelPlan::Constant {
                        label: m.best_constant,
                    }
                };
                Some(mean_of(m, &oracle)? - mean_of(m, &best)?)
            })
            .collect();
        if let Some(e) = estimate(&gain) {
            s += &format!(
                "\nA fogged selector can add at most {} points over the best constant label \
                 (the fogged oracle minus the constant label chosen on validation, paired by seed; \
                 {} seeds).\n",
                if e.n > 1 {
                    format!(
                        "{:.1} [{:.1}, {:.1}]",
                        100.0 * e.mean,
                        100.0 * e.low,
                        100.0 * e.high
                    )
                } else {
                    format!("{:.1}", 100.0 * e.mean)
                },
                e.n
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::rts_bounds::BoundRow;

    fn model(c1: f64, oracle: f64) -> SelectionBounds {
        let r = |name: &str, plan: LabelPlan, mean: f64| BoundRow {
            name: name.into(),
            plan,
            vs_simple: mean,
            vs_hit_n_run: mean,
            mean,
            selection_accuracy: 0.5,
        };
        SelectionBounds {
            best_constant: 1,
            validation_constants: [0.3, 0.4],
            rows: vec![
                r("constant label 0", LabelPlan::Constant { label: 0 }, 0.3),
                r("constant label 1", LabelPlan::Constant { label: 1 }, c1),
                r(
                    "fogged oracle (x)",
                    LabelPlan::FoggedOracle { before: 1 },
                    oracle,
                ),
            ],
        }
    }

    #[test]
    fn the_bound_is_the_oracle_over_the_chosen_constant_paired_by_seed() {
        let t = bounds_table(
            &[model(0.40, 0.50), model(0.44, 0.52)],
            [0.9, 0.8],
            [0.2, 0.1],
        );
        assert!(t.contains("| constant label 1 | 2 | 42.0 ["), "{t}");
        // (0.10 + 0.08) / 2 = 9.0 points, t interval with 1 degree of freedom
        assert!(t.contains("add at most 9.0 ["), "{t}");
        assert!(t.contains("| the experts, each against the other AI (mismatched) | - | 15.0 | 20.0 | 10.0 | - |"), "{t}");
        assert!(bounds_table(&[], [0.0; 2], [0.0; 2]).ends_with("|---|\n"));
    }
}

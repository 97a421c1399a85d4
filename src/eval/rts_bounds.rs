//! What selection can buy a Mini-RTS generator: the same generator driven by each constant
//! label, by a fogged oracle (the true label once the player has seen a trained enemy troop in
//! its own game, the best constant label before), by the true label revealed from decision k,
//! beside its own selector and the true label throughout; and the experts facing the other AI
//! (what a wrong label costs the scripts the generator imitates). No training: rows of one model.

use serde::{Deserialize, Serialize};

use super::rts::{
    evaluate_rts_plan, experts_against, LabelPlan, RtsEvaluation, TEST_SEED, VALIDATION_SEED,
};
use crate::algo::Agent;
use crate::error::Result;

/// The decisions from which the true label is revealed in the bound rows (0 is the true label
/// throughout, its own row).
pub const REVEAL_DECISIONS: [u32; 3] = [10, 20, 40];

/// One row: a way of choosing the generator's labels and the win rates it buys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct BoundRow {
    /// What the row is.
    pub name: String,
    /// How its labels were chosen.
    pub plan: LabelPlan,
    /// Win rate against SIMPLE.
    pub vs_simple: f64,
    /// Win rate against HIT_N_RUN.
    pub vs_hit_n_run: f64,
    /// The mean of the two (Table III's).
    pub mean: f64,
    /// The share of decisions whose label named the opponent, over both AIs' games.
    pub selection_accuracy: f64,
}

/// [`selection_bounds`]' rows and how the best constant label was chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SelectionBounds {
    /// The constant label with the better mean win rate on the validation games (the label the
    /// oracle rows play before they know).
    pub best_constant: usize,
    /// The two constant labels' mean win rates on the validation games.
    pub validation_constants: [f64; 2],
    /// The test rows.
    pub rows: Vec<BoundRow>,
}

fn row(name: &str, plan: LabelPlan, e: &RtsEvaluation) -> BoundRow {
    let (a, b) = (e.vs_simple.report.win_rate, e.vs_hit_n_run.report.win_rate);
    BoundRow {
        name: name.to_string(),
        plan,
        vs_simple: a,
        vs_hit_n_run: b,
        mean: 0.5 * (a + b),
        selection_accuracy: 0.5
            * (e.vs_simple.selection_accuracy + e.vs_hit_n_run.selection_accuracy),
    }
}

/// The bound rows of `agent` on `games` test games per AI: each constant label, the fogged
/// oracle, the true label revealed from each of [`REVEAL_DECISIONS`], the true label throughout,
/// and (with a selector) its own; the constant label the oracles start from is chosen on
/// `validation_games` validation games per AI.
///
/// # Errors
/// As [`evaluate_rts_plan`].
pub fn selection_bounds(
    agent: &Agent,
    games: usize,
    validation_games: usize,
) -> Result<SelectionBounds> {
    let mut validation_constants = [0.0; 2];
    for (label, v) in validation_constants.iter_mut().enumerate() {
        let plan = LabelPlan::Constant { label };
        *v = row(
            "",
            plan,
            &evaluate_rts_plan(agent, validation_games, VALIDATION_SEED, plan)?,
        )
        .mean;
    }
    let best = usize::from(validation_constants[1] > validation_constants[0]);
    let mut plans = vec![
        (
            "constant label 0 (anti-SIMPLE)".to_string(),
            LabelPlan::Constant { label: 0 },
        ),
        (
            "constant label 1 (anti-HIT_N_RUN)".to_string(),
            LabelPlan::Constant { label: 1 },
        ),
        (
            "fogged oracle (the best constant until a trained enemy troop is seen)".to_string(),
            LabelPlan::FoggedOracle { before: best },
        ),
    ];
    for k in REVEAL_DECISIONS {
        plans.push((
            format!("true label from decision {k} (the best constant before)"),
            LabelPlan::RevealedFrom {
                decision: k,
                before: best,
            },
        ));
    }
    // (revealed from the first decision: the true label, scored on the labels played)
    plans.push((
        "true label throughout".to_string(),
        LabelPlan::RevealedFrom {
            decision: 0,
            before: best,
        },
    ));
    if agent.has_selector() {
        plans.push(("its own selector".to_string(), LabelPlan::Selector));
        // the leak test: the selector scored beside a generator told the true or the other label
        plans.push((
            "the generator on the true label; its selector's labels scored".to_string(),
            LabelPlan::True,
        ));
        plans.push((
            "the generator on the other label; its selector's labels scored".to_string(),
            LabelPlan::Wrong,
        ));
    }
    let rows = plans
        .into_iter()
        .map(|(name, plan)| {
            Ok(row(
                &name,
                plan,
                &evaluate_rts_plan(agent, games, TEST_SEED, plan)?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(SelectionBounds {
        best_constant: best,
        validation_constants,
        rows,
    })
}

/// The experts facing the other AI, `[anti-SIMPLE against HIT_N_RUN, anti-HIT_N_RUN against
/// SIMPLE]`, deciding every `AGENT_FRAME_SKIP` ticks as the imitators do, over `games` games
/// of match seed `seed` (beside `eval::rts::matched_experts`).
///
/// # Errors
/// As [`experts_against`].
pub fn mismatched_experts(games: usize, seed: u64) -> Result<[f64; 2]> {
    experts_against(games, seed, |label| 1 - label)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::tests::{burn_lock, quick};
    use crate::algo::Trainer;
    use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};
    use crate::task::{RtsTask, Task};

    /// A small Mini-RTS task: two training games per label, one of each other split.
    fn small_task() -> RtsTask {
        let set = RtsDemoSet::generate(&RtsDemoConfig {
            seed: 1,
            train: 2,
            validation: 1,
            test: 1,
        })
        .unwrap();
        RtsTask::new(std::sync::Arc::new(set))
    }

    /// An untrained Triple-GAIL model of Mini-RTS (its networks from the seed alone).
    fn untrained() -> Agent {
        let task = small_task();
        let config = quick(serde_json::json!({"algorithm": "triple-gail", "seed": 2,
            "bcEpochs": 0, "selectorWarmEpochs": 0, "iterations": 1}));
        Trainer::new(task, config).unwrap().agent()
    }

    #[test]
    fn the_label_plans_play_the_labels_they_say() {
        let _guard = burn_lock();
        let agent = untrained();
        let eval = |plan| evaluate_rts_plan(&agent, 6, TEST_SEED, plan).unwrap();
        // a constant label names SIMPLE's opponent label always and HIT_N_RUN's never
        let c0 = eval(LabelPlan::Constant { label: 0 });
        assert_eq!(c0.vs_simple.selection_accuracy, 1.0);
        assert_eq!(c0.vs_hit_n_run.selection_accuracy, 0.0);
        // revealed from decision 0 is the true label throughout, game for game
        let truth = eval(LabelPlan::True);
        let from0 = eval(LabelPlan::RevealedFrom {
            decision: 0,
            before: 1,
        });
        assert_eq!(from0.vs_simple.outcomes, truth.vs_simple.outcomes);
        assert_eq!(from0.vs_hit_n_run.outcomes, truth.vs_hit_n_run.outcomes);
        assert_eq!(from0.vs_hit_n_run.selection_accuracy, 1.0);
        // revealed later: the constant before, the truth after
        let from10 = eval(LabelPlan::RevealedFrom {
            decision: 10,
            before: 0,
        });
        let a = from10.vs_hit_n_run.selection_accuracy;
        assert!(a > 0.0 && a < 1.0, "{a}");
        // the fogged oracle against the opponent of its first label plays that label throughout
        // the wrong label plays against its opponent what the other label's constant plays
        let c1 = eval(LabelPlan::Constant { label: 1 });
        let wrong = eval(LabelPlan::Wrong);
        assert_eq!(wrong.vs_simple.outcomes, c1.vs_simple.outcomes);
        assert_eq!(wrong.vs_hit_n_run.outcomes, c0.vs_hit_n_run.outcomes);
        let oracle = eval(LabelPlan::FoggedOracle { before: 0 });
        assert_eq!(oracle.vs_simple.outcomes, c0.vs_simple.outcomes);
        assert_eq!(oracle.vs_simple.selection_accuracy, 1.0);
        let a = oracle.vs_hit_n_run.selection_accuracy;
        assert!((0.0..1.0).contains(&a), "{a}");
    }

    #[test]
    fn flag_accuracy_scores_every_expert_decision_per_flag_and_whole() {
        let _guard = burn_lock();
        let agent = untrained();
        let task = small_task();
        let f = crate::eval::rts_selection::flag_accuracy(&agent, &task, crate::data::Split::Test)
            .unwrap();
        assert_eq!(f.decisions, task.expert(crate::data::Split::Test).len());
        assert!(f.decisions > 0);
        let lowest = f.per_flag.iter().copied().fold(1.0, f64::min);
        assert!(f.whole_set <= lowest, "{f:?}");
        assert!(f.per_flag.iter().all(|a| (0.0..=1.0).contains(a)), "{f:?}");
    }

    #[test]
    fn the_bound_rows_choose_their_first_label_on_validation_and_name_every_row() {
        let _guard = burn_lock();
        let agent = untrained();
        let b = selection_bounds(&agent, 4, 4).unwrap();
        let v = b.validation_constants;
        assert_eq!(b.best_constant, usize::from(v[1] > v[0]));
        let names: Vec<&str> = b.rows.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names.len(), 3 + REVEAL_DECISIONS.len() + 4, "{names:?}");
        assert!(names[2].starts_with("fogged oracle"), "{names:?}");
        assert_eq!(names[names.len() - 3], "its own selector");
        assert!(names.last().unwrap().contains("other label"), "{names:?}");
        for r in &b.rows {
            assert!((r.mean - 0.5 * (r.vs_simple + r.vs_hit_n_run)).abs() < 1e-12);
        }
        let m = mismatched_experts(4, TEST_SEED).unwrap();
        assert!(m.iter().all(|w| (0.0..=1.0).contains(w)), "{m:?}");
    }
}

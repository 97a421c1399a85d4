//! Table III: the Mini-RTS grid's runs (`experiment::grid::run` trains every variant over several
//! seeds, each model playing fresh games against SIMPLE and HIT_N_RUN: test match seed
//! [`TEST_SEED`], the learning curve's validation games seed [`VALIDATION_SEED`]), beside the
//! scripted rows: the experts matched and mismatched, the built-in AIs, and two players that learn
//! nothing.

use serde::{Deserialize, Serialize};

use super::grid::Run;
use crate::error::Result;
use crate::eval::rts::RtsEvaluation;
pub use crate::eval::rts::{TEST_SEED, VALIDATION_SEED};
use crate::rts::ai::{BuiltIn, Player, Script, AGENT_FRAME_SKIP};
use crate::rts::arena::{game_seed, run_match, EveryTicks, MatchReport};
use crate::rts::expert::{Expert, Idle, RandomPlayer};

/// The variants of Table III (the driving grid's names, and the Mini-RTS ablations of the head
/// and the memory).
pub const RTS_VARIANTS: [&str; 12] = [
    "bc",
    "bc+label",
    "gail",
    "cgail",
    "triple-gail",
    "triple-gail-no-re",
    "triple-gail-no-rg",
    "bc-categorical",
    "triple-gail-categorical",
    "triple-gail-current-frame",
    "trpo-win-reward",
    super::grid::OPPONENT_SELECTOR,
];

/// One trained and evaluated RTS run (a JSON file of the grid).
pub type RtsRunRecord = Run<RtsEvaluation>;

/// A scripted row of Table III: its win rates against SIMPLE and HIT_N_RUN, one per match seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ScriptedRow {
    /// The row's name.
    pub name: String,
    /// Win rates against SIMPLE, one per match seed.
    pub vs_simple: Vec<f64>,
    /// Win rates against HIT_N_RUN, one per match seed.
    pub vs_hit_n_run: Vec<f64>,
    /// Games per match.
    pub games: usize,
}

/// The rows that learn nothing, each over `seeds` matches of `games` games per AI: the
/// instruction experts matched and mismatched, the matched ones deciding every 50 ticks (the
/// imitators' ceiling: what a flawless imitation at the agent's rate wins), the single-action
/// experts (what a 9-way, 50-tick policy can do), the built-in AIs at their 20 ticks and at 50 (a
/// sensitivity check of the frame skip), and two players that learn nothing.
pub fn scripted_rows(games: usize, seeds: u64) -> Result<Vec<ScriptedRow>> {
    type Make = fn(u64) -> Box<dyn Player>;
    fn at50(mut s: Script) -> Box<dyn Player> {
        s.frame_skip = AGENT_FRAME_SKIP;
        Box::new(s)
    }
    fn ai50(b: BuiltIn) -> Box<dyn Player> {
        Box::new(EveryTicks {
            inner: Box::new(b),
            frame_skip: AGENT_FRAME_SKIP,
        })
    }
    let rows: [(&str, Make, Make); 10] = [
        (
            "Expert matched",
            |_| Box::new(Script::anti_simple()),
            |_| Box::new(Script::anti_hit_n_run()),
        ),
        (
            "Expert mismatched",
            |_| Box::new(Script::anti_hit_n_run()),
            |_| Box::new(Script::anti_simple()),
        ),
        (
            "Expert matched at 50 ticks (the imitators' ceiling)",
            |_| at50(Script::anti_simple()),
            |_| at50(Script::anti_hit_n_run()),
        ),
        (
            "Single-action expert matched (a 9-way, 50-tick policy)",
            |_| Box::new(Expert::anti_simple()),
            |_| Box::new(Expert::anti_hit_n_run()),
        ),
        (
            "SIMPLE (built-in)",
            |_| Box::new(BuiltIn::Simple),
            |_| Box::new(BuiltIn::Simple),
        ),
        (
            "HIT_N_RUN (built-in)",
            |_| Box::new(BuiltIn::HitNRun),
            |_| Box::new(BuiltIn::HitNRun),
        ),
        (
            "SIMPLE at 50 ticks",
            |_| ai50(BuiltIn::Simple),
            |_| ai50(BuiltIn::Simple),
        ),
        (
            "HIT_N_RUN at 50 ticks",
            |_| ai50(BuiltIn::HitNRun),
            |_| ai50(BuiltIn::HitNRun),
        ),
        (
            "random actions (learns nothing)",
            |k| Box::new(RandomPlayer::new(k)),
            |k| Box::new(RandomPlayer::new(k)),
        ),
        (
            "START only (learns nothing)",
            |_| Box::new(Idle),
            |_| Box::new(Idle),
        ),
    ];
    let mut out = Vec::new();
    for (name, vs_s, vs_h) in rows {
        let mut row = ScriptedRow {
            name: name.into(),
            vs_simple: Vec::new(),
            vs_hit_n_run: Vec::new(),
            games,
        };
        for seed in 1..=seeds {
            for (make, opp, into) in [
                (vs_s, BuiltIn::Simple, &mut row.vs_simple),
                (vs_h, BuiltIn::HitNRun, &mut row.vs_hit_n_run),
            ] {
                let mut k = 0;
                let mut me = || {
                    k += 1;
                    make(game_seed(seed ^ 0x5eed, k))
                };
                let mut them = || Box::new(opp) as Box<dyn Player>;
                let r: MatchReport = run_match(&mut me, &mut them, games, TEST_SEED + seed)?;
                into.push(r.win_rate);
            }
        }
        out.push(row);
    }
    Ok(out)
}

/// A small RTS task of `train` games per label (seed `seed`) and a quick grid of `iterations`.
#[cfg(test)]
fn small(
    seed: u64,
    train: usize,
    iterations: usize,
    curve_every: usize,
) -> (crate::task::RtsTask, super::grid::GridSettings) {
    use super::grid::GridSettings;
    use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};
    use crate::task::RtsTask;
    let set = RtsDemoSet::generate(&RtsDemoConfig {
        seed,
        train,
        validation: 1,
        test: 1,
    })
    .expect("a valid config");
    let grid = GridSettings {
        preset: crate::algo::Preset::Quick,
        iterations: Some(iterations),
        curve_every,
        compute: crate::nn::Compute::Cpu,
    };
    (RtsTask::new(std::sync::Arc::new(set)), grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::grid::variant;

    #[test]
    fn scripted_rows_measure_the_experts_and_the_floors() {
        let rows = scripted_rows(40, 2).unwrap();
        let names: Vec<&str> = rows.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names.len(), 10, "{names:?}");
        for r in &rows {
            assert_eq!(
                (r.vs_simple.len(), r.vs_hit_n_run.len(), r.games),
                (2, 2, 40)
            );
            assert!(r
                .vs_simple
                .iter()
                .chain(&r.vs_hit_n_run)
                .all(|w| (0.0..=1.0).contains(w)));
        }
        let idle = rows.iter().find(|r| r.name.starts_with("START")).unwrap();
        // START alone wins a game now and then (in about 0.5% of decided games on 1,000)
        assert!(idle
            .vs_simple
            .iter()
            .chain(&idle.vs_hit_n_run)
            .all(|&w| w < 0.05));
        let matched = &rows[0];
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(mean(&matched.vs_simple) > mean(&idle.vs_simple) + 0.4);
    }

    #[test]
    fn a_run_trains_evaluates_and_renders_into_table_three() {
        let _g = crate::algo::tests::burn_lock();
        let (task, grid) = small(2, 3, 2, 1);
        let opts = crate::experiment::grid::RunOptions {
            test_episodes: Some(6),
            curve_episodes: Some(4),
            traces: false,
        };
        let tg =
            crate::experiment::grid::run(&task, &grid, &variant("triple-gail").unwrap(), 1, &opts)
                .unwrap();
        assert_eq!(tg.curve.len(), 2);
        assert!(tg.curve.iter().all(|p| p.selection_accuracy.is_some()));
        assert_eq!(tg.test.vs_simple.report.games, 6);
        assert!(tg.test_label.is_some(), "conditioned: the +label row too");
        let bc =
            crate::experiment::grid::run(&task, &grid, &variant("bc").unwrap(), 1, &opts).unwrap();
        assert!(bc.test_label.is_none() && bc.curve[0].selection_accuracy.is_none());
        // the selector is scored on the experts' games too, with and without a_prev
        let d = tg.test.demo_selection.expect("a selector");
        assert!(d
            .with_prev
            .iter()
            .chain(&d.without_prev)
            .all(|a| (0.0..=1.0).contains(a)));
        assert!(bc.test.demo_selection.is_none());
        assert_eq!(tg.test.vs_simple.outcomes.len(), 6);
        assert!(tg
            .test
            .vs_simple
            .outcomes
            .iter()
            .all(|o| (-1..=1).contains(o)));
        let base = crate::eval::rts_selection::selection_baselines(&task, crate::data::Split::Test)
            .unwrap();
        assert_eq!(base.len(), 5);
        // the player's own workers name the expert it is (each keeps its own count) on its games
        assert!(base[4].balanced() > 0.8, "{:?}", base[4]);
        // always anti-SIMPLE: right on every anti-SIMPLE decision, never on the others
        assert_eq!(base[0].per_label, [1.0, 0.0]);
        assert_eq!(base[0].balanced(), 0.5);
        // the ceiling is at least a coin on every label and at least the remembering rule's
        assert!(base[3].per_label.iter().all(|&a| a >= 0.5));
        let runs = [tg, bc];
        let table = crate::report::rts_tables::table3(&runs, &scripted_rows(10, 1).unwrap());
        for row in [
            "| BC |",
            "| Triple-GAIL |",
            "| Triple-GAIL+label |",
            "| Expert matched |",
        ] {
            assert!(table.contains(row), "{row} in\n{table}");
        }
        let crossed = crate::eval::rts_selection::crossed_selection_baselines(
            &task,
            crate::data::Split::Test,
        )
        .unwrap();
        let sel = crate::report::rts_tables::selection_table(&runs, &base, &crossed);
        assert!(sel.contains("| always anti-SIMPLE (learns nothing) | experts' test games | 100.0 | 0.0 | 50.0 |"), "{sel}");
        assert!(sel.contains("| always anti-SIMPLE (learns nothing) | crossed test games (each AI met by the other expert) | 100.0 | 0.0 | 50.0 |"), "{sel}");
        // the runs measured their selector on the crossed games too
        assert!(
            sel.contains("| Triple-GAIL | crossed test games (each AI met by the other expert) |"),
            "{sel}"
        );
        assert!(
            sel.contains("| Triple-GAIL | its own test games |"),
            "{sel}"
        );
        let diag = crate::report::rts_tables::diagnosis_table(&runs);
        assert!(
            diag.contains("| Triple-GAIL |") && !diag.contains("| BC |"),
            "{diag}"
        );
        let diff = crate::report::rts_tables::rts_differences(&runs);
        assert!(diff.contains("| Triple-GAIL - BC | 1 / 1 |"), "{diff}");
        assert!(!table.contains("| GAIL |"), "no runs, no row");
    }
}

#[cfg(test)]
mod reward {
    use super::*;

    /// Rewarded by the outcome, the rollouts play whole games and the rewards are the games'
    /// results on their last steps: the check that TRPO can improve on the BC start at all.
    #[test]
    fn an_outcome_rewarded_run_plays_whole_games_and_scores_their_results() {
        let _g = crate::algo::tests::burn_lock();
        let (task, _) = small(4, 2, 1, 1);
        let mut config = crate::algo::TrainConfig::preset(crate::algo::Preset::Quick);
        config.algorithm = crate::algo::Algorithm::Gail;
        config.episodes_per_iteration = 4;
        config.bc_epochs = 1;
        config.reward = crate::algo::RewardSource::Environment;
        let mut t = crate::algo::Trainer::new(task.clone(), config).unwrap();
        let m = t.iterate().unwrap();
        let total = m.mean_reward * m.env_steps;
        assert!(
            (total - total.round()).abs() < 1e-3,
            "a sum of +-1s: {total}"
        );
        // every game was played to its end, won (+1) or lost or tied (-1): none was cut at the
        // demonstration's length with no reward
        let wins = m.rollout_success * 4.0;
        assert!(
            (total - (2.0 * wins - 4.0)).abs() < 1e-3,
            "{total} from {wins} wins of 4"
        );
        assert!(m.d_accuracy >= 0.0 && m.d_accuracy <= 1.0);
    }
}

#[cfg(test)]
mod learning {
    use super::*;
    use crate::experiment::grid::variant;

    /// Behaviour cloning given the true label, on a small budget, wins clearly more often than
    /// the players that learn nothing (random actions win about 17% against SIMPLE and 19%
    /// against HIT_N_RUN, START alone almost never), on the mean of three seeds and on most of
    /// them. (Without the label, BC imitates a mixture of two experts whose flag sets differ.)
    #[test]
    fn bc_on_the_experts_games_beats_random_play() {
        use crate::algo::tests::{majority, mean_of, LEARNING_SEEDS};
        let _g = crate::algo::tests::burn_lock();
        let (task, grid) = small(1, 100, 60, 60);
        let wins: Vec<(f64, f64)> = LEARNING_SEEDS[..3]
            .iter()
            .map(|&seed| {
                let r = crate::experiment::grid::run(
                    &task,
                    &grid,
                    &variant("bc+label").unwrap(),
                    seed,
                    &crate::experiment::grid::RunOptions {
                        test_episodes: Some(200),
                        curve_episodes: Some(50),
                        traces: false,
                    },
                )
                .unwrap();
                let t = r
                    .test_label
                    .expect("a conditioned run plays the true label too");
                (t.vs_simple.report.win_rate, t.vs_hit_n_run.report.win_rate)
            })
            .collect();
        eprintln!("BC+label wins per seed (vs SIMPLE, vs HIT_N_RUN): {wins:.3?}");
        let (s, h) = (mean_of(&wins, |w| w.0), mean_of(&wins, |w| w.1));
        // measured: 0.55 / 0.52, 0.47 / 0.46, 0.63 / 0.55
        assert!(s > 0.40 && h > 0.40, "BC's mean wins {s:.3} / {h:.3}");
        let (n, most) = majority(&wins, |w| w.0 > 0.35 && w.1 > 0.35);
        assert!(most, "BC beats random play on {n} of 3 seeds: {wins:?}");
    }
}

//! Training and evaluation together: the expert's own score, a short run that learns to select
//! skills, and the trainer on a second task, all scored by the evaluation code.

use crate::algo::tests::{
    benchmark, burn_lock, line_config, majority, mean_of, quick, LEARNING_SEEDS,
};
use crate::algo::Trainer;
use crate::data::Split;
use crate::task::line::LineTask;
use crate::task::{HighwayTask, Task};

use super::{evaluate_agent, evaluate_expert, selection_accuracy, Drive};

#[test]
fn expert_replay_scores_full_success_and_zero_kl() {
    let task = HighwayTask::new(benchmark()).unwrap();
    for split in [Split::Train, Split::Test] {
        let r = evaluate_expert(&task, &task.episodes(split)).unwrap();
        assert!(r.success_rate >= 0.99, "{r:?}");
        for kl in [
            r.kl_per_skill.left,
            r.kl_per_skill.keep,
            r.kl_per_skill.right,
        ] {
            assert!((0.0..0.01).contains(&kl), "{r:?}");
        }
        assert!(
            r.lane_change_completion.left > 0.95 && r.lane_change_completion.right > 0.95,
            "{r:?}"
        );
    }
}

/// From scratch (no warm start), a few iterations teach the selector to read the skill on
/// held-out demonstrations: on most seeds well above chance, and far above where it started.
#[test]
fn a_short_run_from_scratch_learns_to_select_skills() {
    let _g = burn_lock();
    let task = HighwayTask::new(benchmark()).unwrap();
    let runs: Vec<(f64, f64)> = LEARNING_SEEDS[..3]
        .iter()
        .map(|&seed| {
            let config = quick(
                serde_json::json!({"seed": seed, "bcEpochs": 0, "selectorWarmEpochs": 0,
                "iterations": 6, "episodesPerIteration": 12, "selectorEpochs": 3}),
            );
            let mut t = Trainer::new(task.clone(), config).unwrap();
            let before = t.step_accuracy(Split::Validation);
            let mut last = None;
            for _ in 0..6 {
                last = Some(t.iterate().unwrap());
            }
            let m = last.unwrap();
            assert_eq!(m.iteration, 6.0);
            for v in [
                m.disc_loss,
                m.selector_loss,
                m.value_loss,
                m.mean_reward,
                m.entropy,
            ] {
                assert!(v.is_finite(), "seed {seed}: {m:?}");
            }
            // the discriminator tells labels apart on generated pairs: the selector gets a signal
            assert!(
                m.selector_signal_spread.is_finite() && m.selector_signal_spread > 0.0,
                "seed {seed}: {m:?}"
            );
            let after = selection_accuracy(&t.agent(), t.task(), Split::Validation)
                .unwrap()
                .hysteresis;
            (before, after)
        })
        .collect();
    eprintln!("held-out selection accuracy, before -> after, per seed: {runs:.3?}");
    let (n, most) = majority(&runs, |&(b, a)| a > 0.6 && a > b + 0.15);
    assert!(
        most,
        "well above chance (1/3) and the start on {n} of 3 seeds: {runs:?}"
    );
    let mean = mean_of(&runs, |r| r.1);
    assert!(mean > 0.7, "mean held-out accuracy {mean}: {runs:?}");
}

#[test]
fn the_trainer_runs_against_another_task() {
    let _g = burn_lock();
    let task = LineTask { nan_after: None };
    let mut t = Trainer::new(task.clone(), line_config()).unwrap();
    for _ in 0..5 {
        t.iterate().unwrap();
    }
    // what it learns there is checked over seeds by `every_algorithm_learns_the_line_task`
    let r = evaluate_agent(&t.agent(), &task, Split::Test, None, Drive::Selector).unwrap();
    assert_eq!(r.episodes, 6);
    assert!(r.selection_accuracy.is_some(), "{r:?}");
    let expert = evaluate_expert(&task, &task.episodes(Split::Test)).unwrap();
    assert_eq!(expert.lane_change_completion.left, 1.0, "{expert:?}");
    assert_eq!(expert.lane_change_completion.right, 1.0, "{expert:?}");
}

/// A variant of the line-task config.
fn line_variant(over: serde_json::Value) -> crate::algo::TrainConfig {
    let mut v = serde_json::to_value(line_config()).unwrap();
    for (k, x) in over.as_object().unwrap() {
        v[k] = x.clone();
    }
    crate::algo::TrainConfig::from_json(v).unwrap()
}

/// Every variant learns the line task, on a majority of five seeds (each seed alone may fall on a
/// bad model on some CPU's rounding):
/// - every one keeps the point on the line and, driven as it is deployed, reaches both ends;
/// - the selectors trained with R_E (CGAIL, Triple-GAIL) read the cue;
/// - without R_E (and without the warm start that is also supervised on the labels) the selector
///   is given no label's meaning and stays at chance, the paper's point about R_E: here what is
///   learned is the generator, so that ablation is driven by the true labels.
#[test]
fn every_algorithm_learns_the_line_task() {
    let _g = burn_lock();
    let task = LineTask { nan_after: None };
    for (name, over, drive, selects) in [
        (
            "bc",
            serde_json::json!({"algorithm": "bc", "iterations": 300}),
            Drive::Selector,
            None,
        ),
        (
            "bc+label",
            serde_json::json!({"algorithm": "bc", "conditioned": true, "iterations": 300}),
            Drive::DemoLabel,
            None,
        ),
        (
            "gail",
            serde_json::json!({"algorithm": "gail"}),
            Drive::Selector,
            None,
        ),
        (
            "cgail",
            serde_json::json!({"algorithm": "cgail"}),
            Drive::Selector,
            Some(true),
        ),
        (
            "triple-gail",
            serde_json::json!({"algorithm": "triple-gail"}),
            Drive::Selector,
            Some(true),
        ),
        (
            "triple-gail without R_E",
            serde_json::json!({"lambdaE": 0.0, "selectorWarmEpochs": 0}),
            Drive::DemoLabel,
            Some(false),
        ),
    ] {
        let reports: Vec<_> = LEARNING_SEEDS
            .iter()
            .map(|&seed| {
                let mut over = over.clone();
                over["seed"] = seed.into();
                let config = line_variant(over);
                let iterations = if config.algorithm == crate::algo::Algorithm::Bc {
                    300
                } else {
                    5
                };
                let mut t = Trainer::new(task.clone(), config).unwrap();
                for _ in 0..iterations {
                    t.iterate().unwrap();
                }
                let r = evaluate_agent(&t.agent(), &task, Split::Test, None, drive).unwrap();
                let acc = match drive {
                    Drive::DemoLabel if selects.is_some() => {
                        evaluate_agent(&t.agent(), &task, Split::Test, None, Drive::Selector)
                            .unwrap()
                            .selection_accuracy
                    }
                    _ => r.selection_accuracy,
                };
                (r, acc)
            })
            .collect();
        for (seed, (r, acc)) in LEARNING_SEEDS.iter().zip(&reports) {
            eprintln!("{name} seed {seed}: selection {acc:?}, {r:?}");
        }
        let (n, most) = majority(&reports, |(r, _)| r.success_rate > 0.99);
        assert!(most, "{name} stays on the line on {n} of 5 seeds");
        let (n, most) = majority(&reports, |(r, _)| {
            r.lane_change_completion.left >= 0.5 && r.lane_change_completion.right >= 0.5
        });
        assert!(most, "{name} learns both directions on {n} of 5 seeds");
        let mean = mean_of(&reports, |(r, _)| r.success_rate);
        assert!(mean > 0.9, "{name}'s mean success {mean}");
        match selects {
            None => {}
            Some(true) => {
                let (n, most) = majority(&reports, |(_, acc)| acc.unwrap() > 0.6);
                assert!(most, "{name}'s selector reads the cue on {n} of 5 seeds");
                let mean = mean_of(&reports, |(_, acc)| acc.unwrap());
                assert!(mean > 0.75, "{name}'s mean selection accuracy {mean}");
            }
            Some(false) => {
                let (n, most) = majority(&reports, |(_, acc)| acc.unwrap() < 0.5);
                assert!(
                    most,
                    "{name}'s selector stays near chance on {n} of 5 seeds"
                );
            }
        }
    }
}

#[test]
fn trivial_rows_and_the_label_rule_on_the_benchmark() {
    use super::{evaluate_controller, label_rule_accuracy, Controller};
    let task = HighwayTask::new(benchmark()).unwrap();
    for c in [Controller::Zero, Controller::Keep, Controller::Autopilot] {
        let r = evaluate_controller(&task, c, Split::Test, None).unwrap();
        eprintln!("{c:?}: {r:?}");
        assert!(r.selection_accuracy.is_none());
        // a controller that never changes lanes can only succeed at keeping demonstrations
        if c != Controller::Autopilot {
            assert!(r.skill_success_rate <= 0.34, "{c:?}: {r:?}");
            assert!(r.lane_change_completion.left < 0.1 && r.lane_change_completion.right < 0.1);
        }
        assert!(r.skill_success_rate <= r.success_rate);
    }
    let expert = evaluate_expert(&task, &task.episodes(Split::Test)).unwrap();
    assert!(expert.skill_success_rate > 0.95, "{expert:?}");
    let rule = label_rule_accuracy(&task, Split::Test, 3);
    eprintln!("label rule: {rule:?}");
    // once a lane change has happened its sign gives the label away; before it, it cannot
    assert!(rule.raw > 0.6, "{rule:?}");
    assert!(rule.pre_crossing < rule.raw, "{rule:?}");
    // the charts' reference lines: chance, the most frequent label, the rule, on validation
    let refs = super::references::driving_references(&task);
    let names: Vec<&str> = refs.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(
        names,
        ["chance", "most frequent label", "displacement rule"]
    );
    assert!(refs.iter().all(|r| r.metric == "selectionAccuracy"));
    assert!((refs[0].value - 1.0 / 3.0).abs() < 1e-12);
    assert!(refs[1].value >= refs[0].value && refs[1].value <= 1.0);
    let val = label_rule_accuracy(&task, Split::Validation, 1).raw;
    assert_eq!(refs[2].value, val);
    // a set without validation demonstrations (a recorded drive) measures nothing: chance alone
    let set = benchmark();
    let train = set.indices(Split::Train);
    let task = HighwayTask::new(set.subset(&train).unwrap().into()).unwrap();
    let refs = super::references::driving_references(&task);
    assert_eq!(refs.len(), 1, "{refs:?}");
    assert_eq!(refs[0].label, "chance");
}

#[test]
fn the_mixture_weights_the_generators_skills_by_the_selector() {
    let _g = burn_lock();
    let task = LineTask { nan_after: None };
    let t = Trainer::new(task.clone(), line_config()).unwrap();
    let agent = t.agent();
    let s = agent.normalise(&[0.3, -0.2, 1.0, -0.1, 0.4, -1.0]);
    let per_label: Vec<Vec<f32>> = (0..3).map(|c| agent.actions(&s, &[c, c])).collect();
    // one-hot probabilities give that label's action
    let onehot = [0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let m = agent.mixture_actions(&s, &onehot);
    assert!((m[0] - per_label[1][0]).abs() < 1e-5 && (m[1] - per_label[2][1]).abs() < 1e-5);
    // uniform probabilities give the mean of the three (no clipping at these small actions)
    let third = [1.0 / 3.0; 6];
    let m = agent.mixture_actions(&s, &third);
    for j in 0..2 {
        let mean = (0..3).map(|c| per_label[c][j]).sum::<f32>() / 3.0;
        if mean.abs() < 0.99 {
            assert!((m[j] - mean).abs() < 1e-5, "{m:?} {per_label:?}");
        }
    }
    // and evaluation can be driven by it
    let r = evaluate_agent(&agent, &task, Split::Test, None, Drive::Mixture).unwrap();
    assert_eq!(r.episodes, 6);
}

#[test]
fn the_policy_steps_bench_trains_the_web_network_and_refuses_bad_sizes() {
    let b = crate::eval::bench::policy_steps(3, 16).unwrap();
    assert_eq!((b.steps, b.batch), (3, 16));
    assert_eq!(
        b.parameters, 19_618,
        "the web policy's layers, as make bench gives TF.js"
    );
    assert!(b.steps_per_s.is_finite() && b.steps_per_s > 0.0);
    for (s, n) in [(0, 16), (3, 0), (200_000, 16)] {
        let e = crate::eval::bench::policy_steps(s, n)
            .unwrap_err()
            .to_string();
        assert!(e.contains("steps must be in"), "{e}");
    }
}

/// The closing evaluation of a short run (the page's) is the core's choice per task and set:
/// Mini-RTS' validation games, `i80-intent`'s test starts with their modes, the test split of
/// another driving set, and the training demonstrations of a set without test ones; the
/// report is the one that choice asks for.
#[test]
fn a_short_runs_closing_evaluation_is_chosen_by_task_and_set() {
    use super::tasks::RUN_END_GAMES;
    use super::tasks::{AnyDemos, AnyReport, AnyTrainer, TaskOptions, RUN_END_EPISODES};
    use crate::algo::{Algorithm, Preset, TrainConfig};
    use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};
    use crate::nn::Compute;
    use std::sync::Arc;
    let _g = crate::algo::tests::burn_lock();
    let config = || {
        let mut c = TrainConfig::preset(Preset::Web);
        c.algorithm = Algorithm::Bc;
        c
    };
    let trainer = |demos: AnyDemos| {
        AnyTrainer::new(&demos, config(), Compute::Cpu, TaskOptions::default()).unwrap()
    };
    let synthetic = crate::algo::tests::benchmark();
    let t = trainer(AnyDemos::Driving(synthetic.clone()));
    let o = t.run_end_options();
    assert_eq!((o.split(), o.modes, o.episodes), (Split::Test, None, None));
    // a set without test demonstrations (a recorded drive): its training demos
    let train: Vec<usize> = (0..synthetic.demos.len())
        .filter(|&i| synthetic.demos[i].split == Split::Train)
        .take(6)
        .collect();
    let drive = Arc::new(synthetic.subset(&train).unwrap());
    let t = trainer(AnyDemos::Driving(drive));
    assert_eq!(t.run_end_options().split(), Split::Train);
    match t.evaluate_run_end().unwrap() {
        super::tasks::RunEnd {
            split: Split::Train,
            report: AnyReport::Driving(r),
            experts: None,
        } => assert_eq!(r.episodes, 6),
        other => panic!("{other:?}"),
    }
    let intent = crate::data::synthetic::small_intent_set(2);
    let o = trainer(AnyDemos::Driving(intent)).run_end_options();
    assert_eq!(
        (o.split(), o.modes, o.episodes, o.commanded),
        (Split::Test, Some(1), Some(RUN_END_EPISODES), true)
    );
    let rts = RtsDemoSet::generate(&RtsDemoConfig {
        seed: 1,
        train: 2,
        validation: 1,
        test: 1,
    })
    .unwrap();
    let o = trainer(AnyDemos::Rts(Arc::new(rts))).run_end_options();
    assert_eq!(
        (o.split(), o.episodes),
        (Split::Validation, Some(RUN_END_GAMES))
    );
    // what a Mini-RTS model's win rates are read against: the matched experts on the same
    // games, deciding as often as a model (Table III: 78% and 63% on the test games)
    let [s, h] = super::rts::matched_experts(RUN_END_GAMES, super::rts::VALIDATION_SEED).unwrap();
    assert!(s > 0.6 && h > 0.45 && s <= 1.0 && h <= 1.0, "{s} {h}");
    assert_eq!(
        super::rts::matched_experts(RUN_END_GAMES, super::rts::VALIDATION_SEED).unwrap(),
        [s, h],
        "the same games"
    );
}

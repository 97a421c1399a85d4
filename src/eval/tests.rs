//! Training and evaluation together: the expert's own score, a short run that learns to select
//! skills, and the trainer on a second task, all scored by the evaluation code.

use crate::algo::tests::{benchmark, burn_lock, line_config, quick};
use crate::algo::Trainer;
use crate::data::Split;
use crate::task::line::LineTask;
use crate::task::{HighwayTask, Task};

use super::{evaluate_agent, evaluate_expert, selection_accuracy};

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

#[test]
fn a_short_run_from_scratch_learns_to_select_skills() {
    let _g = burn_lock();
    let task = HighwayTask::new(benchmark()).unwrap();
    let config = quick(
        serde_json::json!({"bcEpochs": 0, "iterations": 6, "episodesPerIteration": 12, "selectorEpochs": 3}),
    );
    let mut t = Trainer::new(task, config).unwrap();
    let before = t.step_accuracy(Split::Test);
    let mut last = None;
    for _ in 0..6 {
        last = Some(t.iterate().unwrap());
    }
    let m = last.unwrap();
    assert_eq!(m.iteration, 6.0);
    let after = selection_accuracy(&t.agent(), t.task(), Split::Test);
    eprintln!("held-out selection accuracy {before:.3} -> {after:.3}");
    assert!(after > 0.6, "well above chance (1/3): {after}");
    assert!(after > before + 0.15, "{before} -> {after}");
    for v in [
        m.disc_loss,
        m.selector_loss,
        m.value_loss,
        m.mean_reward,
        m.entropy,
    ] {
        assert!(v.is_finite());
    }
}

#[test]
fn the_trainer_runs_against_another_task() {
    let _g = burn_lock();
    let task = LineTask { nan_after: None };
    let mut t = Trainer::new(task.clone(), line_config()).unwrap();
    for _ in 0..5 {
        t.iterate().unwrap();
    }
    let r = evaluate_agent(&t.agent(), &task, Split::Test, None, false).unwrap();
    assert_eq!(r.episodes, 6);
    assert!(r.success_rate > 0.99, "{r:?}");
    let expert = evaluate_expert(&task, &task.episodes(Split::Test)).unwrap();
    assert_eq!(expert.lane_change_completion.left, 1.0, "{expert:?}");
    assert!(
        r.lane_change_completion.left >= 0.5 && r.lane_change_completion.right >= 0.5,
        "{r:?}"
    );
}

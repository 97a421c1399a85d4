//! The `i80-intent` measures end to end: the commanded runs of the controllers that learn
//! nothing, and every deployment and measure of an agent through `Measured::measure`.

use std::sync::{Arc, OnceLock};

use crate::algo::tests::{burn_lock, quick};
use crate::algo::{Agent, Trainer};
use crate::data::synthetic::{generate, Benchmark};
use crate::data::Split;
use crate::task::{HighwayTask, LawPart, Task};

use super::commanded::{controller_commanded, crossing_step};
use super::controllers::{intent_direction, Controller, LabelSource};
use super::deploy::{deploy, Deployment, Drive};
use super::measured::Measured;
use super::modes::{measured_episodes, Counterfactual};
use super::options::EvalOptions;

/// The headline `i80-intent` benchmark (beta 1, kappa 0.5), built once.
fn intent_task() -> HighwayTask {
    static SET: OnceLock<Arc<crate::data::DemoSet>> = OnceLock::new();
    let set = SET.get_or_init(|| {
        let config = Benchmark::I80Intent.config(1, None, None).unwrap();
        Arc::new(generate(&config, &mut |_, _| {}).unwrap())
    });
    HighwayTask::new(set.clone()).unwrap()
}

/// An untrained agent of `algorithm` on the intent task (its networks from the seed alone).
fn untrained(task: &HighwayTask, algorithm: &str) -> Agent {
    let config = quick(
        serde_json::json!({"algorithm": algorithm, "seed": 3, "bcEpochs": 0,
        "selectorWarmEpochs": 0, "iterations": 1}),
    );
    Trainer::new(task.clone(), config).unwrap().agent()
}

#[test]
fn crossing_step_is_the_first_step_in_another_lane() {
    // lane 3 (y in [7.4, 11.1)) to lane 2 at 1 m/s from t = 1 s: crosses 7.4 after 1.85 s more
    let ys: Vec<f64> = (0..100)
        .map(|k| 9.25 - (k as f64 * 0.1 - 1.0).max(0.0))
        .collect();
    assert_eq!(crossing_step(&ys), Some(29));
    assert_eq!(crossing_step(&[9.0; 50]), None);
    assert_eq!(crossing_step(&[]), None);
}

#[test]
fn commanded_runs_score_the_ceiling_at_one_and_a_label_blind_controller_below() {
    let task = intent_task();
    let eps = measured_episodes(&task, Split::Validation, true).unwrap();
    let cf = Counterfactual::new(&task, &eps).unwrap();
    // the intent autopilot commanded is the ceiling itself
    let own = controller_commanded(&task, &cf, Controller::IntentAutopilot).unwrap();
    let c = own.controllability;
    assert_eq!(
        (c.left, c.keep, c.right, c.min),
        (Some(1.0), Some(1.0), Some(1.0), Some(1.0)),
        "{own:?}"
    );
    assert_eq!(own.success, own.ceiling);
    assert_eq!(own.true_label_skill_success, own.true_label_ceiling);
    assert_eq!(own.crossing_time_error_s.left, Some(0.0), "{own:?}");
    assert_eq!(own.crossing_time_bias_s.right, Some(0.0), "{own:?}");
    for kl in [
        own.kl_per_commanded_skill.left,
        own.kl_per_commanded_skill.keep,
        own.kl_per_commanded_skill.right,
    ] {
        assert_eq!(kl, 0.0, "{own:?}");
    }
    // the label-blind autopilot does what it does whatever it is told: it cannot be commanded
    // to change lanes where its own law keeps
    let blind = controller_commanded(&task, &cf, Controller::Autopilot).unwrap();
    let b = blind.controllability;
    assert!(
        b.min.unwrap() < 0.4 && b.left.unwrap() < 0.5 && b.right.unwrap() < 0.5,
        "{blind:?}"
    );
    assert!(
        blind.kl_per_commanded_skill.left > 0.1 && blind.kl_per_commanded_skill.right > 0.1,
        "{blind:?}"
    );
    // the expert's replay is the `expert` controller, and commanded it does what it recorded
    let eps_all = task.episodes(Split::Validation);
    assert_eq!(
        super::evaluate_controller(&task, Controller::Expert, Split::Validation, None).unwrap(),
        super::evaluate_expert(&task, &eps_all).unwrap()
    );
    let replay = controller_commanded(&task, &cf, Controller::Expert).unwrap();
    // (told its own intent, it does it wherever its window realised it: not where it found no gap)
    let demos = &task.demos().demos;
    let realised = eps
        .iter()
        .filter(|&&e| demos[e].intent.unwrap().realised == demos[e].skill)
        .count();
    assert_eq!(
        replay.true_label_skill_success,
        realised as f64 / eps.len() as f64,
        "{replay:?}"
    );
    // the zero controller never changes lanes: no keep ceiling lost, no lateral skill done
    let zero = controller_commanded(&task, &cf, Controller::Zero).unwrap();
    assert_eq!(zero.success.left, 0.0, "{zero:?}");
    assert_eq!(zero.crossing_time_error_s.left, None, "{zero:?}");
}

#[test]
fn every_deployment_and_measure_of_an_agent_runs_and_is_deterministic() {
    let _g = burn_lock();
    let task = intent_task();
    let agent = untrained(&task, "triple-gail");
    let options = EvalOptions {
        split: Some(Split::Validation),
        episodes: Some(24),
        deploy: Some(Drive::SampleCommit),
        modes: Some(3),
        commanded: true,
        phases: true,
        ..Default::default()
    };
    let r = task.measure(&agent, &options).unwrap();
    assert_eq!(
        r,
        task.measure(&agent, &options).unwrap(),
        "same seed, same report"
    );
    let m = r.modes.as_ref().unwrap();
    assert_eq!((m.starts, m.deployments), (24, 3));
    assert!(
        (0.0..=1.0).contains(&m.mode_tv) && m.noise_floor > 0.0,
        "{m:?}"
    );
    let c = r.commanded.as_ref().unwrap();
    assert_eq!(c.starts, 24);
    let p = r.phases.unwrap();
    // the law's scores are on the expert's steps, as the teacher-forced ones
    let eps = &measured_episodes(&task, Split::Validation, true).unwrap()[..24];
    let steps: usize = eps.iter().map(|&e| task.horizon(e)).sum();
    let tf = p.teacher_forced.unwrap();
    assert!(p.closed_loop.is_some());
    let n = tf.before_decision.steps + tf.decision_to_crossing.steps + tf.after_crossing.steps;
    assert!(n >= steps && n <= steps + eps.len(), "{n} {steps}");
    assert_eq!(p.law.before_decision.steps, tf.before_decision.steps);
    assert!(
        tf.after_crossing.steps > 0 && tf.decision_to_crossing.steps > 0,
        "{p:?}"
    );
    // the hindsight rule reads a change once it has happened, and says keep before it
    let rule = p.hindsight_rule;
    assert!(rule.after_crossing.accuracy > 0.9, "{rule:?}");
    assert_eq!(rule.before_decision.steps, tf.before_decision.steps);
    // the law, which knows p(c | s), is at least as likely as a selector that learned nothing
    assert!(p.law.before_decision.nll < tf.before_decision.nll, "{p:?}");
    // the sample-commit draws differ between deployments, and are the same for the same draw
    let d = |draw| Deployment {
        drive: Drive::SampleCommit,
        draw,
        ..Default::default()
    };
    let (a, b) = (
        deploy(&agent, &task, eps, &d(1)).unwrap(),
        deploy(&agent, &task, eps, &d(2)).unwrap(),
    );
    assert_eq!(
        a.selected,
        deploy(&agent, &task, eps, &d(1)).unwrap().selected
    );
    assert_ne!(a.selected, b.selected);
}

#[test]
fn the_prior_deployment_draws_the_intent_autopilots_labels_and_holds_them() {
    let _g = burn_lock();
    let task = intent_task();
    let agent = untrained(&task, "triple-gail");
    let eps = &measured_episodes(&task, Split::Test, true).unwrap()[..40];
    for draw in [1, 7] {
        let d = Deployment {
            drive: Drive::Prior,
            draw,
            ..Default::default()
        };
        let out = deploy(&agent, &task, eps, &d).unwrap();
        for (&ep, sel) in eps.iter().zip(&out.selected) {
            let want = intent_direction(&task, ep, LabelSource::Sampled, draw).unwrap() + 1;
            assert!(sel.iter().all(|&c| c as i8 == want), "{ep}: {sel:?}");
        }
    }
    // on a benchmark that does not know its labels' distribution it is an error
    let synthetic = HighwayTask::new(crate::algo::tests::benchmark()).unwrap();
    let agent = untrained(&synthetic, "triple-gail");
    let d = Deployment {
        drive: Drive::Prior,
        ..Default::default()
    };
    let e = deploy(&agent, &synthetic, &[0], &d)
        .unwrap_err()
        .to_string();
    assert!(e.contains("i80-intent"), "{e}");
}

#[test]
fn a_gail_policy_deployed_with_sampled_actions_differs_by_draw_and_has_no_phases() {
    let _g = burn_lock();
    let task = intent_task();
    let agent = untrained(&task, "gail");
    let eps = &measured_episodes(&task, Split::Test, true).unwrap()[..12];
    let d = |draw| Deployment {
        sample_actions: true,
        draw,
        ..Default::default()
    };
    let pos = |draw| -> Vec<Vec<(f64, f64)>> {
        deploy(&agent, &task, eps, &d(draw))
            .unwrap()
            .results
            .into_iter()
            .map(|r| r.positions)
            .collect()
    };
    assert_eq!(pos(1), pos(1));
    assert_ne!(pos(1), pos(2));
    let mean = deploy(&agent, &task, eps, &Deployment::default()).unwrap();
    assert_ne!(
        pos(1),
        mean.results
            .into_iter()
            .map(|r| r.positions)
            .collect::<Vec<_>>()
    );
    let e = task
        .measure(
            &agent,
            &EvalOptions {
                phases: true,
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("selector"), "{e}");
    // options that contradict each other are refused
    let e = EvalOptions {
        mixture: true,
        deploy: Some(Drive::Prior),
        ..Default::default()
    }
    .drive()
    .unwrap_err()
    .to_string();
    assert!(e.contains("deploy"), "{e}");
}

#[test]
fn commanded_traces_follow_the_command_from_feasible_starts() {
    let _guard = burn_lock();
    let task = intent_task();
    let agent = untrained(&task, "triple-gail");
    let got = Measured::commanded_traces(&task, &agent).unwrap().unwrap();
    let experts = super::commanded_traces::expert_commanded_traces(&task).unwrap();
    assert_eq!((got.len(), experts.len()), (3, 3));
    for c in 0..3 {
        // the same starts: as many, from the same first positions
        assert_eq!(got[c].len(), experts[c].len(), "label {c}");
        assert!(!got[c].is_empty() && got[c].len() <= super::commanded_traces::COMMANDED_TRACES);
        for (a, e) in got[c].iter().zip(&experts[c]) {
            assert_eq!(a.points[0], e.points[0]);
            assert!(
                a.selected.iter().all(|&s| usize::from(s) == c),
                "commanded {c}"
            );
            assert!(a.selected.len() <= a.points.len());
            assert_eq!(
                (a.label, e.label),
                (c, c),
                "coloured by the label it was told"
            );
        }
    }
    // the experts told "left" end up to the left (smaller y) of where they started
    let left_moves = experts[0]
        .iter()
        .filter(|t| t.points.last().unwrap().1 < t.points[0].1 - 2.0)
        .count();
    assert!(
        left_moves * 2 > experts[0].len(),
        "{left_moves} of {}",
        experts[0].len()
    );
    // none for an unconditioned generator, nor off i80-intent
    assert!(Measured::commanded_traces(&task, &untrained(&task, "gail"))
        .unwrap()
        .is_none());
}

/// The law's parts (`EvalOptions::law`): handing the onset to the experts' law makes a model
/// whose own event never fires change lanes as told, and handing it everything (with the
/// primitive) drives well above the model; the options that cannot apply are refused.
#[test]
fn the_law_takes_over_the_parts_it_is_given() {
    let _guard = burn_lock();
    let task = intent_task().with_primitive().unwrap();
    // an event that never fires on its own: a threshold the untrained logits never pass
    let agent = untrained(&task, "triple-gail")
        .with_onset_threshold(Some(0.999))
        .unwrap();
    let eval = |law: Option<LawPart>| {
        let o = EvalOptions {
            split: Some(Split::Validation),
            demo_labels: true,
            per_episode: true,
            law,
            ..Default::default()
        };
        Measured::measure(&task, &agent, &o).unwrap()
    };
    let changed_as_told = |r: &crate::eval::EvalReport| {
        let eps = r.per_episode.as_ref().unwrap();
        let lateral: Vec<_> = eps.iter().filter(|e| e.label != Some(1)).collect();
        let told = lateral.iter().filter(|e| e.realised == e.label).count();
        (told, lateral.len())
    };
    let (own, n) = changed_as_told(&eval(None));
    let (law, _) = changed_as_told(&eval(Some(LawPart::Onset)));
    assert!(n >= 30, "{n} lateral episodes");
    // (its untrained steering drifts a few across a marking without an event)
    assert!(
        law >= own + n / 3,
        "the law's onset: {law} of {n} changed as told, {own} without it"
    );
    eprintln!("changed as told: {own} of {n} by the model's own event, {law} by the law's");
    // everything handed over but the untrained steering before a change (which drifts the ego
    // off the lane centre, where the law does not commit): well above the model's own
    let own_success = eval(None).skill_success_rate;
    let both = eval(Some(LawPart::Both)).skill_success_rate;
    eprintln!("skill success: {own_success} the model's own, {both} with everything the law's");
    assert!(both >= own_success + 0.1, "{both} against {own_success}");
    // a rule's actions on the onset head's task (its event none) drive as on the plain task
    let ceiling = |t: &HighwayTask| {
        crate::eval::evaluate_controller_with(
            t,
            Controller::IntentAutopilot,
            LabelSource::True,
            Split::Validation,
            None,
        )
        .unwrap()
    };
    assert_eq!(ceiling(&task), ceiling(&intent_task()));
    // refused: the onset of a model without the onset head; the law off a benchmark of intents
    let plain = intent_task();
    let err = plain.clone().with_law(Some(LawPart::Onset)).err().unwrap();
    assert!(err.to_string().contains("onset head"), "{err}");
    assert!(plain.with_law(Some(LawPart::Acceleration)).is_ok());
    let synthetic = HighwayTask::new(crate::algo::tests::benchmark()).unwrap();
    let err = synthetic.with_law(Some(LawPart::Both)).err().unwrap();
    assert!(err.to_string().contains("benchmark of intents"), "{err}");
}

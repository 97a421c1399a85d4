//! How an episode's end reaches the value targets: a terminated episode (a game's end, a
//! collision, a reached destination) is not bootstrapped, a truncated one is, from the state
//! after its last step; under absorbing states the terminal transition leads to a state that D
//! judges.

use burn::module::Module;
use burn::tensor::Device;
use rand::SeedableRng;

use super::config::{Algorithm, RewardSource, TrainConfig};
use super::context::UpdateCtx;
use super::players::Players;
use super::samples::{EpisodeSpan, ExpertSamples, Generated};
use super::score::outcome_rewards;
use super::tests::{burn_lock, line_config};
use super::value::{advantages, VALUE_SCALE};
use super::{gail, rollout};
use crate::data::Split;
use crate::nn::host::{matrix, values};
use crate::nn::Normaliser;
use crate::sim::SimRng;
use crate::task::line::LineTask;
use crate::task::{EpisodeEnd, Task, TaskEnv, TaskSpec};

/// A fresh trainer's networks, normaliser and devices for `task` under `config`.
fn players<T: Task>(task: &T, config: &TrainConfig) -> (Players, Normaliser, Device) {
    let dev = Device::flex().autodiff();
    dev.seed(config.seed);
    let spec = task.spec();
    let norm = Normaliser::fit(&task.expert(Split::Train).states, spec.state_size);
    (Players::new(config, &spec, &dev), norm, dev)
}

fn ctx<'a>(
    spec: &'a TaskSpec,
    config: &'a TrainConfig,
    dev: &'a Device,
    idev: &'a Device,
) -> UpdateCtx<'a> {
    UpdateCtx {
        spec,
        config,
        dev,
        idev,
        iteration: 0,
    }
}

/// The line task's episodes run to its time limit: each is truncated, carries the state after
/// its last step (the state an environment replaying its actions reaches), and its last return
/// bootstraps from V of that state; marked terminated instead, the same episode's last return is
/// its reward alone.
#[test]
fn a_truncated_episode_bootstraps_from_the_state_after_its_last_step() {
    let _g = burn_lock();
    let task = LineTask::default();
    let config = line_config();
    let (nets, norm, dev) = players(&task, &config);
    let idev = dev.clone().inner();
    let spec = task.spec();
    let c = ctx(&spec, &config, &dev, &idev);
    let mut rng = SimRng::seed_from_u64(4);
    let eps = task.episodes(Split::Train);
    let g = rollout::sample(
        &task,
        &mut Vec::new(),
        &eps,
        (&nets.policy.valid(), &norm),
        &mut rng,
        &c,
    )
    .unwrap();
    let mut env = task.make_env().unwrap();
    let mut truncated = 0;
    for (ep, span) in eps.iter().zip(&g.episodes) {
        match span.end {
            EpisodeEnd::Truncated => {
                truncated += 1;
                env.reset(*ep, crate::task::Horizon::Demo).unwrap();
                for t in span.start..span.start + span.len {
                    env.step(&g.a[t..t + 1]);
                }
                let mut after = vec![0f32; 3];
                env.state(&mut after);
                norm.apply(&mut after);
                assert_eq!(span.last.as_ref(), Some(&after), "episode {ep}");
            }
            EpisodeEnd::Terminated => assert!(span.last.is_none()),
        }
    }
    assert!(
        truncated >= 5,
        "{truncated} of 9 line episodes ran to the time limit"
    );
    let rewards: Vec<f32> = (0..g.c.len()).map(|i| 0.1 * (i % 7) as f32).collect();
    let vnet = nets.value.valid();
    let (_, ret) = advantages(&vnet, &g, &rewards, None, &spec, &config, &idev);
    let (gamma, k) = (config.gamma as f32, spec.labels);
    let span = g
        .episodes
        .iter()
        .find(|e| e.end == EpisodeEnd::Truncated)
        .unwrap();
    let last = span.start + span.len - 1;
    let v_after = values(vnet.forward_onehot(
        matrix(span.last.as_ref().unwrap(), 3, &idev),
        matrix(&super::samples::onehot(&[g.c[span.start]], k), k, &idev),
    ))[0]
        * VALUE_SCALE;
    let want = rewards[last] + gamma * v_after;
    assert!(
        (ret[last] - want).abs() < 1e-4,
        "{} against {want}",
        ret[last]
    );
    assert!(
        v_after.abs() > 1e-3,
        "the bootstrap value is not trivially 0"
    );
    // the same episodes, all marked terminated: no bootstrap
    let ended = Generated {
        episodes: g
            .episodes
            .iter()
            .map(|e| EpisodeSpan {
                start: e.start,
                len: e.len,
                end: EpisodeEnd::Terminated,
                failed: e.failed,
                success: e.success,
                last: None,
            })
            .collect(),
        ..g
    };
    let (_, ret) = advantages(&vnet, &ended, &rewards, None, &spec, &config, &idev);
    assert_eq!(ret[last], rewards[last]);
}

/// Under the win reward a won game ends in a terminal state: a one-step won game's value target
/// is its reward, exactly 1, whatever V says of the state it stopped in (the old code
/// bootstrapped it as if cut off, to 1 + gamma V).
#[test]
fn the_value_target_of_a_one_step_won_game_is_exactly_one() {
    let _g = burn_lock();
    let task = LineTask::default();
    let mut config = line_config();
    config.reward = RewardSource::Environment;
    let (nets, _, dev) = players(&task, &config);
    let idev = dev.clone().inner();
    let spec = task.spec();
    let stale = vec![2.0f32, -1.0, 1.0];
    let g = Generated {
        s: stale.clone(),
        sample: vec![0.3],
        a: vec![0.3],
        prev: vec![0.0],
        c: vec![2],
        allowed: Vec::new(),
        gauss_weights: Vec::new(),
        episodes: vec![EpisodeSpan {
            start: 0,
            len: 1,
            end: EpisodeEnd::Terminated,
            failed: false,
            success: true,
            last: None,
        }],
        successes: 1,
        distance: 1.0,
    };
    let r = outcome_rewards(&g);
    assert_eq!(r, vec![1.0]);
    let (_, ret) = advantages(&nets.value.valid(), &g, &r, None, &spec, &config, &idev);
    assert_eq!(ret, vec![1.0]);
}

/// Whole Mini-RTS games played by a fresh policy under the win reward all end in a terminal
/// state (won, lost or tied), keep no state after their end, and each one's last value target is
/// its result, +1 or -1, exactly.
#[test]
fn whole_games_are_terminal_and_their_last_targets_are_their_results() {
    let _g = burn_lock();
    let set = crate::data::rts_demo::RtsDemoSet::generate(&crate::data::rts_demo::RtsDemoConfig {
        seed: 5,
        train: 4,
        validation: 1,
        test: 1,
    })
    .unwrap();
    let task = crate::task::RtsTask::new(std::sync::Arc::new(set));
    let mut config = TrainConfig::preset(super::Preset::Quick);
    config.algorithm = Algorithm::Gail;
    config.reward = RewardSource::Environment;
    let (nets, norm, dev) = players(&task, &config);
    let idev = dev.clone().inner();
    let spec = task.spec();
    let c = ctx(&spec, &config, &dev, &idev);
    let mut rng = SimRng::seed_from_u64(8);
    let eps: Vec<usize> = task.episodes(Split::Train).repeat(2);
    let g = rollout::sample(
        &task,
        &mut Vec::new(),
        &eps,
        (&nets.policy.valid(), &norm),
        &mut rng,
        &c,
    )
    .unwrap();
    let r = outcome_rewards(&g);
    let (_, ret) = advantages(&nets.value.valid(), &g, &r, None, &spec, &config, &idev);
    for e in &g.episodes {
        assert_eq!(e.end, EpisodeEnd::Terminated);
        assert!(e.last.is_none());
        let last = e.start + e.len - 1;
        let want = if e.success { 1.0 } else { -1.0 };
        assert_eq!((r[last], ret[last]), (want, want));
    }
}

/// With `wholeEpisodes` the discriminator-rewarded rollouts of Mini-RTS play each game to its
/// end (terminated, some past their demonstration's length); without it they stop at the
/// demonstration's length.
#[test]
fn whole_episodes_play_past_the_demonstration() {
    let _g = burn_lock();
    let set = crate::data::rts_demo::RtsDemoSet::generate(&crate::data::rts_demo::RtsDemoConfig {
        seed: 5,
        train: 3,
        validation: 1,
        test: 1,
    })
    .unwrap();
    let task = crate::task::RtsTask::new(std::sync::Arc::new(set));
    let eps: Vec<usize> = task.episodes(Split::Train);
    let run = |whole: bool| {
        let mut config = TrainConfig::preset(super::Preset::Quick);
        config.algorithm = Algorithm::TripleGail;
        config.whole_episodes = whole;
        let (nets, norm, dev) = players(&task, &config);
        let idev = dev.clone().inner();
        let spec = task.spec();
        let c = ctx(&spec, &config, &dev, &idev);
        let mut rng = SimRng::seed_from_u64(9);
        let policy = (&nets.policy.valid(), &norm);
        rollout::sample(&task, &mut Vec::new(), &eps, policy, &mut rng, &c).unwrap()
    };
    let (cut, whole) = (run(false), run(true));
    let mut longer = 0;
    for (k, (a, b)) in cut.episodes.iter().zip(&whole.episodes).enumerate() {
        let demo = task.horizon(eps[k]);
        assert!(
            a.len <= demo,
            "cut at the demonstration: {} > {demo}",
            a.len
        );
        assert_eq!(b.end, EpisodeEnd::Terminated, "a whole game ends");
        longer += usize::from(b.len > demo);
    }
    assert!(longer > 0, "some games outlast their demonstrations");
}

/// Under absorbing states D sees one absorbing triple per terminated episode on each side, and
/// learns from them: where only the expert's episodes end (the generator's are cut), D comes to
/// call the absorbing state the expert's and its reward rises; where only the generator's do, it
/// falls. Without the indicator D would have no input to tell it from a zero state.
#[test]
fn absorbing_states_reach_the_discriminator() {
    let _g = burn_lock();
    let task = LineTask::default();
    let mut config = line_config();
    config.absorbing = true;
    config.disc_epochs = 60;
    config.disc_lr = 3e-3;
    let spec = task.spec();
    let reward_after = |expert_ends: bool| {
        let (mut nets, norm, dev) = players(&task, &config);
        assert!(nets.disc.has_indicator(spec.state_size));
        let idev = dev.clone().inner();
        let c = ctx(&spec, &config, &dev, &idev);
        let mut rng = SimRng::seed_from_u64(3);
        let eps = task.episodes(Split::Train);
        let mut g = rollout::sample(
            &task,
            &mut Vec::new(),
            &eps,
            (&nets.policy.valid(), &norm),
            &mut rng,
            &c,
        )
        .unwrap();
        for e in g.episodes.iter_mut() {
            (e.end, e.last) = if expert_ends {
                (EpisodeEnd::Truncated, e.last.take().or(Some(vec![0.0; 3])))
            } else {
                (EpisodeEnd::Terminated, None)
            };
        }
        let ends = |_| {
            if expert_ends {
                EpisodeEnd::Terminated
            } else {
                EpisodeEnd::Truncated
            }
        };
        let expert =
            ExpertSamples::new(task.expert(Split::Train), &spec, &norm, true).with_ends(ends);
        assert_eq!(
            expert.terminal_labels.len(),
            if expert_ends { 9 } else { 0 }
        );
        let before = gail::absorbing_rewards(&nets.disc.valid(), &spec, 10.0, &idev);
        let mut opt = super::players::adam();
        gail::update(&mut nets.disc, &mut opt, &g, &expert, None, &mut rng, &c).unwrap();
        let after = gail::absorbing_rewards(&nets.disc.valid(), &spec, 10.0, &idev);
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
        eprintln!("expert episodes end: {expert_ends}; absorbing rewards {before:?} -> {after:?}");
        (mean(&before), mean(&after))
    };
    let (b, a) = reward_after(true);
    assert!(
        a > b + 0.2,
        "expert episodes end: the absorbing reward {b} -> {a}"
    );
    let (b, a) = reward_after(false);
    assert!(
        a < b - 0.2,
        "generated episodes end: the absorbing reward {b} -> {a}"
    );
}

//! DAgger with the experts' law as the expert (Ross, Gordon and Bagnell, 2011): a diagnostic on
//! `i80-intent`, not an imitation method (the law can be asked at any state only because the
//! benchmark is synthetic).
//!
//! Round 0 is behaviour cloning with the true label on the demonstrations (the BC+label row).
//! Each later round drives every training start with its label, at each step the law acting
//! with probability `beta^round` and the policy otherwise, records the law's action at every
//! state visited, adds those steps to the training data ([`Trainer::aggregate`]) and clones
//! again. If the policy, fed its own states, reaches the law's skill success, the network and
//! its state can represent the skill and what the imitation methods miss is the training
//! signal on their own trajectories; if it does not, the representation is the limit.

use std::ops::ControlFlow;

use rand::{Rng, SeedableRng};
use serde::Serialize;

use crate::algo::{train, Algorithm, Step, TrainConfig, Trainer};
use crate::data::{Skill, Split};
use crate::error::{Error, Result};
use crate::eval::measured::Measured;
use crate::eval::options::EvalOptions;
use crate::eval::skills::PerSkill;
use crate::sim::SimRng;
use crate::task::highway_state::onset_direction;
use crate::task::{ExpertData, HighwayTask, Horizon, Task, TaskEnv};

/// How a DAgger run goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DaggerOptions {
    /// Rounds after round 0's behaviour cloning.
    pub rounds: usize,
    /// Behaviour-cloning epochs (iterations) per round, round 0's included.
    pub epochs: usize,
    /// The law acts at a step with probability `beta^round` (Ross et al.'s beta_i = p^(i-1),
    /// counted from round 0's pure demonstrations).
    pub beta: f64,
}

impl Default for DaggerOptions {
    fn default() -> Self {
        DaggerOptions {
            rounds: 4,
            epochs: 100,
            beta: 0.5,
        }
    }
}

impl DaggerOptions {
    /// Refuse a run that cannot be made.
    ///
    /// # Errors
    /// [`Error::Config`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if self.epochs == 0 {
            return Err(Error::config("epochs", "must be at least 1"));
        }
        if !(0.0..=1.0).contains(&self.beta) {
            return Err(Error::config(
                "beta",
                format!("must be in [0, 1], got {}", self.beta),
            ));
        }
        Ok(())
    }
}

/// One round: the training data after it and the policy's validation measures with the true
/// label.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct DaggerRound {
    /// 0 for behaviour cloning on the demonstrations alone.
    pub round: usize,
    /// The probability the law acted at a step of this round's rollouts (0 in round 0).
    pub beta: f64,
    /// Steps this round's rollouts added.
    pub added_steps: usize,
    /// Steps in the training data after the round.
    pub training_steps: usize,
    /// The share of this round's lateral rollouts in which a change began (0 in round 0).
    pub lateral_onset: f64,
    /// Validation skill success with the true label.
    pub skill_success: f64,
    /// Validation collision rate with the true label.
    pub collision_rate: f64,
    /// Validation lane-change completion per skill (keep: stayed in its lane).
    pub lane_change_completion: PerSkill,
    /// The onset event's teacher-forced AUC on the validation demonstrations (left, right),
    /// where the evaluation reports it.
    pub onset_auc: [Option<f64>; 2],
}

/// A DAgger run of `config` (made behaviour cloning with the true label) on `task`, an
/// `i80-intent` task (with the onset head, to learn the event): one [`DaggerRound`] per round,
/// and the trainer after the last (its model can be saved and evaluated like any other).
///
/// # Errors
/// [`Error::Config`] for bad options or a task without an intent law; as the trainer and the
/// evaluation otherwise.
pub fn dagger(
    task: &HighwayTask,
    mut config: TrainConfig,
    o: &DaggerOptions,
) -> Result<(Vec<DaggerRound>, Trainer<HighwayTask>)> {
    o.validate()?;
    (config.algorithm, config.conditioned) = (Algorithm::Bc, Some(true));
    config.iterations = o.epochs * (o.rounds + 1);
    let mut rng = SimRng::seed_from_u64(config.seed ^ 0x6461_6767_6572);
    let mut t = Trainer::new(task.clone(), config)?;
    let validation = EvalOptions {
        split: Some(Split::Validation),
        demo_labels: true,
        ..Default::default()
    };
    let mut rounds = Vec::new();
    for round in 0..=o.rounds {
        let (beta, mut added, mut onset) = (o.beta.powi(round as i32), 0, 0.0);
        if round > 0 {
            let (data, share) = law_labelled_rollouts(task, &t, beta, &mut rng)?;
            (added, onset) = (data.len(), share);
            t.aggregate(data)?;
        }
        let until = t.iteration() + o.epochs;
        train(
            &mut t,
            until,
            &mut |_: &Trainer<HighwayTask>, _: &Step<'_>| Ok(ControlFlow::Continue(())),
        )?;
        let r = task.measure(&t.agent(), &validation)?;
        rounds.push(DaggerRound {
            round,
            beta: if round == 0 { 0.0 } else { beta },
            added_steps: added,
            training_steps: t.training_steps(),
            lateral_onset: onset,
            skill_success: r.skill_success_rate,
            collision_rate: r.collision_rate,
            lane_change_completion: r.lane_change_completion,
            onset_auc: r.onset.map_or([None, None], |o| o.auc),
        });
    }
    Ok((rounds, t))
}

/// Every training start driven with its label, the law acting at a step with probability
/// `beta` and the trainer's current policy otherwise (its onset event drawn), to the
/// demonstration's length or the episode's end; the law's action recorded at every state. Also
/// the share of lateral episodes in which a change began.
fn law_labelled_rollouts(
    task: &HighwayTask,
    t: &Trainer<HighwayTask>,
    beta: f64,
    rng: &mut SimRng,
) -> Result<(ExpertData, f64)> {
    let agent = t.agent();
    let spec = task.spec();
    let (sd, ad) = (spec.state_size, spec.action_size);
    let mut env = task.make_env()?;
    let mut out = ExpertData::default();
    let (mut state, mut law, mut prev) = (vec![0f32; sd], vec![0f32; ad], vec![0f32; ad]);
    let (mut lateral, mut began) = (0usize, 0usize);
    for ep in task.episodes(Split::Train) {
        let c = task.label(ep);
        env.reset(ep, Horizon::Demo)?;
        prev.fill(0.0);
        let mut changed = false;
        for _ in 0..task.horizon(ep) {
            env.state(&mut state);
            env.law_action(&mut law)?;
            let own = agent.act_drawn(&state, &prev, Some(c), Some(rng.random()))?;
            let acted: &[f32] = if rng.random::<f64>() < beta {
                &law
            } else {
                &own.action
            };
            out.states.extend_from_slice(&state);
            out.actions.extend_from_slice(&law);
            out.prev_actions.extend_from_slice(&prev);
            out.labels.push(c);
            out.episode.push(ep);
            changed |= onset_direction(acted) != 0;
            let step = env.step(acted);
            prev.copy_from_slice(acted);
            if step.end.is_some() {
                break;
            }
        }
        if c != Skill::Keep.index() {
            lateral += 1;
            began += usize::from(changed);
        }
    }
    Ok((out, began as f64 / lateral.max(1) as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::Preset;
    use crate::data::synthetic::small_intent_set;

    #[test]
    fn each_round_adds_the_laws_answers_along_the_policys_own_states_and_repeats_by_seed() {
        let _g = crate::algo::tests::burn_lock();
        let task = HighwayTask::new(small_intent_set(3))
            .unwrap()
            .with_onset()
            .unwrap();
        let o = DaggerOptions {
            rounds: 2,
            epochs: 2,
            beta: 0.5,
        };
        let config = TrainConfig::preset(Preset::Quick);
        let (rounds, t) = dagger(&task, config.clone(), &o).unwrap();
        assert_eq!(t.iteration(), 3 * o.epochs);
        assert_eq!(rounds.len(), 3);
        let demo_steps = task.expert(Split::Train).len();
        assert_eq!(
            (rounds[0].added_steps, rounds[0].training_steps),
            (0, demo_steps)
        );
        assert_eq!(
            rounds.iter().map(|r| r.beta).collect::<Vec<_>>(),
            [0.0, 0.5, 0.25]
        );
        let mut total = demo_steps;
        for r in &rounds[1..] {
            // every training start driven at least one step, at most its demonstration's length
            assert!(r.added_steps >= task.episodes(Split::Train).len(), "{r:?}");
            assert!(r.added_steps <= demo_steps, "{r:?}");
            total += r.added_steps;
            assert_eq!(r.training_steps, total);
            assert!(
                (0.0..=1.0).contains(&r.lateral_onset) && (0.0..=1.0).contains(&r.skill_success)
            );
        }
        assert_eq!(dagger(&task, config.clone(), &o).unwrap().0, rounds);
        // bad options are refused
        let bad = DaggerOptions { epochs: 0, ..o };
        let e = dagger(&task, config.clone(), &bad).err().unwrap();
        assert!(e.to_string().contains("epochs"), "{e}");
        let bad = DaggerOptions { beta: 1.5, ..o };
        let e = dagger(&task, config, &bad).err().unwrap();
        assert!(e.to_string().contains("beta"), "{e}");
    }
}

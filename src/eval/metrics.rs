//! The paper's metrics, computed the same way for any controller (a trained model or the expert
//! replaying its recorded actions).
//!
//! * **Success rate**: episodes that reach the demonstration's horizon or the road's end without
//!   a collision and without leaving the road.
//! * **Mean distance**: metres travelled along the road before the episode ended.
//! * **KL per skill**: KL(expert || rollout) of the (x, y) displacement histograms of the
//!   episodes of each label ([`super::kl`]); identical sets give 0.
//! * **Lane-change completion per skill**: share of the episodes of a label whose ego ended
//!   in the lane that label names (one lane left, the same lane, one lane right).
//! * **Selection accuracy** (for models): per-step accuracy of the deployed selector's label (with
//!   hysteresis) against the demonstration's label along held-out expert demonstrations.

use serde::{Deserialize, Serialize};

use super::kl::{kl_divergence, PositionHistogram};
use crate::algo::task::{Task, TaskEnv};
use crate::error::{Error, Result};

/// A value per skill label, in the paper's one-hot order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerSkill {
    /// Lane change left.
    pub left: f64,
    /// Lane keeping.
    pub keep: f64,
    /// Lane change right.
    pub right: f64,
}

impl PerSkill {
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        PerSkill {
            left: f(0),
            keep: f(1),
            right: f(2),
        }
    }
}

/// What `triple-gail eval --json` prints and `Trainer.evaluate()` returns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct EvalReport {
    /// Episodes evaluated.
    pub episodes: usize,
    /// Share of successful episodes.
    pub success_rate: f64,
    /// Share of episodes ended by a collision (the rest of the failures left the road).
    pub collision_rate: f64,
    /// Mean distance travelled (m).
    pub mean_distance_m: f64,
    /// Selector accuracy on the split's expert demonstrations (absent for the expert).
    pub selection_accuracy: Option<f64>,
    /// KL(expert || rollout) of the position distribution per skill (nats).
    pub kl_per_skill: PerSkill,
    /// Share of each skill's episodes that ended in the lane the skill names.
    pub lane_change_completion: PerSkill,
    /// Mean episode length (steps).
    pub mean_steps: f64,
}

/// One finished evaluation episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeResult {
    /// The task's episode.
    pub episode: usize,
    /// Its label.
    pub label: usize,
    /// Reached the horizon or the road's end without failure.
    pub success: bool,
    /// Ended by a collision.
    pub collided: bool,
    /// Distance travelled.
    pub distance: f64,
    /// Steps taken.
    pub steps: usize,
    /// Positions, one per state.
    pub positions: Vec<(f64, f64)>,
    /// The label the episode realised (see [`TaskEnv::realised_label`]).
    pub realised: Option<usize>,
}

/// One lock-step request to a controller: the live environments' slots, their episodes, step
/// indices, raw states (`slots.len() x state_size`) and previous raw actions.
pub struct StepRequest<'a> {
    /// Environment slots (stable for an episode's duration).
    pub slots: &'a [usize],
    /// Their episodes.
    pub episodes: &'a [usize],
    /// Their step index within the episode.
    pub t: &'a [usize],
    /// Raw states.
    pub states: &'a [f32],
    /// Previous raw actions (zero at the first step).
    pub prev: &'a [f32],
}

/// Run `episodes` to their end in lock step on `envs` (grown as needed), asking `act` for the raw
/// actions of every live environment at once. Non-finite actions are an error.
pub fn run_episodes<T: Task>(
    task: &T,
    envs: &mut Vec<T::Env>,
    episodes: &[usize],
    act: &mut dyn FnMut(&StepRequest, &mut [f32]) -> Result<()>,
) -> Result<Vec<EpisodeResult>> {
    let spec = task.spec();
    let (sd, ad) = (spec.state_size, spec.action_size);
    while envs.len() < episodes.len() {
        envs.push(task.make_env()?);
    }
    let mut results: Vec<EpisodeResult> = Vec::with_capacity(episodes.len());
    for (k, &ep) in episodes.iter().enumerate() {
        envs[k].reset(ep)?;
        results.push(EpisodeResult {
            episode: ep,
            label: task.label(ep),
            success: false,
            collided: false,
            distance: 0.0,
            steps: 0,
            positions: vec![envs[k].position()],
            realised: envs[k].realised_label(),
        });
    }
    let mut live: Vec<usize> = (0..episodes.len()).collect();
    let mut prev = vec![0f32; episodes.len() * ad];
    let (mut states, mut prevs, mut ts, mut eps, mut actions) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    while !live.is_empty() {
        states.resize(live.len() * sd, 0.0);
        prevs.clear();
        ts.clear();
        eps.clear();
        for (j, &k) in live.iter().enumerate() {
            let st = &mut states[j * sd..(j + 1) * sd];
            envs[k].state(st);
            if let Some(i) = st.iter().position(|x| !x.is_finite()) {
                return Err(Error::Numeric(format!(
                    "episode {} step {}: the environment returned a non-finite state value {} at index {i}",
                    episodes[k], results[k].steps, st[i]
                )));
            }
            prevs.extend_from_slice(&prev[k * ad..(k + 1) * ad]);
            ts.push(results[k].steps);
            eps.push(episodes[k]);
        }
        actions.clear();
        actions.resize(live.len() * ad, 0.0);
        act(
            &StepRequest {
                slots: &live,
                episodes: &eps,
                t: &ts,
                states: &states,
                prev: &prevs,
            },
            &mut actions,
        )?;
        if let Some(i) = actions.iter().position(|a| !a.is_finite()) {
            return Err(Error::Numeric(format!(
                "the controller returned a non-finite action ({}) for episode {}",
                actions[i],
                eps[i / ad]
            )));
        }
        let mut still = Vec::with_capacity(live.len());
        for (j, &k) in live.iter().enumerate() {
            let a = &actions[j * ad..(j + 1) * ad];
            let step = envs[k].step(a);
            prev[k * ad..(k + 1) * ad].copy_from_slice(a);
            let r = &mut results[k];
            r.steps += 1;
            r.distance = step.distance;
            r.positions.push(envs[k].position());
            if step.done {
                r.success = !step.failed;
                r.collided = step.collided;
                r.realised = envs[k].realised_label();
            } else {
                still.push(k);
            }
        }
        live = still;
    }
    Ok(results)
}

/// The episodes `0..n` of `split_episodes` cycled to `n` (all of them once if `n` is `None`).
pub fn pick_episodes(split_episodes: &[usize], n: Option<usize>) -> Vec<usize> {
    match n {
        None => split_episodes.to_vec(),
        Some(n) => split_episodes.iter().copied().cycle().take(n).collect(),
    }
}

/// Aggregate finished episodes into a report; expert positions come from the task.
pub fn summarise<T: Task>(
    task: &T,
    results: &[EpisodeResult],
    selection_accuracy: Option<f64>,
) -> EvalReport {
    let n = results.len().max(1) as f64;
    let kl = PerSkill::from_fn(|c| {
        let mut expert = PositionHistogram::default();
        let mut rollout = PositionHistogram::default();
        for r in results.iter().filter(|r| r.label == c) {
            expert.add_episode(&task.expert_positions(r.episode));
            rollout.add_episode(&r.positions);
        }
        kl_divergence(&expert, &rollout)
    });
    let completion = PerSkill::from_fn(|c| {
        let of: Vec<_> = results.iter().filter(|r| r.label == c).collect();
        if of.is_empty() {
            return 0.0;
        }
        of.iter().filter(|r| r.realised == Some(c)).count() as f64 / of.len() as f64
    });
    EvalReport {
        episodes: results.len(),
        success_rate: results.iter().filter(|r| r.success).count() as f64 / n,
        collision_rate: results.iter().filter(|r| r.collided).count() as f64 / n,
        mean_distance_m: results.iter().map(|r| r.distance).sum::<f64>() / n,
        selection_accuracy,
        kl_per_skill: kl,
        lane_change_completion: completion,
        mean_steps: results.iter().map(|r| r.steps as f64).sum::<f64>() / n,
    }
}

/// Evaluate the expert: every episode replays its recorded actions.
pub fn evaluate_expert<T: Task>(task: &T, episodes: &[usize]) -> Result<EvalReport> {
    let ad = task.spec().action_size;
    let mut envs = Vec::new();
    let results = run_episodes(task, &mut envs, episodes, &mut |req, out| {
        for (j, (&ep, &t)) in req.episodes.iter().zip(req.t).enumerate() {
            task.expert_action(ep, t, &mut out[j * ad..(j + 1) * ad]);
        }
        Ok(())
    })?;
    Ok(summarise(task, &results, None))
}

/// Deployment rule of the selector: a new label is adopted once it has been the argmax for
/// `steps` consecutive steps; the first step adopts the argmax at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hysteresis {
    steps: usize,
    current: Option<usize>,
    candidate: usize,
    count: usize,
}

impl Hysteresis {
    /// A rule with `steps` >= 1.
    pub fn new(steps: usize) -> Self {
        Hysteresis {
            steps: steps.max(1),
            current: None,
            candidate: 0,
            count: 0,
        }
    }

    /// Forget the current label (a new episode).
    pub fn reset(&mut self) {
        self.current = None;
        self.count = 0;
    }

    /// The label to use given this step's argmax.
    pub fn update(&mut self, argmax: usize) -> usize {
        match self.current {
            None => {
                self.current = Some(argmax);
                self.count = 0;
            }
            Some(c) if c == argmax => self.count = 0,
            Some(_) => {
                if self.count > 0 && self.candidate == argmax {
                    self.count += 1;
                } else {
                    self.candidate = argmax;
                    self.count = 1;
                }
                if self.count >= self.steps {
                    self.current = Some(argmax);
                    self.count = 0;
                }
            }
        }
        self.current.expect("set above")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hysteresis_holds_a_label_against_short_flicker() {
        let mut h = Hysteresis::new(3);
        let seq = [1, 0, 1, 0, 0, 0, 0, 2, 2, 1, 2, 2, 2];
        let got: Vec<usize> = seq.iter().map(|&a| h.update(a)).collect();
        assert_eq!(got, vec![1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 2]);
        h.reset();
        assert_eq!(h.update(2), 2);
        let mut plain = Hysteresis::new(1);
        assert_eq!(
            seq.iter().map(|&a| plain.update(a)).collect::<Vec<_>>(),
            seq.to_vec()
        );
    }
}

//! Evaluation of a controller on a task's demonstrations: a deployed [`Agent`] (the selector
//! picks the label at every step, with hysteresis, and the generator acts with its mean) or the
//! expert replaying its recorded actions, both scored by the same [`summarise`].

use crate::algo::rollout::{pick_episodes, run_episodes, StepRequest};
use crate::algo::{Agent, Hysteresis};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::task::Task;

use super::metrics::{summarise, EvalReport};

/// Per-step accuracy of `agent`'s deployed selector (argmax with hysteresis, restarted at each
/// episode) along the expert demonstrations of `split`.
pub fn selection_accuracy<T: Task>(agent: &Agent, task: &T, split: Split) -> f64 {
    let e = task.expert(split);
    if e.is_empty() {
        return 0.0;
    }
    let k = agent.spec().labels;
    let p = agent.probabilities(&agent.normalise(&e.states), &e.prev_actions);
    let mut h = agent.hysteresis();
    let mut hits = 0;
    for i in 0..e.len() {
        if i == 0 || e.episode[i] != e.episode[i - 1] {
            h.reset();
        }
        hits += usize::from(
            h.update(crate::algo::samples::argmax(&p[i * k..(i + 1) * k])) == e.labels[i],
        );
    }
    hits as f64 / e.len() as f64
}

/// Evaluate `agent` on `split`: at every step the selector picks the label from (s_t, a_{t-1})
/// with hysteresis, or with `demo_labels` each demonstration's own label drives the generator
/// (the paper's "+label" rows). `episodes` cycles through the split's demonstrations (all of them
/// once if `None`).
pub fn evaluate_agent<T: Task>(
    agent: &Agent,
    task: &T,
    split: Split,
    episodes: Option<usize>,
    demo_labels: bool,
) -> Result<EvalReport> {
    let spec = task.spec();
    if agent.spec() != &spec {
        return Err(Error::Model(format!(
            "the model was trained on task `{}` with {} state features; this task is `{}` with {}",
            agent.spec().name,
            agent.spec().state_size,
            spec.name,
            spec.state_size
        )));
    }
    let eps = pick_episodes(&task.episodes(split), episodes)?;
    if eps.is_empty() {
        return Err(Error::Data(format!(
            "the {split:?} split has no demonstrations"
        )));
    }
    let k = spec.labels;
    let mut hyst: Vec<Hysteresis> = vec![agent.hysteresis(); eps.len()];
    let task_labels: Vec<usize> = eps.iter().map(|&e| task.label(e)).collect();
    let mut envs = Vec::new();
    let results = run_episodes(
        task,
        &mut envs,
        &eps,
        &mut |req: &StepRequest, out: &mut [f32]| {
            let s = agent.normalise(req.states);
            let p = agent.probabilities(&s, req.prev);
            let labels: Vec<usize> = req
                .slots
                .iter()
                .enumerate()
                .map(|(j, &slot)| {
                    if demo_labels {
                        return task_labels[slot];
                    }
                    if req.t[j] == 0 {
                        hyst[slot].reset();
                    }
                    hyst[slot].update(crate::algo::samples::argmax(&p[j * k..(j + 1) * k]))
                })
                .collect();
            out.copy_from_slice(&agent.actions(&s, &labels));
            Ok(())
        },
    )?;
    let acc = selection_accuracy(agent, task, split);
    Ok(summarise(task, &results, Some(acc)))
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

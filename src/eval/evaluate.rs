//! Evaluation of a controller on a task's demonstrations: a deployed [`Agent`] (the selector
//! picks the label at every step, with hysteresis, and the generator acts with its mean), the
//! expert replaying its recorded actions, or a trivial controller, all scored by the same
//! [`summarise`]; and the selection accuracies of an agent's selector or of a rule.

use serde::{Deserialize, Serialize};

use crate::algo::rollout::{pick_episodes, run_episodes};
use crate::algo::samples::argmax;
use crate::algo::{Agent, Hysteresis};
use crate::data::Split;
use crate::error::{DataFault, Error, ModelFault, Result};
use crate::task::{ExpertData, HighwayTask, Horizon, Task};

use super::controllers::{run_controller, Controller, LabelSource};
use super::deploy::{deploy, Deployed, Deployment, Drive};
use super::metrics::{summarise, EvalReport, SelectionAccuracy};
use super::skills::rule_label;

/// The three accuracies of per-step labels `chosen` against the expert's along `e` (`steps` the
/// deployment rule needs for a new label).
fn accuracies<T: Task>(
    task: &T,
    e: &ExpertData,
    steps: usize,
    mut chosen: impl FnMut(usize) -> usize,
) -> SelectionAccuracy {
    let n = e.len();
    if n == 0 {
        return SelectionAccuracy::default();
    }
    let mut h = Hysteresis::new(steps);
    let (mut raw, mut hyst, mut pre, mut pre_n) = (0, 0, 0, 0);
    let mut t = 0;
    for i in 0..n {
        if i == 0 || e.episode[i] != e.episode[i - 1] {
            h.reset();
            t = 0;
        }
        let c = chosen(i);
        raw += usize::from(c == e.labels[i]);
        hyst += usize::from(h.update(c) == e.labels[i]);
        if task.crossing(e.episode[i]).is_none_or(|x| t < x) {
            pre += usize::from(c == e.labels[i]);
            pre_n += 1;
        }
        t += 1;
    }
    SelectionAccuracy {
        raw: raw as f64 / n as f64,
        hysteresis: hyst as f64 / n as f64,
        pre_crossing: pre as f64 / pre_n.max(1) as f64,
    }
}

/// The selection accuracies of `agent`'s selector along the expert demonstrations of `split`
/// (`None` for an agent without a selector).
pub fn selection_accuracy<T: Task>(
    agent: &Agent,
    task: &T,
    split: Split,
) -> Option<SelectionAccuracy> {
    if !agent.has_selector() {
        return None;
    }
    let e = task.expert(split);
    let k = agent.spec().labels;
    let p = agent.probabilities(&agent.normalise(&e.states), &e.prev_actions);
    Some(accuracies(task, &e, agent.hysteresis().steps(), |i| {
        argmax(&p[i * k..(i + 1) * k])
    }))
}

/// The accuracies of a rule that reads the label from the lateral displacement since the
/// episode's start (left beyond -1.85 m, right beyond +1.85 m, keep otherwise), with the
/// deployment rule of `steps`: what Table II gives away for free once a lane change has happened.
pub fn label_rule_accuracy<T: Task>(task: &T, split: Split, steps: usize) -> SelectionAccuracy {
    let e = task.expert(split);
    let mut cache: Option<(usize, Vec<(f64, f64)>)> = None;
    let mut t = 0;
    accuracies(task, &e, steps, |i| {
        let ep = e.episode[i];
        if cache.as_ref().is_none_or(|(c, _)| *c != ep) {
            cache = Some((ep, task.expert_positions(ep)));
            t = 0;
        }
        let pos = &cache.as_ref().expect("set above").1;
        let dy = pos[t.min(pos.len() - 1)].1 - pos[0].1;
        t += 1;
        rule_label(dy)
    })
}

/// One evaluated episode for drawing: the demonstration's label, the positions and, per step,
/// the label the generator drove with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// The demonstration's label.
    pub label: usize,
    /// Positions (x, y) in m, one per state.
    pub points: Vec<(f32, f32)>,
    /// The label driven with at each step.
    pub selected: Vec<u8>,
}

/// Evaluate `agent` on `split`, its generator driven as `drive` says. `episodes` cycles through
/// the split's demonstrations (all of them once if `None`).
pub fn evaluate_agent<T: Task>(
    agent: &Agent,
    task: &T,
    split: Split,
    episodes: Option<usize>,
    drive: Drive,
) -> Result<EvalReport> {
    Ok(evaluate_traced(agent, task, split, episodes, drive)?.0)
}

/// [`evaluate_agent`], with every episode's [`Trace`] (under `Mixture`, the label a trace shows
/// is the selector's deployed label).
pub fn evaluate_traced<T: Task>(
    agent: &Agent,
    task: &T,
    split: Split,
    episodes: Option<usize>,
    drive: Drive,
) -> Result<(EvalReport, Vec<Trace>)> {
    let d = Deployment {
        drive,
        draw: 1,
        ..Default::default()
    };
    let (report, deployed) = evaluate_deployed(agent, task, split, episodes, &d)?;
    Ok((report, traces(&deployed)))
}

/// The [`Trace`]s of a deployment's episodes.
pub fn traces(d: &Deployed) -> Vec<Trace> {
    d.results
        .iter()
        .zip(&d.selected)
        .map(|(r, selected)| Trace {
            label: r.label,
            points: r
                .positions
                .iter()
                .map(|&(x, y)| (x as f32, y as f32))
                .collect(),
            selected: selected.clone(),
        })
        .collect()
}

/// Evaluate `agent` deployed as `d` on `split` (`episodes` cycling through its
/// demonstrations, all of them once if `None`): the report and the deployment's episodes.
///
/// # Errors
/// [`Error::Model`] for a model of another task, [`Error::Data`] for an empty split, and as
/// [`deploy`].
pub fn evaluate_deployed<T: Task>(
    agent: &Agent,
    task: &T,
    split: Split,
    episodes: Option<usize>,
    d: &Deployment,
) -> Result<(EvalReport, Deployed)> {
    check_spec(agent, task)?;
    let eps = pick_episodes(&task.episodes(split), episodes)?;
    if eps.is_empty() {
        return Err(Error::data(
            DataFault::Empty,
            format!("the {split:?} split has no demonstrations"),
        ));
    }
    let deployed = deploy(agent, task, &eps, d)?;
    let report = summarise(
        task,
        &deployed.results,
        selection_accuracy(agent, task, split),
    );
    Ok((report, deployed))
}

/// An error unless `agent` was trained on `task`'s kind of states.
///
/// # Errors
/// [`Error::Model`] naming both.
pub fn check_spec<T: Task>(agent: &Agent, task: &T) -> Result<()> {
    let spec = task.spec();
    if agent.spec() != &spec {
        return Err(Error::model(
            ModelFault::Mismatch,
            format!(
            "the model was trained on task `{}` with {} state features; this task is `{}` with {}",
            agent.spec().name,
            agent.spec().state_size,
            spec.name,
            spec.state_size
        ),
        ));
    }
    Ok(())
}

/// A position rounded to 0.1 m, plenty for drawing and short in JSON.
fn decimetres(x: f64, y: f64) -> (f32, f32) {
    (
        ((x * 10.0).round() / 10.0) as f32,
        ((y * 10.0).round() / 10.0) as f32,
    )
}

/// The expert's own episodes as [`Trace`]s (its recorded positions, coloured by its label).
pub fn expert_traces<T: Task>(task: &T, split: Split) -> Vec<Trace> {
    task.episodes(split)
        .into_iter()
        .map(|ep| {
            let points: Vec<(f32, f32)> = task
                .expert_positions(ep)
                .into_iter()
                .map(|(x, y)| decimetres(x, y))
                .collect();
            let label = task.label(ep);
            Trace {
                label,
                selected: vec![label as u8; points.len().saturating_sub(1)],
                points,
            }
        })
        .collect()
}

/// Evaluate the expert: every episode replays its recorded actions.
pub fn evaluate_expert<T: Task>(task: &T, episodes: &[usize]) -> Result<EvalReport> {
    let ad = task.spec().action_size;
    let mut envs = Vec::new();
    let results = run_episodes(
        task,
        &mut envs,
        episodes,
        Horizon::Evaluation,
        &mut |req, _, out| {
            for (j, (&ep, &t)) in req.episodes.iter().zip(req.t).enumerate() {
                task.expert_action(ep, t, &mut out[j * ad..(j + 1) * ad]);
            }
            Ok(())
        },
    )?;
    Ok(summarise(task, &results, None))
}

/// Evaluate a trivial controller on the driving task's demonstrations of `split` (the intent
/// autopilot with its true labels; [`evaluate_controller_with`] chooses).
///
/// # Errors
/// As [`evaluate_controller_with`].
pub fn evaluate_controller(
    task: &HighwayTask,
    controller: Controller,
    split: Split,
    episodes: Option<usize>,
) -> Result<EvalReport> {
    evaluate_controller_with(task, controller, LabelSource::True, split, episodes)
}

/// Evaluate a trivial controller on the driving task's demonstrations of `split`, the intent
/// autopilot's labels by `label`.
///
/// # Errors
/// [`Error::Config`] for a bad episode count, [`Error::Data`] for the intent autopilot on
/// demonstrations without intents.
pub fn evaluate_controller_with(
    task: &HighwayTask,
    controller: Controller,
    label: LabelSource,
    split: Split,
    episodes: Option<usize>,
) -> Result<EvalReport> {
    let eps = pick_episodes(&task.episodes(split), episodes)?;
    let results = run_controller(task, controller, label, 1, &eps)?;
    Ok(summarise(task, &results, None))
}

//! Evaluation of a controller on a task's demonstrations: a deployed [`Agent`] (the selector
//! picks the label at every step, with hysteresis, and the generator acts with its mean), the
//! expert replaying its recorded actions, or a trivial controller, all scored by the same
//! [`summarise`]; and the selection accuracies of an agent's selector or of a rule.

use serde::{Deserialize, Serialize};

use crate::algo::rollout::{pick_episodes, run_episodes};
use crate::algo::samples::argmax;
use crate::algo::{Agent, Hysteresis};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::sim::intent::IntentLaw;
use crate::task::{ExpertData, HighwayTask, Horizon, Task};

use super::deploy::{deploy, Deployed, Deployment, Drive};
use super::metrics::{summarise, EvalReport, SelectionAccuracy};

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

/// Half a lane (m): the rule below calls a lateral displacement beyond it a lane change.
const RULE_THRESHOLD_M: f64 = 1.85;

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
        if dy < -RULE_THRESHOLD_M {
            0
        } else if dy > RULE_THRESHOLD_M {
            2
        } else {
            1
        }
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
        return Err(Error::Data(format!(
            "the {split:?} split has no demonstrations"
        )));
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
        return Err(Error::Model(format!(
            "the model was trained on task `{}` with {} state features; this task is `{}` with {}",
            agent.spec().name,
            agent.spec().state_size,
            spec.name,
            spec.state_size
        )));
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

/// A controller that learns nothing, for the rows a benchmark gives away for free.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum Controller {
    /// Constant speed, zero steering.
    Zero,
    /// A label-blind IDM lane keeper: car following in its lane, never a lane change.
    Keep,
    /// The IDM + MOBIL autopilot, blind to the label; it drives by the synthetic experts' own law,
    /// so it is a reference, not a floor.
    Autopilot,
    /// On `i80-intent`: the experts' own law given an intent at the commit point, the label
    /// ([`LabelSource`] says which): with the true label, the ceiling of a commanded policy;
    /// with a label sampled from p(c | s), a perfect multi-modal imitator that learns nothing.
    IntentAutopilot,
    /// The expert replaying its recorded actions (`eval --expert`); commanded, it does what it
    /// recorded whatever it is told.
    Expert,
}

crate::choice::choice!(Controller {
    Zero => "zero",
    Keep => "keep",
    Autopilot => "autopilot",
    IntentAutopilot => "intent-autopilot",
    Expert => "expert",
});

/// Where the intent autopilot's label comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum LabelSource {
    /// The demonstration's label (its intent).
    #[default]
    True,
    /// Drawn from the generator's p(c | s) at the demonstration's commit point, a new draw for
    /// each deployment (`draw`).
    Sampled,
}

crate::choice::choice!(LabelSource { True => "true", Sampled => "sampled" });

/// The direction (-1 left, 0 keep, +1 right) the intent autopilot takes on episode `ep`: its
/// label, or one drawn from its p(c | s) with draw number `draw`.
///
/// # Errors
/// [`Error::Data`] for a demonstration without an intent record (not `i80-intent`).
pub fn intent_direction(
    task: &HighwayTask,
    ep: usize,
    label: LabelSource,
    draw: u64,
) -> Result<i8> {
    let d = &task.demos().demos[ep];
    let it = d.intent.ok_or_else(|| {
        Error::Data(
            "the intent autopilot drives demonstrations of latent intents (i80-intent)".into(),
        )
    })?;
    Ok(match label {
        LabelSource::True => d.skill.index() as i8 - 1,
        LabelSource::Sampled => {
            let u = crate::sim::base::unit(crate::sim::base::splitmix(draw, ep as u64));
            IntentLaw::direction(it.probabilities.map(f64::from), u)
        }
    })
}

/// Run a trivial controller on the driving task's `episodes` (the intent autopilot's labels by
/// `label`, draw number `draw`): the episodes' results.
///
/// # Errors
/// [`Error::Data`] for the intent autopilot on demonstrations without intents.
pub fn run_controller(
    task: &HighwayTask,
    controller: Controller,
    label: LabelSource,
    draw: u64,
    episodes: &[usize],
) -> Result<Vec<crate::algo::rollout::EpisodeResult>> {
    let directions = if controller == Controller::IntentAutopilot {
        episodes
            .iter()
            .map(|&ep| Ok((ep, intent_direction(task, ep, label, draw)?)))
            .collect::<Result<std::collections::HashMap<_, _>>>()?
    } else {
        Default::default()
    };
    drive(task, episodes, |env, ep| match controller {
        Controller::Zero => [0.0, 0.0],
        Controller::Keep => env.lane_keeper_action(),
        Controller::Autopilot => env.autopilot_action(),
        Controller::IntentAutopilot => env.intent_autopilot_action(directions[&ep]),
        Controller::Expert => {
            let mut a = [0f32; 2];
            task.expert_action(ep, env.info().steps as usize, &mut a);
            [f64::from(a[0]), f64::from(a[1])]
        }
    })
}

/// Run the driving task's `episodes` with the simulator's ego driven by `act(env, episode)`.
///
/// # Errors
/// As the task's environments.
pub fn drive(
    task: &HighwayTask,
    episodes: &[usize],
    mut act: impl FnMut(&mut crate::sim::Env, usize) -> [f64; 2],
) -> Result<Vec<crate::algo::rollout::EpisodeResult>> {
    let mut envs = Vec::new();
    run_episodes(
        task,
        &mut envs,
        episodes,
        Horizon::Evaluation,
        &mut |req, envs, out| {
            for (j, (&slot, &ep)) in req.slots.iter().zip(req.episodes).enumerate() {
                let a = act(envs[slot].env_mut(), ep);
                out[2 * j] = a[0] as f32;
                out[2 * j + 1] = a[1] as f32;
            }
            Ok(())
        },
    )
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

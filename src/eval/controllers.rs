//! The controllers that learn nothing, for the rows a benchmark gives away for free: constant
//! speed, an IDM lane keeper, the label-blind autopilot, on `i80-intent` the intent autopilot
//! (the experts' law given a label), and the expert's replay; and the runner that drives the
//! simulator's ego by any such rule.

use serde::{Deserialize, Serialize};

use crate::algo::rollout::{run_episodes, EpisodeResult};
use crate::error::{DataFault, Error, Result};
use crate::sim::intent::IntentLaw;
use crate::task::{HighwayTask, Horizon, Task};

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
        Error::data(
            DataFault::Unsupported,
            "the intent autopilot drives demonstrations of latent intents (i80-intent)",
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
) -> Result<Vec<EpisodeResult>> {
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
) -> Result<Vec<EpisodeResult>> {
    let mut envs = Vec::new();
    // an action of the task's size: with the onset head the event's two dimensions stay 0 (the
    // rule steers its own changes)
    let width = task.spec().action_size;
    run_episodes(
        task,
        &mut envs,
        episodes,
        Horizon::Evaluation,
        &mut |req, envs, out| {
            for (j, (&slot, &ep)) in req.slots.iter().zip(req.episodes).enumerate() {
                let a = act(envs[slot].env_mut(), ep);
                let row = &mut out[width * j..width * (j + 1)];
                row.fill(0.0);
                row[0] = a[0] as f32;
                row[1] = a[1] as f32;
            }
            Ok(())
        },
    )
}

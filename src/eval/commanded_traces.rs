//! The commanded episodes kept for Figure 2 on `i80-intent`: a conditioned generator told each
//! feasible label from the headline test starts, beside the benchmark's law told the same.

use super::deploy::{deploy, Deployment, Drive};
use super::evaluate::{traces, Trace};
use super::modes::{measured_episodes, Counterfactual};
use crate::algo::Agent;
use crate::data::Split;
use crate::error::Result;
use crate::task::HighwayTask;

/// Starts per commanded label of [`commanded_traces`].
pub const COMMANDED_TRACES: usize = 60;

/// `traces` with every fourth point (and the last) kept.
fn thinned(mut traces: Vec<Trace>) -> Vec<Trace> {
    for t in &mut traces {
        let n = t.points.len();
        let keep = |i: usize| i % 4 == 0 || i + 1 == n;
        t.points = (t.points.iter().enumerate())
            .filter(|(i, _)| keep(*i))
            .map(|(_, p)| *p)
            .collect();
        t.selected = (t.selected.iter().enumerate())
            .filter(|(i, _)| keep(*i))
            .map(|(_, c)| *c)
            .collect();
    }
    traces
}

/// The counterfactual experts' runs beside [`commanded_traces`]: per intent, the
/// intent autopilot commanded it from the same starts (the first [`COMMANDED_TRACES`] where it
/// is feasible).
///
/// # Errors
/// [`Error::Data`](crate::Error::Data) for demonstrations without intents.
pub fn expert_commanded_traces(task: &HighwayTask) -> Result<Vec<Vec<Trace>>> {
    let (eps, cf) = commanded_starts(task)?;
    Ok((0..3)
        .map(|c| {
            let runs = (0..eps.len())
                .filter(|&k| cf.feasible(k, c))
                .take(COMMANDED_TRACES)
                .map(|k| &cf.runs[c][k]);
            thinned(
                runs.map(|r| Trace {
                    label: c,
                    points: r
                        .positions
                        .iter()
                        .map(|&(x, y)| (x as f32, y as f32))
                        .collect(),
                    selected: vec![c as u8; r.positions.len()],
                })
                .collect(),
            )
        })
        .collect())
}

/// The test split's headline starts and their counterfactual experts.
fn commanded_starts(task: &HighwayTask) -> Result<(Vec<usize>, Counterfactual)> {
    let eps = measured_episodes(task, Split::Test, true)?;
    let cf = Counterfactual::new(task, &eps)?;
    Ok((eps, cf))
}

/// Per label, `agent` commanded it from the first [`COMMANDED_TRACES`] headline test starts
/// where it is feasible, every fourth point (none on a benchmark without intents or for an
/// unconditioned generator).
///
/// # Errors
/// As [`deploy`].
pub fn commanded_traces(task: &HighwayTask, agent: &Agent) -> Result<Option<Vec<Vec<Trace>>>> {
    if task.demos().intent_law.is_none() || !agent.is_conditioned() {
        return Ok(None);
    }
    let (eps, cf) = commanded_starts(task)?;
    let mut out = Vec::new();
    for c in 0..3 {
        let starts: Vec<usize> = (0..eps.len())
            .filter(|&k| cf.feasible(k, c))
            .take(COMMANDED_TRACES)
            .map(|k| eps[k])
            .collect();
        let d = Deployment {
            drive: Drive::Selector,
            sample_actions: false,
            draw: 1,
            command: Some(c),
        };
        let mut told = traces(&deploy(agent, task, &starts, &d)?);
        for t in &mut told {
            t.label = c; // the label it was told, not the demonstration's
        }
        out.push(thinned(told));
    }
    Ok(Some(out))
}

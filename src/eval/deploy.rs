//! How a trained agent is deployed on evaluation episodes: where the label the generator drives
//! with comes from at every step ([`Drive`]), whether the generator acts with its mean or a draw
//! from its Gaussian policy, and, for the counterfactual "+label" runs, a commanded label.
//!
//! - `argmax` (the paper's): the selector's argmax through the deployment rule (hysteresis).
//! - `sample-commit`: a label drawn from C(. | s_0, a_prev) at the first step and held, unless the
//!   selector later puts more than [`COMMIT_SWITCH_P`] on another label (then that one is held).
//! - `mixture`: the mean of the marginal policy sum_c C(c | s) pi(a | s, c).
//! - `demo-label`: each demonstration's own label.
//! - `prior`: a label drawn from the benchmark's p(c | s) at the commit point (`i80-intent`) and
//!   held: a conditioned generator driven by the law's own labels, which isolates what a
//!   learned selector adds. Draw number d gives the same labels as the intent autopilot's.

use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::algo::rollout::{run_episodes, EpisodeResult, StepRequest};
use crate::algo::samples::argmax;
use crate::algo::{Agent, Hysteresis};
use crate::error::{Error, Result};
use crate::sim::base::{splitmix, unit, SimRng};
use crate::sim::intent::IntentLaw;
use crate::task::{Horizon, Task};

/// Where the label an evaluated generator drives with comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum Drive {
    /// The selector's label at every step, by argmax with hysteresis (the deployment the paper
    /// describes).
    #[default]
    #[serde(rename = "argmax", alias = "selector")]
    Selector,
    /// A label drawn from the selector at the first step and held unless the selector later
    /// puts more than [`COMMIT_SWITCH_P`] on another.
    SampleCommit,
    /// The mean action of the marginal policy sum_c C(c|s) pi(a|s,c): the generator's means under
    /// every label weighted by the selector's probabilities, so an unsure selector blends skills
    /// instead of committing to a wrong one.
    Mixture,
    /// Each demonstration's own label (the paper's "+label" rows).
    DemoLabel,
    /// A label drawn from the benchmark's p(c | s) at the commit point and held (`i80-intent`).
    Prior,
}

crate::choice::choice!(Drive {
    Selector => "argmax",
    SampleCommit => "sample-commit",
    Mixture => "mixture",
    DemoLabel => "demo-label",
    Prior => "prior",
});

impl Drive {
    /// Whether two deployments with different draw numbers can differ.
    pub fn is_stochastic(self) -> bool {
        matches!(self, Drive::SampleCommit | Drive::Prior)
    }
}

/// `sample-commit` switches from its held label once the selector puts more than this on another.
pub const COMMIT_SWITCH_P: f32 = 0.9;

/// The `sample-commit` rule of one episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SampleCommit {
    held: Option<usize>,
}

impl SampleCommit {
    /// Forget the held label (a new episode).
    pub fn reset(&mut self) {
        self.held = None;
    }

    /// The label to drive with given the selector's probabilities `p` now: at the first call
    /// one drawn from `p` with the uniform `u`, then the held one unless another has more than
    /// [`COMMIT_SWITCH_P`].
    pub fn update(&mut self, p: &[f32], u: f64) -> usize {
        let c = match self.held {
            None => draw(p, u),
            Some(h) => match p.iter().position(|&x| x > COMMIT_SWITCH_P) {
                Some(c) if c != h => c,
                _ => h,
            },
        };
        self.held = Some(c);
        c
    }
}

/// The label drawn from the distribution `p` by the uniform `u` (inverse CDF; the last label
/// takes what rounding leaves).
fn draw(p: &[f32], u: f64) -> usize {
    let mut acc = 0.0;
    for (c, &x) in p.iter().enumerate() {
        acc += f64::from(x);
        if u < acc {
            return c;
        }
    }
    p.len().saturating_sub(1)
}

/// One deployment of an agent on evaluation episodes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Deployment {
    /// Where the label comes from.
    pub drive: Drive,
    /// Act with a draw from the generator's Gaussian policy instead of its mean (an
    /// unconditioned GAIL policy deployed stochastically).
    pub sample_actions: bool,
    /// Draw number: deployments with different numbers draw independently.
    pub draw: u64,
    /// Drive every episode with this label instead (a commanded, counterfactual "+label" run).
    pub command: Option<usize>,
}

impl Deployment {
    /// Whether deployments with different draw numbers can differ.
    pub fn is_stochastic(&self) -> bool {
        (self.command.is_none() && self.drive.is_stochastic()) || self.sample_actions
    }
}

/// What a deployment returns: per episode, its result, the label driven with at each step and
/// the selector's probabilities at each step (`steps x labels`).
#[derive(Clone, Debug, Default)]
pub struct Deployed {
    /// The episodes' results, in the order asked for.
    pub results: Vec<EpisodeResult>,
    /// Per episode, the label the generator drove with at each step.
    pub selected: Vec<Vec<u8>>,
    /// Per episode, the selector's probabilities at each step (uniform without a selector).
    pub probabilities: Vec<Vec<f32>>,
}

/// The uniform of draw `draw` for episode `ep` in the stream `stream`.
fn uniform(draw: u64, stream: u64, ep: usize) -> f64 {
    unit(splitmix(draw ^ stream, ep as u64))
}

/// `sample-commit`'s stream of first-step draws (the prior's is the intent autopilot's, 0).
const COMMIT_STREAM: u64 = 0x5A3C_0C0A_17D1_E5A1;

/// The onset head's stream of event draws.
const ONSET_STREAM: u64 = 0x05E7_0A5E_7E5E;

/// The uniform of draw `draw` that decides the onset event at step `t` of episode `ep`.
fn onset_uniform(draw: u64, ep: usize, t: usize) -> f32 {
    unit(splitmix(splitmix(draw ^ ONSET_STREAM, ep as u64), t as u64)) as f32
}

/// Run `agent` on `task`'s `episodes` as `d` says.
///
/// # Errors
/// [`Error::Config`] for a commanded label out of range, `prior` on a benchmark that does not
/// know its labels' distribution, sampled actions under `mixture` or on a discrete task; as the
/// environments otherwise.
pub fn deploy<T: Task>(
    agent: &Agent,
    task: &T,
    episodes: &[usize],
    d: &Deployment,
) -> Result<Deployed> {
    let spec = task.spec();
    let (k, ad) = (spec.labels, spec.action_size);
    if let Some(c) = d.command.filter(|&c| c >= k) {
        return Err(Error::config(
            "command",
            format!("must be a label below {k}, got {c}"),
        ));
    }
    if d.sample_actions && d.drive == Drive::Mixture && d.command.is_none() {
        return Err(Error::config(
            "sampleActions",
            "draws around one label's mean; mixture blends the means of all of them",
        ));
    }
    let priors: Vec<usize> = if d.drive == Drive::Prior && d.command.is_none() {
        episodes
            .iter()
            .map(|&ep| {
                let p = task.label_prior(ep).ok_or_else(|| {
                    Error::config(
                        "deploy",
                        "prior draws labels from the benchmark's p(c | s), which only \
                         i80-intent records",
                    )
                })?;
                let p3 = [p[0], p[1], *p.get(2).unwrap_or(&0.0)];
                Ok((IntentLaw::direction(p3, uniform(d.draw, 0, ep)) + 1) as usize)
            })
            .collect::<Result<_>>()?
    } else {
        Vec::new()
    };
    let n = episodes.len();
    let mut hyst: Vec<Hysteresis> = vec![agent.hysteresis(); n];
    let mut commit = vec![SampleCommit::default(); n];
    let mut selected: Vec<Vec<u8>> = vec![Vec::new(); n];
    let mut probs: Vec<Vec<f32>> = vec![Vec::new(); n];
    let mut rng = SimRng::seed_from_u64(splitmix(d.draw, 0xAC7));
    let mut noise = Vec::new();
    let mut envs = Vec::new();
    let results = run_episodes(
        task,
        &mut envs,
        episodes,
        Horizon::Evaluation,
        &mut |req: &StepRequest, _, out: &mut [f32]| {
            let s = agent.normalise(req.states);
            let p = agent.probabilities(&s, req.prev);
            let labels: Vec<usize> = req
                .slots
                .iter()
                .enumerate()
                .map(|(j, &slot)| {
                    let pj = &p[j * k..(j + 1) * k];
                    if req.t[j] == 0 {
                        hyst[slot].reset();
                        commit[slot].reset();
                    }
                    let ep = req.episodes[j];
                    let c = match (d.command, d.drive) {
                        (Some(c), _) => c,
                        (None, Drive::DemoLabel) => task.label(ep),
                        (None, Drive::Prior) => priors[slot],
                        (None, Drive::SampleCommit) => {
                            commit[slot].update(pj, uniform(d.draw, COMMIT_STREAM, ep))
                        }
                        (None, Drive::Selector | Drive::Mixture) => hyst[slot].update(argmax(pj)),
                    };
                    selected[slot].push(c as u8);
                    probs[slot].extend_from_slice(pj);
                    c
                })
                .collect();
            // the onset head's events, drawn per episode and step from a stream of their own
            let u: Vec<f32> = req
                .episodes
                .iter()
                .zip(req.t)
                .map(|(&ep, &t)| onset_uniform(d.draw, ep, t))
                .collect();
            let u = agent.has_onset().then_some(&u[..]);
            if d.drive == Drive::Mixture && d.command.is_none() {
                out.copy_from_slice(&agent.mixture_actions(&s, &p));
            } else if d.sample_actions {
                noise.clear();
                noise.extend(
                    (0..labels.len() * ad).map(|_| -> f32 { StandardNormal.sample(&mut rng) }),
                );
                out.copy_from_slice(&agent.sampled_actions(&s, &labels, &noise, u)?);
            } else {
                out.copy_from_slice(&agent.actions_drawn(&s, &labels, u));
            }
            Ok(())
        },
    )?;
    Ok(Deployed {
        results,
        selected,
        probabilities: probs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_commit_draws_once_and_switches_only_on_a_confident_selector() {
        let mut r = SampleCommit::default();
        // u = 0.5 under (0.2, 0.5, 0.3) draws keep
        assert_eq!(r.update(&[0.2, 0.5, 0.3], 0.5), 1);
        // later draws are ignored: the label is held while no other passes 0.9
        assert_eq!(r.update(&[0.85, 0.1, 0.05], 0.0), 1);
        assert_eq!(r.update(&[0.05, 0.05, 0.9], 0.99), 1);
        // a confident selector moves it, and the new label is held in turn
        assert_eq!(r.update(&[0.02, 0.03, 0.95], 0.0), 2);
        assert_eq!(r.update(&[0.6, 0.3, 0.1], 0.0), 2);
        r.reset();
        assert_eq!(r.update(&[0.2, 0.5, 0.3], 0.1), 0);
        // over many uniforms the first label follows the selector's distribution
        let mut counts = [0usize; 3];
        for i in 0..10_000 {
            let mut r = SampleCommit::default();
            counts[r.update(&[0.2, 0.5, 0.3], unit(splitmix(3, i)))] += 1;
        }
        for (c, want) in counts.iter().zip([2000.0, 5000.0, 3000.0]) {
            assert!((*c as f64 - want).abs() < 200.0, "{counts:?}");
        }
        // rounding that leaves the sum below 1 still gives a label
        assert_eq!(draw(&[0.3, 0.3, 0.3999], 0.99999), 2);
    }
}

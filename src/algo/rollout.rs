//! The lock-step episode runner used by training and evaluation, and the training rollout that
//! samples the stochastic policy.
//!
//! All environments of a batch step together so that a controller sees one batch of states per
//! step: one forward pass of a network for every live episode.

use rand::Rng;
use rand_distr::StandardNormal;

use super::config::RewardSource;
use super::context::UpdateCtx;
use super::samples::{onehot, sample_choice, EpisodeSpan, Generated};
use super::surrogate::{flag_probabilities, probabilities};
use crate::error::{Error, Result};
use crate::nn::host::{matrix, values};
use crate::nn::{GaussianPolicy, Normaliser};
use crate::sim::SimRng;
use crate::task::{EpisodeEnd, Head, Horizon, Task, TaskEnv};

/// One finished evaluation episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeResult {
    /// The task's episode.
    pub episode: usize,
    /// Its label.
    pub label: usize,
    /// Reached its goal (for driving, the destination) within the horizon.
    pub success: bool,
    /// Ended in failure (collision, off the road; a lost or tied game), not by the horizon.
    pub failed: bool,
    /// Why it ended: in a terminal state, or cut by the horizon.
    pub end: EpisodeEnd,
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

/// A controller of lock-step episodes: given the request, the environments and the action
/// buffer (`slots.len() x action_size`), write the raw actions.
pub type ActFn<'a, T> =
    dyn FnMut(&StepRequest, &mut [<T as Task>::Env], &mut [f32]) -> Result<()> + 'a;

/// Run `episodes` to their end in lock step on `envs` (grown as needed), asking `act` for the raw
/// actions of every live environment at once (it also gets the environments, indexed by the
/// request's slots, for controllers that read the world). Non-finite actions are an error.
pub fn run_episodes<T: Task>(
    task: &T,
    envs: &mut Vec<T::Env>,
    episodes: &[usize],
    horizon: Horizon,
    act: &mut ActFn<'_, T>,
) -> Result<Vec<EpisodeResult>> {
    let spec = task.spec();
    let (sd, ad) = (spec.state_size, spec.action_size);
    while envs.len() < episodes.len() {
        envs.push(task.make_env()?);
    }
    let mut results: Vec<EpisodeResult> = Vec::with_capacity(episodes.len());
    for (k, &ep) in episodes.iter().enumerate() {
        envs[k].reset(ep, horizon)?;
        results.push(EpisodeResult {
            episode: ep,
            label: task.label(ep),
            success: false,
            failed: false,
            end: EpisodeEnd::Truncated,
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
                return Err(Error::numeric(format!(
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
            envs.as_mut_slice(),
            &mut actions,
        )?;
        if let Some(i) = actions.iter().position(|a| !a.is_finite()) {
            return Err(Error::numeric(format!(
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
            if let Some(end) = step.end {
                r.end = end;
                r.success = step.success;
                r.failed = step.failed;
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

/// The episodes `0..n` of `split_episodes` cycled to `n` (all of them once if `n` is `None`);
/// `n = 0` is an error.
pub fn pick_episodes(split_episodes: &[usize], n: Option<usize>) -> Result<Vec<usize>> {
    match n {
        None => Ok(split_episodes.to_vec()),
        Some(0) => Err(Error::config("episodes", "must be at least 1")),
        Some(n) => Ok(split_episodes.iter().copied().cycle().take(n).collect()),
    }
}

/// Roll out `policy` (the inference copy on `ctx.idev`) from the episodes `eps` with their labels
/// fixed (label 0 throughout if the config is not conditioned), sampling its actions with `rng`,
/// on `envs` (grown as needed); the generated samples.
pub fn sample<T: Task>(
    task: &T,
    envs: &mut Vec<T::Env>,
    eps: &[usize],
    (policy, norm): (&GaussianPolicy, &Normaliser),
    rng: &mut SimRng,
    ctx: &UpdateCtx,
) -> Result<Generated> {
    let (spec, idev) = (ctx.spec, ctx.idev);
    let conditioned = ctx.config.is_conditioned();
    let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
    let std: Vec<f32> = values(policy.log_std.val())
        .iter()
        .map(|l| l.exp())
        .collect();
    let labels: Vec<usize> = eps
        .iter()
        .map(|&e| if conditioned { task.label(e) } else { 0 })
        .collect();
    let m = eps.len();
    let mut per: Vec<Generated> = (0..m).map(|_| Generated::default()).collect();
    let mut noise = vec![0f32; m * ad];
    // rewarded by the outcome (or asked to), an episode runs to its end
    let horizon = match ctx.config.reward {
        RewardSource::Discriminator if !ctx.config.whole_episodes => Horizon::Demo,
        _ => Horizon::Evaluation,
    };
    let results = run_episodes(
        task,
        envs,
        eps,
        horizon,
        &mut |req: &StepRequest, _, out: &mut [f32]| {
            let live = req.slots.len();
            let mut s = req.states.to_vec();
            norm.apply(&mut s);
            let c: Vec<usize> = req.slots.iter().map(|&j| labels[j]).collect();
            let net_out = policy.forward(matrix(&s, sd, idev), matrix(&onehot(&c, k), k, idev));
            if spec.discrete() {
                let flags = spec.head == Head::Flags;
                let p = values(if flags {
                    flag_probabilities(net_out)
                } else {
                    probabilities(net_out)
                });
                for (j, &slot) in req.slots.iter().enumerate() {
                    let row = &p[j * ad..(j + 1) * ad];
                    // a categorical policy draws one choice, a flag policy each flag on its own
                    let choice = if flags {
                        usize::MAX
                    } else {
                        sample_choice(row, rng.random::<f32>())
                    };
                    let on: Vec<bool> = (0..ad)
                        .map(|d| {
                            if flags {
                                rng.random::<f32>() < row[d]
                            } else {
                                d == choice
                            }
                        })
                        .collect();
                    let g = &mut per[slot];
                    g.s.extend_from_slice(&s[j * sd..(j + 1) * sd]);
                    for d in 0..ad {
                        let v = f32::from(u8::from(on[d]));
                        out[j * ad + d] = v;
                        g.sample.push(v);
                        g.a.push(v);
                        g.prev.push(req.prev[j * ad + d]);
                    }
                    g.c.push(labels[slot]);
                }
                return Ok(());
            }
            let mean = values(net_out);
            let gd = spec.gaussian_dims();
            for x in noise[..live * ad].iter_mut() {
                *x = rng.sample::<f32, _>(StandardNormal);
            }
            // the onset head's events: allowed by the raw state and the label, then drawn
            let allowed = if gd < ad {
                let told = req
                    .slots
                    .iter()
                    .map(|&slot| conditioned.then_some(labels[slot]));
                spec.onset_masks(&req.states[..req.slots.len() * sd], told)
            } else {
                Vec::new()
            };
            let p = super::onset::probabilities(&mean, &allowed, gd);
            for (j, &slot) in req.slots.iter().enumerate() {
                let g = &mut per[slot];
                g.s.extend_from_slice(&s[j * sd..(j + 1) * sd]);
                // where the lane-change primitive steers, the steering is not the policy's: it
                // is recorded as 0 (as the experts' is) and left out of its log-probability
                let weights = spec.gaussian_weights(&req.states[j * sd..(j + 1) * sd]);
                for d in 0..gd {
                    let sample = mean[j * ad + d] + std[d] * noise[j * ad + d];
                    let mine = weights.get(d).is_none_or(|&w| w > 0.0);
                    let raw = if mine {
                        spec.raw_action(d, sample)
                    } else {
                        0.0
                    };
                    out[j * ad + d] = raw;
                    g.sample.push(sample);
                    g.a.push(raw * spec.action_scale[d]);
                }
                g.gauss_weights.extend(weights);
                if gd < ad {
                    let row = &allowed[2 * j..2 * j + 2];
                    let e =
                        super::onset::choose(&p[3 * j..3 * j + 3], row, Some(rng.random()), 0.5);
                    for d in gd..ad {
                        let v = f32::from(u8::from(e == d - gd + 1));
                        out[j * ad + d] = v;
                        g.sample.push(v);
                        g.a.push(v);
                    }
                    g.allowed.extend_from_slice(row);
                }
                for d in 0..ad {
                    g.prev.push(req.prev[j * ad + d] * spec.action_scale[d]);
                }
                g.c.push(labels[slot]);
            }
            Ok(())
        },
    )?;
    // The state after the last step of an episode cut by the horizon, observed to bootstrap its
    // return; a terminated episode has none (a finished game is not observed again).
    let mut out = Generated::default();
    for (slot, (g, r)) in per.into_iter().zip(&results).enumerate() {
        let start = out.c.len();
        let last = (r.end == EpisodeEnd::Truncated).then(|| {
            let mut last = vec![0f32; sd];
            envs[slot].state(&mut last);
            norm.apply(&mut last);
            last
        });
        out.episodes.push(EpisodeSpan {
            start,
            len: g.c.len(),
            end: r.end,
            failed: r.failed,
            success: r.success,
            last,
        });
        out.s.extend(g.s);
        out.sample.extend(g.sample);
        out.a.extend(g.a);
        out.prev.extend(g.prev);
        out.c.extend(g.c);
        out.allowed.extend(g.allowed);
        out.gauss_weights.extend(g.gauss_weights);
        out.successes += usize::from(!r.failed);
        out.distance += r.distance;
    }
    Ok(out)
}

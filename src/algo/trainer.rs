//! The Triple-GAIL trainer (the paper's Algorithm 1) against any [`Task`].
//!
//! Per iteration:
//! 1. sample `episodesPerIteration` training demonstrations; reset an environment from each with
//!    its label c_j fixed and run pi(. | s, c_j) until the demonstration's horizon or the episode's
//!    end (all environments in lock step, one batched forward pass per step);
//! 2. rewards r = -log D(s, a, c_j), clipped to `[0, rewardClip]`; GAE;
//! 3. the policy by TRPO (or PPO), the value net by Adam on the returns;
//! 4. the discriminator by Adam: expert triples against generated triples (weight omega) and the
//!    same generated (s, a) pairs labelled by the selector (weight 1 - omega), with the exact
//!    expectation over the K labels, `sum_c C(c | s, a_prev) * loss(D(s, a, c))`;
//! 5. the selector by Adam on `(1 - omega) * sum_c C(c | s, a_prev) log D(s, a, c)` (D fixed; the
//!    gradient flows through C) `+ lambda_E * R_E + lambda_G(t) * R_G`.
//!
//! The discriminator's convention is the paper's: D -> 1 on generated triples, 0 on expert ones.
//! States are normalised by the expert training data's mean and standard deviation
//! ([`Normaliser`]), which is saved with the model; actions are scaled by the task's
//! `action_scale`. Before the first iteration the generator and the selector can be warm-started
//! by behaviour cloning and cross entropy on the expert data (`bcEpochs`).

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::activation::{log_softmax, softmax, softplus};
use burn::tensor::{Device, Tensor};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use web_time::Instant;

use super::config::{PolicyOptimizer, TrainConfig};
use super::gae::gae;
use super::policy_opt::{
    ppo_update, trpo_step, PolicyBatch, PolicyData, PolicyStep, PpoParams, TrpoParams,
};
use super::task::{ExpertData, Task, TaskEnv, TaskSpec};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::eval::metrics::{
    pick_episodes, run_episodes, summarise, EvalReport, Hysteresis, StepRequest,
};
use crate::nn::host::{matrix, scalar, values};
use crate::nn::models::{Discriminator, GaussianPolicy};
use crate::nn::net::ConditionedNet;
use crate::sim::SimRng;

/// The value net predicts returns divided by this.
const VALUE_SCALE: f32 = 10.0;
/// Smallest standard deviation of the state normaliser.
const MIN_STD: f32 = 0.1;
/// Normalised states are clipped to +- this.
const STATE_CLIP: f32 = 10.0;

/// Per-feature state normalisation `(x - mean) / std`, clipped to +-10.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    /// Feature means.
    pub mean: Vec<f32>,
    /// Feature standard deviations (at least 0.1).
    pub std: Vec<f32>,
}

impl Normaliser {
    /// Fit to `n x dim` rows.
    pub fn fit(rows: &[f32], dim: usize) -> Self {
        let n = (rows.len() / dim).max(1) as f64;
        let mut mean = vec![0f64; dim];
        let mut sq = vec![0f64; dim];
        for r in rows.chunks(dim) {
            for (i, &x) in r.iter().enumerate() {
                mean[i] += x as f64;
                sq[i] += (x as f64) * (x as f64);
            }
        }
        let mean: Vec<f64> = mean.iter().map(|m| m / n).collect();
        let std = sq
            .iter()
            .zip(&mean)
            .map(|(s, m)| ((s / n - m * m).max(0.0).sqrt() as f32).max(MIN_STD))
            .collect();
        Normaliser {
            mean: mean.iter().map(|&m| m as f32).collect(),
            std,
        }
    }

    /// Normalise rows in place.
    pub fn apply(&self, rows: &mut [f32]) {
        let d = self.mean.len();
        for r in rows.chunks_mut(d) {
            for i in 0..d {
                r[i] = ((r[i] - self.mean[i]) / self.std[i]).clamp(-STATE_CLIP, STATE_CLIP);
            }
        }
    }
}

/// What one iteration did; every field a number, so that JS gets a plain object.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct IterationMetrics {
    /// Iteration index (1-based once done).
    pub iteration: f64,
    /// Discriminator loss (binary cross entropy, weighted).
    pub disc_loss: f64,
    /// Mean D on expert triples (want 0).
    pub d_expert: f64,
    /// Mean D on generated triples (want 1 from the discriminator's view).
    pub d_generated: f64,
    /// Selector loss (all terms).
    pub selector_loss: f64,
    /// Its adversarial term sum_c C log D.
    pub selector_adversarial: f64,
    /// R_E.
    pub r_e: f64,
    /// R_G.
    pub r_g: f64,
    /// lambda_G of this iteration.
    pub lambda_g: f64,
    /// Value loss (MSE of scaled returns).
    pub value_loss: f64,
    /// KL(old || new) of the policy step.
    pub policy_kl: f64,
    /// Surrogate improvement of the policy step.
    pub policy_improvement: f64,
    /// 1 if the policy step was accepted, 0 if TRPO kept the old policy.
    pub step_accepted: f64,
    /// Policy entropy (nats).
    pub entropy: f64,
    /// Mean reward -log D per step.
    pub mean_reward: f64,
    /// Share of the iteration's rollouts without collision or leaving the road.
    pub rollout_success: f64,
    /// Mean distance of the rollouts (m).
    pub rollout_distance_m: f64,
    /// Per-step selector accuracy (argmax) on the held-out expert data.
    pub selection_accuracy: f64,
    /// Environment steps this iteration.
    pub env_steps: f64,
    /// Environment steps so far.
    pub total_env_steps: f64,
    /// Warm-start loss (behaviour cloning MSE), on the first iteration only.
    pub bc_loss: f64,
    /// Wall-clock seconds of this iteration.
    pub seconds: f64,
}

/// The selector's and generator's choice for one state.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// Raw action (the policy mean, clipped to the task's range).
    pub action: Vec<f32>,
    /// Argmax label.
    pub label: usize,
    /// Label probabilities C(c | s, a_prev).
    pub probabilities: Vec<f32>,
}

/// Expert data prepared for the networks.
struct Prepared {
    s: Vec<f32>,
    a: Vec<f32>,
    prev: Vec<f32>,
    c: Vec<usize>,
    episode: Vec<usize>,
}

impl Prepared {
    fn new(d: ExpertData, spec: &TaskSpec, norm: &Normaliser) -> Self {
        let mut s = d.states;
        norm.apply(&mut s);
        Prepared {
            s,
            a: spec.scale_actions(&d.actions),
            prev: spec.scale_actions(&d.prev_actions),
            c: d.labels,
            episode: d.episode,
        }
    }
    fn len(&self) -> usize {
        self.c.len()
    }
}

/// Generated data of one iteration.
#[derive(Default)]
struct Generated {
    s: Vec<f32>,
    sample: Vec<f32>,
    a: Vec<f32>,
    prev: Vec<f32>,
    c: Vec<usize>,
    /// (start, len, failed, last state) per episode.
    episodes: Vec<(usize, usize, bool, Vec<f32>)>,
    successes: usize,
    distance: f64,
}

fn onehot(labels: &[usize], k: usize) -> Vec<f32> {
    let mut v = vec![0f32; labels.len() * k];
    for (i, &c) in labels.iter().enumerate() {
        v[i * k + c] = 1.0;
    }
    v
}

fn gather(src: &[f32], cols: usize, idx: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(idx.len() * cols);
    for &i in idx {
        out.extend_from_slice(&src[i * cols..(i + 1) * cols]);
    }
    out
}

fn finite(v: f64, what: &str, iteration: usize) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::Numeric(format!(
            "{what} is not finite ({v}) at iteration {}",
            iteration + 1
        )))
    }
}

fn adam() -> ModuleOptimizer {
    AdamConfig::new().init()
}

/// The three players and their training state.
pub struct Trainer<T: Task> {
    task: T,
    spec: TaskSpec,
    config: TrainConfig,
    dev: Device,
    idev: Device,
    policy: GaussianPolicy,
    value: ConditionedNet,
    selector: ConditionedNet,
    disc: Discriminator,
    opt_policy: ModuleOptimizer,
    opt_value: ModuleOptimizer,
    opt_selector: ModuleOptimizer,
    opt_disc: ModuleOptimizer,
    norm: Normaliser,
    rng: SimRng,
    iteration: usize,
    env_steps: u64,
    expert_train: Prepared,
    expert_test: Prepared,
    train_eps: Vec<usize>,
    envs: Vec<T::Env>,
    warm: bool,
}

impl<T: Task> Trainer<T> {
    /// A fresh trainer: validated config, networks initialised from the seed, normaliser fitted
    /// to the expert training data.
    pub fn new(task: T, config: TrainConfig) -> Result<Self> {
        config.validate()?;
        let spec = task.spec();
        let train = task.expert(Split::Train);
        if train.is_empty() {
            return Err(Error::Data(
                "the task has no training demonstrations".into(),
            ));
        }
        if let Some(i) = train.states.iter().position(|x| !x.is_finite()) {
            return Err(Error::Data(format!(
                "expert state value {i} is not finite ({})",
                train.states[i]
            )));
        }
        if let Some(i) = train.actions.iter().position(|x| !x.is_finite()) {
            return Err(Error::Data(format!(
                "expert action value {i} is not finite ({})",
                train.actions[i]
            )));
        }
        let norm = Normaliser::fit(&train.states, spec.state_size);
        Self::build(task, config, norm, train, 0, 0, false)
    }

    fn build(
        task: T,
        config: TrainConfig,
        norm: Normaliser,
        train: ExpertData,
        iteration: usize,
        env_steps: u64,
        warm: bool,
    ) -> Result<Self> {
        let spec = task.spec();
        if norm.mean.len() != spec.state_size || norm.std.len() != spec.state_size {
            return Err(Error::Model(format!(
                "normaliser has {} features, the task {}",
                norm.mean.len(),
                spec.state_size
            )));
        }
        let dev = Device::default().autodiff();
        let idev = dev.clone().inner();
        dev.seed(config.seed);
        let (sd, ad, k) = (spec.state_size, spec.action_size, spec.labels);
        let policy = GaussianPolicy::new(
            &config.generator,
            sd,
            k,
            ad,
            config.init_log_std as f32,
            &dev,
        );
        let value = ConditionedNet::new(&config.generator, sd, k, 1, &dev);
        let selector = ConditionedNet::new(&config.selector, sd, ad, k, &dev);
        let disc = Discriminator::new(&config.discriminator, sd, ad, k, &dev);
        let test = task.expert(Split::Test);
        let expert_train = Prepared::new(train, &spec, &norm);
        let expert_test = Prepared::new(test, &spec, &norm);
        let train_eps = task.episodes(Split::Train);
        Ok(Trainer {
            rng: SimRng::seed_from_u64(config.seed ^ 0x7472_6970_6c65),
            task,
            spec,
            config,
            dev,
            idev,
            policy,
            value,
            selector,
            disc,
            opt_policy: adam(),
            opt_value: adam(),
            opt_selector: adam(),
            opt_disc: adam(),
            norm,
            iteration,
            env_steps,
            expert_train,
            expert_test,
            train_eps,
            envs: Vec::new(),
            warm,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }
    /// The task's sizes.
    pub fn spec(&self) -> &TaskSpec {
        &self.spec
    }
    /// The task.
    pub fn task(&self) -> &T {
        &self.task
    }
    /// Iterations done.
    pub fn iteration(&self) -> usize {
        self.iteration
    }
    /// Environment steps so far.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }
    /// The state normaliser.
    pub fn normaliser(&self) -> &Normaliser {
        &self.norm
    }

    /// Behaviour cloning of the policy means and cross entropy of the selector on the expert
    /// training data; returns the final BC mean squared error (scaled units).
    fn warm_start(&mut self) -> Result<f64> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let n = self.expert_train.len();
        let mut order: Vec<usize> = (0..n).collect();
        let mut last = 0.0;
        for _ in 0..self.config.bc_epochs {
            order.shuffle(&mut self.rng);
            let (mut sum, mut count) = (0.0, 0);
            for chunk in order.chunks(self.config.minibatch) {
                let e = &self.expert_train;
                let s = matrix(&gather(&e.s, sd, chunk), sd, &self.dev);
                let c_idx: Vec<usize> = chunk.iter().map(|&i| e.c[i]).collect();
                let c = matrix(&onehot(&c_idx, k), k, &self.dev);
                let a = matrix(&gather(&e.a, ad, chunk), ad, &self.dev);
                let prev = matrix(&gather(&e.prev, ad, chunk), ad, &self.dev);
                let loss = (self.policy.forward(s.clone(), c.clone()) - a)
                    .square()
                    .mean();
                let l = finite(scalar(loss.clone().detach()), "the BC loss", self.iteration)?;
                sum += l;
                count += 1;
                let g = GradientsParams::from_grads(loss.backward(), &self.policy);
                self.policy = self
                    .opt_policy
                    .step(self.config.bc_lr, self.policy.clone(), g);
                let ce = (log_softmax(self.selector.forward(s, prev), 1) * c)
                    .sum_dim(1)
                    .mean()
                    .neg();
                finite(
                    scalar(ce.clone().detach()),
                    "the selector's warm-start loss",
                    self.iteration,
                )?;
                let g = GradientsParams::from_grads(ce.backward(), &self.selector);
                self.selector = self
                    .opt_selector
                    .step(self.config.bc_lr, self.selector.clone(), g);
            }
            last = sum / count.max(1) as f64;
        }
        Ok(last)
    }

    /// Roll out the policy from `eps` (labels fixed), sampling actions.
    fn rollout(&mut self, eps: &[usize]) -> Result<Generated> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let policy = self.policy.valid();
        let std: Vec<f32> = values(policy.log_std.val())
            .iter()
            .map(|l| l.exp())
            .collect();
        let labels: Vec<usize> = eps.iter().map(|&e| self.task.label(e)).collect();
        let m = eps.len();
        let mut per: Vec<Generated> = (0..m).map(|_| Generated::default()).collect();
        let mut noise = vec![0f32; m * ad];
        let spec = self.spec.clone();
        let norm = self.norm.clone();
        let idev = self.idev.clone();
        let rng = &mut self.rng;
        let results = run_episodes(
            &self.task,
            &mut self.envs,
            eps,
            &mut |req: &StepRequest, out: &mut [f32]| {
                let live = req.slots.len();
                let mut s = req.states.to_vec();
                norm.apply(&mut s);
                let c: Vec<usize> = req.slots.iter().map(|&j| labels[j]).collect();
                let mean =
                    values(policy.forward(matrix(&s, sd, &idev), matrix(&onehot(&c, k), k, &idev)));
                for x in noise[..live * ad].iter_mut() {
                    *x = rng.sample::<f32, _>(StandardNormal);
                }
                for (j, &slot) in req.slots.iter().enumerate() {
                    let g = &mut per[slot];
                    g.s.extend_from_slice(&s[j * sd..(j + 1) * sd]);
                    for d in 0..ad {
                        let sample = mean[j * ad + d] + std[d] * noise[j * ad + d];
                        let raw = spec.raw_action(d, sample);
                        out[j * ad + d] = raw;
                        g.sample.push(sample);
                        g.a.push(raw * spec.action_scale[d]);
                        g.prev.push(req.prev[j * ad + d] * spec.action_scale[d]);
                    }
                    g.c.push(labels[slot]);
                }
                Ok(())
            },
        )?;
        // The state after the last step, for bootstrapping episodes cut by the horizon.
        let mut out = Generated::default();
        for (slot, (g, r)) in per.into_iter().zip(&results).enumerate() {
            let start = out.c.len();
            let mut last = vec![0f32; sd];
            self.envs[slot].state(&mut last);
            self.norm.apply(&mut last);
            out.episodes.push((start, g.c.len(), !r.success, last));
            out.s.extend(g.s);
            out.sample.extend(g.sample);
            out.a.extend(g.a);
            out.prev.extend(g.prev);
            out.c.extend(g.c);
            out.successes += usize::from(r.success);
            out.distance += r.distance;
        }
        Ok(out)
    }

    /// Rewards -log D(s, a, c), clipped, per generated step.
    fn rewards(&self, g: &Generated) -> Vec<f32> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let d = self.disc.valid();
        let logits = d.forward(
            matrix(&g.s, sd, &self.idev),
            matrix(&g.a, ad, &self.idev),
            matrix(&onehot(&g.c, k), k, &self.idev),
        );
        // -log sigmoid(l) = softplus(-l)
        values(softplus(logits.neg(), 1.0))
            .into_iter()
            .map(|r| r.clamp(0.0, self.config.reward_clip as f32))
            .collect()
    }

    /// One iteration of Algorithm 1 (the first one runs the warm start before it). A non-finite
    /// loss, gradient, state or action is an error naming the iteration; the networks are then
    /// left as they were before the failing update.
    pub fn iterate(&mut self) -> Result<IterationMetrics> {
        let it = self.iteration + 1;
        self.iterate_inner().map_err(|e| match e {
            Error::Numeric(m) if !m.contains("iteration") => {
                Error::Numeric(format!("{m} at iteration {it}"))
            }
            e => e,
        })
    }

    fn iterate_inner(&mut self) -> Result<IterationMetrics> {
        let t0 = Instant::now();
        let it = self.iteration;
        let mut m = IterationMetrics::default();
        if !self.warm {
            self.warm = true;
            if self.config.bc_epochs > 0 {
                m.bc_loss = self.warm_start()?;
            }
        }
        let (sd, k) = (self.spec.state_size, self.spec.labels);
        let cfg = self.config.clone();

        // 1. rollouts from sampled training demonstrations
        let mut eps = self.train_eps.clone();
        eps.shuffle(&mut self.rng);
        eps.truncate(cfg.episodes_per_iteration.min(eps.len()));
        let g = self.rollout(&eps)?;
        let n = g.c.len();
        self.env_steps += n as u64;
        m.env_steps = n as f64;
        m.total_env_steps = self.env_steps as f64;
        m.rollout_success = g.successes as f64 / eps.len() as f64;
        m.rollout_distance_m = g.distance / eps.len() as f64;

        // 2. rewards and advantages
        let rewards = self.rewards(&g);
        m.mean_reward = finite(
            rewards.iter().map(|&r| r as f64).sum::<f64>() / n.max(1) as f64,
            "the mean reward",
            it,
        )?;
        let c_hot = onehot(&g.c, k);
        let vnet = self.value.valid();
        let v_all =
            values(vnet.forward(matrix(&g.s, sd, &self.idev), matrix(&c_hot, k, &self.idev)));
        let mut adv = Vec::with_capacity(n);
        let mut ret = Vec::with_capacity(n);
        for (start, len, failed, last) in &g.episodes {
            let label = g.c.get(*start).copied().unwrap_or(0);
            let v_last = values(vnet.forward(
                matrix(last, sd, &self.idev),
                matrix(&onehot(&[label], k), k, &self.idev),
            ))[0];
            let mut v: Vec<f32> = v_all[*start..start + len]
                .iter()
                .map(|x| x * VALUE_SCALE)
                .collect();
            v.push(v_last * VALUE_SCALE);
            let (a, r) = gae(
                &rewards[*start..start + len],
                &v,
                *failed,
                cfg.gamma as f32,
                cfg.gae_lambda as f32,
            );
            adv.extend(a);
            ret.extend(r);
        }
        let mean_adv = adv.iter().map(|&x| x as f64).sum::<f64>() / n.max(1) as f64;
        let std_adv = (adv
            .iter()
            .map(|&x| (x as f64 - mean_adv).powi(2))
            .sum::<f64>()
            / n.max(1) as f64)
            .sqrt()
            .max(1e-8);
        let adv: Vec<f32> = adv
            .iter()
            .map(|&x| ((x as f64 - mean_adv) / std_adv) as f32)
            .collect();

        // 3. policy and value
        let data = PolicyData {
            s: g.s.clone(),
            c: c_hot.clone(),
            a: g.sample.clone(),
            adv,
        };
        let batch = PolicyBatch::new(&data, sd, k, &self.policy, &self.dev);
        let step: PolicyStep = match cfg.optimizer {
            PolicyOptimizer::Trpo => {
                let (p, s) = trpo_step(
                    self.policy.clone(),
                    &batch,
                    &TrpoParams {
                        max_kl: cfg.trpo.max_kl,
                        cg_iters: cfg.trpo.cg_iters,
                        damping: cfg.trpo.damping,
                        backtracks: cfg.trpo.backtracks,
                        kl_tolerance: cfg.trpo.kl_tolerance,
                        entropy_weight: cfg.entropy_weight,
                    },
                )
                .map_err(|e| Error::Numeric(format!("{e} at iteration {}", it + 1)))?;
                self.policy = p;
                s
            }
            PolicyOptimizer::Ppo => {
                let rng = &mut self.rng;
                let (p, s) = ppo_update(
                    self.policy.clone(),
                    &mut self.opt_policy,
                    &batch,
                    &PpoParams {
                        clip: cfg.ppo.clip,
                        epochs: cfg.ppo.epochs,
                        lr: cfg.ppo.lr,
                        minibatch: cfg.minibatch,
                        entropy_weight: cfg.entropy_weight,
                    },
                    |o| o.shuffle(rng),
                )
                .map_err(|e| Error::Numeric(format!("{e} at iteration {}", it + 1)))?;
                self.policy = p;
                s
            }
        };
        m.policy_kl = step.kl;
        m.policy_improvement = step.improvement;
        m.step_accepted = if step.accepted { 1.0 } else { 0.0 };
        m.entropy = step.entropy;
        m.value_loss = self.update_value(&g, &c_hot, &ret)?;

        // 4. discriminator, 5. selector
        let (dl, de, dg) = self.update_disc(&g)?;
        m.disc_loss = dl;
        m.d_expert = de;
        m.d_generated = dg;
        m.lambda_g = cfg.lambda_g.at(it);
        let (sl, sa, re, rg) = self.update_selector(&g, m.lambda_g)?;
        m.selector_loss = sl;
        m.selector_adversarial = sa;
        m.r_e = re;
        m.r_g = rg;
        m.selection_accuracy = self.step_accuracy(Split::Test);

        self.iteration += 1;
        m.iteration = self.iteration as f64;
        m.seconds = t0.elapsed().as_secs_f64();
        Ok(m)
    }

    fn update_value(&mut self, g: &Generated, c_hot: &[f32], ret: &[f32]) -> Result<f64> {
        let (sd, k) = (self.spec.state_size, self.spec.labels);
        let n = g.c.len();
        let mut order: Vec<usize> = (0..n).collect();
        let (mut sum, mut count) = (0.0, 0);
        for _ in 0..self.config.value_epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(self.config.minibatch) {
                let s = matrix(&gather(&g.s, sd, chunk), sd, &self.dev);
                let c = matrix(&gather(c_hot, k, chunk), k, &self.dev);
                let target: Vec<f32> = chunk.iter().map(|&i| ret[i] / VALUE_SCALE).collect();
                let loss = (self.value.forward(s, c) - matrix(&target, 1, &self.dev))
                    .square()
                    .mean();
                sum += finite(
                    scalar(loss.clone().detach()),
                    "the value loss",
                    self.iteration,
                )?;
                count += 1;
                let gr = GradientsParams::from_grads(loss.backward(), &self.value);
                self.value = self
                    .opt_value
                    .step(self.config.value_lr, self.value.clone(), gr);
            }
        }
        Ok(sum / count.max(1) as f64)
    }

    /// Selector probabilities C(c | s, a_prev) of generated data (no gradient).
    fn selector_probs(&self, s: &[f32], prev: &[f32]) -> Vec<f32> {
        let (sd, ad) = (self.spec.state_size, self.spec.action_size);
        let sel = self.selector.valid();
        values(softmax(
            sel.forward(matrix(s, sd, &self.idev), matrix(prev, ad, &self.idev)),
            1,
        ))
    }

    fn update_disc(&mut self, g: &Generated) -> Result<(f64, f64, f64)> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let omega = self.config.omega;
        let probs = self.selector_probs(&g.s, &g.prev);
        let n = g.c.len();
        let ne = self.expert_train.len();
        let mut order: Vec<usize> = (0..n).collect();
        let (mut sum, mut de, mut dg, mut count) = (0.0, 0.0, 0.0, 0);
        for _ in 0..self.config.disc_epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(self.config.minibatch) {
                let b = chunk.len();
                let e_idx: Vec<usize> = (0..b).map(|_| self.rng.random_range(0..ne)).collect();
                let e = &self.expert_train;
                let ec: Vec<usize> = e_idx.iter().map(|&i| e.c[i]).collect();
                let le = self.disc.forward(
                    matrix(&gather(&e.s, sd, &e_idx), sd, &self.dev),
                    matrix(&gather(&e.a, ad, &e_idx), ad, &self.dev),
                    matrix(&onehot(&ec, k), k, &self.dev),
                );
                let gs = matrix(&gather(&g.s, sd, chunk), sd, &self.dev);
                let ga = matrix(&gather(&g.a, ad, chunk), ad, &self.dev);
                let gc: Vec<usize> = chunk.iter().map(|&i| g.c[i]).collect();
                let lg = self.disc.forward(
                    gs.clone(),
                    ga.clone(),
                    matrix(&onehot(&gc, k), k, &self.dev),
                );
                // expert: -log(1 - D) = softplus(l); generated: -log D = softplus(-l)
                let mut loss = softplus(le.clone(), 1.0).mean()
                    + softplus(lg.clone().neg(), 1.0).mean().mul_scalar(omega);
                let p = gather(&probs, k, chunk);
                for c in 0..k {
                    let lc = self.disc.forward(
                        gs.clone(),
                        ga.clone(),
                        matrix(&onehot(&vec![c; b], k), k, &self.dev),
                    );
                    let w: Vec<f32> = (0..b).map(|j| p[j * k + c]).collect();
                    loss = loss
                        + (softplus(lc.neg(), 1.0) * matrix(&w, 1, &self.dev))
                            .mean()
                            .mul_scalar(1.0 - omega);
                }
                sum += finite(
                    scalar(loss.clone().detach()),
                    "the discriminator loss",
                    self.iteration,
                )?;
                de += values(burn::tensor::activation::sigmoid(le.detach()).mean())[0] as f64;
                dg += values(burn::tensor::activation::sigmoid(lg.detach()).mean())[0] as f64;
                count += 1;
                let gr = GradientsParams::from_grads(loss.backward(), &self.disc);
                self.disc = self
                    .opt_disc
                    .step(self.config.disc_lr, self.disc.clone(), gr);
            }
        }
        let c = count.max(1) as f64;
        Ok((sum / c, de / c, dg / c))
    }

    fn update_selector(&mut self, g: &Generated, lambda_g: f64) -> Result<(f64, f64, f64, f64)> {
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let omega = self.config.omega;
        let n = g.c.len();
        // log D(s, a, c) of the generated pairs under every label, with D fixed
        let d = self.disc.valid();
        let (s_i, a_i) = (matrix(&g.s, sd, &self.idev), matrix(&g.a, ad, &self.idev));
        let mut log_d = vec![0f32; n * k];
        for c in 0..k {
            let l = d.forward(
                s_i.clone(),
                a_i.clone(),
                matrix(&onehot(&vec![c; n], k), k, &self.idev),
            );
            for (j, v) in values(softplus(l.neg(), 1.0)).into_iter().enumerate() {
                log_d[j * k + c] = -v;
            }
        }
        let ne = self.expert_train.len();
        let mut order: Vec<usize> = (0..n).collect();
        let (mut sum, mut adv_sum, mut re_sum, mut rg_sum, mut count) = (0.0, 0.0, 0.0, 0.0, 0);
        for _ in 0..self.config.selector_epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(self.config.minibatch) {
                let b = chunk.len();
                let gc: Vec<usize> = chunk.iter().map(|&i| g.c[i]).collect();
                let e_idx: Vec<usize> = (0..b).map(|_| self.rng.random_range(0..ne)).collect();
                let e = &self.expert_train;
                let ec: Vec<usize> = e_idx.iter().map(|&i| e.c[i]).collect();
                let terms = selector_loss(
                    &self.selector,
                    &SelectorInputs {
                        gen_s: matrix(&gather(&g.s, sd, chunk), sd, &self.dev),
                        gen_prev: matrix(&gather(&g.prev, ad, chunk), ad, &self.dev),
                        gen_log_d: matrix(&gather(&log_d, k, chunk), k, &self.dev),
                        gen_c: matrix(&onehot(&gc, k), k, &self.dev),
                        exp_s: matrix(&gather(&e.s, sd, &e_idx), sd, &self.dev),
                        exp_prev: matrix(&gather(&e.prev, ad, &e_idx), ad, &self.dev),
                        exp_c: matrix(&onehot(&ec, k), k, &self.dev),
                    },
                    omega,
                    self.config.lambda_e,
                    lambda_g,
                );
                adv_sum += scalar(terms.adversarial.detach());
                re_sum += scalar(terms.r_e.detach());
                rg_sum += scalar(terms.r_g.detach());
                let loss = terms.loss;
                sum += finite(
                    scalar(loss.clone().detach()),
                    "the selector loss",
                    self.iteration,
                )?;
                count += 1;
                let gr = GradientsParams::from_grads(loss.backward(), &self.selector);
                self.selector =
                    self.opt_selector
                        .step(self.config.selector_lr, self.selector.clone(), gr);
            }
        }
        let c = count.max(1) as f64;
        Ok((sum / c, adv_sum / c, re_sum / c, rg_sum / c))
    }

    fn expert_of(&self, split: Split) -> &Prepared {
        match split {
            Split::Train => &self.expert_train,
            Split::Test => &self.expert_test,
        }
    }

    /// Per-step argmax accuracy of the selector on the expert data of `split`.
    pub fn step_accuracy(&self, split: Split) -> f64 {
        let e = self.expert_of(split);
        if e.len() == 0 {
            return 0.0;
        }
        let k = self.spec.labels;
        let p = self.selector_probs(&e.s, &e.prev);
        let hits = (0..e.len())
            .filter(|&i| argmax(&p[i * k..(i + 1) * k]) == e.c[i])
            .count();
        hits as f64 / e.len() as f64
    }

    /// Per-step accuracy of the deployed selector (argmax with hysteresis, restarted at each
    /// episode) on the expert demonstrations of `split`.
    pub fn selection_accuracy(&self, split: Split) -> f64 {
        let e = self.expert_of(split);
        if e.len() == 0 {
            return 0.0;
        }
        let k = self.spec.labels;
        let p = self.selector_probs(&e.s, &e.prev);
        let mut h = Hysteresis::new(self.config.hysteresis_steps);
        let mut hits = 0;
        for i in 0..e.len() {
            if i == 0 || e.episode[i] != e.episode[i - 1] {
                h.reset();
            }
            hits += usize::from(h.update(argmax(&p[i * k..(i + 1) * k])) == e.c[i]);
        }
        hits as f64 / e.len() as f64
    }

    /// Evaluate the deployed model: at every step the selector picks the label from (s_t, a_{t-1})
    /// with hysteresis and the generator acts with its mean action. `episodes` cycles through the
    /// split's demonstrations (all of them once if `None`).
    pub fn evaluate(&mut self, split: Split, episodes: Option<usize>) -> Result<EvalReport> {
        self.evaluate_with(split, episodes, false)
    }

    /// [`evaluate`](Self::evaluate), or with `demo_labels` the generator driven by each
    /// demonstration's own label instead of the selector's (the paper's "+label" rows).
    pub fn evaluate_with(
        &mut self,
        split: Split,
        episodes: Option<usize>,
        demo_labels: bool,
    ) -> Result<EvalReport> {
        let eps = pick_episodes(&self.task.episodes(split), episodes);
        if eps.is_empty() {
            return Err(Error::Data(format!(
                "the {split:?} split has no demonstrations"
            )));
        }
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        let policy = self.policy.valid();
        let selector = self.selector.valid();
        let spec = self.spec.clone();
        let norm = self.norm.clone();
        let idev = self.idev.clone();
        let mut hyst = vec![Hysteresis::new(self.config.hysteresis_steps); eps.len()];
        let task_labels: Vec<usize> = eps.iter().map(|&e| self.task.label(e)).collect();
        let results = run_episodes(
            &self.task,
            &mut self.envs,
            &eps,
            &mut |req: &StepRequest, out: &mut [f32]| {
                let mut s = req.states.to_vec();
                norm.apply(&mut s);
                let prev = spec.scale_actions(req.prev);
                let p = values(softmax(
                    selector.forward(matrix(&s, sd, &idev), matrix(&prev, ad, &idev)),
                    1,
                ));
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
                        hyst[slot].update(argmax(&p[j * k..(j + 1) * k]))
                    })
                    .collect();
                let mean = values(
                    policy.forward(matrix(&s, sd, &idev), matrix(&onehot(&labels, k), k, &idev)),
                );
                for (i, o) in out.iter_mut().enumerate() {
                    *o = spec.raw_action(i % ad, mean[i]);
                }
                Ok(())
            },
        )?;
        let acc = self.selection_accuracy(split);
        Ok(summarise(&self.task, &results, Some(acc)))
    }

    /// The selector's label and the generator's mean action for one raw state and previous raw
    /// action (no hysteresis: a single call has no history).
    pub fn act(&self, state: &[f32], prev_action: &[f32]) -> Result<Decision> {
        self.act_with(state, prev_action, None)
    }

    /// [`act`](Self::act), with the generator driven by `label` if given (the deployment rule's
    /// label after hysteresis, or a demonstration's label) instead of the selector's argmax;
    /// `label` and `probabilities` still report the selector.
    pub fn act_with(
        &self,
        state: &[f32],
        prev_action: &[f32],
        drive: Option<usize>,
    ) -> Result<Decision> {
        if let Some(c) = drive.filter(|&c| c >= self.spec.labels) {
            return Err(Error::Data(format!(
                "label must be below {}, got {c}",
                self.spec.labels
            )));
        }
        let (sd, ad, k) = (
            self.spec.state_size,
            self.spec.action_size,
            self.spec.labels,
        );
        if state.len() != sd {
            return Err(Error::Data(format!(
                "state must have {sd} values (the observation followed by the history features), got {}",
                state.len()
            )));
        }
        if prev_action.len() != ad {
            return Err(Error::Data(format!(
                "previous action must have {ad} values, got {}",
                prev_action.len()
            )));
        }
        if let Some(i) = state.iter().chain(prev_action).position(|x| !x.is_finite()) {
            return Err(Error::Data(format!(
                "input value {i} is not a finite number"
            )));
        }
        let mut s = state.to_vec();
        self.norm.apply(&mut s);
        let prev = self.spec.scale_actions(prev_action);
        let probabilities = self.selector_probs(&s, &prev);
        let label = argmax(&probabilities);
        let driving = drive.unwrap_or(label);
        let policy = self.policy.valid();
        let mean = values(policy.forward(
            matrix(&s, sd, &self.idev),
            matrix(&onehot(&[driving], k), k, &self.idev),
        ));
        let action = mean
            .iter()
            .enumerate()
            .map(|(d, &m)| self.spec.raw_action(d, m))
            .collect();
        Ok(Decision {
            action,
            label,
            probabilities,
        })
    }
}

/// The selector's inputs of one minibatch: generated states, previous actions, log D under every
/// label (D fixed) and generating labels (one-hot); expert states, previous actions and labels.
pub struct SelectorInputs {
    /// Generated states `[n, state]`.
    pub gen_s: Tensor<2>,
    /// Their previous actions `[n, actions]`.
    pub gen_prev: Tensor<2>,
    /// log D(s, a, c) for every label `[n, labels]` (constants).
    pub gen_log_d: Tensor<2>,
    /// Generating labels c_j, one-hot `[n, labels]`.
    pub gen_c: Tensor<2>,
    /// Expert states `[m, state]`.
    pub exp_s: Tensor<2>,
    /// Their previous actions.
    pub exp_prev: Tensor<2>,
    /// Expert labels, one-hot.
    pub exp_c: Tensor<2>,
}

/// The terms of the selector objective.
pub struct SelectorTerms {
    /// `(1 - omega) * adversarial + lambda_E * R_E + lambda_G * R_G`.
    pub loss: Tensor<1>,
    /// `mean sum_c C(c | s, a_prev) log D(s, a, c)` on generated data.
    pub adversarial: Tensor<1>,
    /// Cross entropy on expert data.
    pub r_e: Tensor<1>,
    /// Cross entropy on generated data with the generating label.
    pub r_g: Tensor<1>,
}

/// The selector objective of Algorithm 1 (minimised). The adversarial term is the exact
/// expectation over labels and its gradient flows through C into the selector.
pub fn selector_loss(
    selector: &ConditionedNet,
    x: &SelectorInputs,
    omega: f64,
    lambda_e: f64,
    lambda_g: f64,
) -> SelectorTerms {
    let logp = log_softmax(selector.forward(x.gen_s.clone(), x.gen_prev.clone()), 1);
    let adversarial = (logp.clone().exp() * x.gen_log_d.clone()).sum_dim(1).mean();
    let r_g = (logp * x.gen_c.clone()).sum_dim(1).mean().neg();
    let le = log_softmax(selector.forward(x.exp_s.clone(), x.exp_prev.clone()), 1);
    let r_e = (le * x.exp_c.clone()).sum_dim(1).mean().neg();
    let loss = adversarial.clone().mul_scalar(1.0 - omega)
        + r_e.clone().mul_scalar(lambda_e)
        + r_g.clone().mul_scalar(lambda_g);
    SelectorTerms {
        loss,
        adversarial,
        r_e,
        r_g,
    }
}

fn argmax(v: &[f32]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

const SECTIONS: [&str; 8] = [
    "policy",
    "value",
    "selector",
    "discriminator",
    "policy.adam",
    "value.adam",
    "selector.adam",
    "discriminator.adam",
];

fn optim_bytes(o: &ModuleOptimizer) -> Result<Vec<u8>> {
    Ok(o.into_bytes()
        .map_err(|e| Error::Model(format!("cannot serialise the optimiser state: {e:?}")))?
        .to_vec())
}

fn load_optim(name: &str, bytes: &[u8]) -> Result<ModuleOptimizer> {
    adam()
        .from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| Error::Model(format!("section `{name}`: {e:?}")))
}

fn record_bytes<M: Module>(m: &M) -> Result<Vec<u8>> {
    let bytes = m
        .clone()
        .into_record()
        .into_bytes()
        .map_err(|e| Error::Model(format!("cannot serialise the networks: {e:?}")))?;
    Ok(bytes.to_vec())
}

fn load_record<M: Module>(m: M, name: &str, bytes: &[u8]) -> Result<M> {
    let record =
        burn::store::ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes.to_vec()))
            .map_err(|e| Error::Model(format!("section `{name}`: {e:?}")))?;
    m.try_load_record(record).map_err(|e| {
        Error::Model(format!(
            "section `{name}` does not fit the configured network: {e:?}"
        ))
    })
}

impl<T: Task> Trainer<T> {
    /// The model file (see [`super::model_file`]): config, normaliser, the four networks, their
    /// Adam moments and the sampling RNG's position, so that training resumed after
    /// [`load`](Self::load) continues exactly as if it had not stopped.
    pub fn save(&self) -> Result<Vec<u8>> {
        let header = super::model_file::Header {
            config: self.config.clone(),
            spec: self.spec.clone(),
            normaliser: self.norm.clone(),
            fingerprint: self.task.fingerprint(),
            iteration: self.iteration,
            env_steps: self.env_steps,
            rng: super::model_file::RngState {
                seed: self
                    .rng
                    .get_seed()
                    .iter()
                    .map(|b| format!("{b:02x}"))
                    .collect(),
                stream: self.rng.get_stream(),
                word_pos: self.rng.get_word_pos().to_string(),
            },
            sections: Vec::new(),
        };
        let sections = vec![
            (SECTIONS[0], record_bytes(&self.policy)?),
            (SECTIONS[1], record_bytes(&self.value)?),
            (SECTIONS[2], record_bytes(&self.selector)?),
            (SECTIONS[3], record_bytes(&self.disc)?),
            (SECTIONS[4], optim_bytes(&self.opt_policy)?),
            (SECTIONS[5], optim_bytes(&self.opt_value)?),
            (SECTIONS[6], optim_bytes(&self.opt_selector)?),
            (SECTIONS[7], optim_bytes(&self.opt_disc)?),
        ];
        Ok(super::model_file::encode(header, sections))
    }

    /// A trainer restored from a model file for `task`; the file must have been trained on the
    /// same task and expert data.
    pub fn load(task: T, bytes: &[u8]) -> Result<Self> {
        let (header, sections) = super::model_file::decode(bytes)?;
        header
            .config
            .validate()
            .map_err(|e| Error::Model(e.to_string()))?;
        let spec = task.spec();
        if header.spec != spec {
            return Err(Error::Model(format!(
                "the model was trained on task `{}` with {} state features and {} actions; this task is `{}` with {} and {}",
                header.spec.name, header.spec.state_size, header.spec.action_size, spec.name, spec.state_size, spec.action_size
            )));
        }
        let fp = task.fingerprint();
        if header.fingerprint != fp {
            return Err(Error::Model(format!(
                "the model was trained on expert data {}, these demonstrations are {fp}",
                header.fingerprint
            )));
        }
        let names: Vec<&str> = sections.iter().map(|(n, _)| n.as_str()).collect();
        if names != SECTIONS {
            return Err(Error::Model(format!(
                "expected sections {SECTIONS:?}, found {names:?}"
            )));
        }
        let rng = header.rng.restore()?;
        let train = task.expert(Split::Train);
        let mut t = Self::build(
            task,
            header.config,
            header.normaliser,
            train,
            header.iteration,
            header.env_steps,
            true,
        )?;
        t.policy = load_record(t.policy, "policy", sections[0].1)?;
        t.value = load_record(t.value, "value", sections[1].1)?;
        t.selector = load_record(t.selector, "selector", sections[2].1)?;
        t.disc = load_record(t.disc, "discriminator", sections[3].1)?;
        t.opt_policy = load_optim(SECTIONS[4], sections[4].1)?;
        t.opt_value = load_optim(SECTIONS[5], sections[5].1)?;
        t.opt_selector = load_optim(SECTIONS[6], sections[6].1)?;
        t.opt_disc = load_optim(SECTIONS[7], sections[7].1)?;
        t.rng = rng;
        Ok(t)
    }
}

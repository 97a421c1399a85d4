//! The Triple-GAIL trainer: the paper's Algorithm 1 against any [`Task`].
//!
//! Per iteration:
//! 1. sample `episodesPerIteration` training demonstrations; reset an environment from each with
//!    its label c_j fixed and run pi(. | s, c_j) until the demonstration's horizon or the episode's
//!    end ([`rollout::sample`]);
//! 2. rewards r = -log D(s, a, c_j), clipped ([`gail::rewards`]); advantages by GAE
//!    ([`value::advantages`]);
//! 3. the policy by TRPO ([`super::trpo`]) or PPO ([`super::ppo`]), the value net by Adam on the
//!    returns;
//! 4. the discriminator ([`gail::update`]); 5. the selector ([`selector::update`]).
//!
//! States are normalised by the expert training data's statistics ([`Normaliser`]), which are
//! saved with the model; actions are scaled by the task's `action_scale`. Before the first
//! iteration the generator and the selector can be warm-started ([`bc`], `bcEpochs`).

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::tensor::Device;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use web_time::Instant;

use super::agent::Agent;
use super::checkpoint::{self, Header, ModelFile, RngState};
use super::config::{Algorithm, PolicyOptimizer, TrainConfig};
use super::metrics::IterationMetrics;
use super::parallel;
use super::players::{Optimisers, Players};
use super::ppo::{ppo_update, PpoParams};
use super::rollout;
use super::samples::{finite, onehot, ExpertSamples};
use super::surrogate::{PolicyBatch, PolicyData, PolicyStep};
use super::trpo::{trpo_step, TrpoParams};
use super::{bc, gail, selector, value};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::nn::{Compute, GaussianPolicy, Normaliser};
use crate::sim::SimRng;
use crate::task::{ExpertData, Task, TaskSpec};

/// The three players and their training state.
pub struct Trainer<T: Task> {
    task: T,
    spec: TaskSpec,
    config: TrainConfig,
    dev: Device,
    idev: Device,
    nets: Players,
    opts: Optimisers,
    norm: Normaliser,
    rng: SimRng,
    iteration: usize,
    env_steps: u64,
    expert_train: ExpertSamples,
    expert_val: ExpertSamples,
    train_eps: Vec<usize>,
    envs: Vec<T::Env>,
    warm: bool,
    compute: Compute,
}

impl<T: Task> Trainer<T> {
    /// A fresh trainer: validated config, networks initialised from the seed, normaliser fitted
    /// to the expert training data.
    pub fn new(task: T, config: TrainConfig) -> Result<Self> {
        Self::new_on(task, config, Compute::Cpu)
    }

    /// [`Trainer::new`] with the networks on `compute` (the CPU by default; see [`Compute`]).
    pub fn new_on(task: T, config: TrainConfig, compute: Compute) -> Result<Self> {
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
        Self::build(task, config, norm, train, (0, 0), false, compute)
    }

    fn build(
        task: T,
        config: TrainConfig,
        norm: Normaliser,
        train: ExpertData,
        (iteration, env_steps): (usize, u64),
        warm: bool,
        compute: Compute,
    ) -> Result<Self> {
        let spec = task.spec();
        if norm.mean.len() != spec.state_size || norm.std.len() != spec.state_size {
            return Err(Error::Model(format!(
                "normaliser has {} features, the task {}",
                norm.mean.len(),
                spec.state_size
            )));
        }
        let dev = compute.device()?.autodiff();
        let idev = dev.clone().inner();
        dev.seed(config.seed);
        let nets = Players::new(&config, &spec, &dev);
        let val = task.expert(Split::Validation);
        let cond = config.is_conditioned();
        let expert_train = ExpertSamples::new(train, &spec, &norm, cond);
        let expert_val = ExpertSamples::new(val, &spec, &norm, cond);
        let train_eps = task.episodes(Split::Train);
        Ok(Trainer {
            rng: SimRng::seed_from_u64(config.seed ^ 0x7472_6970_6c65),
            task,
            spec,
            config,
            dev,
            idev,
            nets,
            opts: Optimisers::default(),
            norm,
            iteration,
            env_steps,
            expert_train,
            expert_val,
            train_eps,
            envs: Vec::new(),
            warm,
            compute,
        })
    }

    /// Where the networks run.
    pub fn compute(&self) -> Compute {
        self.compute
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

    /// The networks (for tests that look inside a run).
    #[cfg(test)]
    pub(crate) fn nets(&self) -> &Players {
        &self.nets
    }

    /// The current policy and selector, frozen for deployment.
    pub fn agent(&self) -> Agent {
        Agent::new(
            self.spec.clone(),
            self.norm.clone(),
            self.nets.policy.valid(),
            self.nets.selector.valid(),
            &self.config,
            self.idev.clone(),
        )
    }

    /// Per-step argmax accuracy of the selector on the expert data of `split` (0 for an
    /// algorithm without a selector). Training reports it on the validation split; the test split
    /// is read here only when a caller asks for it.
    pub fn step_accuracy(&self, split: Split) -> f64 {
        if !self.config.has_selector() {
            return 0.0;
        }
        let test;
        let e = match split {
            Split::Train => &self.expert_train,
            Split::Validation => &self.expert_val,
            Split::Test => {
                test =
                    ExpertSamples::new(self.task.expert(Split::Test), &self.spec, &self.norm, true);
                &test
            }
        };
        let p = selector::probabilities(
            &self.nets.selector.valid(),
            &e.s,
            &e.prev,
            &self.spec,
            &self.idev,
        );
        selector::accuracy(&p, &e.c, self.spec.labels)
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
        let (spec, cfg) = (self.spec.clone(), self.config.clone());
        let (dev, idev) = (self.dev.clone(), self.idev.clone());
        if !self.warm {
            self.warm = true;
            let epochs = match cfg.algorithm {
                Algorithm::Bc => (0, 0),
                Algorithm::Gail => (cfg.bc_epochs, 0),
                Algorithm::Cgail | Algorithm::TripleGail => {
                    (cfg.bc_epochs, cfg.selector_warm_epochs)
                }
            };
            if epochs != (0, 0) {
                m.bc_loss = self.clone_expert(epochs, it)?;
            }
        }
        if cfg.algorithm == Algorithm::Bc {
            // behaviour cloning: one epoch on the expert data, no environment
            m.bc_loss = self.clone_expert((1, 0), it)?;
            m.total_env_steps = self.env_steps as f64;
            return Ok(self.finish(m, t0));
        }

        // 1. rollouts from sampled training demonstrations
        let mut lap = Instant::now();
        let mut split = |slot: &mut f64| {
            *slot = lap.elapsed().as_secs_f64();
            lap = Instant::now();
        };
        let mut eps = self.train_eps.clone();
        eps.shuffle(&mut self.rng);
        eps.truncate(cfg.episodes_per_iteration.min(eps.len()));
        let (task, envs, rng) = (&self.task, &mut self.envs, &mut self.rng);
        let (policy, norm) = (self.nets.policy.valid(), &self.norm);
        let g = parallel::one_lane(|| {
            rollout::sample(
                task,
                envs,
                &eps,
                &policy,
                norm,
                &spec,
                cfg.is_conditioned(),
                rng,
                &idev,
            )
        })?;
        let n = g.c.len();
        self.env_steps += n as u64;
        m.env_steps = n as f64;
        m.total_env_steps = self.env_steps as f64;
        m.rollout_success = g.successes as f64 / eps.len() as f64;
        m.rollout_distance_m = g.distance / eps.len() as f64;
        split(&mut m.rollout_seconds);

        // 2. rewards and advantages
        let (disc, value) = (self.nets.disc.valid(), self.nets.value.valid());
        let (rewards, (adv, ret)) = parallel::one_lane(|| {
            let r = gail::rewards(&disc, &g, &spec, cfg.reward_clip, &idev);
            let a = value::advantages(&value, &g, &r, &spec, &cfg, &idev);
            (r, a)
        });
        m.mean_reward = finite(
            rewards.iter().map(|&r| r as f64).sum::<f64>() / n.max(1) as f64,
            "the mean reward",
            it,
        )?;
        split(&mut m.reward_seconds);

        // 3. policy and value
        let data = PolicyData {
            s: g.s.clone(),
            c: onehot(&g.c, spec.labels),
            a: g.sample.clone(),
            adv,
        };
        let batch = PolicyBatch::new(
            &data,
            (spec.state_size, spec.labels, spec.discrete),
            &self.nets.policy,
            &dev,
        );
        // The policy step and the other players' updates are independent given the rollouts
        // (the selector's probabilities for D come from its state before the update; the
        // selector's adversarial term reads the updated D). Natively they run on two threads
        // scheduled by their measured costs: the discriminator's epochs and then the policy step
        // on one, the value net's epochs and then the selector's (once D is updated; it is
        // handed over with the shared RNG) on the other. Each player has its own RNG or takes
        // the shared one in a fixed order (D, then the selector), so the result does not depend
        // on the schedule; wasm runs the two threads' work one after the other.
        let triple = cfg.algorithm == Algorithm::TripleGail;
        let probs = triple.then(|| {
            selector::probabilities(&self.nets.selector.valid(), &g.s, &g.prev, &spec, &idev)
        });
        let mut policy_rng = SimRng::seed_from_u64(self.rng.random());
        let mut value_rng = SimRng::seed_from_u64(self.rng.random());
        let Players {
            policy,
            value: vnet,
            selector: snet,
            disc,
        } = &mut self.nets;
        let (popt, vopt, sopt, dopt) = (
            &mut self.opts.policy,
            &mut self.opts.value,
            &mut self.opts.selector,
            &mut self.opts.disc,
        );
        let (rng, expert) = (&mut self.rng, &self.expert_train);
        // D, updated, and the shared RNG, from the first thread to the selector on the second
        let (hand_over, updated_disc) = std::sync::mpsc::sync_channel(1);
        let (first, second) = parallel::lanes(
            || {
                let hand_over = hand_over; // the sender moves to this thread
                let t = Instant::now();
                let d = gail::update(
                    disc,
                    dopt,
                    &g,
                    expert,
                    probs.as_deref(),
                    &spec,
                    &cfg,
                    rng,
                    &dev,
                    it,
                );
                let td = t.elapsed().as_secs_f64();
                // a failed D update leaves the selector's update undone (the error is returned)
                let _ = hand_over.send(d.is_ok().then(|| (disc.valid(), rng)));
                let t = Instant::now();
                let p = policy_step(policy.clone(), popt, &batch, &cfg, &mut policy_rng, it);
                (
                    d.map(|d| (d, td)),
                    p.map(|r| (r, t.elapsed().as_secs_f64())),
                )
            },
            || {
                let updated_disc = updated_disc; // the receiver moves to this thread
                let t = Instant::now();
                let v = value::update(vnet, vopt, &g, &ret, &spec, &cfg, &mut value_rng, &dev, it)
                    .map(|v| (v, t.elapsed().as_secs_f64()));
                let s = match updated_disc.recv() {
                    Ok(Some((d, rng))) if triple => {
                        let t = Instant::now();
                        selector::update(
                            snet,
                            sopt,
                            &d,
                            &g,
                            expert,
                            cfg.lambda_g.at(it),
                            &spec,
                            &cfg,
                            rng,
                            (&dev, &idev),
                            it,
                        )
                        .map(|s| (s, t.elapsed().as_secs_f64()))
                    }
                    _ => Ok((selector::SelectorStats::default(), 0.0)),
                };
                (v, s)
            },
        );
        let (disc_done, stepped) = first;
        let (valued, selected) = second;
        let (d, td) = disc_done?;
        let (s, ts) = selected?;
        let (v, tv) = valued?;
        let ((new_policy, step), tp) = stepped?;
        *policy = new_policy;
        m.policy_kl = step.kl;
        m.policy_improvement = step.improvement;
        m.step_accepted = if step.accepted { 1.0 } else { 0.0 };
        m.entropy = step.entropy;
        m.value_loss = v;
        m.disc_loss = d.loss;
        m.d_expert = d.d_expert;
        m.d_generated = d.d_generated;
        if triple {
            m.lambda_g = cfg.lambda_g.at(it);
            m.selector_loss = s.loss;
            m.selector_adversarial = s.adversarial;
            m.r_e = s.r_e;
            m.r_g = s.r_g;
        }
        (m.policy_seconds, m.value_seconds) = (tp, tv);
        (m.disc_seconds, m.selector_seconds) = (td, ts);
        split(&mut m.update_seconds);
        Ok(self.finish(m, t0))
    }

    /// Close iteration `m`: the validation accuracy, the counters, the wall time.
    fn finish(&mut self, mut m: IterationMetrics, t0: Instant) -> IterationMetrics {
        m.selection_accuracy = self.step_accuracy(Split::Validation);
        self.iteration += 1;
        m.iteration = self.iteration as f64;
        m.seconds = t0.elapsed().as_secs_f64();
        m.other_seconds = m.seconds - (m.rollout_seconds + m.reward_seconds + m.update_seconds);
        m
    }

    /// `(policy, selector)` epochs of supervised learning on the expert training data
    /// ([`bc::warm_start`]); the last policy epoch's loss.
    fn clone_expert(&mut self, epochs: (usize, usize), it: usize) -> Result<f64> {
        bc::warm_start(
            &mut self.nets,
            &mut self.opts,
            &self.expert_train,
            epochs,
            &self.spec,
            &self.config,
            &mut self.rng,
            &self.dev,
            it,
        )
    }

    /// The model file (see [`checkpoint`]): config, normaliser, the four networks, their Adam
    /// moments and the sampling RNG's position, so that training resumed after
    /// [`load`](Self::load) continues exactly as if it had not stopped.
    pub fn save(&self) -> Result<Vec<u8>> {
        let header = Header {
            config: self.config.clone(),
            spec: self.spec.clone(),
            normaliser: self.norm.clone(),
            fingerprint: self.task.fingerprint(),
            iteration: self.iteration,
            env_steps: self.env_steps,
            rng: RngState::of(&self.rng),
            sections: Vec::new(),
        };
        checkpoint::save(header, &self.nets, &self.opts)
    }

    /// A trainer restored from a model file for `task`; the file must have been trained on the
    /// same task and expert data; its networks on the CPU.
    pub fn load(task: T, bytes: &[u8]) -> Result<Self> {
        Self::load_on(task, bytes, Compute::Cpu)
    }

    /// [`Trainer::load`] with the networks on `compute`: a model trained on one backend resumes
    /// on either.
    pub fn load_on(task: T, bytes: &[u8], compute: Compute) -> Result<Self> {
        let file = ModelFile::read(bytes)?;
        let h = &file.header;
        let spec = task.spec();
        if h.spec != spec {
            return Err(Error::Model(format!(
                "the model was trained on task `{}` with {} state features and {} actions; this task is `{}` with {} and {}",
                h.spec.name, h.spec.state_size, h.spec.action_size, spec.name, spec.state_size, spec.action_size
            )));
        }
        let fp = task.fingerprint();
        if h.fingerprint != fp {
            return Err(Error::Model(format!(
                "the model was trained on expert data {}, these demonstrations are {fp}",
                h.fingerprint
            )));
        }
        let rng = h.rng.restore()?;
        let train = task.expert(Split::Train);
        let mut t = Self::build(
            task,
            h.config.clone(),
            h.normaliser.clone(),
            train,
            (h.iteration, h.env_steps),
            true,
            compute,
        )?;
        t.nets = file.players(t.nets)?;
        t.opts = file.optimisers()?;
        t.rng = rng;
        Ok(t)
    }
}

/// The policy update of iteration `it` by the configured optimiser (`opt` and `rng` serve PPO).
fn policy_step(
    policy: GaussianPolicy,
    opt: &mut ModuleOptimizer,
    batch: &PolicyBatch,
    cfg: &TrainConfig,
    rng: &mut SimRng,
    it: usize,
) -> Result<(GaussianPolicy, PolicyStep)> {
    let numeric = |e: Error| Error::Numeric(format!("{e} at iteration {}", it + 1));
    match cfg.optimizer {
        PolicyOptimizer::Trpo => trpo_step(
            policy,
            batch,
            &TrpoParams {
                max_kl: cfg.trpo.max_kl,
                cg_iters: cfg.trpo.cg_iters,
                damping: cfg.trpo.damping,
                backtracks: cfg.trpo.backtracks,
                kl_tolerance: cfg.trpo.kl_tolerance,
                entropy_weight: cfg.entropy_weight,
                fisher_subsample: cfg.trpo.fisher_subsample,
            },
        )
        .map_err(numeric),
        PolicyOptimizer::Ppo => ppo_update(
            policy,
            opt,
            batch,
            &PpoParams {
                clip: cfg.ppo.clip,
                epochs: cfg.ppo.epochs,
                lr: cfg.ppo.lr,
                minibatch: cfg.minibatch,
                entropy_weight: cfg.entropy_weight,
            },
            |o| o.shuffle(rng),
        )
        .map_err(numeric),
    }
}

//! The Triple-GAIL trainer: the paper's Algorithm 1 against any [`Task`].
//!
//! Per iteration:
//! 1. sample `episodesPerIteration` training demonstrations; reset an environment from each with
//!    its label c_j fixed and run pi(. | s, c_j) until the demonstration's horizon or the episode's
//!    end ([`rollout::sample`]);
//! 2. rewards r = -log D(s, a, c_j), clipped, and advantages by GAE ([`score`]), which bootstrap
//!    only episodes cut by the horizon;
//! 3. the policy by TRPO ([`super::trpo`]) or PPO ([`super::ppo`]), the value net by Adam on the
//!    returns;
//! 4. the discriminator ([`super::gail::update`]); 5. the selector ([`selector::update`]).
//!
//! States are normalised by the expert training data's statistics ([`Normaliser`]), which are
//! saved with the model; actions are scaled by the task's `action_scale`. Before the first
//! iteration the generator and the selector can be warm-started ([`bc`], `bcEpochs`).

use burn::module::Module;
use burn::tensor::Device;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use web_time::Instant;

mod file;

use super::agent::Agent;
use super::config::{Algorithm, TrainConfig};
use super::context::UpdateCtx;
use super::metrics::IterationMetrics;
use super::parallel;
use super::players::{Optimisers, Players};
use super::rollout;
use super::samples::{ExpertSamples, Generated};
use super::update::{update_players, Learn};
use super::{bc, score, selector};
use crate::data::Split;
use crate::error::{DataFault, Error, ModelFault, Result};
use crate::nn::{Compute, Normaliser};
use crate::sim::SimRng;
use crate::task::{EpisodeEnd, ExpertData, Task, TaskSpec};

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
    /// The selector's own expert data, where the task gives it ([`Task::selector_expert`]):
    /// training, validation.
    selector_data: Option<(ExpertSamples, ExpertSamples)>,
    train_eps: Vec<usize>,
    envs: Vec<T::Env>,
    warm: bool,
    /// Steps added to the training data by [`Trainer::aggregate`] (DAgger), none by default.
    aggregated: ExpertData,
    compute: Compute,
}

impl<T: Task> super::training::Iterate for Trainer<T> {
    fn iterate(&mut self) -> Result<IterationMetrics> {
        Trainer::iterate(self)
    }
    fn iteration(&self) -> usize {
        self.iteration
    }
}

impl<T: Task> Trainer<T> {
    /// A fresh trainer: validated config, networks initialised from the seed, normaliser fitted
    /// to the expert training data.
    ///
    /// # Errors
    /// As [`Trainer::new_on`].
    pub fn new(task: T, config: TrainConfig) -> Result<Self> {
        Self::new_on(task, config, Compute::Cpu)
    }

    /// [`Trainer::new`] with the networks on `compute` (the CPU by default; see [`Compute`]).
    ///
    /// # Errors
    /// [`Error::Config`] for an invalid config or one the task cannot run (naming the field);
    /// [`Error::Data`] for expert data that is empty (`Empty`) or not finite (`NotFinite`); a
    /// `compute` this build or machine lacks.
    pub fn new_on(task: T, config: TrainConfig, compute: Compute) -> Result<Self> {
        config.validate()?;
        let spec = task.spec();
        let train = task.expert(Split::Train);
        train.check()?;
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
            return Err(Error::model(
                ModelFault::Mismatch,
                format!(
                    "normaliser has {} features, the task {}",
                    norm.mean.len(),
                    spec.state_size
                ),
            ));
        }
        let dev = compute.device()?.autodiff();
        let idev = dev.clone().inner();
        dev.seed(config.seed);
        let nets = Players::new(&config, &spec, &dev);
        let val = task.expert(Split::Validation);
        let cond = config.is_conditioned();
        let ends = |ep| task.expert_end(ep);
        let expert_train = ExpertSamples::new(train, &spec, &norm, cond).with_ends(ends);
        let expert_val = ExpertSamples::new(val, &spec, &norm, cond).with_ends(ends);
        // (asked only for a selector: Mini-RTS plays its crossed games to build them)
        let selector_data = if config.has_selector() {
            task.selector_expert(Split::Train)
                .zip(task.selector_expert(Split::Validation))
                .map(|(t, v)| {
                    (
                        ExpertSamples::new(t, &spec, &norm, cond),
                        ExpertSamples::new(v, &spec, &norm, cond),
                    )
                })
        } else {
            None
        };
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
            selector_data,
            train_eps,
            envs: Vec::new(),
            warm,
            aggregated: ExpertData::default(),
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

    /// The current policy and selector, frozen for deployment (the selector at the temperature
    /// [`Trainer::selector_temperature`] fits).
    pub fn agent(&self) -> Agent {
        let t = self.selector_temperature();
        Agent::new(
            self.spec.clone(),
            self.norm.clone(),
            self.nets.policy.valid(),
            self.nets
                .selector
                .valid()
                .with_output_scale((1.0 / t) as f32),
            &self.config,
            self.idev.clone(),
        )
    }

    /// The temperature the deployed selector's probabilities are taken at: with
    /// `calibrateSelector` and a selector, the one that minimises its negative log-likelihood on
    /// the validation demonstrations ([`selector::fit_temperature`]); 1 otherwise. Training
    /// itself runs at temperature 1.
    pub fn selector_temperature(&self) -> f64 {
        if !(self.config.calibrate_selector && self.config.has_selector()) {
            return 1.0;
        }
        let net = self.nets.selector.valid();
        let val = self
            .selector_data
            .as_ref()
            .map_or(&self.expert_val, |d| &d.1);
        selector::fit_temperature(&net, val, &self.spec, &self.idev)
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

    /// DAgger's aggregation (Ross et al., 2011; a diagnostic, see
    /// `experiment::dagger`): `extra`, steps an expert labelled at states the policy itself
    /// visited, joins the training demonstrations that behaviour cloning and the discriminator
    /// read (and every earlier aggregate). The normaliser stays the demonstrations'; the added
    /// steps are not saved with the model.
    ///
    /// # Errors
    /// [`Error::Data`] for no steps, a non-finite value or a width other than the task's.
    pub fn aggregate(&mut self, extra: ExpertData) -> Result<()> {
        extra.check()?;
        let (sd, ad, n) = (self.spec.state_size, self.spec.action_size, extra.len());
        if extra.states.len() != n * sd
            || extra.actions.len() != n * ad
            || extra.prev_actions.len() != n * ad
            || extra.episode.len() != n
        {
            return Err(Error::data(
                DataFault::Shape,
                format!("aggregated steps must have {sd} state and {ad} action values each"),
            ));
        }
        self.aggregated.extend(extra);
        let mut train = self.task.expert(Split::Train);
        train.extend(self.aggregated.clone());
        let cond = self.config.is_conditioned();
        let task = &self.task;
        self.expert_train = ExpertSamples::new(train, &self.spec, &self.norm, cond)
            .with_ends(|ep| task.expert_end(ep));
        Ok(())
    }

    /// Steps in the training data (the demonstrations' and any [`Trainer::aggregate`]d).
    pub fn training_steps(&self) -> usize {
        self.expert_train.len()
    }

    /// One iteration of Algorithm 1 (the first one runs the warm start before it). A non-finite
    /// loss, gradient, state or action is an error naming the iteration; the networks are then
    /// left as they were before the failing update.
    ///
    /// # Errors
    /// [`Error::Numeric`] (with the iteration) for a non-finite loss, gradient, state or action;
    /// the simulator's and the task's errors.
    pub fn iterate(&mut self) -> Result<IterationMetrics> {
        let it = self.iteration + 1;
        self.iterate_inner().map_err(|e| e.at_iteration(it))
    }

    fn iterate_inner(&mut self) -> Result<IterationMetrics> {
        let t0 = Instant::now();
        let mut m = IterationMetrics::default();
        let (spec, config) = (self.spec.clone(), self.config.clone());
        let (dev, idev) = (self.dev.clone(), self.idev.clone());
        let ctx = UpdateCtx {
            spec: &spec,
            config: &config,
            dev: &dev,
            idev: &idev,
            iteration: self.iteration,
        };
        if !self.warm {
            self.warm = true;
            let epochs = match config.algorithm {
                Algorithm::Bc => (0, 0),
                Algorithm::Gail => (config.bc_epochs, 0),
                Algorithm::Cgail | Algorithm::TripleGail => {
                    (config.bc_epochs, config.selector_warm_epochs)
                }
            };
            if epochs != (0, 0) {
                m.bc_loss = self.clone_expert(epochs, &ctx)?;
            }
        }
        if config.algorithm == Algorithm::Bc {
            // behaviour cloning: one epoch on the expert data, no environment
            m.bc_loss = self.clone_expert((1, 0), &ctx)?;
            m.total_env_steps = self.env_steps as f64;
            return Ok(self.finish(m, t0));
        }
        let mut lap = Instant::now();
        let mut split = || {
            std::mem::replace(&mut lap, Instant::now())
                .elapsed()
                .as_secs_f64()
        };
        let g = self.collect(&ctx, &mut m)?;
        m.rollout_seconds = split();
        let (adv, ret) = self.score(&g, &ctx, &mut m)?;
        m.reward_seconds = split();
        let learn = Learn {
            g: &g,
            adv,
            ret,
            expert: &self.expert_train,
            selector_expert: self
                .selector_data
                .as_ref()
                .map_or(&self.expert_train, |d| &d.0),
        };
        update_players(
            &mut self.nets,
            &mut self.opts,
            &mut self.rng,
            learn,
            &ctx,
            &mut m,
        )?;
        m.update_seconds = split();
        Ok(self.finish(m, t0))
    }

    /// Step 1: rollouts of the policy from `episodesPerIteration` sampled training
    /// demonstrations, each with its label fixed.
    fn collect(&mut self, ctx: &UpdateCtx, m: &mut IterationMetrics) -> Result<Generated> {
        let mut eps = self.train_eps.clone();
        eps.shuffle(&mut self.rng);
        eps.truncate(ctx.config.episodes_per_iteration.min(eps.len()));
        let (task, envs, rng) = (&self.task, &mut self.envs, &mut self.rng);
        let (policy, norm) = (self.nets.policy.valid(), &self.norm);
        let g =
            parallel::one_lane(|| rollout::sample(task, envs, &eps, (&policy, norm), rng, ctx))?;
        let n = g.c.len();
        self.env_steps += n as u64;
        m.env_steps = n as f64;
        m.total_env_steps = self.env_steps as f64;
        m.rollout_success = g.successes as f64 / eps.len() as f64;
        let ended = g
            .episodes
            .iter()
            .filter(|e| e.end == EpisodeEnd::Terminated);
        m.rollout_terminated = ended.count() as f64 / eps.len() as f64;
        m.rollout_distance_m = g.distance / eps.len() as f64;
        m.rollout_lateral_onset = g.lateral_onset_share(&self.spec, ctx.config.is_conditioned());
        Ok(g)
    }

    /// Step 2: the rewards and the advantages and returns ([`score::score`]).
    fn score(
        &self,
        g: &Generated,
        ctx: &UpdateCtx,
        m: &mut IterationMetrics,
    ) -> Result<(Vec<f32>, Vec<f32>)> {
        let (disc, value) = (self.nets.disc.valid(), self.nets.value.valid());
        parallel::one_lane(|| score::score(&disc, &value, g, ctx, m))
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
    fn clone_expert(&mut self, epochs: (usize, usize), ctx: &UpdateCtx) -> Result<f64> {
        bc::warm_start(
            &mut self.nets,
            &mut self.opts,
            &self.expert_train,
            self.selector_data.as_ref().map(|d| &d.0),
            epochs,
            &mut self.rng,
            ctx,
        )
    }
}

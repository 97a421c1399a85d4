//! A trained model at deployment: the selector picks the label from (s_t, a_{t-1}) at every step,
//! the deployment rule ([`Hysteresis`]) smooths it, and the generator acts with its mean action
//! for that label. An [`Agent`] is frozen (no autodiff, no optimiser state) and comes from a
//! trainer or straight from a model file.

use burn::tensor::Device;

mod mixture;
mod single;

pub use single::{Decision, DeployedStep};

use super::checkpoint::ModelFile;
use super::config::TrainConfig;
use super::hysteresis::Hysteresis;
use super::samples::{argmax, onehot};
use super::selector;
use crate::error::{DataFault, Error, ModelFault, Result};
use crate::nn::host::{matrix, values};
use crate::nn::{ConditionedNet, GaussianPolicy, Normaliser};
use crate::task::{Head, TaskSpec};

/// The policy, the selector, the state normaliser and the deployment rule of a trained model.
#[derive(Clone, Debug)]
pub struct Agent {
    spec: TaskSpec,
    norm: Normaliser,
    policy: GaussianPolicy,
    selector: ConditionedNet,
    hysteresis_steps: usize,
    conditioned: bool,
    has_selector: bool,
    onset_threshold: Option<f32>,
    dev: Device,
}

impl Agent {
    /// An agent of inference copies (`valid()`) of the networks on `dev`, deployed as `config`
    /// says (its hysteresis, whether the generator sees a label, whether a selector picks it).
    pub fn new(
        spec: TaskSpec,
        norm: Normaliser,
        policy: GaussianPolicy,
        selector: ConditionedNet,
        config: &TrainConfig,
        dev: Device,
    ) -> Self {
        Agent {
            spec,
            norm,
            policy,
            selector,
            hysteresis_steps: config.hysteresis_steps,
            conditioned: config.is_conditioned(),
            has_selector: config.has_selector(),
            onset_threshold: config.onset_threshold.map(|t| t as f32),
            dev,
        }
    }

    /// The agent of a model file (from `Trainer::save`); its task is the file's.
    ///
    /// # Errors
    /// [`Error::Model`]: `Corrupt` for bytes that are not a whole model file, `Version` for a
    /// format this build does not read, `Invalid` for a file whose config or values are out of
    /// range.
    pub fn from_model_file(bytes: &[u8]) -> Result<Self> {
        let file = ModelFile::read(bytes)?;
        let dev = crate::nn::Compute::Cpu.device()?;
        let nets = file.players_on(&dev)?;
        let h = file.header;
        let t = h.selector_temperature;
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::model(
                ModelFault::Invalid,
                format!("the selector's temperature must be a positive number, got {t}"),
            ));
        }
        Ok(Agent::new(
            h.spec,
            h.normaliser,
            nets.policy,
            nets.selector.with_output_scale((1.0 / t) as f32),
            &h.config,
            dev,
        ))
    }

    /// The task's sizes.
    pub fn spec(&self) -> &TaskSpec {
        &self.spec
    }
    /// The state normaliser.
    pub fn normaliser(&self) -> &Normaliser {
        &self.norm
    }
    /// Whether a trained selector picks the label (`cgail`, `triple-gail`); without one the
    /// probabilities are uniform and the label means nothing.
    pub fn has_selector(&self) -> bool {
        self.has_selector
    }
    /// Whether the generator acts on the label.
    pub fn is_conditioned(&self) -> bool {
        self.conditioned
    }
    /// The same agent with another deployment rule: a label must win `steps` steps in a row
    /// (1: the selector's argmax at every step).
    pub fn with_hysteresis(&self, steps: usize) -> Agent {
        Agent {
            hysteresis_steps: steps.max(1),
            ..self.clone()
        }
    }
    /// A new deployment rule for one episode.
    pub fn hysteresis(&self) -> Hysteresis {
        Hysteresis::new(self.hysteresis_steps)
    }

    /// Raw states (`n x state`), normalised.
    pub fn normalise(&self, states: &[f32]) -> Vec<f32> {
        let mut s = states.to_vec();
        self.norm.apply(&mut s);
        s
    }

    /// Label probabilities (`n x labels`) of normalised states and raw previous actions
    /// (uniform without a selector).
    pub fn probabilities(&self, s: &[f32], prev: &[f32]) -> Vec<f32> {
        let k = self.spec.labels;
        if !self.has_selector {
            return vec![1.0 / k as f32; s.len() / self.spec.state_size * k];
        }
        let prev = self.spec.scale_actions(prev);
        selector::probabilities(&self.selector, s, &prev, &self.spec, &self.dev)
    }

    /// The generator's mean actions (raw, clipped to the action range; `n x actions`) of
    /// normalised states under `labels` (ignored by an unconditioned generator). With the onset
    /// head the event is the most likely lateral one if above the threshold (`onsetThreshold`,
    /// 0.5 by default; [`Agent::actions_drawn`] draws it).
    pub fn actions(&self, s: &[f32], labels: &[usize]) -> Vec<f32> {
        self.actions_drawn(s, labels, None)
    }

    /// [`Agent::actions`], with the onset head's events drawn by the uniforms `u` (one per
    /// state) unless the config thresholds them (`onsetThreshold`): the deployment's default.
    pub fn actions_drawn(&self, s: &[f32], labels: &[usize], u: Option<&[f32]>) -> Vec<f32> {
        let allowed = self.allowed(s, labels);
        self.raw_actions(s, &self.means(s, labels), &allowed, u)
    }

    /// This agent with the onset head's event deployed by `threshold` (`None` draws it from the
    /// seeded stream; `Some(t)`, 0 < t < 1, begins a change once its probability passes t): a
    /// deployment choice, tuned on validation, that overrides the model file's `onsetThreshold`.
    ///
    /// # Errors
    /// [`Error::Config`] for a threshold outside (0, 1), or on a generator without the onset head.
    pub fn with_onset_threshold(mut self, threshold: Option<f64>) -> Result<Self> {
        if let Some(t) = threshold {
            if !(t.is_finite() && t > 0.0 && t < 1.0) {
                return Err(Error::config(
                    "onsetThreshold",
                    format!("must be in (0, 1), got {t}"),
                ));
            }
            if !self.has_onset() {
                return Err(Error::config(
                    "onsetThreshold",
                    "needs a generator with the onset head (this model has none: train it with --onset)",
                ));
            }
        }
        self.onset_threshold = threshold.map(|t| t as f32);
        Ok(self)
    }

    /// Whether the generator has the onset head.
    pub fn has_onset(&self) -> bool {
        self.spec.head == Head::GaussianOnset
    }

    /// With the onset head, the events each normalised state allows the generator under
    /// `labels` (`n x 2`; see [`TaskSpec::onset_mask`]); empty otherwise.
    pub fn allowed(&self, s: &[f32], labels: &[usize]) -> Vec<f32> {
        if !self.has_onset() {
            return Vec::new();
        }
        let labels: Vec<Option<usize>> = labels
            .iter()
            .map(|&c| self.conditioned.then_some(c))
            .collect();
        super::onset::allowed(&self.spec, &self.norm, s, &labels)
    }

    /// With the onset head, the event's probabilities (none, left, right; `n x 3`) of normalised
    /// states under `labels`; empty otherwise.
    pub fn onset_probabilities(&self, s: &[f32], labels: &[usize]) -> Vec<f32> {
        if !self.has_onset() {
            return Vec::new();
        }
        let allowed = self.allowed(s, labels);
        super::onset::probabilities(&self.means(s, labels), &allowed, self.spec.gaussian_dims())
    }

    /// The generator's outputs (its means in the network's action scale, then the onset head's
    /// logits; `n x actions`) of normalised states under `labels` (ignored by an unconditioned
    /// generator).
    pub fn means(&self, s: &[f32], labels: &[usize]) -> Vec<f32> {
        let blind;
        let labels = if self.conditioned {
            labels
        } else {
            blind = vec![0; labels.len()];
            &blind
        };
        let (sd, k) = (self.spec.state_size, self.spec.labels);
        values(self.policy.forward(
            matrix(s, sd, &self.dev),
            matrix(&onehot(labels, k), k, &self.dev),
        ))
    }

    /// Actions drawn from the generator's Gaussian policy (raw, clipped; `n x actions`) for
    /// normalised states under `labels`, from standard normal `noise` (`n x actions`): the mean
    /// plus the policy's standard deviation times the noise, in the network's action scale.
    ///
    /// # Errors
    /// [`Error::Config`] on a discrete (categorical or flag) task, whose policy is not Gaussian.
    pub fn sampled_actions(
        &self,
        s: &[f32],
        labels: &[usize],
        noise: &[f32],
        u: Option<&[f32]>,
    ) -> Result<Vec<f32>> {
        if self.spec.discrete() {
            return Err(Error::config(
                "sampleActions",
                "draws from a Gaussian policy (driving); a Mini-RTS policy plays its most likely action",
            ));
        }
        let ad = self.spec.action_size;
        let mean = self.means(s, labels);
        if noise.len() != mean.len() {
            return Err(Error::data(
                DataFault::Shape,
                format!(
                    "noise must have {} values (one per action of each state), got {}",
                    mean.len(),
                    noise.len()
                ),
            ));
        }
        let std: Vec<f32> = values(self.policy.log_std.val())
            .iter()
            .map(|l| l.exp())
            .collect();
        let gd = self.spec.gaussian_dims();
        let drawn: Vec<f32> = mean
            .iter()
            .zip(noise)
            .enumerate()
            .map(|(i, (&m, &z))| if i % ad < gd { m + std[i % ad] * z } else { m })
            .collect();
        Ok(self.raw_actions(s, &drawn, &self.allowed(s, labels), u))
    }

    /// Raw actions from the generator's outputs (`n x actions`): means clipped to the action
    /// range; on a categorical task the one-hot of each row's most likely choice (greedy, as ELF
    /// evaluates); on a flag task every flag more likely on than off (logit above 0); with the
    /// onset head the event under `allowed`, drawn by `u` or thresholded ([`Agent::actions`]),
    /// and 0 on the steering the lane-change primitive drives at the normalised states `s`.
    fn raw_actions(&self, s: &[f32], out: &[f32], allowed: &[f32], u: Option<&[f32]>) -> Vec<f32> {
        let ad = self.spec.action_size;
        match self.spec.head {
            Head::Categorical => {
                return out
                    .chunks(ad)
                    .flat_map(|row| self.spec.one_hot(argmax(row)))
                    .collect()
            }
            Head::Flags => return out.iter().map(|&z| f32::from(u8::from(z > 0.0))).collect(),
            Head::GaussianOnset => {
                let draw = u.filter(|_| self.onset_threshold.is_none());
                let threshold = self.onset_threshold.unwrap_or(0.5);
                let mut a = super::onset::deployed(&self.spec, out, allowed, draw, threshold);
                self.leave_to_primitive(s, &mut a);
                return a;
            }
            Head::Gaussian => {}
        }
        out.iter()
            .enumerate()
            .map(|(i, &m)| self.spec.raw_action(i % ad, m))
            .collect()
    }

    /// Set to 0 the steering of raw actions `a` (`n x actions`) at the normalised states `s` where
    /// the lane-change primitive steers (as the task records it; the environment steers there).
    pub(super) fn leave_to_primitive(&self, s: &[f32], a: &mut [f32]) {
        if !self.spec.primitive {
            return;
        }
        let Some(k) = self.spec.phase_index() else {
            return;
        };
        let (sd, ad) = (self.spec.state_size, self.spec.action_size);
        let (mean, std) = (self.norm.mean[k], self.norm.std[k]);
        for (row, act) in s.chunks(sd).zip(a.chunks_mut(ad)) {
            // the raw phase, un-normalised: the primitive steers while it is on
            if row[k] * std + mean > 0.5 {
                act[crate::task::PRIMITIVE_DIM] = 0.0;
            }
        }
    }
}

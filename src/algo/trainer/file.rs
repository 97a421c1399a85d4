//! A trainer saved and restored: its model file ([`checkpoint`]), from which training resumes
//! exactly where it stopped.

use super::Trainer;
use crate::algo::checkpoint::{self, Header, ModelFile, RngState};
use crate::data::Split;
use crate::error::{Error, ModelFault, Result};
use crate::nn::Compute;
use crate::task::Task;

impl<T: Task> Trainer<T> {
    /// The model file (see [`checkpoint`]): config, normaliser, the four networks, their Adam
    /// moments and the sampling RNG's position, so that training resumed after
    /// [`load`](Self::load) continues exactly as if it had not stopped.
    ///
    /// # Errors
    /// [`Error::Model`] of kind `Encode` if burn cannot serialise a network or optimiser.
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
            selector_temperature: self.selector_temperature(),
        };
        checkpoint::save(header, &self.nets, &self.opts)
    }

    /// A trainer restored from a model file for `task`; the file must have been trained on the
    /// same task and expert data; its networks on the CPU.
    ///
    /// # Errors
    /// As [`Trainer::load_on`].
    pub fn load(task: T, bytes: &[u8]) -> Result<Self> {
        Self::load_on(task, bytes, Compute::Cpu)
    }

    /// [`Trainer::load`] with the networks on `compute`: a model trained on one backend resumes
    /// on either.
    ///
    /// # Errors
    /// [`Error::Model`]: `Corrupt`, `Version` or `Invalid` as [`crate::algo::Agent::from_model_file`],
    /// `Mismatch` for a file trained on another task, state layout, network or expert data.
    pub fn load_on(task: T, bytes: &[u8], compute: Compute) -> Result<Self> {
        let file = ModelFile::read(bytes)?;
        let h = &file.header;
        let spec = task.spec();
        if h.spec != spec {
            return Err(Error::model(ModelFault::Mismatch, format!(
                "the model was trained on task `{}` with {} state features and {} actions; this task is `{}` with {} and {}",
                h.spec.name, h.spec.state_size, h.spec.action_size, spec.name, spec.state_size, spec.action_size
            )));
        }
        let fp = task.fingerprint();
        if h.fingerprint != fp {
            return Err(Error::model(
                ModelFault::Mismatch,
                format!(
                    "the model was trained on expert data {}, these demonstrations are {fp}",
                    h.fingerprint
                ),
            ));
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

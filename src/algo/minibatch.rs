//! The one minibatch loop and Adam step every supervised update goes through: the warm start, the
//! value net, the discriminator and the selector.

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::Tensor;
use rand::seq::SliceRandom;

use super::samples::finite;
use crate::error::Result;
use crate::nn::host::scalar;
use crate::sim::SimRng;

/// Call `f(epoch, indices, rng)` for shuffled minibatches of at most `size` of the `n` sample
/// indices, `epochs` times over. One order is shuffled again at each epoch (not rebuilt), so a
/// run's batches depend only on the RNG's position.
pub fn minibatches(
    rng: &mut SimRng,
    n: usize,
    epochs: usize,
    size: usize,
    mut f: impl FnMut(usize, &[usize], &mut SimRng) -> Result<()>,
) -> Result<()> {
    let mut order: Vec<usize> = (0..n).collect();
    for epoch in 0..epochs {
        order.shuffle(rng);
        for chunk in order.chunks(size) {
            f(epoch, chunk, rng)?;
        }
    }
    Ok(())
}

/// One optimiser step of `module` down the gradient of `loss`, after checking that the loss is
/// finite (the error names `what` and the 0-based `iteration`); returns the loss.
pub fn descend<M: Module>(
    opt: &mut ModuleOptimizer,
    lr: f64,
    module: &mut M,
    loss: Tensor<1>,
    what: &str,
    iteration: usize,
) -> Result<f64> {
    let l = finite(scalar(loss.clone().detach()), what, iteration)?;
    let g = GradientsParams::from_grads(loss.backward(), module);
    *module = opt.step(lr, module.clone(), g);
    Ok(l)
}

/// A running mean.
#[derive(Clone, Copy, Debug, Default)]
pub struct Mean {
    sum: f64,
    count: usize,
}

impl Mean {
    /// Add a value.
    pub fn add(&mut self, v: f64) {
        self.sum += v;
        self.count += 1;
    }
    /// The mean so far (0 with no value).
    pub fn get(&self) -> f64 {
        self.sum / self.count.max(1) as f64
    }
}

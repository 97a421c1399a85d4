//! Supervised skill classification: a selector C(c | s, a_prev) trained by cross entropy on expert
//! demonstrations alone. This is CGAIL's fixed classifier and the R_E term of Triple-GAIL.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::activation::log_softmax;
use burn::tensor::Device;
use rand::seq::SliceRandom;
use rand::SeedableRng;

use crate::data::{DemoSet, Split};
use crate::nn::host::matrix;
use crate::nn::net::{ConditionedNet, NetShape};
use crate::sim::SimRng;

/// Scale of the previous action fed to the selector: acceleration / 3 m/s^2, steering / 0.02 rad.
pub const ACTION_SCALE: [f32; 2] = [1.0 / 3.0, 1.0 / 0.02];

/// Per-step (observation, previous action, label) of the demonstrations of `split`.
pub fn selector_batch(set: &DemoSet, split: Split) -> (Vec<f32>, Vec<f32>, Vec<usize>) {
    let n = set.obs_size();
    let (mut obs, mut prev, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    for d in set.demos.iter().filter(|d| d.split == split) {
        for t in 0..d.frames as usize {
            obs.extend_from_slice(&d.obs[t * n..(t + 1) * n]);
            if t == 0 {
                prev.extend_from_slice(&[0.0, 0.0]);
            } else {
                prev.push(d.actions[2 * (t - 1)] * ACTION_SCALE[0]);
                prev.push(d.actions[2 * (t - 1) + 1] * ACTION_SCALE[1]);
            }
            labels.push(d.skill.index());
        }
    }
    (obs, prev, labels)
}

/// Per-step accuracy of `net` on `(obs, prev, labels)`.
pub fn accuracy(
    net: &ConditionedNet,
    obs: &[f32],
    prev: &[f32],
    labels: &[usize],
    obs_size: usize,
    device: &Device,
) -> f64 {
    let logits = net.forward(matrix(obs, obs_size, device), matrix(prev, 2, device));
    let v: Vec<f32> = logits.into_data().try_to_vec::<f32>().expect("f32 logits");
    let hits = v
        .chunks(3)
        .zip(labels)
        .filter(|(row, &l)| {
            let best = (0..3)
                .max_by(|&a, &b| row[a].total_cmp(&row[b]))
                .expect("3 logits");
            best == l
        })
        .count();
    hits as f64 / labels.len().max(1) as f64
}

/// Train a selector by cross entropy on the training demonstrations; returns it with its per-step
/// accuracy on the test demonstrations.
pub fn train_selector(
    set: &DemoSet,
    shape: &NetShape,
    epochs: usize,
    seed: u64,
) -> (ConditionedNet, f64) {
    let device = Device::default().autodiff();
    device.seed(seed);
    let n = set.obs_size();
    let mut net = ConditionedNet::new(shape, n, 2, 3, &device);
    let mut optim = AdamConfig::new().init();
    let (obs, prev, labels) = selector_batch(set, Split::Train);
    let mut order: Vec<usize> = (0..labels.len()).collect();
    let mut rng = SimRng::seed_from_u64(seed);
    let batch = 256;
    for _ in 0..epochs {
        order.shuffle(&mut rng);
        for chunk in order.chunks(batch) {
            let mut bo = Vec::with_capacity(chunk.len() * n);
            let mut bp = Vec::with_capacity(chunk.len() * 2);
            let mut onehot = vec![0f32; chunk.len() * 3];
            for (k, &i) in chunk.iter().enumerate() {
                bo.extend_from_slice(&obs[i * n..(i + 1) * n]);
                bp.extend_from_slice(&prev[2 * i..2 * i + 2]);
                onehot[3 * k + labels[i]] = 1.0;
            }
            let logits = net.forward(matrix(&bo, n, &device), matrix(&bp, 2, &device));
            let loss = (log_softmax(logits, 1) * matrix(&onehot, 3, &device))
                .sum_dim(1)
                .mean()
                .neg();
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(1e-3, net, grads);
        }
    }
    let (to, tp, tl) = selector_batch(set, Split::Test);
    let inner = net.valid();
    let acc = accuracy(&inner, &to, &tp, &tl, n, &inner_device(&device));
    (net, acc)
}

fn inner_device(d: &Device) -> Device {
    d.clone().inner()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::{generate, SyntheticConfig};

    #[test]
    fn supervised_selector_beats_chance_on_held_out_demos() {
        let set = generate(&SyntheticConfig::default(), &mut |_, _| {}).unwrap();
        let (_, acc) = train_selector(&set, &NetShape::quick(), 8, 1);
        eprintln!("held-out selection accuracy of the supervised selector: {acc:.3}");
        assert!(acc > 0.6, "accuracy {acc}");
    }
}

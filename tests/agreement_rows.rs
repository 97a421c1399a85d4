//! Shared by `tests/agreement.rs` (native) and `tests/node.rs` (wasm): the pretrained model's
//! selector probabilities and actions on the first 20 states of the first 5 test demonstrations.

use std::sync::Arc;

use triple_gail::algo::Agent;
use triple_gail::data::synthetic::{generate, SyntheticConfig};
use triple_gail::data::Split;
use triple_gail::task::{HighwayTask, Task};

/// The fixture both builds must reproduce within [`TOLERANCE`].
pub const FIXTURE: &str = include_str!("fixtures/pretrained-decisions.json");
/// Largest difference allowed between the builds. The fixture holds within it on every CPU path
/// the project runs on: native x86-64 with AVX-512 and with AVX2 only, and wasm's simd128
/// kernels (measured differences below 1e-6). Inference only: no training amplifies them.
pub const TOLERANCE: f32 = 1e-5;

/// `(probabilities, actions)`: 3 and 2 values per row, 100 rows.
pub fn decisions() -> (Vec<f32>, Vec<f32>) {
    let agent =
        Agent::from_model_file(include_bytes!("../www/models/triple-gail-web.bin")).unwrap();
    let set = generate(&SyntheticConfig::default(), &mut |_, _| {}).unwrap();
    let task = HighwayTask::new(Arc::new(set)).unwrap();
    let spec = task.spec();
    let e = task.expert(Split::Test);
    let eps: Vec<usize> = task.episodes(Split::Test).into_iter().take(5).collect();
    let (mut states, mut prev) = (Vec::new(), Vec::new());
    for &ep in &eps {
        let rows: Vec<usize> = (0..e.len())
            .filter(|&r| e.episode[r] == ep)
            .take(20)
            .collect();
        for r in rows {
            states.extend_from_slice(&e.states[r * spec.state_size..(r + 1) * spec.state_size]);
            prev.extend_from_slice(
                &e.prev_actions[r * spec.action_size..(r + 1) * spec.action_size],
            );
        }
    }
    let s = agent.normalise(&states);
    let p = agent.probabilities(&s, &prev);
    let labels: Vec<usize> = p
        .chunks(spec.labels)
        .map(|row| (0..row.len()).fold(0, |b, i| if row[i] > row[b] { i } else { b }))
        .collect();
    (p, agent.actions(&s, &labels))
}

/// The fixture's `(probabilities, actions)`.
pub fn fixture() -> (Vec<f32>, Vec<f32>) {
    let v: serde_json::Value = serde_json::from_str(FIXTURE).unwrap();
    let f = |k: &str| -> Vec<f32> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect()
    };
    (f("probabilities"), f("actions"))
}

/// Largest absolute difference between two equally long vectors.
pub fn max_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

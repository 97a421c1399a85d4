//! Tests of the learning algorithms on tiny problems and on the I-80 benchmark.

use std::sync::{Arc, Mutex, OnceLock};

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::Device;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

use super::checkpoint;
use super::config::{Preset, TrainConfig};
use super::selector::{selector_loss, SelectorInputs};
use super::surrogate::{PolicyBatch, PolicyData};
use super::trainer::Trainer;
use super::trpo::{fisher_vector_product, trpo_step, TrpoParams};
use crate::data::synthetic::{generate, SyntheticConfig};
use crate::data::{DemoSet, Split};
use crate::error::{DataFault, Error, ModelFault};
use crate::nn::flat;
use crate::nn::host::{matrix, scalar};
use crate::nn::{ConditionedNet, DiscShape, Discriminator, GaussianPolicy, NetShape};
use crate::sim::SimRng;
use crate::task::line::LineTask;
use crate::task::{Head, HighwayTask, Task, TaskSpec};

/// burn's seed is global: tests that depend on it take this lock.
pub(crate) fn burn_lock() -> std::sync::MutexGuard<'static, ()> {
    static L: Mutex<()> = Mutex::new(());
    L.lock().unwrap_or_else(|e| e.into_inner())
}

/// Seeds of the learning tests. A learning test runs on several seeds and checks a majority and a
/// mean, never one seed: AVX-512, AVX2, aarch64 and wasm round the same sums differently, and a
/// short training run turns the last bit into a different model (as on the AVX2 machine whose
/// seed-1 ablation learned one direction only).
pub(crate) const LEARNING_SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// How many of `xs` pass `ok`, and whether that is a strict majority.
pub(crate) fn majority<T>(xs: &[T], ok: impl Fn(&T) -> bool) -> (usize, bool) {
    let n = xs.iter().filter(|x| ok(x)).count();
    (n, 2 * n > xs.len())
}

/// The mean of `f` over `xs`.
pub(crate) fn mean_of<T>(xs: &[T], f: impl Fn(&T) -> f64) -> f64 {
    xs.iter().map(f).sum::<f64>() / xs.len().max(1) as f64
}

pub(crate) fn benchmark() -> Arc<DemoSet> {
    static SET: OnceLock<Arc<DemoSet>> = OnceLock::new();
    SET.get_or_init(|| Arc::new(generate(&SyntheticConfig::default(), &mut |_, _| {}).unwrap()))
        .clone()
}

fn tiny() -> NetShape {
    NetShape {
        input: [8, 8],
        condition: 4,
        joint: [8, 6],
    }
}

fn randn(rng: &mut SimRng, n: usize) -> Vec<f32> {
    (0..n)
        .map(|_| rng.sample::<f32, _>(StandardNormal))
        .collect()
}

fn onehots(rng: &mut SimRng, n: usize, k: usize) -> Vec<f32> {
    let mut v = vec![0f32; n * k];
    for i in 0..n {
        v[i * k + rng.random_range(0..k)] = 1.0;
    }
    v
}

/// A random policy and batch: Gaussian over 2 dimensions, categorical over 4 choices with
/// one-hot actions, 4 Bernoulli flags with random 0/1 actions, or the onset head's Gaussian over
/// 2 dimensions and an event (none, left, right) under random masks that allow it.
fn policy_batch(seed: u64, n: usize, head: Head) -> (GaussianPolicy, PolicyBatch, Device) {
    let dev = Device::flex().autodiff();
    dev.seed(seed);
    let mut rng = SimRng::seed_from_u64(seed);
    let ad = if head == Head::Gaussian { 2 } else { 4 };
    let policy = GaussianPolicy::new(&tiny(), 3, 3, ad, -0.5, &dev);
    let data = PolicyData {
        s: randn(&mut rng, n * 3),
        c: onehots(&mut rng, n, 3),
        a: match head {
            Head::Categorical => onehots(&mut rng, n, ad),
            Head::Flags => (0..n * ad)
                .map(|_| f32::from(u8::from(rng.random_bool(0.4))))
                .collect(),
            Head::Gaussian => randn(&mut rng, n * ad),
            Head::GaussianOnset => (0..n)
                .flat_map(|_| {
                    let e = rng.random_range(0..3);
                    let [x, y]: [f32; 2] = [rng.sample(StandardNormal), rng.sample(StandardNormal)];
                    [
                        x,
                        y,
                        f32::from(u8::from(e == 1)),
                        f32::from(u8::from(e == 2)),
                    ]
                })
                .collect(),
        },
        adv: randn(&mut rng, n),
        allowed: Vec::new(),
        gauss_weights: Vec::new(),
    };
    // the onset head: every taken event allowed, the other lateral one at random
    let mut data = data;
    if head == Head::GaussianOnset {
        data.allowed = data
            .a
            .chunks(4)
            .flat_map(|a| {
                let r: bool = rng.random_bool(0.5);
                [
                    f32::from(u8::from(a[2] > 0.5 || (a[3] < 0.5 && r))),
                    f32::from(u8::from(a[3] > 0.5 || (a[2] < 0.5 && !r))),
                ]
            })
            .collect();
    }
    let batch = PolicyBatch::new(&data, (3, 3, head), &policy, &dev);
    (policy, batch, dev)
}

/// The four policy heads.
const HEADS: [Head; 4] = [
    Head::Gaussian,
    Head::Categorical,
    Head::Flags,
    Head::GaussianOnset,
];

#[test]
fn fisher_vector_product_matches_the_hessian_of_the_kl() {
    let _g = burn_lock();
    for head in HEADS {
        let (policy, batch, _) = policy_batch(3, 16, head);
        let theta = flat::params(&policy);
        let m = policy.log_std.val().dims()[0];
        let net = theta.len() - m;
        let mut rng = SimRng::seed_from_u64(9);
        let v = randn(&mut rng, theta.len());
        let fv = fisher_vector_product(&policy, &batch, &v, 0.0);
        // Hessian-vector product of KL(old || theta) at theta_old by central differences of its
        // autodiff gradient.
        let grad_at = |h: f32| {
            let moved: Vec<f32> = theta.iter().zip(&v).map(|(t, x)| t + h * x).collect();
            let p = flat::assign(policy.clone(), &moved);
            let g = GradientsParams::from_grads(batch.kl(&p).backward(), &p);
            flat::grads(&p, &g)
        };
        let h = 1e-3;
        let (gp, gm) = (grad_at(h), grad_at(-h));
        let hv: Vec<f32> = gp
            .iter()
            .zip(&gm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect();
        let err: f64 = fv[..net]
            .iter()
            .zip(&hv[..net])
            .map(|(a, b)| ((a - b) as f64).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm: f64 = hv[..net]
            .iter()
            .map(|x| (*x as f64).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(norm > 1e-3, "a meaningful Hessian-vector product ({norm})");
        assert!(
            err / norm < 0.03,
            "{head:?}: relative error {} (|Hv| {norm})",
            err / norm
        );
        for k in net..theta.len() {
            // the log-std block is exactly 2 v (for the categorical and flag policies it is
            // unused: its Hessian is 0 and 2 v keeps the system positive definite; the onset
            // head uses the first two of its four)
            assert!((fv[k] - 2.0 * v[k]).abs() < 1e-5);
            let used = match head {
                Head::Gaussian => true,
                Head::GaussianOnset => k - net < 2,
                Head::Categorical | Head::Flags => false,
            };
            let want = if used { 2.0 * v[k] } else { 0.0 };
            assert!(
                (hv[k] - want).abs() < 2e-2 * (1.0 + v[k].abs()),
                "{} vs {}",
                hv[k],
                v[k]
            );
        }
    }
}

#[test]
fn trpo_steps_stay_inside_the_trust_region_and_improve_the_surrogate() {
    let _g = burn_lock();
    for (seed, max_kl, head) in [
        (1, 0.01, Head::Gaussian),
        (2, 0.05, Head::Gaussian),
        (4, 0.001, Head::Gaussian),
        (1, 0.01, Head::Categorical),
        (2, 0.05, Head::Categorical),
        (1, 0.01, Head::Flags),
        (2, 0.05, Head::Flags),
    ] {
        let (policy, batch, _) = policy_batch(seed, 64, head);
        let before = batch.surrogate(&policy.valid(), 0.0);
        let p = TrpoParams {
            max_kl,
            cg_iters: 10,
            damping: 0.1,
            backtracks: 10,
            kl_tolerance: 1.5,
            entropy_weight: 0.0,
            fisher_subsample: 1,
        };
        let (new, step) = trpo_step(policy, &batch, &p).unwrap();
        assert!(
            step.accepted,
            "seed {seed}: a step is found on a random surrogate"
        );
        let kl = scalar(batch.kl(&new.valid()));
        assert!(
            kl <= 1.5 * max_kl + 1e-6,
            "seed {seed}: KL {kl} > 1.5 x {max_kl}"
        );
        assert!(
            kl > 0.05 * max_kl,
            "seed {seed}: the step uses the region (KL {kl})"
        );
        let after = scalar(batch.surrogate(&new.valid(), 0.0));
        assert!(after > scalar(before), "seed {seed}: surrogate improves");
        assert!((step.kl - kl).abs() < 1e-5);
    }
}

/// A spec of 4 state values, 2 actions and 3 labels whose selector reads `selector_inputs`.
fn small_spec(selector_inputs: Option<Vec<usize>>) -> TaskSpec {
    TaskSpec {
        name: "t".into(),
        state_size: 4,
        action_size: 2,
        labels: 3,
        action_scale: vec![1.0; 2],
        action_range: vec![[-1.0, 1.0]; 2],
        head: Head::Gaussian,
        primitive: false,
        selector_inputs,
    }
}

#[test]
fn selector_gradient_matches_finite_differences_and_includes_the_adversarial_term() {
    let _g = burn_lock();
    let dev = Device::flex().autodiff();
    dev.seed(5);
    let mut rng = SimRng::seed_from_u64(5);
    let sel = ConditionedNet::new(&tiny(), 4, 2, 3, &dev);
    let (n, m) = (12, 10);
    let inputs = |d: &Device, rng: &mut SimRng| SelectorInputs {
        gen_s: matrix(&randn(rng, n * 4), 4, d),
        gen_prev: matrix(&randn(rng, n * 2), 2, d),
        gen_log_d: matrix(
            &randn(rng, n * 3)
                .iter()
                .map(|x| -x.abs())
                .collect::<Vec<f32>>(),
            3,
            d,
        ),
        gen_c: matrix(&onehots(rng, n, 3), 3, d),
        exp_s: matrix(&randn(rng, m * 4), 4, d),
        exp_prev: matrix(&randn(rng, m * 2), 2, d),
        exp_c: matrix(&onehots(rng, m, 3), 3, d),
    };
    let x = inputs(&dev, &mut rng);
    let spec = small_spec(None);
    let (omega, le, lg) = (0.5, 1.0, 0.3);
    let loss = selector_loss(&sel, &spec, &x, omega, le, lg).loss;
    let g = flat::grads(&sel, &GradientsParams::from_grads(loss.backward(), &sel));
    let theta = flat::params(&sel);
    let at = |th: &[f32]| {
        scalar(selector_loss(&flat::assign(sel.clone(), th), &spec, &x, omega, le, lg).loss)
    };
    let h = 1e-3f32;
    for _ in 0..12 {
        let k = rng.random_range(0..theta.len());
        let (mut p, mut q) = (theta.clone(), theta.clone());
        p[k] += h;
        q[k] -= h;
        let fd = (at(&p) - at(&q)) / (2.0 * h as f64);
        assert!(
            (fd - g[k] as f64).abs() < 1e-3 + 0.05 * fd.abs(),
            "param {k}: autodiff {} vs fd {fd}",
            g[k]
        );
    }
    // With both cross-entropy weights at zero the gradient is the adversarial term's alone:
    // it must reach the selector (the public implementation detached it).
    let adv_only = selector_loss(&sel, &spec, &x, omega, 0.0, 0.0).loss;
    let g = flat::grads(
        &sel,
        &GradientsParams::from_grads(adv_only.backward(), &sel),
    );
    assert!(
        flat::dot(&g, &g) > 1e-8,
        "the adversarial term has a gradient"
    );
}

#[test]
fn a_masked_selector_reads_only_its_inputs_and_no_previous_action() {
    let _g = burn_lock();
    let dev = Device::flex();
    dev.seed(6);
    let mut rng = SimRng::seed_from_u64(6);
    let sel = ConditionedNet::new(&tiny(), 4, 2, 3, &dev);
    let spec = small_spec(Some(vec![0, 2]));
    let (s, prev) = (randn(&mut rng, 4), randn(&mut rng, 2));
    let p = |s: &[f32], prev: &[f32]| super::selector::probabilities(&sel, s, prev, &spec, &dev);
    let base = p(&s, &prev);
    // the masked-out state values and the previous action change nothing
    let mut other = s.clone();
    other[1] += 3.0;
    other[3] -= 2.0;
    assert_eq!(p(&other, &[5.0, -5.0]), base);
    // a value it reads does (for some change: a tiny network's units can be dead at one)
    let moved = [(0, 2.0), (0, -2.0), (2, 2.0), (2, -2.0)]
        .iter()
        .any(|&(i, d)| {
            let mut read = s.clone();
            read[i] += d;
            p(&read, &prev) != base
        });
    assert!(moved, "the selector reads state values 0 and 2");
    // the paper's selector reads everything
    let paper = TaskSpec {
        selector_inputs: None,
        ..spec.clone()
    };
    let q = |s: &[f32], prev: &[f32]| super::selector::probabilities(&sel, s, prev, &paper, &dev);
    assert_ne!(q(&s, &[5.0, -5.0]), q(&s, &prev));
    // a model file keeps the inputs; one without them reads as the paper's
    let json = serde_json::to_string(&spec).unwrap();
    assert_eq!(serde_json::from_str::<TaskSpec>(&json).unwrap(), spec);
    let json = serde_json::to_string(&paper).unwrap();
    assert!(!json.contains("selectorInputs"), "{json}");
}

/// On three seeds, D learns to tell a label-dependent expert from random actions.
#[test]
fn discriminator_separates_expert_from_random_actions() {
    let _g = burn_lock();
    let accs: Vec<f64> = LEARNING_SEEDS[..3]
        .iter()
        .map(|&seed| discriminator_accuracy(seed))
        .collect();
    eprintln!("discriminator accuracy per seed: {accs:.3?}");
    let (n, most) = majority(&accs, |&a| a > 0.8);
    assert!(most, "above 0.8 on {n} of 3 seeds: {accs:?}");
    assert!(mean_of(&accs, |&a| a) > 0.8, "{accs:?}");
}

/// Held-out accuracy of a discriminator trained 300 steps on seed `seed`.
fn discriminator_accuracy(seed: u64) -> f64 {
    let dev = Device::flex().autodiff();
    dev.seed(seed + 1);
    let mut rng = SimRng::seed_from_u64(seed + 1);
    let mut d = Discriminator::new(
        &DiscShape {
            branch: 16,
            joint: [16, 8],
        },
        3,
        1,
        2,
        &dev,
    );
    let mut opt = burn::optim::AdamConfig::new().init();
    // expert: a = label ? -s0 : s0 ; generated: uniform random actions
    let sample = |rng: &mut SimRng, expert: bool, n: usize| {
        let s = randn(rng, n * 3);
        let c = onehots(rng, n, 2);
        let a: Vec<f32> = (0..n)
            .map(|i| {
                if expert {
                    if c[2 * i] > 0.5 {
                        s[3 * i]
                    } else {
                        -s[3 * i]
                    }
                } else {
                    rng.random_range(-2.0..2.0)
                }
            })
            .collect();
        (s, a, c)
    };
    use burn::tensor::activation::softplus;
    for _ in 0..300 {
        let (es, ea, ec) = sample(&mut rng, true, 64);
        let (gs, ga, gc) = sample(&mut rng, false, 64);
        let le = d.forward(
            matrix(&es, 3, &dev),
            matrix(&ea, 1, &dev),
            matrix(&ec, 2, &dev),
        );
        let lg = d.forward(
            matrix(&gs, 3, &dev),
            matrix(&ga, 1, &dev),
            matrix(&gc, 2, &dev),
        );
        let loss = softplus(le, 1.0).mean() + softplus(lg.neg(), 1.0).mean();
        let g = GradientsParams::from_grads(loss.backward(), &d);
        d = opt.step(3e-3, d, g);
    }
    let v = d.valid();
    let idev = dev.clone().inner();
    let (es, ea, ec) = sample(&mut rng, true, 500);
    let (gs, ga, gc) = sample(&mut rng, false, 500);
    let pe: Vec<f32> = v
        .forward(
            matrix(&es, 3, &idev),
            matrix(&ea, 1, &idev),
            matrix(&ec, 2, &idev),
        )
        .into_data()
        .try_to_vec()
        .unwrap();
    let pg: Vec<f32> = v
        .forward(
            matrix(&gs, 3, &idev),
            matrix(&ga, 1, &idev),
            matrix(&gc, 2, &idev),
        )
        .into_data()
        .try_to_vec()
        .unwrap();
    let right = pe.iter().filter(|l| **l < 0.0).count() + pg.iter().filter(|l| **l > 0.0).count();
    right as f64 / 1000.0
}

pub(crate) fn quick(over: serde_json::Value) -> TrainConfig {
    let mut v = serde_json::to_value(TrainConfig::preset(Preset::Quick)).unwrap();
    for (k, x) in over.as_object().unwrap() {
        v[k] = x.clone();
    }
    TrainConfig::from_json(v).unwrap()
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let _g = burn_lock();
    let task = HighwayTask::new(benchmark()).unwrap();
    let e = task.expert(Split::Test);
    let run = || {
        let mut t = Trainer::new(
            task.clone(),
            quick(serde_json::json!({"bcEpochs": 1, "episodesPerIteration": 6})),
        )
        .unwrap();
        let m = t.iterate().unwrap().without_timings();
        let acts: Vec<_> = (0..50)
            .map(|i| {
                t.agent()
                    .act(
                        &e.states[i * 43..(i + 1) * 43],
                        &e.prev_actions[2 * i..2 * i + 2],
                        None,
                    )
                    .unwrap()
            })
            .collect();
        (m, acts)
    };
    let (a, xa) = run();
    let (b, xb) = run();
    assert_eq!(a, b);
    assert!(xa == xb, "identical decisions");
}

#[test]
fn the_two_lane_schedule_does_not_change_what_is_learned() {
    let _g = burn_lock();
    let task = HighwayTask::new(benchmark()).unwrap();
    let config = quick(serde_json::json!({"bcEpochs": 1, "episodesPerIteration": 5}));
    let run = |in_turn: bool| {
        let mut t = Trainer::new(task.clone(), config.clone()).unwrap();
        let mut go = || t.iterate().unwrap().without_timings();
        let ms: Vec<_> = (0..2)
            .map(|_| {
                if in_turn {
                    crate::algo::parallel::in_turn(&mut go)
                } else {
                    go()
                }
            })
            .collect();
        let e = task.expert(Split::Test);
        let act = t
            .agent()
            .act(&e.states[..43], &e.prev_actions[..2], None)
            .unwrap();
        (ms, act)
    };
    let (lanes, turn) = (run(false), run(true));
    assert!(lanes.0[1].selector_loss != 0.0, "the selector was trained");
    assert_eq!(lanes, turn, "two lanes and in turn learn the same");
}

/// Resumed from its model file a run continues exactly, also with absorbing states (whose D
/// has one more state input).
#[test]
fn training_resumed_from_a_model_file_continues_exactly() {
    let _g = burn_lock();
    let task = HighwayTask::new(benchmark()).unwrap();
    for absorbing in [false, true] {
        let config = quick(serde_json::json!({
            "bcEpochs": 1, "episodesPerIteration": 5, "absorbing": absorbing
        }));
        let mut a = Trainer::new(task.clone(), config.clone()).unwrap();
        a.iterate().unwrap();
        let ma = a.iterate().unwrap().without_timings();
        let mut b = Trainer::new(task.clone(), config).unwrap();
        b.iterate().unwrap();
        let mut b = Trainer::load(task.clone(), &b.save().unwrap()).unwrap();
        let mb = b.iterate().unwrap().without_timings();
        assert_eq!(
            ma, mb,
            "the resumed run's second iteration is the uninterrupted run's (absorbing {absorbing})"
        );
        let e = task.expert(Split::Test);
        for i in [3, 300] {
            let (s, p) = (
                &e.states[i * 43..(i + 1) * 43],
                &e.prev_actions[2 * i..2 * i + 2],
            );
            assert_eq!(
                a.agent().act(s, p, None).unwrap(),
                b.agent().act(s, p, None).unwrap()
            );
        }
    }
}

#[test]
fn save_load_round_trip_is_exact_and_corruption_is_refused() {
    let _g = burn_lock();
    let task = HighwayTask::new(benchmark()).unwrap();
    let mut t = Trainer::new(
        task.clone(),
        quick(serde_json::json!({"bcEpochs": 2, "episodesPerIteration": 6})),
    )
    .unwrap();
    t.iterate().unwrap();
    let bytes = t.save().unwrap();
    let u = Trainer::load(task.clone(), &bytes).unwrap();
    // save(load(f)) == f, section by section; the Adam sections hold the same state (the resume
    // test checks it), but burn writes their entries in hash-map order
    let again = u.save().unwrap();
    let (h1, s1) = checkpoint::decode(&bytes).unwrap();
    let (h2, s2) = checkpoint::decode(&again).unwrap();
    let strip = |mut h: checkpoint::Header| {
        h.sections.clear();
        h
    };
    assert_eq!(s1.len(), 8);
    assert_eq!(strip(h1), strip(h2));
    for ((n1, b1), (n2, b2)) in s1.iter().zip(&s2) {
        assert_eq!(n1, n2);
        if n1.ends_with(".adam") {
            assert!(b1.len() > 1000 && b2.len() > 1000, "{n1}");
        } else {
            assert!(b1 == b2, "section {n1} differs");
        }
    }
    assert_eq!(u.iteration(), 1);
    let e = task.expert(Split::Test);
    for i in [0, 17, 400] {
        let s = &e.states[i * 43..(i + 1) * 43];
        let p = &e.prev_actions[2 * i..2 * i + 2];
        assert_eq!(
            t.agent().act(s, p, None).unwrap(),
            u.agent().act(s, p, None).unwrap()
        );
    }
    let err = |b: &[u8]| match Trainer::load(task.clone(), b) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted a bad model file"),
    };
    assert!(err(&[]).contains("too short"));
    assert!(err(&bytes[..bytes.len() / 2]).contains("checksum"));
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 3] ^= 0x10;
    assert!(err(&flipped).contains("checksum"));
    let mut magic = bytes.clone();
    magic[0] = b'X';
    assert!(err(&magic).contains("magic"));
    // each refusal is of a kind a caller can match on
    let kind = |b: &[u8]| match Trainer::load(task.clone(), b) {
        Err(Error::Model { kind, file, .. }) => {
            assert_eq!(file, None, "the core names no file it did not read");
            kind
        }
        Err(e) => panic!("not a model error: {e}"),
        Ok(_) => panic!("accepted a bad model file"),
    };
    assert_eq!(kind(&flipped), ModelFault::Corrupt);
    assert_eq!(kind(&magic), ModelFault::Corrupt);
    let mut version = bytes.clone();
    version[8..12].copy_from_slice(&99u32.to_le_bytes());
    assert_eq!(kind(&version), ModelFault::Version);
    assert!(err(&version).contains("format version 99"));
    let named = Trainer::load(task.clone(), &version)
        .err()
        .unwrap()
        .in_model_file("runs/x/model.bin");
    assert!(
        named
            .to_string()
            .starts_with("invalid model file runs/x/model.bin: format version 99"),
        "{named}"
    );
    // a different dataset is refused by name
    let other = Arc::new(
        generate(
            &SyntheticConfig {
                seed: 2,
                per_skill: 6,
                validation_per_skill: 1,
                test_per_skill: 2,
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap(),
    );
    let other = HighwayTask::new(other).unwrap();
    assert!(matches!(
        Trainer::load(other.clone(), &bytes),
        Err(Error::Model {
            kind: ModelFault::Mismatch,
            ..
        })
    ));
    assert!(err_with(other, &bytes).contains("expert data"));
    // bad inputs to act
    let short = t.agent().act(&[0.0; 5], &[0.0; 2], None).unwrap_err();
    assert!(short.to_string().contains("43"));
    assert!(matches!(
        short,
        Error::Data {
            kind: DataFault::Shape,
            ..
        }
    ));
    let mut s = e.states[..43].to_vec();
    s[3] = f32::NAN;
    let nan = t.agent().act(&s, &[0.0; 2], None).unwrap_err();
    assert!(nan.to_string().contains("finite"));
    assert!(matches!(
        nan,
        Error::Data {
            kind: DataFault::NotFinite,
            ..
        }
    ));
}

fn err_with(task: HighwayTask, b: &[u8]) -> String {
    match Trainer::load(task, b) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted"),
    }
}

pub(crate) fn line_config() -> TrainConfig {
    let shape = NetShape {
        input: [16, 16],
        condition: 8,
        joint: [16, 8],
    };
    TrainConfig {
        generator: shape.clone(),
        selector: shape,
        discriminator: DiscShape {
            branch: 16,
            joint: [16, 8],
        },
        episodes_per_iteration: 9,
        minibatch: 32,
        bc_epochs: 300,
        ..TrainConfig::preset(Preset::Quick)
    }
}

/// The parameters of the four networks of a trainer, in order.
fn parameters<T: Task>(t: &Trainer<T>) -> [Vec<f32>; 4] {
    let n = t.nets();
    [
        flat::params(&n.policy),
        flat::params(&n.value),
        flat::params(&n.selector),
        flat::params(&n.disc),
    ]
}

#[test]
fn non_finite_states_stop_training_with_the_iteration_named() {
    let _g = burn_lock();
    // no warm start, so that the failing iteration is the first thing that could train
    let config = TrainConfig {
        bc_epochs: 0,
        selector_warm_epochs: 0,
        ..line_config()
    };
    let mut t = Trainer::new(LineTask { nan_after: Some(5) }, config.clone()).unwrap();
    let before = parameters(&t);
    match t.iterate() {
        Err(Error::Numeric {
            iteration: Some(1),
            what,
        }) => {
            assert!(what.contains("non-finite state"), "{what}");
            assert!(!what.contains("numerical failure"), "{what}");
        }
        other => panic!("expected a numerical error, got {other:?}"),
    }
    assert_eq!(t.iteration(), 0);
    assert!(
        parameters(&t) == before,
        "the networks are left as they were"
    );
    // the comparison can fail: the same iteration on clean states changes every network
    let mut clean = Trainer::new(LineTask { nan_after: None }, config).unwrap();
    assert!(parameters(&clean) == before, "same seed, same networks");
    clean.iterate().unwrap();
    let trained = parameters(&clean);
    for (k, (a, b)) in trained.iter().zip(&before).enumerate() {
        assert!(a != b, "network {k} is changed by a clean iteration");
    }
}

#[test]
fn ppo_is_an_alternative_optimiser_behind_the_same_interface() {
    let _g = burn_lock();
    for head in HEADS {
        let (policy, batch, _) = policy_batch(6, 64, head);
        let before = scalar(batch.surrogate(&policy.valid(), 0.0));
        let mut opt = burn::optim::AdamConfig::new().init();
        let p = super::ppo::PpoParams {
            clip: 0.2,
            epochs: 5,
            lr: 3e-3,
            minibatch: 16,
            entropy_weight: 0.01,
        };
        let mut rng = SimRng::seed_from_u64(1);
        let (new, step) = super::ppo::ppo_update(policy, &mut opt, &batch, &p, |o| {
            use rand::seq::SliceRandom;
            o.shuffle(&mut rng)
        })
        .unwrap();
        let after = scalar(batch.surrogate(&new.valid(), 0.0));
        assert!(after > before, "surrogate {before} -> {after}");
        assert!(step.kl > 0.0 && step.kl < 0.5, "{step:?}");
        assert!(step.entropy.is_finite() && step.entropy > 0.0, "{step:?}");
        match head {
            Head::Categorical => assert!(step.entropy <= (4f64).ln() + 1e-6, "{step:?}"),
            Head::Flags => assert!(step.entropy <= 4.0 * (2f64).ln() + 1e-6, "{step:?}"),
            Head::Gaussian | Head::GaussianOnset => {}
        }
    }
    // and the trainer runs with it
    let mut t = Trainer::new(
        LineTask { nan_after: None },
        TrainConfig {
            optimizer: super::config::PolicyOptimizer::Ppo,
            ..line_config()
        },
    )
    .unwrap();
    let m = t.iterate().unwrap();
    assert!(m.policy_kl.is_finite() && m.step_accepted == 1.0);
}

#[test]
fn a_uniform_draw_picks_the_choice_its_cumulative_probability_covers() {
    use super::samples::sample_choice;
    let p = [0.2, 0.5, 0.3];
    assert_eq!(sample_choice(&p, 0.0), 0);
    assert_eq!(sample_choice(&p, 0.19), 0);
    assert_eq!(sample_choice(&p, 0.21), 1);
    assert_eq!(sample_choice(&p, 0.69), 1);
    assert_eq!(sample_choice(&p, 0.71), 2);
    assert_eq!(
        sample_choice(&[0.5, 0.4999], 0.99995),
        1,
        "rounding: the last"
    );
}

#[test]
fn flag_log_probabilities_are_sums_of_bernoulli_terms() {
    let _g = burn_lock();
    let dev = Device::flex();
    let z = matrix(&[0.0, 3f32.ln(), -(3f32.ln()), 0.0], 2, &dev);
    let a = matrix(&[1.0, 0.0, 1.0, 1.0], 2, &dev);
    let lp = crate::nn::host::values(super::surrogate::flag_log_prob(z.clone(), a));
    // p = (0.5, 0.75): on, off -> ln 0.5 + ln 0.25; p = (0.25, 0.5): on, on -> ln 0.25 + ln 0.5
    let want = 0.5f32.ln() + 0.25f32.ln();
    assert!(
        (lp[0] - want).abs() < 1e-6 && (lp[1] - want).abs() < 1e-6,
        "{lp:?}"
    );
    let p = crate::nn::host::values(super::surrogate::flag_probabilities(z));
    assert!((p[1] - 0.75).abs() < 1e-6 && (p[2] - 0.25).abs() < 1e-6);
}

#[test]
fn a_spec_without_a_head_reads_the_old_discrete_flag() {
    let old = r#"{"name":"minirts","stateSize":806,"actionSize":9,"labels":2,
        "actionScale":[1,1,1,1,1,1,1,1,1],"actionRange":[[0,1],[0,1],[0,1],[0,1],[0,1],[0,1],[0,1],[0,1],[0,1]],
        "discrete":true}"#;
    let spec: TaskSpec = serde_json::from_str(old).unwrap();
    assert_eq!(spec.head, Head::Categorical);
    let driving = old.replace(r#""discrete":true"#, r#""discrete":false"#);
    assert_eq!(
        serde_json::from_str::<TaskSpec>(&driving).unwrap().head,
        Head::Gaussian
    );
    // a new file says its head, and reads back the same
    let flags = TaskSpec {
        head: Head::Flags,
        primitive: false,
        ..spec
    };
    let json = serde_json::to_string(&flags).unwrap();
    assert!(json.contains(r#""head":"flags""#), "{json}");
    assert_eq!(serde_json::from_str::<TaskSpec>(&json).unwrap(), flags);
}

/// The onset head's log-probability is the Gaussian's over its two dimensions plus the log of
/// the masked event's probability (with the lane-change primitive's weights, without the
/// steering's term where it weighs 0); its KL to itself is 0 and its entropy the two parts'.
#[test]
fn onset_log_probabilities_are_the_gaussian_and_the_masked_event() {
    let _g = burn_lock();
    let (policy, batch, _) = policy_batch(5, 12, Head::GaussianOnset);
    let p = policy.valid();
    let b = batch.inner();
    let out = crate::nn::host::values(p.forward(b.s.clone(), b.c.clone()));
    let lp =
        crate::nn::host::values(b.log_prob(&p, p.forward(b.s.clone(), b.c.clone()), b.a.clone()));
    let a = crate::nn::host::values(b.a.clone());
    let mask = crate::nn::host::values(b.onset.clone().unwrap().0);
    let ls = crate::nn::host::values(p.log_std.val());
    // the primitive steers every third row: its steering weighs 0 there
    let weights: Vec<f32> = (0..12)
        .flat_map(|i| [1.0, if i % 3 == 0 { 0.0 } else { 1.0 }])
        .collect();
    let mut weighted = batch.inner();
    weighted.gauss_weights = Some(crate::nn::host::matrix(&weights, 2, &b.s.device()));
    let lp_w = crate::nn::host::values(weighted.log_prob(
        &p,
        p.forward(b.s.clone(), b.c.clone()),
        b.a.clone(),
    ));
    for i in 0..12 {
        let row = &out[4 * i..4 * i + 4];
        let mut want = 0.0f64;
        let mut steer = 0.0f64;
        for d in 0..2 {
            let z = (a[4 * i + d] - row[d]) as f64 / (ls[d] as f64).exp();
            let term = -0.5 * z * z - ls[d] as f64 - 0.5 * (2.0 * std::f64::consts::PI).ln();
            want += term;
            steer = term;
        }
        let logits = [0.0, row[2] + mask[3 * i + 1], row[3] + mask[3 * i + 2]];
        let lse = logits.iter().map(|&x| (x as f64).exp()).sum::<f64>().ln();
        let e = if a[4 * i + 2] > 0.5 {
            1
        } else if a[4 * i + 3] > 0.5 {
            2
        } else {
            0
        };
        assert!(mask[3 * i + e] == 0.0, "the taken event is allowed");
        want += logits[e] as f64 - lse;
        assert!(
            (lp[i] as f64 - want).abs() < 1e-4,
            "row {i}: {} vs {want}",
            lp[i]
        );
        let want_w = want - if i % 3 == 0 { steer } else { 0.0 };
        assert!(
            (lp_w[i] as f64 - want_w).abs() < 1e-4,
            "row {i} weighted: {} vs {want_w}",
            lp_w[i]
        );
    }
    let kl = scalar(b.kl(&p));
    assert!(kl.abs() < 1e-6, "KL(old || old) = {kl}");
    let h = scalar(b.entropy_of(&p));
    let gauss = (ls[0] + ls[1]) as f64 + 2.0 * (0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln());
    assert!(
        h > gauss,
        "the event adds entropy: {h} against the Gaussian's {gauss}"
    );
}

/// The deployed selector is taken at the temperature that fits the validation demonstrations:
/// its negative log-likelihood there is no worse than at 1 (and better for the overconfident
/// selector a long warm start makes), its argmax is unchanged, and a model file's agent
/// deploys it at the same temperature as the trainer's.
#[test]
fn the_deployed_selector_is_calibrated_on_validation() {
    let _g = burn_lock();
    let task = LineTask::default();
    let mut config = line_config();
    config.selector_warm_epochs = 300;
    let mut t = Trainer::new(task.clone(), config.clone()).unwrap();
    t.iterate().unwrap();
    let temp = t.selector_temperature();
    assert!(temp.is_finite() && temp > 0.0 && temp != 1.0, "{temp}");
    let e = task.expert(Split::Validation);
    let (sd, ad) = (3, 1);
    let nll = |agent: &super::Agent| {
        let mut total = 0.0;
        for i in 0..e.len() {
            let s = agent.normalise(&e.states[i * sd..(i + 1) * sd]);
            let p = agent.probabilities(&s, &e.prev_actions[i * ad..(i + 1) * ad]);
            total -= (p[e.labels[i]] as f64).max(1e-12).ln();
        }
        total / e.len() as f64
    };
    let calibrated = t.agent();
    let mut raw_config = config;
    raw_config.calibrate_selector = false;
    let mut raw = Trainer::new(task.clone(), raw_config).unwrap();
    raw.iterate().unwrap();
    assert_eq!(raw.selector_temperature(), 1.0);
    let (a, b) = (nll(&calibrated), nll(&raw.agent()));
    eprintln!("temperature {temp:.3}: validation NLL {a:.4} against {b:.4} at 1");
    assert!(a <= b + 1e-9, "{a} against {b}");
    // the same argmax, and the model file deploys the same probabilities
    let file = super::Agent::from_model_file(&t.save().unwrap()).unwrap();
    for i in [0, 7, 30] {
        let (s, p) = (
            &e.states[i * sd..(i + 1) * sd],
            &e.prev_actions[i * ad..(i + 1) * ad],
        );
        let (x, y, z) = (
            calibrated.act(s, p, None).unwrap(),
            file.act(s, p, None).unwrap(),
            raw.agent().act(s, p, None).unwrap(),
        );
        assert_eq!(x.probabilities, y.probabilities);
        assert_eq!(x.label, z.label);
    }
}

/// The deployment's onset threshold can be overridden on a loaded agent (tuning on validation):
/// a threshold near 0 begins a change wherever the state allows one, one near 1 nowhere, and
/// drawing (no threshold) lies between; a threshold outside (0, 1) and a generator without the
/// onset head are refused with a message naming `onsetThreshold`.
#[test]
fn the_onset_threshold_override_fires_where_allowed_and_is_checked() {
    let _g = burn_lock();
    let set = crate::data::synthetic::small_intent_set(2);
    let plain = HighwayTask::new(set).unwrap();
    let task = plain.clone().with_onset().unwrap();
    let mut c = TrainConfig::preset(Preset::Quick);
    (c.algorithm, c.conditioned, c.generator, c.selector) =
        (super::Algorithm::Bc, Some(true), tiny(), tiny());
    let agent = Trainer::new(task.clone(), c.clone()).unwrap().agent();
    let e = task.expert(Split::Train);
    let (s, labels) = (&agent.normalise(&e.states), &e.labels);
    let events = |a: &[f32]| {
        a.chunks(task.spec().action_size)
            .filter(|r| r[2] + r[3] > 0.5)
            .count()
    };
    let allowed = agent
        .allowed(s, labels)
        .chunks(2)
        .filter(|r| r[0] + r[1] > 0.5)
        .count();
    assert!(allowed > 0, "some expert states allow a change");
    let u: Vec<f32> = (0..labels.len()).map(|i| (i % 97) as f32 / 97.0).collect();
    let drawn = events(&agent.actions_drawn(s, labels, Some(&u)));
    let low = agent.clone().with_onset_threshold(Some(1e-6)).unwrap();
    let high = agent.clone().with_onset_threshold(Some(0.999_999)).unwrap();
    // a threshold overrides the draw, whatever the uniforms
    assert_eq!(events(&low.actions_drawn(s, labels, Some(&u))), allowed);
    assert_eq!(events(&high.actions_drawn(s, labels, Some(&u))), 0);
    assert!(drawn > 0 && drawn < allowed, "drawn {drawn} of {allowed}");
    // back to drawing
    let again = low.with_onset_threshold(None).unwrap();
    assert_eq!(events(&again.actions_drawn(s, labels, Some(&u))), drawn);
    for bad in [0.0, 1.0, -0.5, f64::NAN] {
        let err = agent.clone().with_onset_threshold(Some(bad)).unwrap_err();
        assert!(err.to_string().contains("onsetThreshold"), "{err}");
    }
    let gaussian = Trainer::new(plain, c).unwrap().agent();
    let err = gaussian.with_onset_threshold(Some(0.1)).unwrap_err();
    assert!(err.to_string().contains("onset head"), "{err}");
}

/// The rollouts' lateral onset share (whether the generator begins the changes it is told along
/// its own trajectories) is reported with the onset head and a conditioned generator, as a
/// share, and not otherwise.
#[test]
fn the_rollouts_lateral_onset_share_is_reported_with_the_onset_head() {
    let _g = burn_lock();
    let set = crate::data::synthetic::small_intent_set(2);
    let plain = HighwayTask::new(set).unwrap();
    let mut c = TrainConfig::preset(Preset::Quick);
    (c.generator, c.selector, c.episodes_per_iteration) = (tiny(), tiny(), 6);
    (c.bc_epochs, c.selector_warm_epochs) = (1, 1);
    let share = |task: HighwayTask, c: TrainConfig| {
        let mut t = Trainer::new(task, c).unwrap();
        t.iterate().unwrap().rollout_lateral_onset
    };
    let s = share(plain.clone().with_onset().unwrap(), c.clone());
    assert!(s.is_some_and(|s| (0.0..=1.0).contains(&s)), "{s:?}");
    assert_eq!(
        share(plain.clone(), c.clone()),
        None,
        "the Gaussian head has no event"
    );
    c.algorithm = super::Algorithm::Gail;
    assert_eq!(
        share(plain.with_onset().unwrap(), c),
        None,
        "an unconditioned generator is told no label"
    );
}

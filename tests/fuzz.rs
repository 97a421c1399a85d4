//! Seeded fuzzing of everything a user can feed the library: NGSIM text, model files,
//! demonstration-set bytes, JSON configs and actions. Every case must end in `Ok` or in an error whose message names the
//! problem, never in a panic. `make test` runs a sample (`FUZZ_CASES`, default 1,500 per target);
//! `make fuzz` runs 25,000 per target, 125,000 in all.

use std::panic::{catch_unwind, AssertUnwindSafe};

use rand::{Rng, SeedableRng};
use triple_gail::algo::{Agent, TrainConfig, Trainer};
use triple_gail::data::ngsim::{read_ngsim, NgsimRecipe};
use triple_gail::data::synthetic::SyntheticConfig;
use triple_gail::sim::vehicle::action_from;
use triple_gail::sim::{Env, SimConfig, SimRng};
use triple_gail::task::line::LineTask;

#[path = "common/tamper.rs"]
mod tamper;
use tamper::rehash_demo_set;

fn cases() -> usize {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500)
}

/// Run `f` on `cases()` inputs from `gen`; a panic fails the test with the input that caused it.
fn fuzz<I: std::fmt::Debug>(
    name: &str,
    seed: u64,
    mut gen: impl FnMut(&mut SimRng) -> I,
    mut f: impl FnMut(&I) -> Option<String>,
) {
    let mut rng = SimRng::seed_from_u64(seed);
    let (mut ok, mut refused) = (0, 0);
    for k in 0..cases() {
        let input = gen(&mut rng);
        match catch_unwind(AssertUnwindSafe(|| f(&input))) {
            Ok(None) => ok += 1,
            Ok(Some(msg)) => {
                assert!(
                    msg.trim().len() > 8,
                    "{name} case {k}: an error without a message: {msg:?}"
                );
                refused += 1;
            }
            Err(_) => {
                let shown = format!("{input:?}");
                panic!(
                    "{name} case {k} panicked on ({} chars) {}",
                    shown.len(),
                    &shown[..shown.len().min(400)]
                )
            }
        }
    }
    eprintln!(
        "{name}: {} cases, {ok} accepted, {refused} refused with a message",
        ok + refused
    );
    assert!(refused > 0, "{name}: the fuzzer produced bad input");
}

const HEADER: &str = "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway,Location";

fn sample_lines() -> Vec<String> {
    include_str!("../datasets/ngsim-sample/i80-sample.csv")
        .lines()
        .skip(1)
        .take(400)
        .map(String::from)
        .collect()
}

const WEIRD: [&str; 12] = [
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "",
    "x",
    "0x10",
    "1.5.2",
    "-0",
    "99999999999999999999",
    " 3 ",
];

/// A mutated NGSIM CSV: truncated lines, wrong column counts, odd numbers, unsorted frames,
/// duplicate rows, other locations, random bytes.
fn ngsim_text(rng: &mut SimRng, lines: &[String]) -> String {
    let n = rng.random_range(1..60);
    let start = rng.random_range(0..lines.len() - n);
    let mut rows: Vec<String> = lines[start..start + n].to_vec();
    for _ in 0..rng.random_range(0..6) {
        let i = rng.random_range(0..rows.len());
        match rng.random_range(0..8) {
            0 => {
                let mut cut = rng.random_range(0..rows[i].len().max(1));
                while !rows[i].is_char_boundary(cut) {
                    cut -= 1;
                }
                rows[i].truncate(cut);
            }
            1 => rows[i].push_str(",7"),
            2 => {
                let mut f: Vec<&str> = rows[i].split(',').collect();
                let k = rng.random_range(0..f.len());
                f[k] = WEIRD[rng.random_range(0..WEIRD.len())];
                rows[i] = f.join(",");
            }
            3 => {
                let j = rng.random_range(0..rows.len());
                rows.swap(i, j);
            }
            4 => rows.push(rows[i].clone()),
            5 => rows[i] = rows[i].replace("synthetic-i80", "us-101"),
            6 => {
                let bytes: Vec<u8> = (0..rng.random_range(0..40)).map(|_| rng.random()).collect();
                rows[i] = String::from_utf8_lossy(&bytes).into_owned();
            }
            _ => rows.remove(i).truncate(0),
        }
        if rows.is_empty() {
            rows.push(String::new());
        }
    }
    let header = if rng.random_range(0..20) == 0 {
        HEADER.replace("Local_X,", "")
    } else {
        HEADER.to_string()
    };
    format!("{header}\n{}\n", rows.join("\n"))
}

#[test]
fn ngsim_text_never_panics() {
    let lines = sample_lines();
    let opts = NgsimRecipe {
        min_rows: 2,
        ..Default::default()
    };
    fuzz(
        "ngsim",
        1,
        |rng| ngsim_text(rng, &lines),
        |text| {
            read_ngsim(text, "fuzz.csv", &opts)
                .err()
                .map(|e| e.to_string())
        },
    );
}

/// A small valid model file of the line task.
fn model_file() -> Vec<u8> {
    let config = TrainConfig {
        iterations: 1,
        episodes_per_iteration: 3,
        bc_epochs: 1,
        selector_warm_epochs: 1,
        minibatch: 16,
        ..TrainConfig::from_json(serde_json::json!({"preset": "web"})).unwrap()
    };
    let mut t = Trainer::new(LineTask::default(), config).unwrap();
    t.iterate().unwrap();
    t.save().unwrap()
}

fn rehash(mut body: Vec<u8>) -> Vec<u8> {
    use sha2::{Digest, Sha256};
    let n = body.len().saturating_sub(32);
    body.truncate(n);
    let d = Sha256::digest(&body);
    body.extend_from_slice(&d);
    body
}

#[test]
fn model_files_never_panic() {
    let good = model_file();
    assert!(Agent::from_model_file(&good).is_ok());
    let task = LineTask::default();
    fuzz(
        "model file",
        2,
        |rng| {
            mutate(rng, &good, 8..good.len() - 32, rehash, |b, rng| {
                // cut short, with a valid checksum (the digest is the last 32 bytes)
                let cut = rng.random_range(48..b.len());
                rehash([&b[..cut], &[0; 32][..]].concat())
            })
        },
        |b| {
            let a = Agent::from_model_file(b).err().map(|e| e.to_string());
            let t = Trainer::load(task.clone(), b).err().map(|e| e.to_string());
            a.or(t)
        },
    );
}

/// Model files whose burn records are tampered with and re-sealed (a valid checksum over them):
/// a changed byte in a record's metadata, one network's or optimiser's record in another's place,
/// a record cut short. burn's loaders would panic on many of these (and abort a wasm instance);
/// each is refused with a message, and what is accepted acts and trains without a panic.
#[test]
fn resealed_model_records_never_panic() {
    let good = model_file();
    let task = LineTask::default();
    fuzz(
        "model records",
        6,
        |rng| tamper::tampered_records(rng, &good),
        |b| {
            let refused = |e: triple_gail::Error| Some(e.to_string());
            let agent = match Agent::from_model_file(b) {
                Ok(a) => a,
                Err(e) => return refused(e),
            };
            let state = vec![0.1f32; agent.spec().state_size];
            if let Err(e) = agent.act(&state, &[0.0], None) {
                return refused(e);
            }
            let mut t = match Trainer::load(task.clone(), b) {
                Ok(t) => t,
                Err(e) => return refused(e),
            };
            t.iterate().err().map(|e| e.to_string())
        },
    );
}

/// `good` mutated one of four ways: flipped bits; cut short; bytes of `body` replaced, under a
/// valid checksum (`rehash`); or `cut` (cut short under a valid checksum).
fn mutate(
    rng: &mut SimRng,
    good: &[u8],
    body: std::ops::Range<usize>,
    rehash: fn(Vec<u8>) -> Vec<u8>,
    cut: impl Fn(&[u8], &mut SimRng) -> Vec<u8>,
) -> Vec<u8> {
    let mut b = good.to_vec();
    match rng.random_range(0..4) {
        0 => {
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..b.len());
                b[i] ^= 1 << rng.random_range(0..8);
            }
            b
        }
        1 => {
            b.truncate(rng.random_range(0..b.len()));
            b
        }
        2 => {
            for _ in 0..rng.random_range(1..8) {
                b[rng.random_range(body.clone())] = rng.random();
            }
            rehash(b)
        }
        _ => cut(&b, rng),
    }
}

/// A small benchmark as `DemoSet::to_bytes` writes it.
fn demo_set_bytes() -> Vec<u8> {
    let config = SyntheticConfig {
        per_skill: 1,
        validation_per_skill: 1,
        test_per_skill: 1,
        ..Default::default()
    };
    triple_gail::data::synthetic::generate(&config, &mut |_, _| {})
        .unwrap()
        .to_bytes()
}

/// Demonstration-set bytes (what a page's Worker posts, or a user saves): flipped bits, cuts and
/// valid digests over invalid contents are refused with a message; whatever is accepted replays
/// without a panic.
#[test]
fn demo_set_bytes_never_panic() {
    use triple_gail::data::DemoSet;
    let good = demo_set_bytes();
    assert!(DemoSet::from_bytes(&good).is_ok());
    let mut env = Env::new(SimConfig::default()).unwrap();
    fuzz(
        "demo set bytes",
        5,
        |rng| {
            if rng.random_range(0..3) == 0 {
                return tamper::tampered_demo_set(rng, &good);
            }
            mutate(rng, &good, 40..good.len(), rehash_demo_set, |b, rng| {
                // cut short, with a valid digest (bytes 8..40)
                rehash_demo_set(b[..rng.random_range(41..b.len())].to_vec())
            })
        },
        |b| match DemoSet::from_bytes(b) {
            Err(e) => Some(e.to_string()),
            Ok(set) => {
                for i in 0..set.demos.len() {
                    set.reset_env(&mut env, i).ok()?;
                    for _ in 0..5 {
                        env.step([0.5, 0.0]);
                    }
                }
                None
            }
        },
    );
}

fn random_json(rng: &mut SimRng, depth: u32) -> serde_json::Value {
    use serde_json::json;
    match rng.random_range(0..if depth > 2 { 6 } else { 8 }) {
        0 => json!(null),
        1 => json!(rng.random::<bool>()),
        2 => json!(rng.random_range(-1e6..1e6)),
        3 => json!(rng.random_range(-5i64..2000)),
        4 => json!(WEIRD[rng.random_range(0..WEIRD.len())]),
        5 => json!(f64::MAX),
        6 => json!([random_json(rng, depth + 1), random_json(rng, depth + 1)]),
        _ => {
            let mut m = serde_json::Map::new();
            for _ in 0..rng.random_range(0..3) {
                m.insert(
                    format!("k{}", rng.random_range(0..3)),
                    random_json(rng, depth + 1),
                );
            }
            serde_json::Value::Object(m)
        }
    }
}

/// A config object with some of its real fields set to random values, and sometimes an unknown
/// field.
fn config_json(rng: &mut SimRng, fields: &[&str]) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for _ in 0..rng.random_range(1..4) {
        let f = fields[rng.random_range(0..fields.len())];
        m.insert(f.into(), random_json(rng, 0));
    }
    if rng.random_range(0..5) == 0 {
        m.insert("notAField".into(), serde_json::json!(1));
    }
    serde_json::Value::Object(m)
}

#[test]
fn configs_never_panic() {
    let train_fields = [
        "algorithm",
        "preset",
        "seed",
        "iterations",
        "episodesPerIteration",
        "gamma",
        "gaeLambda",
        "optimizer",
        "trpo",
        "ppo",
        "entropyWeight",
        "initLogStd",
        "minibatch",
        "omega",
        "lambdaE",
        "lambdaG",
        "rewardClip",
        "bcEpochs",
        "selectorWarmEpochs",
        "conditioned",
        "generator",
        "discriminator",
        "hysteresisSteps",
    ];
    let sim_fields = [
        "seed",
        "mode",
        "density",
        "rampDensity",
        "speedRange",
        "truckShare",
        "warmupS",
        "maxSteps",
        "egoLane",
        "egoX",
        "egoSpeed",
        "road",
        "idm",
        "mobil",
    ];
    let synth_fields = [
        "seed",
        "perSkill",
        "validationPerSkill",
        "testPerSkill",
        "densities",
        "sceneSeconds",
        "maxPerScene",
        "maxScenes",
        "speedRange",
        "road",
        "rules",
    ];
    fuzz(
        "configs",
        3,
        |rng| {
            (
                config_json(rng, &train_fields),
                config_json(rng, &sim_fields),
                config_json(rng, &synth_fields),
            )
        },
        |(t, s, d)| {
            let mut errs = Vec::new();
            if let Err(e) = TrainConfig::from_json(t.clone()) {
                errs.push(e.to_string());
            }
            match serde_json::from_value::<SimConfig>(s.clone()) {
                // a valid config makes an env (validated again there); stepping it is the
                // simulator's stress test, not this one's
                Ok(c) => {
                    if let Err(e) = c.validate() {
                        errs.push(e.to_string());
                    }
                }
                Err(e) => errs.push(e.to_string()),
            }
            match serde_json::from_value::<SyntheticConfig>(d.clone()) {
                Ok(c) => {
                    if let Err(e) = c.validate() {
                        errs.push(e.to_string());
                    }
                }
                Err(e) => errs.push(e.to_string()),
            }
            (!errs.is_empty()).then(|| errs.join("; "))
        },
    );
}

#[test]
fn actions_never_panic() {
    let mut env = Env::new(SimConfig::default()).unwrap();
    let values = [
        0.0,
        1.0,
        -9.0,
        5.0,
        0.6,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        -0.0,
    ];
    fuzz(
        "actions",
        4,
        |rng| {
            (0..rng.random_range(0..4))
                .map(|_| values[rng.random_range(0..values.len())])
                .collect::<Vec<f32>>()
        },
        |a| match action_from(a) {
            Ok(a) => {
                let info = env.step(a);
                assert!(env.ego().x.is_finite() && env.ego().speed.is_finite());
                if info.done {
                    env.reset(None);
                }
                None
            }
            Err(e) => Some(e.to_string()),
        },
    );
}

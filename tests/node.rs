//! The wasm boundary under Node (`wasm-pack test --node`): construction, stepping, determinism
//! and every bad-input error. Node only: nothing here is configured for a browser, so
//! `wasm-pack test --node` skips nothing (scripts/wasm-test.sh also checks the count).
#![cfg(target_arch = "wasm32")]

use js_sys::Float32Array;
use triple_gail::wasm::Simulator;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

/// A plain JS object from JSON text.
fn obj(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    v.dyn_into::<js_sys::Error>()
        .expect("a JS Error")
        .message()
        .into()
}

fn get(v: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(v, &key.into()).unwrap()
}

fn run(seed: u32, steps: usize) -> Vec<f32> {
    let mut sim = Simulator::new(obj(&format!("{{\"seed\": {seed}}}"))).unwrap();
    let mut out = Vec::new();
    for _ in 0..steps {
        let a = sim.autopilot_action().to_vec();
        let info = sim.step(&a).unwrap();
        out.extend(sim.observation().to_vec());
        if get(&info, "done").as_bool().unwrap() {
            break;
        }
    }
    out
}

/// The wasm build is the featureless one (the native tests run with `gpu` and `ndarray`): a
/// backend it lacks is an error that says how to get it.
#[wasm_bindgen_test]
fn a_build_without_the_features_says_how_to_get_the_gpu_and_ndarray() {
    use triple_gail::nn::Compute;
    let e = Compute::Gpu.device().unwrap_err().to_string();
    assert!(e.contains("--features gpu"), "{e}");
    let e = Compute::Ndarray.device().unwrap_err().to_string();
    assert!(e.contains("--features ndarray"), "{e}");
    assert!(Compute::Cpu.device().is_ok());
}

#[wasm_bindgen_test]
fn construct_with_defaults_and_step() {
    let mut sim = Simulator::new(JsValue::UNDEFINED).unwrap();
    assert_eq!(sim.observation_size(), triple_gail::sim::OBS_SIZE);
    assert_eq!(sim.observation().length() as usize, sim.observation_size());
    let n = sim.vehicle_count();
    assert!(n > 10, "traffic present: {n}");
    let cars = sim.vehicles();
    assert_eq!(cars.length() as usize, 6 * n);
    assert_eq!(cars.get_index(5), 1.0, "ego first, flagged");
    let info = sim.step(&[0.0, 0.0]).unwrap();
    for key in ["done", "collided", "offRoad", "success"] {
        assert!(get(&info, key).as_bool().is_some(), "{key} is a boolean");
    }
    assert!(get(&info, "distanceM").as_f64().unwrap() > 1.0);
    let road = sim.road().unwrap();
    assert_eq!(get(&road, "laneWidthM").as_f64(), Some(3.7));
    assert_eq!(get(&road, "lanes").as_f64(), Some(7.0));
    // the realised label, as the core's scorers read it: from one lane to the left of the
    // ego's it is a change right, from its own lane keeping, two lanes away none
    let lane = get(&sim.ego().unwrap(), "lane").as_f64().unwrap() as i32;
    assert_eq!(
        [lane + 1, lane, lane - 1, lane - 2].map(|l| sim.realised_label(l)),
        [Some(0), Some(1), Some(2), None]
    );
}

#[wasm_bindgen_test]
fn episodes_are_deterministic() {
    let a = run(4, 60);
    assert_eq!(a, run(4, 60));
    assert_ne!(a, run(5, 60));
    // reset(seed) reproduces a fresh construction
    let mut sim = Simulator::new(obj("{\"seed\": 9}")).unwrap();
    for _ in 0..20 {
        sim.step(&[1.0, 0.0]).unwrap();
    }
    sim.reset(JsValue::from(4.0)).unwrap();
    let mut b = Vec::new();
    for _ in 0..60 {
        let act = sim.autopilot_action().to_vec();
        let info = sim.step(&act).unwrap();
        b.extend(sim.observation().to_vec());
        if get(&info, "done").as_bool().unwrap() {
            break;
        }
    }
    assert_eq!(a, b);
}

#[wasm_bindgen_test]
fn replay_mode_and_density() {
    let mut sim = Simulator::new(obj(
        "{\"mode\": \"replay\", \"density\": 40, \"maxSteps\": 50}",
    ))
    .unwrap();
    let cars = sim.vehicle_count();
    assert!(cars > 10);
    let v = sim.vehicles().to_vec();
    // every car but the ego replays its recording (flag 8)
    assert_eq!(v[5] as u32 & 9, 1, "the ego is flagged ego, not replayed");
    assert!((1..cars).all(|i| v[6 * i + 5] as u32 & 8 == 8), "{v:?}");
    let mut steps = 0;
    loop {
        let info = sim.step(&[0.0, 0.0]).unwrap();
        steps += 1;
        if get(&info, "done").as_bool().unwrap() {
            break;
        }
    }
    assert!(steps <= 50, "maxSteps ends the episode ({steps})");
    let sparse = Simulator::new(obj(
        "{\"mode\": \"replay\", \"density\": 10, \"maxSteps\": 50}",
    ))
    .unwrap();
    assert!(sparse.vehicle_count() < cars, "density sets the traffic");
    // the ego's view comes from the core
    let ego = sim.ego().unwrap();
    assert!(get(&ego, "speed").as_f64().unwrap() >= 0.0);
    let lane = get(&ego, "lane").as_f64().unwrap();
    assert!((1.0..=7.0).contains(&lane), "lane {lane}");
}

#[wasm_bindgen_test]
fn bad_actions_throw_clear_errors() {
    let mut sim = Simulator::new(JsValue::UNDEFINED).unwrap();
    let e = message(sim.step(&[f32::NAN, 0.0]).unwrap_err());
    assert!(e.contains("action[0] is not a finite number"), "{e}");
    let e = message(sim.step(&[0.0, f32::INFINITY]).unwrap_err());
    assert!(e.contains("action[1]"), "{e}");
    let e = message(sim.step(&[0.0]).unwrap_err());
    assert!(e.contains("action must have 2 values"), "{e}");
    let e = message(sim.step(&[0.0, 0.0, 0.0]).unwrap_err());
    assert!(e.contains("got 3"), "{e}");
    // the simulator is still usable after refusing
    assert!(sim.step(&[0.0, 0.0]).is_ok());
    let e = message(sim.reset(JsValue::from(-1.0)).unwrap_err());
    assert!(e.contains("seed"), "{e}");
}

#[wasm_bindgen_test]
fn bad_configs_throw_clear_errors() {
    let cases = [
        ("{\"dencity\": 3}", "unknown field `dencity`"),
        ("{\"density\": \"high\"}", "density"),
        ("{\"density\": -5}", "density must be in"),
        ("{\"mode\": \"teleport\"}", "teleport"),
        ("{\"egoLane\": 12}", "egoLane"),
        ("{\"road\": {\"laneWidthM\": 0.2}}", "laneWidthM"),
    ];
    for (json, want) in cases {
        match Simulator::new(obj(json)) {
            Ok(_) => panic!("{json} was accepted"),
            Err(e) => {
                let m = message(e);
                assert!(m.contains(want), "{json}: {m}");
            }
        }
    }
}

mod demos {
    use super::*;
    use triple_gail::wasm::DemoSet;

    #[wasm_bindgen_test]
    fn the_minirts_demonstrations_are_the_native_ones() {
        // the committed config's games, states (with memory) and flag sets, bit for bit
        let set = DemoSet::minirts(JsValue::UNDEFINED).unwrap();
        assert_eq!(set.length(), 520);
        assert_eq!(
            set.checksum(),
            include_str!("../datasets/minirts/checksum.txt").trim()
        );
    }

    #[wasm_bindgen_test]
    fn the_intent_benchmark_is_the_native_one() {
        let set = DemoSet::intent(JsValue::UNDEFINED).unwrap();
        assert_eq!(set.length(), 681);
        // same checksum as the native build and datasets/
        assert_eq!(
            set.checksum(),
            include_str!("../datasets/i80-intent/checksum.txt").trim()
        );
        let info = set.info(0).unwrap();
        let intent = get(&info, "intent");
        assert!(get(&intent, "commitFrame").as_f64().is_some(), "{info:?}");
        assert!(DemoSet::intent(obj("{\"beta\": -1}")).is_err());
        assert!(DemoSet::intent(obj("{\"gamma\": 1}")).is_err());
        // the rows that learn nothing, and the intent autopilot's modes
        let e = set
            .evaluate_controller(obj(
                r#"{"controller": "intent-autopilot", "label": "sampled", "split": "validation", "modes": 3}"#,
            ))
            .unwrap();
        let modes = get(&e, "modes");
        assert_eq!(get(&modes, "deployments").as_f64(), Some(3.0));
        let tv = get(&modes, "modeTv").as_f64().unwrap();
        assert!((0.0..=1.0).contains(&tv), "{tv}");
        assert_eq!(get(&e, "episodes").as_f64(), Some(51.0));
        // commanded, the intent autopilot is its own ceiling
        let c = set
            .evaluate_controller(obj(
                r#"{"controller": "intent-autopilot", "split": "validation", "commanded": true, "traffic": "reactive"}"#,
            ))
            .unwrap();
        let ctl = get(&get(&c, "commanded"), "controllability");
        assert_eq!(get(&ctl, "min").as_f64(), Some(1.0), "{c:?}");
        let rule = set
            .evaluate_controller(obj(r#"{"split": "validation", "phases": true}"#))
            .unwrap();
        let after = get(
            &get(&get(&rule, "phases"), "hindsightRule"),
            "afterCrossing",
        );
        assert!(get(&after, "accuracy").as_f64().unwrap() > 0.9, "{rule:?}");
        // an agent of this benchmark, measured in all the ways an i80-intent model can be
        let t = triple_gail::wasm::Trainer::new(
            obj(r#"{"preset": "web", "seed": 2, "bcEpochs": 0, "selectorWarmEpochs": 0}"#),
            &set,
        )
        .unwrap();
        let agent = t.agent().unwrap();
        let o = r#"{"split": "validation", "episodes": 8, "deploy": "sample-commit", "modes": 2,
            "commanded": true, "phases": true, "traffic": "reactive"}"#;
        let r = agent.evaluate(&set, obj(o)).unwrap();
        assert_eq!(get(&get(&r, "modes"), "starts").as_f64(), Some(8.0));
        assert_eq!(get(&get(&r, "commanded"), "starts").as_f64(), Some(8.0));
        let before = get(&get(&get(&r, "phases"), "law"), "beforeDecision");
        assert!(get(&before, "steps").as_f64().unwrap() > 0.0, "{r:?}");
        // the same twice, and the trainer's own evaluate agrees with its agent's
        let again = agent.evaluate(&set, obj(o)).unwrap();
        assert_eq!(
            js_sys::JSON::stringify(&r).unwrap(),
            js_sys::JSON::stringify(&again).unwrap()
        );
        let mut t = t;
        let own = t.evaluate(obj(o)).unwrap();
        assert_eq!(
            js_sys::JSON::stringify(&r).unwrap(),
            js_sys::JSON::stringify(&own).unwrap()
        );
        let e = agent
            .evaluate(&set, obj(r#"{"deploy": "fly"}"#))
            .err()
            .unwrap();
        assert!(message(e).contains("deploy"));
        // the onset head drives a Simulator with two-value actions and says when it began a
        // change; with the lane-change primitive the change is then steered by the lane
        // tracker: the same network (same seed) acts alike until its event, and after it only
        // the primitive's ego moves across
        let drive = |primitive: bool| {
            let c = format!(
                r#"{{"preset": "web", "seed": 2, "bcEpochs": 0, "selectorWarmEpochs": 0,
                "onset": true, "primitive": {primitive}}}"#
            );
            let mut agent = triple_gail::wasm::Trainer::new(obj(&c), &set)
                .unwrap()
                .agent()
                .unwrap();
            let i = set.indices("validation".into()).unwrap().get_index(0) as usize;
            let mut sim = Simulator::new(JsValue::UNDEFINED).unwrap();
            sim.reset_from_demo(&set, i, None).unwrap();
            let lane = get(&sim.ego().unwrap(), "lane").as_f64().unwrap();
            let command = if lane > 1.0 { 0 } else { 2 };
            let (mut steering, mut ys, mut onset) = (Vec::new(), Vec::new(), None);
            for t in 0..60 {
                let s = agent.step(&sim, Some(command)).unwrap();
                let a: Vec<f32> = get(&s, "action")
                    .dyn_into::<Float32Array>()
                    .unwrap()
                    .to_vec();
                assert_eq!(a.len(), 2, "the simulator gets the driving action");
                let e = get(&s, "onset").as_f64().unwrap();
                if e != 0.0 && onset.is_none() {
                    assert_eq!(
                        e,
                        if command == 0 { -1.0 } else { 1.0 },
                        "toward the command"
                    );
                    onset = Some(t);
                }
                steering.push(a[1]);
                let info = sim.step(&a).unwrap();
                ys.push(get(&sim.ego().unwrap(), "y").as_f64().unwrap());
                if get(&info, "done").as_bool() == Some(true) {
                    break;
                }
            }
            (steering, ys, onset)
        };
        let (own, own_y, t0) = drive(false);
        let (prim, prim_y, t1) = drive(true);
        assert_eq!(t0, t1, "the same events");
        let t = t0.expect("an untrained event head begins a change within 60 steps");
        assert_eq!(own[..=t], prim[..=t], "alike up to the event");
        assert_ne!(own[t + 1], prim[t + 1], "the tracker steers after it");
        let k = (t + 30).min(own_y.len().min(prim_y.len()) - 1);
        let moved = |ys: &[f64]| (ys[k] - ys[t]).abs();
        assert!(
            moved(&prim_y) > 1.0 && moved(&prim_y) > moved(&own_y),
            "primitive {} m, own steering {} m",
            moved(&prim_y),
            moved(&own_y)
        );
        let e = triple_gail::wasm::Trainer::new(obj(r#"{"preset": "web", "primitive": 3}"#), &set)
            .err()
            .unwrap();
        assert!(message(e).contains("primitive"));
        let plain = set
            .evaluate_controller(obj(r#"{"controller": "zero", "episodes": 4}"#))
            .unwrap();
        assert!(get(&plain, "modes").is_undefined());
        assert!(set
            .evaluate_controller(obj(r#"{"controller": "fly"}"#))
            .is_err());
    }

    #[wasm_bindgen_test]
    fn the_intent_autopilot_needs_demonstrations_of_intents() {
        let set = DemoSet::synthetic(obj(
            r#"{"perSkill": 2, "validationPerSkill": 1, "testPerSkill": 1}"#,
        ))
        .unwrap();
        let e = set.evaluate_controller(obj(r#"{"controller": "intent-autopilot"}"#));
        assert!(message(e.err().unwrap()).contains("i80-intent"));
        let e = set.evaluate_controller(obj(r#"{"controller": "autopilot", "commanded": true}"#));
        assert!(message(e.err().unwrap()).contains("i80-intent"));
        let t = triple_gail::wasm::Trainer::new(obj(r#"{"preset": "web"}"#), &set).unwrap();
        let e = t.agent().unwrap().evaluate(&set, obj(r#"{"modes": 3}"#));
        assert!(message(e.err().unwrap()).contains("i80-intent"));
    }

    #[wasm_bindgen_test]
    fn synthetic_benchmark_and_reset_from_demo() {
        let set = DemoSet::synthetic(obj("{\"seed\": 1}")).unwrap();
        assert_eq!(set.length(), 351);
        let c = set.counts(JsValue::from("train")).unwrap();
        for k in ["left", "keep", "right"] {
            assert_eq!(get(&c, k).as_f64(), Some(50.0), "{k}");
        }
        let v = set.counts(JsValue::from("validation")).unwrap();
        assert_eq!(get(&v, "keep").as_f64(), Some(17.0));
        // same checksum as the native build and datasets/
        assert_eq!(
            set.checksum(),
            include_str!("../datasets/i80-synthetic/checksum.txt").trim()
        );
        let test = set.indices("test".into()).unwrap();
        assert_eq!(test.length(), 150);
        let i = test.get_index(0) as usize;
        let info = set.info(i).unwrap();
        assert_eq!(get(&info, "split").as_string().as_deref(), Some("test"));
        assert_eq!(set.track(i).unwrap().length(), 260);
        // replaying the demo's actions from its start succeeds
        let actions = set.actions(i).unwrap().to_vec();
        let mut sim = Simulator::new(JsValue::UNDEFINED).unwrap();
        sim.reset_from_demo(&set, i, None).unwrap();
        let obs = set.observations(i).unwrap().to_vec();
        assert_eq!(
            sim.observation().to_vec(),
            obs[..sim.observation_size()].to_vec()
        );
        let mut last = JsValue::UNDEFINED;
        for t in 0..129 {
            last = sim.step(&actions[2 * t..2 * t + 2]).unwrap();
        }
        assert_eq!(get(&last, "done").as_bool(), Some(true));
        assert_eq!(get(&last, "success").as_bool(), Some(true));
        sim.reset_from_demo(&set, i, Some(true)).unwrap();
        assert!(sim.step(&actions[0..2]).is_ok());
        let e = message(sim.reset_from_demo(&set, 351, None).unwrap_err());
        assert!(e.contains("out of range"), "{e}");
    }

    #[wasm_bindgen_test]
    fn ngsim_text_and_bad_input() {
        let text = include_str!("../datasets/ngsim-sample/i80-sample.csv");
        // the sample is 25 s long: too short to split three ways by time, so all of it trains
        let set =
            DemoSet::from_ngsim(text, obj(r#"{"validationShare": 0, "testShare": 0}"#)).unwrap();
        assert!(set.length() > 0);
        // split three ways, no window fits in a period of its own, and the error says so
        let e = message(DemoSet::from_ngsim(text, JsValue::UNDEFINED).err().unwrap());
        assert!(
            e.contains("no demonstrations in ngsim: its ") && e.contains("cross a boundary"),
            "{e}"
        );
        let e = message(
            DemoSet::from_ngsim(text, obj(r#"{"validationShare": 0.6, "testShare": 0.5}"#))
                .err()
                .unwrap(),
        );
        assert!(
            e.contains("validationShare + testShare must be below 1"),
            "{e}"
        );
        let e = message(
            DemoSet::from_ngsim("Vehicle_ID,Frame_ID\n1,2\n", JsValue::UNDEFINED)
                .err()
                .unwrap(),
        );
        assert!(e.contains("missing column `Local_X`"), "{e}");
        let e = message(
            DemoSet::from_ngsim(text, obj("{\"location\": \"us-101\"}"))
                .err()
                .unwrap(),
        );
        assert!(e.contains("`us-101` is not in the file"), "{e}");
        let e = message(DemoSet::synthetic(obj("{\"perSkil\": 3}")).err().unwrap());
        assert!(e.contains("unknown field `perSkil`"), "{e}");
        let e = message(DemoSet::synthetic(obj("{\"perSkill\": 0}")).err().unwrap());
        assert!(e.contains("perSkill"), "{e}");
    }
}

mod trainer {
    use super::*;
    use triple_gail::wasm::{DemoSet, Trainer};

    fn small_set() -> DemoSet {
        DemoSet::synthetic(obj(
            r#"{"seed": 1, "perSkill": 6, "validationPerSkill": 2, "testPerSkill": 2}"#,
        ))
        .unwrap()
    }

    fn config() -> JsValue {
        obj(
            r#"{"algorithm": "triple-gail", "preset": "web", "seed": 1, "episodesPerIteration": 4, "bcEpochs": 1}"#,
        )
    }

    #[wasm_bindgen_test]
    fn iterate_evaluate_act_save_load() {
        let set = small_set();
        let mut t = Trainer::new(config(), &set).unwrap();
        for _ in 0..2 {
            let m = t.iterate().unwrap();
            for key in [
                "discLoss",
                "selectorLoss",
                "valueLoss",
                "meanReward",
                "policyKl",
                "selectionAccuracy",
                "envSteps",
                "seconds",
            ] {
                assert!(get(&m, key).as_f64().unwrap().is_finite(), "{key}");
            }
        }
        assert_eq!(t.iteration(), 2);
        let r = t.evaluate(obj(r#"{"episodes": 3}"#)).unwrap();
        assert_eq!(get(&r, "episodes").as_f64(), Some(3.0));
        let s = get(&r, "successRate").as_f64().unwrap();
        assert!((0.0..=1.0).contains(&s));
        assert!(get(&get(&r, "klPerSkill"), "keep").as_f64().unwrap() >= 0.0);
        let obs = vec![0.5f32; 37];
        let state = Trainer::state(&obs, &[10.0, 10.1, 10.3], None, None)
            .unwrap()
            .to_vec();
        assert_eq!(state.len(), t.state_size());
        // four lags only
        let short = Trainer::state(&obs, &[10.0, 10.1, 10.3], Some(41), None)
            .unwrap()
            .to_vec();
        assert_eq!(&short[..], &state[..41]);
        assert!(Trainer::state(&obs, &[10.0], Some(49), None).is_err());
        // an i80-intent model's states stop at the 40-step lag and end with the route features,
        // which need the ego's front position
        let e = Trainer::state(&obs, &[10.0], Some(50), None).err().unwrap();
        assert!(message(e).contains("frontX"));
        let intent = Trainer::state(&obs, &[10.0, 10.1, 10.3], Some(50), Some(240.0))
            .unwrap()
            .to_vec();
        assert_eq!(&intent[..41], &state[..41]);
        assert!(
            (intent[41] - 0.1).abs() < 1e-6,
            "10 m past the commit point"
        );
        let d = t.agent().unwrap().act(&state, &[0.0, 0.0], None).unwrap();
        let p: Float32Array = get(&d, "probabilities").dyn_into().unwrap();
        let sum: f32 = p.to_vec().iter().sum();
        assert!((sum - 1.0).abs() < 1e-4);
        let label = get(&d, "label").as_f64().unwrap() as usize;
        assert!(label < 3);
        let bytes = t.save().unwrap();
        let u = Trainer::load(&bytes, &set, None).unwrap();
        assert_eq!(u.iteration(), 2);
        let e = u.agent().unwrap().act(&state, &[0.0, 0.0], None).unwrap();
        let a1: Float32Array = get(&d, "action").dyn_into().unwrap();
        let a2: Float32Array = get(&e, "action").dyn_into().unwrap();
        assert_eq!(a1.to_vec(), a2.to_vec(), "identical after a round trip");
        let mut bad = bytes.clone();
        bad.truncate(bytes.len() - 7);
        assert!(message(Trainer::load(&bad, &set, None).err().unwrap()).contains("checksum"));
    }

    #[wasm_bindgen_test]
    fn bad_configs_and_inputs_throw() {
        let set = small_set();
        let e = Trainer::new(obj(r#"{"omega": 3}"#), &set).err().unwrap();
        assert!(message(e).contains("omega"));
        let e = Trainer::new(obj(r#"{"preset": "huge"}"#), &set)
            .err()
            .unwrap();
        assert!(message(e).contains("preset"));
        let e = Trainer::new(obj(r#"{"bogus": 1}"#), &set).err().unwrap();
        assert!(message(e).contains("bogus"));
        let mut t = Trainer::new(config(), &set).unwrap();
        assert!(message(
            t.agent()
                .unwrap()
                .act(&[0.0; 3], &[0.0, 0.0], None)
                .err()
                .unwrap()
        )
        .contains("43"));
        assert!(message(
            t.agent()
                .unwrap()
                .act(&[f32::NAN; 43], &[0.0, 0.0], None)
                .err()
                .unwrap()
        )
        .contains("finite"));
        assert!(message(t.evaluate(obj(r#"{"split": "dev"}"#)).err().unwrap()).contains("split"));
        assert!(
            message(Trainer::load(&[1, 2, 3], &set, None).err().unwrap()).contains("too short")
        );
    }
}

#[path = "common/tamper.rs"]
mod tamper;

/// In wasm a panic aborts the instance: model files and demonstration sets tampered with under
/// valid checksums are refused with a JS error (or accepted and usable), never a panic. A sample
/// here (`make test`); `make fuzz` builds it with `FUZZ_CASES` for many more.
#[wasm_bindgen_test]
fn tampered_model_files_and_demo_sets_throw_and_never_abort() {
    use rand::SeedableRng;
    use triple_gail::sim::SimRng;
    use triple_gail::wasm::{Agent, DemoSet, Trainer};
    let cases: usize = option_env!("FUZZ_CASES")
        .and_then(|v| v.parse().ok())
        .unwrap_or(60);
    let set = DemoSet::synthetic(obj(
        r#"{"seed": 1, "perSkill": 2, "validationPerSkill": 1, "testPerSkill": 1}"#,
    ))
    .unwrap();
    let mut t = Trainer::new(
        obj(r#"{"preset": "web", "seed": 1, "episodesPerIteration": 2, "bcEpochs": 1, "selectorWarmEpochs": 1}"#),
        &set,
    )
    .unwrap();
    t.iterate().unwrap();
    let model = t.save().unwrap();
    let pretrained = include_bytes!("../www/models/triple-gail-web.bin");
    let mut rng = SimRng::seed_from_u64(7);
    let mut refused = 0;
    for k in 0..cases {
        let (good, trainer): (&[u8], bool) = if k % 2 == 0 {
            (&model, true)
        } else {
            (pretrained, false)
        };
        let b = tamper::tampered_records(&mut rng, good);
        match Agent::load(&b) {
            Err(e) => {
                assert!(message(e).len() > 8);
                refused += 1;
            }
            Ok(a) => {
                let _ = a.act(&vec![0.1; a.state_size()], &[0.0, 0.0], None);
            }
        }
        if trainer {
            if let Ok(mut u) = Trainer::load(&b, &set, None) {
                let _ = u.iterate();
            }
        }
    }
    assert!(
        refused > cases / 4,
        "the tampering was refused {refused} of {cases} times"
    );
    let good = set.to_bytes().unwrap();
    let mut refused = 0;
    for _ in 0..cases {
        match DemoSet::from_bytes(&tamper::tampered_demo_set(&mut rng, &good)) {
            Err(e) => {
                assert!(message(e).len() > 8);
                refused += 1;
            }
            Ok(d) => {
                let _ = d.subset(&[0]);
            }
        }
    }
    assert!(
        refused > 0,
        "a tampered demonstration set was refused {refused} times"
    );
    console_log!("tampered model files and demonstration sets: {cases} each, no abort");
}

#[path = "agreement_rows.rs"]
mod rows;

/// The wasm side of the native/wasm agreement (`tests/agreement.rs`): the pretrained model's
/// decisions on test states equal the fixture the native build reproduces, within 1e-5.
#[wasm_bindgen_test]
fn the_pretrained_models_decisions_agree_with_the_native_build() {
    let (p, a) = rows::decisions();
    let (fp, fa) = rows::fixture();
    let (dp, da) = (rows::max_diff(&p, &fp), rows::max_diff(&a, &fa));
    wasm_bindgen_test::console_log!("wasm vs native: probabilities {dp:e}, actions {da:e}");
    assert!(dp <= rows::TOLERANCE && da <= rows::TOLERANCE, "{dp} {da}");
}

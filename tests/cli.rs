//! The native command-line program, end to end.
#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_triple-gail"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The default synthetic benchmark (seed 1) as a benchmark directory holding its demonstrations
/// as bytes (`demos --bytes`), made once per test run: a command given `--demos` it reads them in
/// a fraction of a second instead of rebuilding them (about 7 s a command).
fn bench_dir() -> &'static str {
    static DIR: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        // in cargo's temporary directory for tests, rewritten by every run
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("bench");
        let d = dir.to_str().unwrap().to_string();
        let (ok, _, err) = cli(&["demos", "--seed", "1", "--out", &d, "--bytes", "--json"]);
        assert!(ok, "{err}");
        d
    })
}

/// `cli` on the default benchmark read from [`bench_dir`] (`--demos DIR` after the arguments).
fn cli_fast(args: &[&str]) -> (bool, String, String) {
    let mut a = args.to_vec();
    a.extend(["--demos", bench_dir()]);
    cli(&a)
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s.trim()).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

#[test]
fn inspect_the_ngsim_sample() {
    let (ok, out, err) = cli(&["inspect", "datasets/ngsim-sample/i80-sample.csv", "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    for key in ["vehicles", "rows", "frames", "durationS", "meanSpeedMps"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    assert_eq!(v["frames"], 250);
    let lc =
        v["laneChanges"]["left"].as_u64().unwrap() + v["laneChanges"]["right"].as_u64().unwrap();
    assert!(lc > 0, "{v}");
    assert!(v["windows"]["keep"].as_u64().unwrap() > 0, "{v}");
}

#[test]
fn inspect_refuses_bad_files() {
    let dir = std::env::temp_dir().join(format!("tg-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.txt");
    std::fs::write(
        &bad,
        "1 1 1 1 1 1 1 1 1 1 2 1 1 2 0 0 0 0\n1 2 1 1 x 1 1 1 1 1 2 1 1 2 0 0 0 0\n",
    )
    .unwrap();
    let (ok, out, err) = cli(&["inspect", bad.to_str().unwrap(), "--json"]);
    assert!(!ok && out.is_empty());
    assert!(
        err.contains("line 2: column 5 (Local_X): `x` is not a number"),
        "{err}"
    );
    let (ok, _, err) = cli(&["inspect", "no/such/file.csv"]);
    assert!(!ok && err.contains("no/such/file.csv"), "{err}");
}

#[test]
fn demos_builds_the_benchmark() {
    let (ok, out, err) = cli(&["demos", "--seed", "1", "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    // the paper's 150 training demonstrations, 50 per skill, plus 17 validation and 50 test
    // demonstrations per skill from scenes of their own
    assert_eq!(v["demos"], 3 * (50 + 17 + 50));
    for (split, n) in [("train", 50), ("validation", 17), ("test", 50)] {
        for skill in ["left", "keep", "right"] {
            assert_eq!(v[split][skill], n, "{split} {skill}: {v}");
        }
    }
    assert_eq!(v["perSkill"]["left"], 117);
    assert_eq!(v["frames"], 351 * 130);
    // the committed dataset files are what the generator writes
    let dir = std::path::Path::new(bench_dir());
    assert!(
        dir.join("demos.bin").exists(),
        "--bytes writes the demonstrations"
    );
    for f in ["config.json", "demos.csv", "checksum.txt"] {
        let want = std::fs::read_to_string(format!("datasets/i80-synthetic/{f}")).unwrap();
        let got = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            got == want,
            "datasets/i80-synthetic/{f} is stale: regenerate it"
        );
    }
    assert!(v["expertReplaySuccess"].as_f64().unwrap() >= 0.99);
}

#[test]
fn demos_builds_the_intent_benchmark_and_its_controllers_run() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("intent");
    let d = dir.to_str().unwrap();
    let (ok, out, err) = cli(&[
        "demos",
        "--benchmark",
        "i80-intent",
        "--out",
        d,
        "--bytes",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert_eq!(v["demos"], 3 * (50 + 17 + 160));
    assert_eq!(v["expertReplaySuccess"], 1.0);
    for f in ["config.json", "demos.csv", "checksum.txt"] {
        let want = std::fs::read_to_string(format!("datasets/i80-intent/{f}")).unwrap();
        let got = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(
            got == want,
            "datasets/i80-intent/{f} is stale: regenerate it"
        );
    }
    // beta and kappa belong to i80-intent, and are checked
    let (ok, _, err) = cli(&["demos", "--beta", "1", "--json"]);
    assert!(!ok && err.contains("i80-intent"), "{err}");
    let (ok, _, err) = cli(&[
        "demos",
        "--benchmark",
        "i80-intent",
        "--kappa",
        "2",
        "--json",
    ]);
    assert!(!ok && err.contains("intent.kappa"), "{err}");
    // the committed larger training split is current
    let big = dir.join("450");
    let (ok, _, err) = cli(&[
        "demos",
        "--benchmark",
        "i80-intent",
        "--train-per-skill",
        "150",
        "--out",
        big.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    for f in ["config.json", "demos.csv", "checksum.txt"] {
        let want = std::fs::read_to_string(format!("datasets/i80-intent-450/{f}")).unwrap();
        let got = std::fs::read_to_string(big.join(f)).unwrap();
        assert!(
            got == want,
            "datasets/i80-intent-450/{f} is stale: regenerate it"
        );
    }
    // a larger training split is checked like the recipe's own field
    let (ok, _, err) = cli(&[
        "demos",
        "--benchmark",
        "i80-intent",
        "--train-per-skill",
        "0",
        "--json",
    ]);
    assert!(!ok && err.contains("perSkill"), "{err}");
    // the intent autopilot, with its true and sampled labels, and its modes
    let (ok, out, err) = cli(&[
        "eval",
        "--demos",
        d,
        "--controller",
        "intent-autopilot",
        "--label",
        "sampled",
        "--episodes",
        "6",
        "--modes",
        "2",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert_eq!(v["episodes"], 6);
    assert_eq!(v["modes"]["deployments"], 2);
    assert!(v["modes"]["modeTv"].as_f64().unwrap() >= 0.0);
    // it drives demonstrations of intents only
    let (ok, _, err) = cli_fast(&["eval", "--controller", "intent-autopilot", "--json"]);
    assert!(!ok && err.contains("i80-intent"), "{err}");
    // the label-blind autopilot commanded, in reactive traffic: it cannot be told what to do
    let (ok, out, err) = cli(&[
        "eval",
        "--demos",
        d,
        "--controller",
        "autopilot",
        "--split",
        "validation",
        "--commanded",
        "--phases",
        "--traffic",
        "reactive",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    let c = &v["commanded"];
    assert!(c["controllability"]["min"].as_f64().unwrap() < 0.5, "{c}");
    // a controller has no selector: the phases are the law's and the hindsight rule's
    let p = &v["phases"];
    assert!(p["teacherForced"].is_null(), "{p}");
    assert!(
        p["hindsightRule"]["afterCrossing"]["accuracy"]
            .as_f64()
            .unwrap()
            > 0.9,
        "{p}"
    );
    // a model of this benchmark, deployed and measured in every way
    let over = dir.join("over.json");
    std::fs::write(&over, r#"{"episodesPerIteration": 6, "bcEpochs": 1}"#).unwrap();
    let model_dir = dir.join("model");
    let (ok, _, err) = cli(&[
        "train",
        "--demos",
        d,
        "--preset",
        "quick",
        "--iterations",
        "1",
        "--quiet",
        "--config",
        over.to_str().unwrap(),
        "--out",
        model_dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let model = model_dir.join("model.bin");
    let (ok, out, err) = cli(&[
        "eval",
        "--demos",
        d,
        "--model",
        model.to_str().unwrap(),
        "--split",
        "validation",
        "--episodes",
        "6",
        "--deploy",
        "sample-commit",
        "--modes",
        "2",
        "--commanded",
        "--phases",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert_eq!(v["modes"]["starts"], 6);
    assert_eq!(v["commanded"]["starts"], 6);
    assert!(
        v["phases"]["closedLoop"]["beforeDecision"]["steps"]
            .as_u64()
            .unwrap()
            > 0
    );
    // --deploy and --mixture say the same thing twice
    let (ok, _, err) = cli(&[
        "eval",
        "--demos",
        d,
        "--model",
        model.to_str().unwrap(),
        "--deploy",
        "prior",
        "--mixture",
    ]);
    assert!(!ok && err.contains("--mixture"), "{err}");
    // DAgger with the law: a report per round, the last round's model evaluated like any other
    let dagger_out = dir.join("dagger");
    let (ok, out, err) = cli(&[
        "dagger",
        "--demos",
        d,
        "--rounds",
        "1",
        "--epochs",
        "1",
        "--out",
        dagger_out.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    let rounds = v.as_array().unwrap();
    assert_eq!(rounds.len(), 2);
    assert_eq!(rounds[0]["addedSteps"], 0);
    assert!(rounds[1]["addedSteps"].as_u64().unwrap() > 0);
    assert!(rounds[1]["laneChangeCompletion"]["left"].as_f64().is_some());
    let m = dagger_out.join("model.bin");
    let (ok, out, err) = cli(&[
        "eval",
        "--demos",
        d,
        "--model",
        m.to_str().unwrap(),
        "--episodes",
        "3",
        "--json",
    ]);
    assert!(ok, "{err}");
    assert_eq!(json(&out)["episodes"], 3);
    // the law drives on a benchmark of intents only
    let (ok, _, err) = cli_fast(&["dagger", "--rounds", "0", "--epochs", "1"]);
    assert!(!ok && err.contains("i80-intent"), "{err}");
}

#[test]
fn bench_sim_prints_the_documented_fields() {
    let (ok, out, err) = cli(&["bench", "sim", "--seconds", "0.3", "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert!(v["vehicleStepsPerS"].as_f64().unwrap() > 0.0);
    assert!(v["vehicles"].as_f64().unwrap() > 10.0);
    assert_eq!(v["dt"], 0.1);
}

/// The CPU is the default; `--compute gpu` is refused before any work by every command that
/// trains: in a CPU-only build with how to get the GPU, in a build with the `gpu` feature (as
/// `make test` runs these) on a machine without an adapter with why.
#[test]
fn compute_defaults_to_the_cpu_and_the_gpu_needs_its_feature() {
    let dir = std::env::temp_dir().join(format!("tg-cli-compute-{}", std::process::id()));
    for args in [
        vec!["bench", "train", "--iterations", "1", "--compute", "gpu"],
        vec![
            "train",
            "--compute",
            "gpu",
            "--quiet",
            "--iterations",
            "1",
            "--out",
        ],
        vec![
            "experiment",
            "--compute",
            "gpu",
            "--run",
            "bc",
            "--iterations",
            "1",
            "--out",
        ],
    ] {
        let mut args = args;
        let d = dir.to_string_lossy().into_owned();
        if args.last() == Some(&"--out") {
            args.push(&d);
        }
        let (ok, _, err) = cli(&args);
        assert!(!err.contains("panicked"), "{err}");
        if cfg!(feature = "gpu") {
            assert!(ok || err.contains("no GPU device"), "{args:?}: {err}");
        } else {
            assert!(!ok, "{args:?}");
            assert!(err.contains("--features gpu"), "{args:?}: {err}");
        }
    }
    let (ok, _, err) = cli(&["bench", "train", "--iterations", "1", "--compute", "tpu"]);
    assert!(
        !ok && err.contains("invalid value 'tpu'")
            && err.contains("[possible values: cpu, gpu, ndarray]"),
        "{err}"
    );
    // a backend this build lacks is refused before anything is timed, saying how to get it; one
    // it has is timed beside the CPU's
    let (ok, out, err) = cli(&[
        "bench",
        "train",
        "--iterations",
        "1",
        "--against",
        "ndarray",
        "--json",
    ]);
    if cfg!(feature = "ndarray") {
        assert!(ok, "{err}");
        assert!(
            json(&out)["speedup"].as_f64().is_some_and(|s| s > 0.0),
            "{out}"
        );
    } else {
        assert!(!ok && err.contains("--features ndarray"), "{err}");
    }
    let (ok, out, err) = cli(&["bench", "train", "--iterations", "1", "--json"]);
    assert!(ok, "{err}");
    assert_eq!(json(&out)["compute"], "cpu");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn train_then_eval_writes_a_model_and_prints_the_metrics() {
    let dir = std::env::temp_dir().join(format!("tg-train-{}", std::process::id()));
    let cfg = dir.join("over.json");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&cfg, r#"{"episodesPerIteration": 6, "bcEpochs": 1}"#).unwrap();
    let d = dir.to_str().unwrap();
    let (ok, _, err) = cli_fast(&[
        "train",
        "--preset",
        "quick",
        "--seed",
        "3",
        "--iterations",
        "2",
        "--quiet",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        d,
    ]);
    assert!(ok, "{err}");
    let lines = std::fs::read_to_string(dir.join("metrics.jsonl")).unwrap();
    let rows: Vec<_> = lines.lines().map(json).collect();
    assert_eq!(rows.len(), 2);
    for key in [
        "discLoss",
        "selectorLoss",
        "meanReward",
        "policyKl",
        "selectionAccuracy",
        "envSteps",
        "seconds",
    ] {
        assert!(
            rows[1][key].as_f64().unwrap().is_finite(),
            "{key}: {}",
            rows[1]
        );
    }
    let model = dir.join("model.bin");
    let (ok, out, err) = cli_fast(&[
        "eval",
        "--model",
        model.to_str().unwrap(),
        "--episodes",
        "4",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert_eq!(v["episodes"], 4);
    for key in ["successRate", "collisionRate", "selectionAccuracy"] {
        let x = v[key].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&x), "{key} is a share: {v}");
    }
    // four episodes of about 13 s at highway speed; a stuck or absent ego would not get far
    let dist = v["meanDistanceM"].as_f64().unwrap();
    assert!(dist > 20.0 && dist < 450.0, "meanDistanceM {dist}: {v}");
    assert!(v["meanSteps"].as_f64().unwrap() > 1.0, "{v}");
    for s in ["left", "keep", "right"] {
        assert!(v["klPerSkill"][s].as_f64().unwrap() >= 0.0, "{v}");
    }
    // a corrupted model is refused with the file named, no panic
    let mut bytes = std::fs::read(&model).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 1;
    let bad = dir.join("bad.bin");
    std::fs::write(&bad, bytes).unwrap();
    let (ok, _, err) = cli_fast(&["eval", "--model", bad.to_str().unwrap(), "--json"]);
    assert!(
        !ok && err.contains("bad.bin") && err.contains("checksum"),
        "{err}"
    );
    // an invalid override names the field
    std::fs::write(&cfg, r#"{"omega": 2}"#).unwrap();
    let (ok, _, err) = cli_fast(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        d,
        "--quiet",
    ]);
    assert!(!ok && err.contains("omega"), "{err}");
}

#[test]
fn help_lists_every_choice() {
    let (ok, out, err) = cli(&["train", "--help"]);
    assert!(ok, "{err}");
    for list in [
        "[possible values: bc, gail, cgail, triple-gail]",
        "[possible values: paper, web, quick]",
        "[possible values: driving, rts]",
        "[possible values: cpu, gpu, ndarray]",
    ] {
        assert!(out.contains(list), "{list} in\n{out}");
    }
    let (ok, out, _) = cli(&["eval", "--help"]);
    assert!(
        ok && out.contains("[possible values: train, validation, test]"),
        "{out}"
    );
}

#[test]
fn eval_of_the_expert_replay() {
    let (ok, out, err) = cli(&["eval", "--expert", "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    // the benchmark read from its bytes is the one rebuilt from its config
    let (ok, fast, err) = cli_fast(&["eval", "--expert", "--json"]);
    assert!(ok, "{err}");
    assert_eq!(json(&fast), v);
    // bytes that do not match the recorded checksum are refused
    let bad = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("bench-bad");
    std::fs::create_dir_all(&bad).unwrap();
    for f in ["config.json", "demos.csv", "demos.bin"] {
        std::fs::copy(std::path::Path::new(bench_dir()).join(f), bad.join(f)).unwrap();
    }
    std::fs::write(bad.join("checksum.txt"), "0".repeat(64)).unwrap();
    let (ok, _, err) = cli(&["eval", "--expert", "--demos", bad.to_str().unwrap()]);
    assert!(!ok && err.contains("checksum"), "{err}");
    assert_eq!(v["successRate"], 1.0, "{v}");
    assert!(v["selectionAccuracy"].is_null());
    assert_eq!(v["episodes"], 150);
    assert_eq!(v["skillSuccessRate"], 1.0, "{v}");
}

#[test]
fn a_resumed_run_continues_exactly() {
    let base = std::env::temp_dir().join(format!("tg-resume-{}", std::process::id()));
    let (a, b) = (base.join("a"), base.join("b"));
    let over = base.join("over.json");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(&over, r#"{"episodesPerIteration": 4, "bcEpochs": 1}"#).unwrap();
    let train = |dir: &std::path::Path, iterations: &str| {
        let (ok, _, err) = cli_fast(&[
            "train",
            "--preset",
            "web",
            "--seed",
            "2",
            "--iterations",
            iterations,
            "--quiet",
            "--config",
            over.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
    };
    train(&a, "2");
    train(&b, "1");
    let model = b.join("model.bin");
    let (ok, _, err) = cli(&[
        "train",
        "--resume",
        model.to_str().unwrap(),
        "--iterations",
        "2",
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let rows = |dir: &std::path::Path| -> Vec<serde_json::Value> {
        std::fs::read_to_string(dir.join("metrics.jsonl"))
            .unwrap()
            .lines()
            .map(|l| {
                let mut v = json(l);
                // wall-clock fields (`seconds`, `rolloutSeconds`, ...) differ between runs
                for (k, x) in v.as_object_mut().unwrap() {
                    if k == "seconds" || k.ends_with("Seconds") {
                        *x = 0.into();
                    }
                }
                v
            })
            .collect()
    };
    let (ra, rb) = (rows(&a), rows(&b));
    assert_eq!(rb.len(), 2, "the resumed run appended its iteration");
    assert_eq!(ra, rb);
    let (ok, _, err) = cli(&["train", "--resume", model.to_str().unwrap(), "--seed", "4"]);
    assert!(!ok && err.contains("--seed"), "{err}");
}

#[test]
fn trivial_controllers_and_every_algorithm_from_the_cli() {
    let (ok, out, err) = cli_fast(&["eval", "--controller", "zero", "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    let skill = v["skillSuccessRate"].as_f64().unwrap();
    assert!(skill <= 0.34, "a controller that never changes lanes: {v}");
    assert!(v["selectionAccuracy"].is_null());
    let (ok, _, err) = cli_fast(&["eval", "--controller", "fly", "--json"]);
    assert!(
        !ok && err.contains("[possible values: zero, keep, autopilot, intent-autopilot, expert]"),
        "{err}"
    );
    let (ok, _, err) = cli_fast(&["eval", "--controller", "keep", "--expert"]);
    assert!(!ok && err.contains("cannot be used with"), "{err}");
    let dir = std::env::temp_dir().join(format!("tg-algos-{}", std::process::id()));
    for algo in ["bc", "gail", "cgail", "triple-gail"] {
        let d = dir.join(algo);
        let (ok, _, err) = cli_fast(&[
            "train",
            "--algo",
            algo,
            "--preset",
            "web",
            "--iterations",
            "1",
            "--quiet",
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(ok, "{algo}: {err}");
        let (ok, out, err) = cli_fast(&[
            "eval",
            "--model",
            d.join("model.bin").to_str().unwrap(),
            "--split",
            "validation",
            "--json",
        ]);
        assert!(ok, "{algo}: {err}");
        let v = json(&out);
        assert_eq!(v["episodes"], 51, "{algo}: {v}");
        let has_selector = algo == "cgail" || algo == "triple-gail";
        assert_eq!(
            v["selectionAccuracy"].is_number(),
            has_selector,
            "{algo}: {v}"
        );
        let rows = std::fs::read_to_string(d.join("metrics.jsonl")).unwrap();
        let m = json(rows.lines().next().unwrap());
        assert_eq!(
            m["envSteps"].as_f64().unwrap() == 0.0,
            algo == "bc",
            "{algo}: {m}"
        );
    }
    let (ok, _, err) = cli_fast(&["train", "--algo", "dagger", "--quiet"]);
    assert!(
        !ok && err.contains("[possible values: bc, gail, cgail, triple-gail]"),
        "{err}"
    );
}

#[test]
fn the_experiment_grid_runs_resumes_and_renders() {
    let dir = std::env::temp_dir().join(format!("tg-exp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let args = [
        "experiment",
        "--preset",
        "web",
        "--iterations",
        "2",
        "--seeds",
        "2",
        "--variants",
        "bc,cgail,triple-gail,triple-gail-short-lags",
        "--curve-every",
        "1",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ];
    let (ok, out, err) = cli_fast(&args);
    assert!(ok, "{err}");
    let runs = std::fs::read_dir(dir.join("runs")).unwrap().count();
    assert_eq!(runs, 8, "4 variants x 2 seeds");
    let t1 = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    for row in [
        "| BC | 2 |",
        "| CGAIL | 2 |",
        "| Triple-GAIL | 2 |",
        "| Triple-GAIL+label | 2 |",
        "| Triple-GAIL, no hysteresis | 2 |",
        "| Triple-GAIL, lags up to 40 steps | 2 |",
        "| zero controller",
    ] {
        assert!(t1.contains(row), "{row} in\n{t1}");
    }
    let t2 = std::fs::read_to_string(dir.join("table2.md")).unwrap();
    assert!(
        t2.contains("| Triple-GAIL | 2 |") && t2.contains("| rule:"),
        "{t2}"
    );
    assert!(out.contains("skill success"), "the tables are printed");
    let fig = std::fs::read_to_string(dir.join("fig2.svg")).unwrap();
    assert!(
        fig.matches("<polyline").count() > 100,
        "trajectories are drawn"
    );
    assert!(std::fs::read_to_string(dir.join("curves.svg"))
        .unwrap()
        .contains("triple-gail"));
    let run: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("runs/triple-gail-s1.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(run["curve"].as_array().unwrap().len(), 2);
    assert!(run["testLabel"].is_object() && run["traces"].is_array());
    // the deployment rule's ablation is measured for a selector, on the same test episodes
    let raw = &run["deployments"]["no-hysteresis"];
    assert_eq!(
        raw["perEpisode"].as_array().map(Vec::len),
        run["test"]["perEpisode"].as_array().map(Vec::len)
    );
    let short: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("runs/triple-gail-short-lags-s1.json")).unwrap(),
    )
    .unwrap();
    assert!(short["deployments"]["no-hysteresis"].is_object());
    let bc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("runs/bc-s1.json")).unwrap())
            .unwrap();
    assert!(bc.get("deployments").is_none(), "BC has no selector");
    // resumable: a finished run is kept, a missing one is redone
    let kept = std::fs::metadata(dir.join("runs/bc-s1.json"))
        .unwrap()
        .modified()
        .unwrap();
    std::fs::remove_file(dir.join("runs/cgail-s2.json")).unwrap();
    let (ok, _, err) = cli_fast(&args);
    assert!(ok, "{err}");
    assert!(dir.join("runs/cgail-s2.json").exists());
    let again = std::fs::metadata(dir.join("runs/bc-s1.json"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(kept, again);
    let (ok, _, err) = cli_fast(&[
        "experiment",
        "--variants",
        "dagger",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("variant `dagger` is unknown"), "{err}");
    // the sweep reads experiment directories back as one table and one figure
    let point = format!("synthetic={}", dir.display());
    let sweep = dir.join("sweep");
    let (ok, out, err) = cli(&[
        "sweep",
        &point,
        "--seeds",
        "1",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("| synthetic | triple-gail | 1 |"), "{out}");
    assert!(std::fs::read_to_string(sweep.join("beta-sweep.svg"))
        .unwrap()
        .contains("<polyline"));
    // a folder records its benchmark, so a bare DIR is labelled by its beta ("synthetic" here)
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("benchmark.json")).unwrap())
            .unwrap();
    assert_eq!(record["checksum"], run["fingerprint"], "{record}");
    assert!(record["intentLaw"].is_null(), "{record}");
    let (ok, bare, err) = cli(&[
        "sweep",
        dir.to_str().unwrap(),
        "--seeds",
        "1",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(bare, out, "labelled by the folder's own record");
    // a folder without the record (made before it was kept) needs its label
    std::fs::remove_file(dir.join("benchmark.json")).unwrap();
    let (ok, _, err) = cli(&["sweep", dir.to_str().unwrap(), "--out", "target/x"]);
    assert!(!ok && err.contains("give the point as LABEL=DIR"), "{err}");
}

#[test]
fn a_benchmark_from_ngsim_files_trains_and_evaluates_end_to_end() {
    let dir = std::env::temp_dir().join(format!("tg-ngsim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // two time periods: the shipped sample (25 s: too short to give every split a window that
    // reaches the end of the road within its time limit) and three minutes of recorded traffic
    // in the same format
    let period = dir.join("period-2.csv");
    let (ok, _, err) = cli(&[
        "scene",
        "--seed",
        "11",
        "--seconds",
        "180",
        "--density",
        "30",
        "--out",
        period.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let bench = dir.join("bench");
    let (ok, out, err) = cli(&[
        "demos",
        "--ngsim",
        "datasets/ngsim-sample/i80-sample.csv",
        period.to_str().unwrap(),
        "--validation-share",
        "0.25",
        "--test-share",
        "0.25",
        "--out",
        bench.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&out);
    // the 25 s sample gives no window within one period: it is left out, and says why
    assert_eq!(v["scenes"], 1, "{v}");
    assert!(
        err.contains("no demonstrations in ") && err.contains("i80-sample.csv: its 85 cars"),
        "{err}"
    );
    for split in ["train", "validation", "test"] {
        let n: u64 = ["left", "keep", "right"]
            .iter()
            .map(|s| v[split][*s].as_u64().unwrap())
            .sum();
        assert!(n > 0, "{split} has demonstrations: {v}");
    }
    assert!(v["expertReplaySuccess"].as_f64().unwrap() > 0.9, "{v}");
    for f in ["ngsim.json", "demos.csv", "checksum.txt"] {
        assert!(bench.join(f).exists(), "{f}");
    }
    let model_dir = dir.join("run");
    let (ok, _, err) = cli(&[
        "train",
        "--demos",
        bench.to_str().unwrap(),
        "--preset",
        "web",
        "--iterations",
        "1",
        "--quiet",
        "--out",
        model_dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let (ok, out, err) = cli(&[
        "eval",
        "--demos",
        bench.to_str().unwrap(),
        "--model",
        model_dir.join("model.bin").to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    assert_eq!(
        json(&out)["episodes"].as_u64(),
        Some(
            v["test"]
                .as_object()
                .unwrap()
                .values()
                .map(|x| x.as_u64().unwrap())
                .sum()
        )
    );
    // the marginal policy's mean drives the same episodes; it excludes the true labels
    let (b, m) = (
        bench.to_str().unwrap(),
        model_dir.join("model.bin").to_str().unwrap().to_string(),
    );
    let (ok, mixed, err) = cli(&["eval", "--demos", b, "--model", &m, "--mixture", "--json"]);
    assert!(ok, "{err}");
    assert_eq!(json(&mixed)["episodes"], json(&out)["episodes"]);
    let (ok, _, err) = cli(&[
        "eval",
        "--demos",
        b,
        "--model",
        &m,
        "--mixture",
        "--demo-labels",
    ]);
    assert!(!ok && err.contains("cannot be used with"), "{err}");
    // a changed file no longer matches the recorded checksum
    let text = std::fs::read_to_string(&period).unwrap();
    let keep: Vec<&str> = text.lines().take(text.lines().count() / 2).collect();
    std::fs::write(&period, keep.join("\n") + "\n").unwrap();
    let (ok, _, err) = cli(&[
        "eval",
        "--demos",
        bench.to_str().unwrap(),
        "--controller",
        "zero",
    ]);
    assert!(
        !ok && (err.contains("checksum") || err.contains("period-2.csv")),
        "{err}"
    );
}

#[test]
fn two_shards_merged_give_the_single_run() {
    let base = std::env::temp_dir().join(format!("tg-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (one, two) = (base.join("one"), base.join("sharded"));
    let grid = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "experiment",
            "--preset",
            "web",
            "--iterations",
            "1",
            "--seeds",
            "2",
            "--variants",
            "bc,gail",
            "--curve-every",
            "1",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (ok, _, err) = cli_fast(&args);
        assert!(ok, "{err}");
    };
    grid(&one, &[]);
    grid(&two, &["--shard", "0/2"]);
    let count = || std::fs::read_dir(two.join("runs")).unwrap().count();
    assert_eq!(count(), 2, "half of the 4 runs");
    assert!(!two.join("table1.md").exists(), "a shard renders nothing");
    grid(&two, &["--shard", "1/2"]);
    assert_eq!(count(), 4);
    let (ok, _, err) = cli(&["experiment", "--merge", "--out", two.to_str().unwrap()]);
    assert!(ok, "{err}");
    for f in ["table1.md", "table2.md"] {
        let a = std::fs::read_to_string(one.join(f)).unwrap();
        let b = std::fs::read_to_string(two.join(f)).unwrap();
        assert_eq!(a, b, "{f}: 2 shards = 1 run");
    }
    let (ok, _, err) = cli_fast(&[
        "experiment",
        "--shard",
        "2/2",
        "--out",
        two.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("--shard must be I/N"), "{err}");
}

#[test]
fn rts_play_and_bench_report_as_documented() {
    let args = [
        "rts",
        "play",
        "--a",
        "simple",
        "--b",
        "hit-n-run",
        "--games",
        "40",
        "--seed",
        "3",
        "--json",
    ];
    let (ok, out, err) = cli(&args);
    assert!(ok, "{err}");
    let v = json(&out);
    let n = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"));
    assert_eq!(n("games"), 40.0);
    assert_eq!(n("wins") + n("losses") + n("ties"), 40.0);
    assert!((n("winRate") - n("wins") / (n("wins") + n("losses"))).abs() < 1e-12);
    assert!(n("meanTicks") > 0.0 && n("ticksPerS") > 0.0);
    // the same seed replays the same games
    let (_, again, _) = cli(&args);
    assert_eq!(json(&again)["wins"], v["wins"]);
    let (ok, _, err) = cli(&["rts", "play", "--a", "simpel", "--b", "simple"]);
    assert!(!ok && err.contains("`simpel` is unknown"), "{err}");
    // the instruction experts, and any player at another frame skip
    let (ok, out, err) = cli(&[
        "rts",
        "play",
        "--a",
        "instructions-simple@50",
        "--b",
        "simple@50",
        "--games",
        "4",
        "--json",
    ]);
    assert!(ok, "{err}");
    assert_eq!(json(&out)["games"], 4);
    let (ok, _, err) = cli(&[
        "rts", "play", "--a", "simple", "--b", "simple", "--games", "0",
    ]);
    assert!(!ok && err.contains("games must be at least 1"), "{err}");
    let (ok, out, err) = cli(&["bench", "rts", "--games", "20", "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert_eq!(v["games"], 20);
    assert!(v["ticksPerS"].as_f64().unwrap() > 0.0 && v["ratioToElf"].as_f64().unwrap() > 0.0);
}

#[test]
fn rts_experts_play_and_rts_demos_write_the_committed_dataset() {
    let rate = |b: &str| {
        let (ok, out, err) = cli(&[
            "rts",
            "play",
            "--a",
            "expert-simple",
            "--b",
            b,
            "--games",
            "60",
            "--json",
        ]);
        assert!(ok, "{err}");
        json(&out)["winRate"].as_f64().unwrap()
    };
    let (matched, mismatched) = (rate("simple"), rate("hit-n-run"));
    assert!(matched > mismatched, "{matched} vs {mismatched}");
    let dir = std::env::temp_dir().join(format!("tg-rts-demos-{}", std::process::id()));
    let (ok, out, err) = cli(&["rts", "demos", "--out", dir.to_str().unwrap(), "--json"]);
    assert!(ok, "{err}");
    let v = json(&out);
    assert_eq!(v["splits"].as_array().unwrap().len(), 6);
    for f in ["config.json", "demos.csv", "checksum.txt"] {
        let want = std::fs::read_to_string(format!("datasets/minirts/{f}")).unwrap();
        let got = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(got == want, "datasets/minirts/{f} is stale: regenerate it");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let (ok, _, err) = cli(&["rts", "demos", "--test", "0"]);
    assert!(
        !ok && err.contains("must each be at least one game"),
        "{err}"
    );
}

#[test]
fn train_and_eval_run_on_the_rts_task_and_a_model_plays_rts() {
    let dir = std::env::temp_dir().join(format!("tg-rts-train-{}", std::process::id()));
    let (ok, err) = train_rts(&dir, &["--algo", "triple-gail", "--iterations", "2"]);
    assert!(ok, "{err}");
    let model = dir.join("model.bin");
    let m = model.to_str().unwrap();
    let (ok, stdout, err) = cli(&[
        "eval", "--task", "rts", "--model", m, "--games", "6", "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&stdout);
    for k in ["vsSimple", "vsHitNRun"] {
        assert_eq!(v[k]["report"]["games"], 6, "{v}");
        let acc = v[k]["selectionAccuracy"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&acc), "{v}");
        assert_eq!(v[k]["outcomes"].as_array().unwrap().len(), 6, "{v}");
    }
    // the selector on the experts' test games, with and without the previous action
    assert_eq!(
        v["demoSelection"]["withPrev"].as_array().unwrap().len(),
        2,
        "{v}"
    );
    // the ablations train from the CLI too: one action a decision, the current frame alone
    let cat = dir.join("categorical");
    let (ok, err) = train_rts(
        &cat,
        &[
            "--algo",
            "bc",
            "--iterations",
            "2",
            "--rts-head",
            "categorical",
            "--current-frame",
        ],
    );
    assert!(ok, "{err}");
    assert!(
        eval_rts(&cat.join("model.bin"), 2)["demoSelection"].is_null(),
        "BC has no selector"
    );
    let (ok, _, err) = cli(&["train", "--task", "rts", "--rts-head", "softmax"]);
    assert!(!ok && err.contains("softmax"), "{err}");
    let model_player = format!("model:{m}");
    let (ok, stdout, err) = cli(&[
        "rts",
        "play",
        "--a",
        &model_player,
        "--b",
        "simple",
        "--games",
        "4",
        "--json",
    ]);
    assert!(ok, "{err}");
    assert_eq!(json(&stdout)["games"], 4);
    // a driving model is refused by the RTS commands, and an unknown task is named
    let (ok, _, err) = cli(&["eval", "--task", "chess", "--model", m]);
    assert!(
        !ok && err.contains("invalid value 'chess'")
            && err.contains("[possible values: driving, rts]"),
        "{err}"
    );
    // the controllers drive: on Mini-RTS the rows that learn nothing are players
    let (ok, _, err) = cli(&["eval", "--task", "rts", "--expert"]);
    assert!(
        !ok && err.contains("eval needs --model") && err.contains("rts play"),
        "{err}"
    );
    let (ok, stdout, err) = cli(&[
        "bench",
        "train",
        "--task",
        "rts",
        "--preset",
        "web",
        "--iterations",
        "1",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v = json(&stdout);
    assert_eq!(v["task"], "minirts");
    assert!(
        v["secondsPerIteration"].as_f64().unwrap() > 0.0
            && v["ratioToReplay"].as_f64().unwrap() > 0.0
    );
    // the opponent-reading selector: trained, evaluated on the crossed games too, and refused
    // without the memory it reads
    let opp = dir.join("opponent");
    let (ok, err) = train_rts(
        &opp,
        &[
            "--algo",
            "triple-gail",
            "--rts-selector",
            "opponent",
            "--rts-clock",
            "--iterations",
            "1",
        ],
    );
    assert!(ok, "{err}");
    let v = eval_rts(&opp.join("model.bin"), 4);
    let crossed = v["demoSelection"]["crossed"]
        .as_array()
        .expect("crossed games scored");
    assert!(
        crossed
            .iter()
            .all(|a| (0.0..=1.0).contains(&a.as_f64().unwrap())),
        "{v}"
    );
    let (ok, err) = train_rts(
        &opp,
        &[
            "--rts-selector",
            "opponent",
            "--current-frame",
            "--iterations",
            "1",
        ],
    );
    assert!(!ok && err.contains("needs the memory"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_experiment_renders_table_three_for_the_rts_task() {
    let dir = std::env::temp_dir().join(format!("tg-rts-exp-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    // refused before any run starts, by the task's own check
    let (ok, _, err) = cli(&[
        "experiment",
        "--task",
        "rts",
        "--games",
        "0",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(
        !ok && err.contains("--games") && err.contains("at least 1"),
        "{err}"
    );
    assert!(!dir.join("runs").exists());
    let (ok, stdout, err) = cli(&[
        "experiment",
        "--task",
        "rts",
        "--seeds",
        "1",
        "--iterations",
        "1",
        "--games",
        "4",
        "--variants",
        "bc,triple-gail",
        "--out",
        out,
        "--quiet",
    ]);
    assert!(ok, "{err}");
    for row in [
        "| BC |",
        "| Triple-GAIL |",
        "| Triple-GAIL+label |",
        "| Expert matched |",
    ] {
        assert!(stdout.contains(row), "{row}:\n{stdout}");
    }
    for f in [
        "table3.md",
        "selection.md",
        "differences.md",
        "diagnosis.md",
        "curves.svg",
        "scripted.json",
        "runs/bc-s1.json",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let sel = std::fs::read_to_string(dir.join("selection.md")).unwrap();
    assert!(sel.contains("fogged ceiling"), "{sel}");
    // rendering again from the run files alone gives the same table
    let (ok, again, err) = cli(&["experiment", "--task", "rts", "--merge", "--out", out]);
    assert!(ok, "{err}");
    assert_eq!(again, stdout);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `train --task rts --quiet --out OUT` with `args`: whether it succeeded, and its stderr.
fn train_rts(out: &std::path::Path, args: &[&str]) -> (bool, String) {
    let mut all = vec![
        "train",
        "--task",
        "rts",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let (ok, _, err) = cli(&all);
    (ok, err)
}

/// `eval --task rts` of a model over `games` games per AI, as JSON.
fn eval_rts(model: &std::path::Path, games: usize) -> serde_json::Value {
    let g = games.to_string();
    let m = model.to_str().unwrap();
    let (ok, out, err) = cli(&[
        "eval", "--task", "rts", "--model", m, "--games", &g, "--json",
    ]);
    assert!(ok, "{err}");
    json(&out)
}

/// `eval` of a shipped page model on the test split, as JSON.
fn eval_test_split(model: &str) -> serde_json::Value {
    let (ok, out, err) = cli(&["eval", "--model", model, "--split", "test", "--json"]);
    assert!(ok, "{err}");
    json(&out)
}

#[test]
fn the_pretrained_model_of_the_page_scores_as_documented() {
    let v = eval_test_split("www/models/triple-gail-web.bin");
    let n = |k: &str| v[k].as_f64().unwrap();
    // www/models/README.md: success 93.3%, skill success 82.7%, selection accuracy 91.0%
    assert_eq!(n("episodes"), 150.0);
    assert!((n("skillSuccessRate") - 0.827).abs() < 0.02, "{v}");
    assert!((n("successRate") - 0.933).abs() < 0.02, "{v}");
    assert!((n("selectionAccuracy") - 0.910).abs() < 0.02, "{v}");
    // the page's Compare: GAIL, success 91.3%, skill success 77.3%, no selector
    let g = eval_test_split("www/models/gail-web.bin");
    let n = |k: &str| g[k].as_f64().unwrap();
    assert!((n("skillSuccessRate") - 0.773).abs() < 0.02, "{g}");
    assert!((n("successRate") - 0.913).abs() < 0.02, "{g}");
}

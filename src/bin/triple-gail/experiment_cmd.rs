//! `experiment`: the grid of Tables I and II (every variant x seeds) with one progress bar,
//! resumable (finished runs are kept as files), each run a child process so that the runs are
//! independent and both cores work; then the tables and figures from the run files.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use indicatif::{ProgressBar, ProgressStyle};

use triple_gail::data::DemoSet;
use triple_gail::data::Split;
use triple_gail::eval::deployments::ARGMAX;
use triple_gail::eval::{
    evaluate_controller, evaluate_expert, expert_traces, label_rule_accuracy, Controller,
};
use triple_gail::experiment::grid::{self as experiment, GridSettings};
use triple_gail::experiment::records::{intent_baselines, Baselines, RunRecord};
use triple_gail::report::{figures, intent_tables, tables};
use triple_gail::task::{HighwayTask, Task};

use crate::data_cmd::DemoSource;
use triple_gail::eval::rts_selection::selection_baselines;
use triple_gail::experiment::rts::{scripted_rows, RtsRunRecord, ScriptedRow, RTS_VARIANTS};
use triple_gail::report::rts_tables::{diagnosis_table, rts_differences, selection_table, table3};
use triple_gail::task::TaskKind;
use triple_gail::{Error, Result};

fn io(p: &Path, e: std::io::Error) -> Error {
    Error::file(p, e)
}

fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_vec(v).expect("serialisable")).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// The driving benchmark `set` as a directory under `out` that holds its demonstrations as bytes
/// (`benchmark-CHECKSUM/`, as `demos --bytes` writes and `--demos DIR` reads), so that the grid's
/// runs read it in a fraction of a second instead of each rebuilding it (about 7 s a run). Files
/// are written through temporary names: shards started at once never read a half-written one.
fn share_benchmark(out: &Path, set: &DemoSet) -> Result<DemoSource> {
    let sum = set.checksum();
    let dir = out.join(format!("benchmark-{}", &sum[..16.min(sum.len())]));
    std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
    let put = |name: &str, bytes: &[u8]| -> Result<()> {
        let p = dir.join(name);
        if std::fs::read(&p).is_ok_and(|b| b == bytes) {
            return Ok(());
        }
        let tmp = dir.join(format!("{name}.{}.tmp", std::process::id()));
        std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
        std::fs::rename(&tmp, &p).map_err(|e| io(&p, e))
    };
    put("demos.bin", &set.to_bytes())?;
    put("checksum.txt", format!("{sum}\n").as_bytes())?;
    Ok(DemoSource::Dir(dir))
}

fn run_file(out: &Path, variant: &str, seed: u64) -> PathBuf {
    out.join("runs").join(format!("{variant}-s{seed}.json"))
}

/// Figure 2's panels beside the expert's: (title, variant).
const FIG2: [(&str, &str); 4] = [
    ("BC", "bc"),
    ("GAIL", "gail"),
    ("CGAIL", "cgail"),
    ("Triple-GAIL", "triple-gail"),
];

/// Options of `experiment`.
pub struct ExperimentArgs<'a> {
    pub grid: GridSettings,
    pub seeds: u64,
    pub out: &'a Path,
    pub jobs: usize,
    pub variants: Option<Vec<String>>,
    pub demos: &'a DemoSource,
    pub quiet: bool,
    /// Run only the grid's runs `k` with `k % n == i` (`--shard i/n`), and render nothing.
    pub shard: Option<(usize, usize)>,
    /// Driving (Tables I and II) or RTS (Table III).
    pub task: TaskKind,
    /// RTS: test games per AI and model.
    pub games: usize,
}

/// `I/N` with `I < N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        Error::config(
            "--shard",
            format!("must be I/N with 0 <= I < N, got \"{s}\""),
        )
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// One run in this process (what the children do).
pub fn run_one(
    variant: &str,
    seed: u64,
    grid: &GridSettings,
    out: &Path,
    demos: &DemoSource,
    (kind, games): (TaskKind, usize),
) -> Result<()> {
    let v = experiment::variant(variant)?;
    // Figure 2 draws the first seed of the four algorithms (driving)
    let traces = seed == 1 && FIG2.iter().any(|(_, n)| *n == variant);
    let record = demos.load_any(kind)?.run(grid, &v, seed, games, traces)?;
    write_json(&run_file(out, variant, seed), &record)
}

/// The whole grid, then the tables and figures.
pub fn experiment(a: ExperimentArgs) -> Result<()> {
    let mut names: Vec<String> = match &a.variants {
        Some(v) => {
            for n in v {
                experiment::variant(n)?;
            }
            v.clone()
        }
        None if a.task == TaskKind::Rts => RTS_VARIANTS.iter().map(|v| v.to_string()).collect(),
        None => experiment::variants()
            .iter()
            .filter(|v| v.name != experiment::ABSORBING)
            .map(|v| v.name.to_string())
            .collect(),
    };
    if a.task == TaskKind::Rts && a.games == 0 {
        return Err(Error::config("--games", "must be at least 1"));
    }
    if a.seeds == 0 || a.jobs == 0 {
        return Err(Error::config("--seeds, --jobs", "must be at least 1"));
    }
    let runs_dir = a.out.join("runs");
    let logs = a.out.join("logs");
    for d in [&runs_dir, &logs] {
        std::fs::create_dir_all(d).map_err(|e| io(d, e))?;
    }
    let baselines_file = a.out.join("baselines.json");
    let scripted_file = a.out.join("scripted.json");
    let shared;
    let demos = if a.task == TaskKind::Rts {
        if !scripted_file.exists() {
            write_json(&scripted_file, &scripted_rows(a.games, a.seeds)?)?;
        }
        a.demos
    } else {
        let set = a.demos.load()?;
        if a.variants.is_none() {
            // a variant that cuts the history runs only where the benchmark has more, the onset
            // head only where the demonstrations record the experts' decisions
            let lags = triple_gail::task::history_size(&set);
            let decisions = set.demos.iter().all(|d| d.intent.is_some());
            // and the Mini-RTS ablations only there
            names.retain(|n| {
                experiment::variant(n).is_ok_and(|v| {
                    v.rts.is_none() && v.history.is_none_or(|h| h < lags) && (decisions || !v.onset)
                })
            });
        }
        shared = share_benchmark(a.out, &set)?;
        if !baselines_file.exists() {
            write_json(&baselines_file, &baselines(&HighwayTask::new(set)?)?)?;
        }
        &shared
    };
    let mut todo: Vec<(String, u64)> = Vec::new();
    let mut total = 0;
    let mut k = 0;
    for seed in 1..=a.seeds {
        for n in &names {
            let mine = a.shard.is_none_or(|(i, m)| k % m == i);
            k += 1;
            if !mine {
                continue;
            }
            total += 1;
            if !run_file(a.out, n, seed).exists() {
                todo.push((n.clone(), seed));
            }
        }
    }
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} runs, eta {eta} {msg}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.set_position(total - todo.len() as u64);
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    let exe = std::env::current_exe().map_err(Error::Io)?;
    let preset_name = serde_json::to_value(a.grid.preset)
        .expect("a preset serialises")
        .as_str()
        .expect("a string")
        .to_string();
    let mut running: Vec<(String, u64, Child)> = Vec::new();
    let mut failed = Vec::new();
    todo.reverse();
    while !todo.is_empty() || !running.is_empty() {
        while running.len() < a.jobs {
            let Some((v, seed)) = todo.pop() else { break };
            let log = logs.join(format!("{v}-s{seed}.log"));
            let file = std::fs::File::create(&log).map_err(|e| io(&log, e))?;
            let mut cmd = Command::new(&exe);
            cmd.args(["experiment", "--run", &v, "--seed", &seed.to_string()])
                .args(["--preset", &preset_name])
                .args(["--curve-every", &a.grid.curve_every.to_string()])
                .args(["--compute", a.grid.compute.name()]);
            if a.task == TaskKind::Rts {
                cmd.args(["--task", "rts", "--games", &a.games.to_string()]);
            }
            if let Some(n) = a.grid.iterations {
                cmd.args(["--iterations", &n.to_string()]);
            }
            let child = cmd
                .args(demos.args())
                .arg("--out")
                .arg(a.out)
                .stdout(Stdio::null())
                .stderr(file)
                .spawn()
                .map_err(Error::Io)?;
            running.push((v, seed, child));
        }
        bar.set_message(
            running
                .iter()
                .map(|(v, s, _)| format!("{v}-s{s}"))
                .collect::<Vec<_>>()
                .join(" "),
        );
        std::thread::sleep(std::time::Duration::from_millis(200));
        let mut still = Vec::new();
        for (v, s, mut c) in running {
            match c.try_wait().map_err(Error::Io)? {
                Some(status) => {
                    if !status.success() {
                        failed.push(format!(
                            "{v}-s{s} (see {})",
                            logs.join(format!("{v}-s{s}.log")).display()
                        ));
                    }
                    bar.inc(1);
                }
                None => still.push((v, s, c)),
            }
        }
        running = still;
    }
    bar.finish_and_clear();
    if !failed.is_empty() {
        return Err(Error::Data(format!("runs failed: {}", failed.join(", "))));
    }
    if let Some((i, n)) = a.shard {
        eprintln!(
            "shard {i}/{n} done; `experiment --merge --out {}` renders the tables once every shard is",
            a.out.display()
        );
        return Ok(());
    }
    render(a.out, demos, a.task)
}

/// The rows that learn nothing, on the test split.
fn baselines(task: &HighwayTask) -> Result<Baselines> {
    let c = |k| evaluate_controller(task, k, Split::Test, None);
    Ok(Baselines {
        zero: c(Controller::Zero)?,
        keep: c(Controller::Keep)?,
        autopilot: c(Controller::Autopilot)?,
        expert: evaluate_expert(task, &task.episodes(Split::Test))?,
        label_rule: label_rule_accuracy(task, Split::Test, 3),
        intent: if task.demos().intent_law.is_some() {
            intent_baselines(task)?
        } else {
            Default::default()
        },
    })
}

/// Every run file under `out/runs`, in name order.
pub(crate) fn read_runs<T: serde::de::DeserializeOwned>(out: &Path) -> Result<Vec<T>> {
    let runs_dir = out.join("runs");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&runs_dir)
        .map_err(|e| io(&runs_dir, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    entries.sort();
    let mut runs = Vec::new();
    for p in entries {
        let text = std::fs::read_to_string(&p).map_err(|e| io(&p, e))?;
        runs.push(
            serde_json::from_str(&text)
                .map_err(|e| Error::Data(format!("{}: {e}", p.display())))?,
        );
    }
    Ok(runs)
}

/// Table III and its learning curves from the RTS run files under `out`.
fn render_rts(out: &Path, demos: &DemoSource) -> Result<()> {
    let runs: Vec<RtsRunRecord> = read_runs(out)?;
    let sf = out.join("scripted.json");
    let scripted: Vec<ScriptedRow> =
        serde_json::from_str(&std::fs::read_to_string(&sf).map_err(|e| io(&sf, e))?)
            .map_err(|e| Error::Data(format!("{}: {e}", sf.display())))?;
    let set = demos.load_any(TaskKind::Rts)?;
    let task = triple_gail::task::RtsTask::new(set.rts("Table III")?.clone());
    let trained_on = runs.first().map(|r| r.fingerprint.clone());
    // the rows that learn nothing read the experts' games the runs were trained on
    let baselines = match trained_on {
        Some(f) if f == task.fingerprint() => selection_baselines(&task, Split::Test)?,
        _ => Vec::new(),
    };
    let t3 = table3(&runs, &scripted);
    for (name, text) in [
        ("table3.md", t3.clone()),
        ("selection.md", selection_table(&runs, &baselines)),
        ("differences.md", rts_differences(&runs)),
        ("diagnosis.md", diagnosis_table(&runs)),
    ] {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| io(&p, e))?;
    }
    let named: Vec<(&str, &[experiment::CurvePoint])> = runs
        .iter()
        .map(|r| (r.variant.as_str(), r.curve.as_slice()))
        .collect();
    let svg = figures::curves_of(
        &named,
        &RTS_VARIANTS,
        [
            "validation win rate (mean of both AIs)",
            "validation selection accuracy",
        ],
    );
    let p = out.join("curves.svg");
    std::fs::write(&p, svg).map_err(|e| io(&p, e))?;
    let p = out.join("fig3.svg");
    std::fs::write(&p, figures::rts_frames(1, &[600, 1500, 30_000])).map_err(|e| io(&p, e))?;
    println!("{t3}");
    eprintln!(
        "wrote {}/table3.md, selection.md, differences.md, diagnosis.md, curves.svg and fig3.svg from {} runs",
        out.display(),
        runs.len()
    );
    Ok(())
}

/// Tables I and II, Figure 2 and the learning curves from the run files under `out` (Table III
/// and its curves for the RTS task).
pub fn render(out: &Path, demos: &DemoSource, kind: TaskKind) -> Result<()> {
    if kind == TaskKind::Rts {
        return render_rts(out, demos);
    }
    let runs: Vec<RunRecord> = read_runs(out)?;
    let bf = out.join("baselines.json");
    let base: Baselines =
        serde_json::from_str(&std::fs::read_to_string(&bf).map_err(|e| io(&bf, e))?)
            .map_err(|e| Error::Data(format!("{}: {e}", bf.display())))?;
    let t1 = tables::table1(&runs, &base);
    let t2 = tables::table2(&runs, &base);
    let write = |name: &str, s: &str| {
        let p = out.join(name);
        std::fs::write(&p, s).map_err(|e| io(&p, e))
    };
    let diffs = triple_gail::report::differences::differences(&runs);
    write("table1.md", &t1)?;
    write("table2.md", &t2)?;
    write("differences.md", &diffs)?;
    if runs.iter().any(|r| r.deployments.contains_key(&ARGMAX)) {
        let it = intent_tables::intent_table(&runs, &base);
        let id = intent_tables::intent_differences(&runs);
        write("intent.md", &it)?;
        write("intent-differences.md", &id)?;
        let phases = intent_tables::intent_table2(&runs, &base);
        write("table2-phases.md", &phases)?;
        println!("{phases}");
        println!("{it}\n{id}");
    }
    let trained_on = runs
        .first()
        .map(|r| r.fingerprint.clone())
        .unwrap_or_default();
    let task = demos.task()?;
    let mut panels = Vec::new();
    if task.fingerprint() == trained_on {
        panels.push((
            "expert".to_string(),
            expert_traces(&task, Split::Test),
            true,
        ));
    }
    for (title, v) in FIG2 {
        if let Some(tr) = runs.iter().find(|r| r.variant == v && r.traces.is_some()) {
            let by_label = !tr.config.has_selector();
            panels.push((
                title.to_string(),
                tr.traces.clone().expect("checked"),
                by_label,
            ));
        }
    }
    write("fig2.svg", &figures::fig2(&panels))?;
    if runs.iter().any(|r| r.commanded_traces.is_some()) {
        let mut columns = Vec::new();
        if task.fingerprint() == trained_on {
            columns.push((
                "experts".to_string(),
                triple_gail::eval::commanded_traces::expert_commanded_traces(&task)?,
            ));
        }
        for (title, v) in FIG2 {
            let run = runs.iter().find(|r| r.variant == v);
            if let Some(tr) = run.and_then(|r| r.commanded_traces.clone()) {
                columns.push((title.to_string(), tr));
            }
        }
        write("fig2-commanded.svg", &figures::fig2_commanded(&columns))?;
    }
    let names: Vec<&str> = experiment::variants().iter().map(|v| v.name).collect();
    write("curves.svg", &figures::curves(&runs, &names))?;
    println!("{t1}\n{t2}\n{diffs}");
    eprintln!(
        "wrote {}/table1.md, table2.md, differences.md, fig2.svg and curves.svg from {} runs",
        out.display(),
        runs.len()
    );
    Ok(())
}

//! `experiment`: the grid of Tables I and II (every variant x seeds) with one progress bar,
//! resumable (finished runs are kept as files), each run a child process so that the runs are
//! independent and both cores work; then the tables and figures from the run files.

use std::path::Path;
use std::process::{Child, Command, Stdio};

use indicatif::{ProgressBar, ProgressStyle};

use triple_gail::choice::Choice;
use triple_gail::eval::tasks::AnyDemos;
use triple_gail::experiment::folder::ExperimentDir;
use triple_gail::experiment::grid::{self as experiment, GridSettings};
use triple_gail::experiment::plan::{default_variants, prepare};
use triple_gail::report::render::FIG2;
use triple_gail::task::TaskKind;
use triple_gail::{Error, Result};

use crate::data_cmd::DemoSource;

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
    let dir = ExperimentDir::new(out);
    dir.write_json(&dir.run_file(variant, seed), &record)
}

/// The whole grid, then the tables and figures.
pub fn experiment(a: ExperimentArgs) -> Result<()> {
    if a.seeds == 0 || a.jobs == 0 {
        return Err(Error::config("--seeds, --jobs", "must be at least 1"));
    }
    let set = a.demos.load_any(a.task)?;
    set.check_games(a.games)?;
    let names: Vec<String> = match &a.variants {
        Some(v) => {
            for n in v {
                experiment::variant(n)?;
            }
            v.clone()
        }
        None => default_variants(&set),
    };
    let dir = ExperimentDir::new(a.out);
    // the runs read a driving benchmark from the folder's shared copy
    let shared = prepare(&dir, &set, (a.games, a.seeds))?.map(DemoSource::Dir);
    let demos = shared.as_ref().unwrap_or(a.demos);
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
            if !dir.run_file(n, seed).exists() {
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
            let log = dir.log_file(&v, seed);
            let file = std::fs::File::create(&log).map_err(|e| Error::file(&log, e))?;
            let mut cmd = Command::new(&exe);
            cmd.args(["experiment", "--run", &v, "--seed", &seed.to_string()])
                .args(["--preset", &preset_name])
                .args(["--curve-every", &a.grid.curve_every.to_string()])
                .args(["--compute", a.grid.compute.name()]);
            cmd.args(["--task", a.task.name(), "--games", &a.games.to_string()]);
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
                        failed.push(format!("{v}-s{s} (see {})", dir.log_file(&v, s).display()));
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
        return Err(Error::Io(std::io::Error::other(format!(
            "runs failed: {}",
            failed.join(", ")
        ))));
    }
    if let Some((i, n)) = a.shard {
        eprintln!(
            "shard {i}/{n} done; `experiment --merge --out {}` renders the tables once every shard is",
            a.out.display()
        );
        return Ok(());
    }
    // the tables from the demonstrations already loaded (the runs were trained on them)
    show(&dir, &set)
}

/// The tables and figures of the experiment folder `out` (Tables I and II, Figure 2 and the
/// learning curves; Table III and its curves for Mini-RTS), from its run files.
pub fn render(out: &Path, demos: &DemoSource, kind: TaskKind) -> Result<()> {
    show(&ExperimentDir::new(out), &demos.load_any(kind)?)
}

/// Render `dir` beside `set`, print its tables and say what it wrote.
fn show(dir: &ExperimentDir, set: &AnyDemos) -> Result<()> {
    let r = triple_gail::report::render::render(dir, set)?;
    let out = dir.root();
    println!("{}", r.tables);
    eprintln!(
        "wrote {} in {} from {} runs",
        r.files.join(", "),
        out.display(),
        r.runs
    );
    Ok(())
}

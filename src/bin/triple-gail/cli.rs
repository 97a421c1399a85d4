//! Command definitions and dispatch.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::args::{choice, print};
use crate::data_cmd::DemoSource;
use triple_gail::algo::Preset;
use triple_gail::data::synthetic::Benchmark;
use triple_gail::nn::Compute;
use triple_gail::task::TaskKind;

#[derive(Parser)]
#[command(
    name = "triple-gail",
    version,
    about = "Triple-GAIL: skill selection and imitation on a highway replay simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one episode with the ego on the built-in IDM + MOBIL autopilot.
    Sim {
        /// Seed of the simulator.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Traffic density (vehicles per km per lane).
        #[arg(long, default_value_t = 25.0)]
        density: f64,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Summarise an NGSIM trajectory file (.txt or .csv): vehicles, rows, lane changes, windows.
    Inspect {
        /// The file.
        file: std::path::PathBuf,
        /// The `Location` to keep when the CSV holds several (e.g. i-80).
        #[arg(long)]
        location: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Build the synthetic I-80 benchmark (150 training, 51 validation and 150 test
    /// demonstrations), or with --ngsim a benchmark from real NGSIM files.
    Demos {
        /// NGSIM trajectory files (.txt or .csv), one time period each; each is split by time
        /// into train, validation and test.
        #[arg(long, num_args = 1..)]
        ngsim: Vec<std::path::PathBuf>,
        /// The `Location` to keep (e.g. i-80) from files that hold several.
        #[arg(long)]
        location: Option<String>,
        /// Share of each period held out for validation (before the test share).
        #[arg(long, default_value_t = 1.0 / 6.0)]
        validation_share: f64,
        /// Share of each period (at its end) held out for testing.
        #[arg(long, default_value_t = 1.0 / 3.0)]
        test_share: f64,
        /// Dataset seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The synthetic benchmark (without --ngsim).
        #[arg(long, default_value = "i80-synthetic", value_parser = choice::<Benchmark>(), conflicts_with = "ngsim")]
        benchmark: Benchmark,
        /// i80-intent: how strongly the situation sways a driver's intent (default 1).
        #[arg(long)]
        beta: Option<f64>,
        /// i80-intent: legibility, the drift toward the target lane as a share of 0.4 m (default 0.5).
        #[arg(long)]
        kappa: Option<f64>,
        /// Training demonstrations per skill instead of the benchmark's (50): a larger training
        /// split; the validation and test splits stay the same demonstrations (their scenes do
        /// not depend on it).
        #[arg(long, conflicts_with = "ngsim")]
        train_per_skill: Option<usize>,
        /// Directory to write config.json, demos.csv and checksum.txt into (and the scenes as
        /// NGSIM CSV files with --scenes).
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Also write every scene's kept traffic (its replay store, decoded) as an NGSIM CSV file.
        #[arg(long)]
        scenes: bool,
        /// Also write the demonstrations themselves as checked bytes (demos.bin, 27 MB for the
        /// synthetic benchmark), which `--demos DIR` then reads instead of rebuilding them.
        #[arg(long, requires = "out")]
        bytes: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Record reactive traffic on the I-80 road and write it as an NGSIM CSV file.
    Scene {
        /// Seed of the traffic.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Recorded length (s).
        #[arg(long, default_value_t = 30.0)]
        seconds: f64,
        /// Traffic density (vehicles per km per lane).
        #[arg(long, default_value_t = 20.0)]
        density: f64,
        /// Output file.
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// Train on the synthetic I-80 benchmark (or, with --task rts, on the Mini-RTS
    /// demonstrations); writes DIR/model.bin and DIR/metrics.jsonl.
    Train(crate::train_cmd::TrainCli),
    /// Evaluate a model, the expert replaying its actions, or a trivial controller, with the
    /// paper's metrics (with --task rts: a model's win rates).
    Eval(crate::train_cmd::EvalCli),
    /// DAgger with the experts' law as the expert (a diagnostic on i80-intent, not an imitation
    /// method): behaviour cloning with the true label, then rounds that add the law's actions at
    /// the states the policy itself visits; the validation skill success after each round.
    Dagger(crate::dagger_cmd::DaggerCli),
    /// The beta sweep: one table and one figure (OUT/beta-sweep.md, OUT/beta-sweep.svg) of
    /// experiment directories on benchmarks of several betas, each given as DIR (its folder
    /// records its benchmark's beta) or LABEL=DIR.
    Sweep {
        /// DIR or LABEL=DIR, in the figure's order (e.g. results/beta0 results/intent
        /// synthetic=results/quick).
        #[arg(required = true)]
        points: Vec<String>,
        /// Only the runs of seeds 1..=N (the sweep compares the same seeds at every beta).
        #[arg(long, default_value_t = 5)]
        seeds: u64,
        /// Output directory.
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// The grid of Tables I and II: every variant x seeds, resumable, both cores; writes
    /// DIR/runs/*.json, DIR/table1.md, DIR/table2.md, DIR/fig2.svg and DIR/curves.svg.
    Experiment {
        /// Preset.
        #[arg(long, default_value = "quick", value_parser = choice::<Preset>())]
        preset: Preset,
        /// Training seeds 1..=N of every variant.
        #[arg(long, default_value_t = 5)]
        seeds: u64,
        /// Output directory.
        #[arg(long, default_value = "results/quick")]
        out: std::path::PathBuf,
        /// Runs at once (each a process).
        #[arg(long, default_value_t = 2)]
        jobs: usize,
        /// Override the preset's iterations.
        #[arg(long)]
        iterations: Option<usize>,
        /// Only these variants (comma-separated; default all).
        #[arg(long, value_delimiter = ',')]
        variants: Option<Vec<String>>,
        /// Validation points of the learning curves every this many iterations.
        #[arg(long, default_value_t = 10)]
        curve_every: usize,
        /// Seed of the synthetic benchmark.
        #[arg(long, default_value_t = 1)]
        demos_seed: u64,
        /// A benchmark directory (`demos --out DIR`, synthetic or from NGSIM files) instead.
        #[arg(long)]
        demos: Option<std::path::PathBuf>,
        /// Render the tables and figures from the run files under --out (from any set of
        /// shards, or copied in from other machines), training nothing.
        #[arg(long, alias = "render")]
        merge: bool,
        /// Run one shard I/N of the grid (runs k with k % N == I, I from 0), as a plain process
        /// that writes its run files; see scripts/slurm-experiment.sh.
        #[arg(long)]
        shard: Option<String>,
        /// Task: driving (Tables I and II) or rts (Table III).
        #[arg(long, default_value = "driving", value_parser = choice::<TaskKind>())]
        task: TaskKind,
        /// rts: test games per AI and model (the learning curve plays a tenth, at least 50).
        #[arg(long, default_value_t = 1000)]
        games: usize,
        /// (internal) Train and evaluate one variant with --seed in this process.
        #[arg(long, hide = true)]
        run: Option<String>,
        /// (internal) The seed of --run.
        #[arg(long, hide = true, default_value_t = 1)]
        seed: u64,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Where the networks run: cpu, or gpu in a build with `--features gpu`.
        #[arg(long, default_value = "cpu", value_parser = choice::<Compute>())]
        compute: Compute,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
    /// Mini-RTS, the second task.
    Rts {
        #[command(subcommand)]
        what: crate::rts_cmd::RtsWhat,
    },
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Mini-RTS engine throughput: ticks per second of whole SIMPLE vs HIT_N_RUN games, one core.
    Rts {
        /// Games to play.
        #[arg(long, default_value_t = 200)]
        games: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Training throughput: seconds per iteration and env steps per second.
    Train {
        /// Preset.
        #[arg(long, default_value = "web", value_parser = choice::<Preset>())]
        preset: Preset,
        /// Iterations to time (after one untimed iteration with the warm start).
        #[arg(long, default_value_t = 3)]
        iterations: usize,
        /// Task.
        #[arg(long, default_value = "driving", value_parser = choice::<TaskKind>())]
        task: TaskKind,
        /// Where the networks run: cpu, or gpu in a build with `--features gpu`.
        #[arg(long, default_value = "cpu", value_parser = choice::<Compute>())]
        compute: Compute,
        /// Also time the same iterations on this backend in the same run (for example ndarray,
        /// in a build with `--features ndarray`), and print both with their ratio.
        #[arg(long, value_parser = choice::<Compute>())]
        against: Option<Compute>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Simulator throughput in vehicle steps per second.
    Sim {
        /// Wall-clock seconds to measure.
        #[arg(long, default_value_t = 3.0)]
        seconds: f64,
        /// Traffic density (vehicles per km per lane); 30 gives about 50 cars.
        #[arg(long, default_value_t = 30.0)]
        density: f64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Entry point: errors go to stderr with a non-zero exit status.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), triple_gail::Error> {
    match cli.command {
        Command::Rts { what } => crate::rts_cmd::run(what)?,
        Command::Bench {
            what: BenchWhat::Rts { games, json },
        } => print(&crate::rts_cmd::bench(games)?, json),
        Command::Sim {
            seed,
            density,
            json,
        } => print(&crate::data_cmd::autopilot_episode(seed, density)?, json),
        Command::Scene {
            seed,
            seconds,
            density,
            out,
        } => crate::data_cmd::scene(seed, seconds, density, &out)?,
        Command::Inspect {
            file,
            location,
            json,
        } => print(&crate::data_cmd::inspect(&file, location)?, json),
        Command::Demos {
            ngsim,
            location,
            validation_share,
            test_share,
            seed,
            benchmark,
            beta,
            kappa,
            train_per_skill,
            out,
            scenes,
            bytes,
            json,
        } => {
            let extras = triple_gail::data::benchmark::Extras { scenes, bytes };
            let report = if ngsim.is_empty() {
                let mut config = benchmark.config(seed, beta, kappa)?;
                if let Some(n) = train_per_skill {
                    config.per_skill = n;
                    config.validate()?;
                }
                crate::data_cmd::demos(config, out.as_deref(), extras, !json)?
            } else {
                crate::data_cmd::ngsim_demos(
                    triple_gail::data::benchmark::NgsimFiles {
                        files: ngsim,
                        recipe: triple_gail::data::ngsim::NgsimRecipe {
                            location,
                            validation_share,
                            test_share,
                            ..Default::default()
                        },
                    },
                    out.as_deref(),
                    extras,
                )?
            };
            print(&report, json)
        }
        Command::Train(t) => crate::train_cmd::train_cli(t)?,
        Command::Eval(e) => crate::train_cmd::eval_cli(e)?,
        Command::Dagger(d) => crate::dagger_cmd::dagger_cli(d)?,
        Command::Experiment {
            preset,
            seeds,
            out,
            jobs,
            iterations,
            variants,
            curve_every,
            demos_seed,
            demos,
            merge,
            shard,
            run,
            seed,
            quiet,
            task,
            games,
            compute,
        } => {
            let grid = triple_gail::experiment::grid::GridSettings {
                preset,
                iterations,
                curve_every,
                compute,
            };
            let demos = DemoSource::new(demos, demos_seed);
            if let Some(v) = run {
                crate::experiment_cmd::run_one(&v, seed, &grid, &out, &demos, (task, games))?;
            } else if merge {
                crate::experiment_cmd::render(&out, &demos, task)?;
            } else {
                crate::experiment_cmd::experiment(crate::experiment_cmd::ExperimentArgs {
                    grid,
                    seeds,
                    out: &out,
                    jobs,
                    variants,
                    demos: &demos,
                    quiet,
                    task,
                    games,
                    shard: shard
                        .as_deref()
                        .map(crate::experiment_cmd::parse_shard)
                        .transpose()?,
                })?;
            }
        }
        Command::Sweep { points, seeds, out } => {
            crate::sweep_cmd::sweep(&points, seeds, &out)?;
        }
        Command::Bench {
            what:
                BenchWhat::Train {
                    preset,
                    iterations,
                    task,
                    compute,
                    against,
                    json,
                },
        } => {
            let bench = |preset, iterations, compute| {
                triple_gail::eval::bench::train_throughput_of(task, preset, iterations, compute)
            };
            if let Some(b) = against {
                b.device()?; // refuse a backend this build lacks before timing anything
            }
            let main = bench(preset, iterations, compute)?;
            match against {
                None => print(&main, json),
                Some(b) => print(
                    &triple_gail::eval::bench::BackendComparison::of(
                        main,
                        bench(preset, iterations, b)?,
                    ),
                    json,
                ),
            }
        }
        Command::Bench {
            what:
                BenchWhat::Sim {
                    seconds,
                    density,
                    json,
                },
        } => {
            print(
                &triple_gail::eval::bench::sim_throughput(density, seconds)?,
                json,
            );
        }
    }
    Ok(())
}

//! Command definitions and dispatch.

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde::Serialize;

use triple_gail::sim::{Env, SimConfig};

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
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

#[derive(Subcommand)]
enum BenchWhat {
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

fn print<T: Serialize + std::fmt::Debug>(v: &T, json: bool) {
    if json {
        println!("{}", serde_json::to_string(v).expect("serializable"));
    } else {
        println!("{v:#?}");
    }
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
        Command::Sim {
            seed,
            density,
            json,
        } => {
            let mut env = Env::new(SimConfig {
                seed,
                density,
                ..Default::default()
            })?;
            let mut info = env.info();
            while !info.done {
                let a = env.autopilot_action();
                info = env.step(a);
            }
            print(&info, json);
        }
        Command::Bench {
            what:
                BenchWhat::Sim {
                    seconds,
                    density,
                    json,
                },
        } => {
            if !(seconds > 0.0 && seconds.is_finite()) {
                return Err(triple_gail::Error::Config(format!(
                    "--seconds must be positive, got {seconds}"
                )));
            }
            print(&triple_gail::bench::sim_throughput(density, seconds), json);
        }
    }
    Ok(())
}

//! `dagger`: DAgger with the experts' law as the expert, a diagnostic on `i80-intent`.

use clap::Args;

use crate::args::{choice, print};
use triple_gail::algo::{Preset, TrainConfig};
use triple_gail::experiment::dagger::{dagger, DaggerOptions};
use triple_gail::task::HighwayTask;
use triple_gail::{Error, Result};

/// The options of `dagger`.
#[derive(Args)]
pub struct DaggerCli {
    /// Preset of the behaviour cloning (its networks and learning rates).
    #[arg(long, default_value = "quick", value_parser = choice::<Preset>())]
    pub preset: Preset,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Rounds after the first behaviour cloning on the demonstrations alone.
    #[arg(long, default_value_t = 4)]
    pub rounds: usize,
    /// Behaviour-cloning epochs per round.
    #[arg(long, default_value_t = 100)]
    pub epochs: usize,
    /// The law acts at a step of round k's rollouts with probability beta^k.
    #[arg(long, default_value_t = 0.5)]
    pub beta: f64,
    /// The lane-change primitive (with the onset head); the onset head alone by default.
    #[arg(long)]
    pub primitive: bool,
    /// A benchmark directory with an intent law (`demos --benchmark i80-intent --out DIR`).
    #[arg(long, default_value = "datasets/i80-intent")]
    pub demos: std::path::PathBuf,
    /// Write the last round's model to DIR/model.bin (for `eval --model`).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// `dagger`: one line (or JSON object) per round.
pub fn dagger_cli(d: DaggerCli) -> Result<()> {
    let set = triple_gail::data::benchmark::read(&d.demos)?;
    let task = HighwayTask::new(std::sync::Arc::new(set))?;
    let task = if d.primitive {
        task.with_primitive()?
    } else {
        task.with_onset()?
    };
    let mut config = TrainConfig::preset(d.preset);
    config.seed = d.seed;
    let options = DaggerOptions {
        rounds: d.rounds,
        epochs: d.epochs,
        beta: d.beta,
    };
    let (rounds, trainer) = dagger(&task, config, &options)?;
    if let Some(dir) = d.out {
        std::fs::create_dir_all(&dir).map_err(|e| Error::file(&dir, e))?;
        let model = dir.join("model.bin");
        std::fs::write(&model, trainer.save()?).map_err(|e| Error::file(&model, e))?;
    }
    print(&rounds, d.json);
    Ok(())
}

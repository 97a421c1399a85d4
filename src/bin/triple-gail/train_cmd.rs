//! `train` and `eval`: the learning commands.

use std::io::Write;
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

use triple_gail::algo::rollout::pick_episodes;
use triple_gail::algo::{Agent, Algorithm, Preset, TrainConfig, Trainer};
use triple_gail::data::Split;
use triple_gail::eval::{
    evaluate_agent, evaluate_controller, evaluate_expert, Controller, Drive, EvalReport,
};
use triple_gail::task::Task;

use crate::data_cmd::DemoSource;
use triple_gail::{Error, Result};

/// Options of `train`.
pub struct TrainArgs<'a> {
    pub algorithm: Algorithm,
    pub preset: Preset,
    pub seed: u64,
    pub iterations: Option<usize>,
    pub config: Option<&'a Path>,
    pub demos: &'a DemoSource,
    pub out: &'a Path,
    pub quiet: bool,
    pub resume: Option<&'a Path>,
}

/// Train, writing `out/model.bin` (also every 10 iterations) and `out/metrics.jsonl`.
pub fn train(a: TrainArgs) -> Result<()> {
    let mut v = match a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Error::Config(format!("{}: {e}", p.display())))?;
            serde_json::from_str(&text)
                .map_err(|e| Error::Config(format!("{}: {e}", p.display())))?
        }
        None => serde_json::json!({}),
    };
    let obj = v
        .as_object_mut()
        .ok_or_else(|| Error::Config("the --config file must hold a JSON object".into()))?;
    obj.insert(
        "algorithm".into(),
        serde_json::to_value(a.algorithm).expect("enum"),
    );
    obj.insert(
        "preset".into(),
        serde_json::to_value(a.preset).expect("enum"),
    );
    obj.insert("seed".into(), a.seed.into());
    if let Some(n) = a.iterations {
        obj.insert("iterations".into(), n.into());
    }
    std::fs::create_dir_all(a.out)?;
    let (mut trainer, total, metrics) = match a.resume {
        None => {
            let config = TrainConfig::from_json(v)?;
            let total = config.iterations;
            let metrics = std::fs::File::create(a.out.join("metrics.jsonl"))?;
            (Trainer::new(a.demos.task()?, config)?, total, metrics)
        }
        Some(p) => {
            let bytes =
                std::fs::read(p).map_err(|e| Error::Data(format!("{}: {e}", p.display())))?;
            let t = Trainer::load(a.demos.task()?, &bytes).map_err(|e| match e {
                Error::Model(m) => Error::Model(format!("{}: {m}", p.display())),
                e => e,
            })?;
            let total = a.iterations.unwrap_or(t.config().iterations);
            let metrics = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(a.out.join("metrics.jsonl"))?;
            (t, total, metrics)
        }
    };
    let mut metrics = metrics;
    let start = trainer.iteration();
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total as u64)
    };
    bar.set_position(start as u64);
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    if start == 0 && trainer.config().bc_epochs > 0 {
        bar.set_message(format!(
            "warm start: {} epochs of behaviour cloning, then iteration 1",
            trainer.config().bc_epochs
        ));
    }
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .expect("template")
            .progress_chars("=> "),
    );
    let model = a.out.join("model.bin");
    for it in start..total {
        let m = trainer.iterate()?;
        writeln!(
            metrics,
            "{}",
            serde_json::to_string(&m).expect("metrics serialise")
        )?;
        bar.set_message(format!(
            "D {:.3} (E {:.2} G {:.2}) C {:.3} acc {:.3} succ {:.2} kl {:.4} H {:.2}",
            m.disc_loss,
            m.d_expert,
            m.d_generated,
            m.selector_loss,
            m.selection_accuracy,
            m.rollout_success,
            m.policy_kl,
            m.entropy
        ));
        bar.inc(1);
        if (it + 1) % 10 == 0 || it + 1 == total {
            std::fs::write(&model, trainer.save()?)?;
        }
    }
    bar.finish();
    if !a.quiet {
        eprintln!(
            "wrote {} and {}",
            model.display(),
            a.out.join("metrics.jsonl").display()
        );
    }
    Ok(())
}

/// Evaluate a model file, a trivial controller, or the expert with neither.
pub fn eval(
    model: Option<&Path>,
    controller: Option<Controller>,
    split: Split,
    episodes: Option<usize>,
    demos: &DemoSource,
    drive: Drive,
) -> Result<EvalReport> {
    let task = demos.task()?;
    if let Some(c) = controller {
        return evaluate_controller(&task, c, split, episodes);
    }
    match model {
        None => {
            let eps = pick_episodes(&task.episodes(split), episodes)?;
            evaluate_expert(&task, &eps)
        }
        Some(p) => {
            let bytes =
                std::fs::read(p).map_err(|e| Error::Data(format!("{}: {e}", p.display())))?;
            let agent = Agent::from_model_file(&bytes).map_err(|e| match e {
                Error::Model(m) => Error::Model(format!("{}: {m}", p.display())),
                e => e,
            })?;
            evaluate_agent(&agent, &task, split, episodes, drive)
        }
    }
}

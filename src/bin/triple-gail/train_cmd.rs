//! `train` and `eval`: the learning commands.

use std::io::Write;
use std::ops::ControlFlow;
use std::path::Path;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use triple_gail::algo::training::{self, Step};
use triple_gail::algo::{Agent, Algorithm, Preset, TrainConfig};
use triple_gail::data::Split;
use triple_gail::eval::controller_report::ControllerOptions;
use triple_gail::eval::options::EvalOptions;
use triple_gail::eval::tasks::{AnyDemos, AnyTrainer, TaskOptions};
use triple_gail::eval::{Controller, Drive, LabelSource};
use triple_gail::nn::Compute;
use triple_gail::task::rts::{RtsInput, RtsSelector};
use triple_gail::task::{EvalTraffic, Head, LawPart, TaskKind};

use crate::args::{choice, choice_of, print};
use crate::data_cmd::DemoSource;
use triple_gail::choice::Choice;
use triple_gail::{Error, Result};

/// The options of `train`.
#[derive(Args)]
pub struct TrainCli {
    /// Algorithm (ablations and +label rows by --config, see the README).
    #[arg(long, default_value = "triple-gail", value_parser = choice::<Algorithm>())]
    pub algo: Algorithm,
    /// Preset.
    #[arg(long, default_value = "quick", value_parser = choice::<Preset>())]
    pub preset: Preset,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Override the preset's number of iterations.
    #[arg(long)]
    pub iterations: Option<usize>,
    /// JSON file of config overrides (camelCase, as in JS).
    #[arg(long)]
    pub config: Option<std::path::PathBuf>,
    /// Task: driving (the I-80 benchmark) or rts (Mini-RTS).
    #[arg(long, default_value = "driving", value_parser = choice::<TaskKind>())]
    pub task: TaskKind,
    /// Seed of the synthetic benchmark (for rts: of the demonstrations).
    #[arg(long, default_value_t = 1)]
    pub demos_seed: u64,
    /// A benchmark directory (`demos --out DIR`, synthetic or from NGSIM files; for rts an
    /// `rts demos --out DIR` directory) instead.
    #[arg(long)]
    pub demos: Option<std::path::PathBuf>,
    /// Output directory (default runs/PRESET-sSEED, or the resumed model's directory).
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Where the networks run: cpu, or gpu in a build with `--features gpu` (see the README's
    /// "On a GPU").
    #[arg(long, default_value = "cpu", value_parser = choice::<Compute>())]
    pub compute: Compute,
    /// Continue the run saved in this model file (its config; --iterations sets the new
    /// total) exactly where it stopped.
    #[arg(long, conflicts_with_all = ["config", "preset", "seed", "algo"])]
    pub resume: Option<std::path::PathBuf>,
    /// rts: the policy head, flags (the 9-flag sets) or categorical (the primary flag alone).
    #[arg(long, default_value = "flags", value_parser = choice_of(&[Head::Flags, Head::Categorical]))]
    pub rts_head: Head,
    /// rts: states of the current frame only, without the player's memory of the game.
    #[arg(long)]
    pub current_frame: bool,
    /// rts: what the selector reads: paper (the paper's C(c | s, a_prev), the whole state and
    /// the previous action) or opponent (only evidence of the opponent, with a game clock,
    /// learned from matched and crossed expert games; a departure from the paper).
    #[arg(long, default_value = "paper", value_parser = choice::<RtsSelector>())]
    pub rts_selector: RtsSelector,
    /// rts: a game clock (the decision / 100, capped at 1) at the end of the state, which every
    /// player sees.
    #[arg(long)]
    pub rts_clock: bool,
    /// driving: the onset head, a Gaussian over the action and an event that begins a lane
    /// change, with the manoeuvre phase in the state (i80-intent).
    #[arg(long)]
    pub onset: bool,
    /// driving: the onset head with the lane-change primitive: once a change begins, the
    /// simulator's lane tracker steers it and the policy keeps the acceleration (i80-intent).
    #[arg(long)]
    pub primitive: bool,
}

/// The options of `eval`.
#[derive(Args)]
pub struct EvalCli {
    /// The model file.
    #[arg(long, required_unless_present_any = ["expert", "controller"],
        conflicts_with_all = ["expert", "controller"])]
    pub model: Option<std::path::PathBuf>,
    /// Evaluate the expert's recorded actions instead (the same as --controller expert).
    #[arg(long, conflicts_with = "controller")]
    pub expert: bool,
    /// Evaluate a controller that learns nothing: zero (constant speed, no steering), keep (a
    /// label-blind IDM lane keeper), autopilot (IDM + MOBIL, label-blind) or, on i80-intent,
    /// intent-autopilot (the experts' law given the label at the commit point: see --label).
    #[arg(long, value_parser = choice::<Controller>())]
    pub controller: Option<Controller>,
    /// The intent autopilot's label: the demonstration's (true) or one drawn from the
    /// generator's p(c | s) at the commit point (sampled).
    #[arg(long, default_value = "true", value_parser = choice::<LabelSource>())]
    pub label: LabelSource,
    /// On i80-intent: also measure the skills of the model (as --deploy says) or controller
    /// against the counterfactual experts' distribution on the split's starts in lanes 2-5
    /// (`modeTv`, skill frequencies, abort and straddle rates), with this many deployments per
    /// start.
    #[arg(long)]
    pub modes: Option<usize>,
    /// On i80-intent: command every feasible label from every such start (`controllability`,
    /// `klPerCommandedSkill`, crossing-time error and bias against the counterfactual experts).
    #[arg(long)]
    pub commanded: bool,
    /// On i80-intent: selection by phase (accuracy, NLL and calibration error before the
    /// decision, from it to the crossing and after) of the law's p(c | s) and the hindsight rule,
    /// and with --model of its selector, teacher-forced and closed-loop.
    #[arg(long)]
    pub phases: bool,
    /// Where the generator's label comes from: argmax (the selector's, with hysteresis),
    /// sample-commit (drawn from the selector at the start and held unless it puts more than 0.9
    /// on another), mixture, demo-label, or prior (drawn from i80-intent's p(c | s) and held).
    #[arg(long, value_parser = choice::<Drive>(), conflicts_with_all = ["demo_labels", "mixture"])]
    pub deploy: Option<Drive>,
    /// Add every episode's outcome (`perEpisode`: its scene, success, skill success, collision,
    /// distance), for statistics over test scenes.
    #[arg(long)]
    pub per_episode: bool,
    /// Act with draws from the generator's Gaussian policy instead of its mean (GAIL sampled).
    #[arg(long)]
    pub sample_actions: bool,
    /// With the onset head: begin a lane change once the event's probability passes this
    /// threshold (0 < t < 1) instead of drawing it, overriding the model's `onsetThreshold`
    /// (tune it on the validation split).
    #[arg(long)]
    pub onset_threshold: Option<f64>,
    /// The other cars: replay (their recorded tracks) or reactive (the benchmark's own law).
    #[arg(long, default_value = "replay", value_parser = choice::<EvalTraffic>())]
    pub traffic: EvalTraffic,
    /// A diagnostic on i80-intent: the experts' law (the intent autopilot told each
    /// demonstration's own label) takes over the model's onset event, its acceleration, or both,
    /// from wherever the model has brought the ego, to tell what each part of the model costs.
    #[arg(long, value_parser = choice::<LawPart>(), requires = "model")]
    pub law: Option<LawPart>,
    /// Task: driving (the I-80 benchmark) or rts (Mini-RTS: win rates against both built-in AIs
    /// over fresh games).
    #[arg(long, default_value = "driving", value_parser = choice::<TaskKind>())]
    pub task: TaskKind,
    /// Split. Mini-RTS plays fresh games of the split's match seed (test 1, validation 2).
    #[arg(long, default_value = "test", value_parser = choice::<Split>())]
    pub split: Split,
    /// Episodes: driving cycles through the split (all of it once by default); Mini-RTS plays
    /// this many games per built-in AI (`--games`; 100 by default).
    #[arg(long, alias = "games")]
    pub episodes: Option<usize>,
    /// Seed of the synthetic benchmark the model was trained on.
    #[arg(long, default_value_t = 1)]
    pub demos_seed: u64,
    /// A benchmark directory (`demos --out DIR`, synthetic or from NGSIM files) instead.
    #[arg(long)]
    pub demos: Option<std::path::PathBuf>,
    /// Drive the generator with each demonstration's label instead of the selector's.
    #[arg(long, conflicts_with = "expert")]
    pub demo_labels: bool,
    /// Act with the marginal policy's mean (the selector's probabilities weighting the
    /// generator's skills) instead of the selector's argmax label.
    #[arg(long, conflicts_with_all = ["expert", "demo_labels"])]
    pub mixture: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

impl TrainCli {
    /// The task's options these arguments give.
    fn task_options(&self) -> TaskOptions {
        TaskOptions {
            rts: RtsInput {
                head: self.rts_head,
                memory: !self.current_frame,
                selector: self.rts_selector,
                clock: self.rts_clock,
            },
            onset: self.onset,
            primitive: self.primitive,
        }
    }
}

/// `train`.
pub fn train_cli(t: TrainCli) -> Result<()> {
    let demos = DemoSource::new(t.demos.clone(), t.demos_seed);
    let out = t
        .out
        .clone()
        .unwrap_or_else(|| match t.resume.as_deref().and_then(|p| p.parent()) {
            Some(dir) => dir.to_path_buf(),
            None => format!("runs/{}-s{}", t.preset.name(), t.seed).into(),
        });
    train(&t, &out, &demos.load_any(t.task)?)
}

/// `eval`.
pub fn eval_cli(e: EvalCli) -> Result<()> {
    let demos = DemoSource::new(e.demos, e.demos_seed);
    let options = EvalOptions {
        split: Some(e.split),
        episodes: e.episodes,
        demo_labels: e.demo_labels,
        mixture: e.mixture,
        deploy: e.deploy,
        sample_actions: e.sample_actions,
        traffic: e.traffic,
        law: e.law,
        modes: e.modes,
        commanded: e.commanded,
        phases: e.phases,
        per_episode: e.per_episode,
    };
    let Some(model) = e.model.as_deref() else {
        let set = demos.load_any(e.task)?;
        let controller = if e.expert {
            Controller::Expert
        } else {
            e.controller
                .expect("clap requires --model, --expert or --controller")
        };
        let options = ControllerOptions {
            controller,
            label: e.label,
            split: e.split,
            episodes: e.episodes,
            modes: e.modes,
            commanded: e.commanded,
            phases: e.phases,
            traffic: e.traffic,
        };
        print(&options.evaluate_any(&set)?, e.json);
        return Ok(());
    };
    let mut agent = load_agent(model)?;
    if e.onset_threshold.is_some() {
        agent = agent.with_onset_threshold(e.onset_threshold)?;
    }
    print(&demos.load_any(e.task)?.evaluate(&agent, &options)?, e.json);
    Ok(())
}

/// The agent of a model file, errors naming the file.
pub fn load_agent(p: &Path) -> Result<Agent> {
    let bytes = std::fs::read(p).map_err(|e| Error::file(p, e))?;
    Agent::from_model_file(&bytes).map_err(|e| e.in_model_file(p))
}

/// The checkpoint's cadence: `model.bin` is rewritten every this many iterations and at the end.
const CHECKPOINT_EVERY: usize = 10;

/// Train as `a` says on `demos`, writing `out/model.bin` (also every 10 iterations) and
/// `out/metrics.jsonl`.
fn train(a: &TrainCli, out: &Path, demos: &AnyDemos) -> Result<()> {
    let mut v = match a.config.as_deref() {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Error::config(p.display().to_string(), format!("is invalid: {e}")))?;
            serde_json::from_str(&text)
                .map_err(|e| Error::config(p.display().to_string(), format!("is invalid: {e}")))?
        }
        None => serde_json::json!({}),
    };
    let obj = v
        .as_object_mut()
        .ok_or_else(|| Error::config("the --config file", "must hold a JSON object"))?;
    obj.insert(
        "algorithm".into(),
        serde_json::to_value(a.algo).expect("enum"),
    );
    obj.insert(
        "preset".into(),
        serde_json::to_value(a.preset).expect("enum"),
    );
    obj.insert("seed".into(), a.seed.into());
    if let Some(n) = a.iterations {
        obj.insert("iterations".into(), n.into());
    }
    std::fs::create_dir_all(out)?;
    let (mut trainer, total, metrics) = match a.resume.as_deref() {
        None => {
            let config = TrainConfig::from_json(v)?;
            let total = config.iterations;
            let metrics = std::fs::File::create(out.join("metrics.jsonl"))?;
            (
                AnyTrainer::new(demos, config, a.compute, a.task_options())?,
                total,
                metrics,
            )
        }
        Some(p) => {
            let bytes = std::fs::read(p).map_err(|e| Error::file(p, e))?;
            let t = AnyTrainer::load(demos, &bytes, a.compute).map_err(|e| e.in_model_file(p))?;
            let total = a.iterations.unwrap_or(t.config().iterations);
            let metrics = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(out.join("metrics.jsonl"))?;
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
    let model = out.join("model.bin");
    let mut after_each = |t: &AnyTrainer, step: &Step<'_>| -> Result<ControlFlow<()>> {
        let m = step.metrics;
        writeln!(
            metrics,
            "{}",
            serde_json::to_string(m).expect("metrics serialise")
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
        if step.every(CHECKPOINT_EVERY) {
            std::fs::write(&model, t.save()?)?;
        }
        Ok(ControlFlow::Continue(()))
    };
    training::train(&mut trainer, total, &mut after_each)?;
    bar.finish();
    if !a.quiet {
        eprintln!(
            "wrote {} and {}",
            model.display(),
            out.join("metrics.jsonl").display()
        );
    }
    Ok(())
}

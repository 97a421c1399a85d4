//! Benchmarks shared by the CLI and the wasm build (`triple-gail bench sim|train`, `benchSim()`
//! and `benchTrain()` in JS), each with a baseline measured in the same run.

use std::ops::ControlFlow;

use serde::Serialize;
use web_time::Instant;

use crate::algo::{train, Preset, Step, TrainConfig, Trainer};
use crate::data::synthetic::generate;
use crate::data::Split;
use crate::error::{Error, Result};
use crate::nn::Compute;
use crate::sim::{Env, SimConfig, DT};
use crate::task::{HighwayTask, Task, TaskKind};

/// Simulator throughput figures.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct SimBench {
    /// Vehicle steps per wall-clock second over the whole env loop (traffic, ego, observation).
    pub vehicle_steps_per_s: f64,
    /// Mean number of vehicles on the road, ego included.
    pub vehicles: f64,
    /// Simulation step (s).
    pub dt: f64,
    /// Env steps per second.
    pub env_steps_per_s: f64,
    /// Baseline in the same run: vehicle steps per second of bare bicycle-model integration of the
    /// same number of vehicles, with no traffic logic at all.
    pub integration_only_vehicle_steps_per_s: f64,
    /// `vehicleStepsPerS / integrationOnlyVehicleStepsPerS`.
    pub ratio_to_integration_only: f64,
}

/// Run reactive traffic with `density` for about `seconds` of wall time, resetting episodes as they
/// end, with the ego on autopilot and an observation built every step.
/// `seconds` must be in (0, 600] and `density` valid for the simulator.
pub fn sim_throughput(density: f64, seconds: f64) -> Result<SimBench> {
    if !(seconds > 0.0 && seconds <= 600.0) {
        return Err(Error::config(
            "seconds",
            format!("must be in (0, 600], got {seconds}"),
        ));
    }
    let mut env = Env::new(SimConfig {
        density,
        max_steps: 10_000,
        ..Default::default()
    })?;
    let mut obs = vec![0.0; env.observation_size()];
    let mut steps = 0u64;
    let mut vehicle_steps = 0u64;
    let mut seed = 0;
    // Time the steps only: a reset spends its time in traffic warm-up, which is not an env step.
    let mut el = 0.0;
    while el < seconds {
        let t0 = Instant::now();
        let mut done = false;
        for _ in 0..100 {
            let a = env.autopilot_action();
            let info = env.step(a);
            env.observe(&mut obs);
            steps += 1;
            vehicle_steps += env.world().vehicles.len() as u64;
            if info.done {
                done = true;
                break;
            }
        }
        el += t0.elapsed().as_secs_f64();
        if done {
            seed += 1;
            env.reset(Some(seed));
        }
    }
    let vehicles = vehicle_steps as f64 / steps as f64;
    // Baseline: integrate the same vehicles with constant controls.
    let mut cars = env.world().vehicles.clone();
    let mut base_steps = 0u64;
    let t1 = Instant::now();
    while t1.elapsed().as_secs_f64() < seconds / 4.0 {
        for _ in 0..100 {
            for (k, v) in cars.iter_mut().enumerate() {
                v.step(0.1 * (k % 3) as f64, 0.001, DT);
            }
            base_steps += cars.len() as u64;
        }
    }
    std::hint::black_box(&cars);
    let base = base_steps as f64 / t1.elapsed().as_secs_f64();
    let vsps = vehicle_steps as f64 / el;
    Ok(SimBench {
        vehicle_steps_per_s: vsps,
        vehicles,
        dt: DT,
        env_steps_per_s: steps as f64 / el,
        integration_only_vehicle_steps_per_s: base,
        ratio_to_integration_only: vsps / base,
    })
}

/// Training throughput figures (`triple-gail bench train`, `benchTrain()` in JS).
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct TrainBench {
    /// The task measured (`highway` or `minirts`).
    pub task: String,
    /// Where the networks ran.
    pub compute: Compute,
    /// The preset measured.
    pub preset: Preset,
    /// Iterations timed (after a first, untimed one that includes the warm start).
    pub iterations: usize,
    /// Seconds of the first iteration, warm start included.
    pub first_iteration_s: f64,
    /// Mean seconds per timed iteration.
    pub seconds_per_iteration: f64,
    /// Environment steps per second of training (rollouts, rewards, all updates).
    pub env_steps_per_s: f64,
    /// Baseline in the same run: environment steps per second of the same episodes replaying
    /// the expert's actions (simulator and observations only, no networks).
    pub replay_env_steps_per_s: f64,
    /// `envStepsPerS / replayEnvStepsPerS`: the share of time that is simulation.
    pub ratio_to_replay: f64,
    /// Where a timed iteration's time goes: mean seconds per phase.
    pub phases: Phases,
}

/// Two backends timed on the same training iterations in one run (`bench train --against`).
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct BackendComparison {
    /// The backend measured first (`--compute`).
    pub main: TrainBench,
    /// The baseline (`--against`).
    pub baseline: TrainBench,
    /// `baseline.secondsPerIteration / main.secondsPerIteration`: how many times faster the
    /// first backend trains.
    pub speedup: f64,
}

impl BackendComparison {
    /// The comparison of `main` against `baseline`.
    pub fn of(main: TrainBench, baseline: TrainBench) -> Self {
        BackendComparison {
            speedup: baseline.seconds_per_iteration / main.seconds_per_iteration,
            main,
            baseline,
        }
    }
}

/// Mean seconds per phase of a training iteration (the `*Seconds` fields of
/// [`IterationMetrics`](crate::algo::IterationMetrics)).
#[derive(Clone, Debug, Default, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct Phases {
    /// Rollouts: simulation and the policy's forward passes.
    pub rollout: f64,
    /// Rewards -log D and advantages.
    pub reward: f64,
    /// Every player's update (natively the four below run at once, so they sum to more).
    pub update: f64,
    /// The policy update.
    pub policy: f64,
    /// The value net's epochs.
    pub value: f64,
    /// The discriminator's epochs.
    pub disc: f64,
    /// The selector's epochs.
    pub selector: f64,
    /// The rest (validation accuracy).
    pub other: f64,
}

/// Time `iterations` (1..=1000) training iterations of `preset` on the synthetic I-80 benchmark
/// (seed 1), the networks on `compute`.
pub fn train_throughput(preset: Preset, iterations: usize, compute: Compute) -> Result<TrainBench> {
    check_iterations(iterations)?;
    let set = generate(&Default::default(), &mut |_, _| {})?;
    train_throughput_on(
        HighwayTask::new(std::sync::Arc::new(set))?,
        preset,
        iterations,
        compute,
    )
}

/// [`train_throughput`] on `task`'s benchmark: the synthetic I-80 one or the Mini-RTS
/// demonstrations.
///
/// # Errors
/// As [`train_throughput`] and [`rts_train_throughput`].
pub fn train_throughput_of(
    task: TaskKind,
    preset: Preset,
    iterations: usize,
    compute: Compute,
) -> Result<TrainBench> {
    match task {
        TaskKind::Driving => train_throughput(preset, iterations, compute),
        TaskKind::Rts => rts_train_throughput(preset, iterations, compute),
    }
}

/// [`train_throughput`] on the Mini-RTS task (the committed demonstrations, `datasets/minirts`).
pub fn rts_train_throughput(
    preset: Preset,
    iterations: usize,
    compute: Compute,
) -> Result<TrainBench> {
    check_iterations(iterations)?;
    let set = crate::data::rts_demo::RtsDemoSet::generate(&Default::default())?;
    train_throughput_on(
        crate::task::RtsTask::new(std::sync::Arc::new(set)),
        preset,
        iterations,
        compute,
    )
}

fn check_iterations(iterations: usize) -> Result<()> {
    if !(1..=1000).contains(&iterations) {
        return Err(Error::config(
            "iterations",
            format!("must be in 1..=1000, got {iterations}"),
        ));
    }
    Ok(())
}

/// Time `iterations` training iterations of `preset` on `task`, against the same episodes
/// replaying the expert's actions.
fn train_throughput_on<T: Task>(
    task: T,
    preset: Preset,
    iterations: usize,
    compute: Compute,
) -> Result<TrainBench> {
    let config = TrainConfig::preset(preset);
    // baseline: the expert's own actions over as many episodes as one iteration rolls out
    let eps: Vec<usize> = task
        .episodes(Split::Train)
        .into_iter()
        .take(config.episodes_per_iteration)
        .collect();
    let t0 = Instant::now();
    let mut replay_steps = 0.0;
    let mut rounds = 0;
    while rounds < 3 || t0.elapsed().as_secs_f64() < 0.5 {
        let r = super::evaluate_expert(&task, &eps)?;
        replay_steps += r.mean_steps * r.episodes as f64;
        rounds += 1;
    }
    let replay_env_steps_per_s = replay_steps / t0.elapsed().as_secs_f64();
    let name = task.spec().name;
    let mut trainer = Trainer::new_on(task, config, compute)?;
    let t1 = Instant::now();
    let mut first_iteration_s = 0.0;
    let (mut steps, mut secs) = (0.0, 0.0);
    let mut p = Phases::default();
    let k = 1.0 / iterations as f64;
    // the first iteration (with the warm start) timed apart, then `iterations` averaged
    let mut time = |_: &Trainer<T>, step: &Step<'_>| -> Result<ControlFlow<()>> {
        let m = step.metrics;
        if step.iteration == 1 {
            first_iteration_s = t1.elapsed().as_secs_f64();
            return Ok(ControlFlow::Continue(()));
        }
        steps += m.env_steps;
        secs += m.seconds;
        p.rollout += k * m.rollout_seconds;
        p.reward += k * m.reward_seconds;
        p.update += k * m.update_seconds;
        p.policy += k * m.policy_seconds;
        p.value += k * m.value_seconds;
        p.disc += k * m.disc_seconds;
        p.selector += k * m.selector_seconds;
        p.other += k * m.other_seconds;
        Ok(ControlFlow::Continue(()))
    };
    train(&mut trainer, 1 + iterations, &mut time)?;
    let env_steps_per_s = steps / secs;
    Ok(TrainBench {
        task: name,
        compute,
        preset,
        iterations,
        first_iteration_s,
        seconds_per_iteration: secs / iterations as f64,
        env_steps_per_s,
        replay_env_steps_per_s,
        ratio_to_replay: env_steps_per_s / replay_env_steps_per_s,
        phases: p,
    })
}

/// Supervised training steps of the `web` preset's policy network, the peer figure for a
/// JavaScript user's alternative (`make bench` trains the same layers, batch and Adam with
/// TensorFlow.js in the same Node run).
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct PolicyStepsBench {
    /// Adam steps per second (forward, mean squared error, backward, update).
    pub steps_per_s: f64,
    /// Steps timed (after 5 untimed ones).
    pub steps: usize,
    /// Rows per step.
    pub batch: usize,
    /// Weights of the network.
    pub parameters: usize,
}

/// Time `steps` (1..=100,000) Adam steps (lr 1e-3) of the web policy's mean network (43 state
/// features and a one-hot label of 3, 2 outputs) on a fixed random batch of `batch` (1..=65,536)
/// rows, regressing onto random targets.
pub fn policy_steps(steps: usize, batch: usize) -> Result<PolicyStepsBench> {
    use crate::algo::minibatch::descend;
    use crate::nn::host::matrix;
    use crate::nn::{GaussianPolicy, NetShape};
    use burn::module::Module;
    use rand::{Rng, SeedableRng};
    if !(1..=100_000).contains(&steps) || !(1..=65_536).contains(&batch) {
        return Err(Error::config(
            "steps",
            format!("must be in 1..=100000 and batch in 1..=65536, got {steps} and {batch}"),
        ));
    }
    let (sd, k, ad) = (crate::task::highway_state::HIGHWAY_STATE_SIZE, 3, 2);
    let dev = Compute::Cpu.device()?.autodiff();
    dev.seed(1);
    let mut policy = GaussianPolicy::new(&NetShape::web(), sd, k, ad, -1.0, &dev);
    let mut opt = crate::algo::players::adam();
    let mut rng = crate::sim::SimRng::seed_from_u64(1);
    let mut rows = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.0..1.0)).collect() };
    let s = matrix(&rows(batch * sd), sd, &dev);
    let target = matrix(&rows(batch * ad), ad, &dev);
    let labels: Vec<f32> = (0..batch)
        .flat_map(|i| (0..k).map(move |j| if i % k == j { 1.0 } else { 0.0 }))
        .collect();
    let c = matrix(&labels, k, &dev);
    let mut step = |policy: &mut GaussianPolicy| -> Result<f64> {
        let loss = (policy.forward(s.clone(), c.clone()) - target.clone())
            .square()
            .mean();
        descend(&mut opt, 1e-3, policy, loss, "the benchmark loss", 0)
    };
    for _ in 0..5 {
        step(&mut policy)?;
    }
    let t0 = Instant::now();
    for _ in 0..steps {
        step(&mut policy)?;
    }
    Ok(PolicyStepsBench {
        steps_per_s: steps as f64 / t0.elapsed().as_secs_f64(),
        steps,
        batch,
        parameters: policy.mean.num_params(),
    })
}

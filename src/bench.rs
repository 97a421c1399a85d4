//! Benchmarks shared by the CLI and the wasm build (`triple-gail bench sim`, `benchSim()` in JS).

use serde::Serialize;
use web_time::Instant;

use crate::sim::{Env, SimConfig, DT};

/// Simulator throughput figures.
#[derive(Clone, Debug, Serialize)]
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
pub fn sim_throughput(density: f64, seconds: f64) -> SimBench {
    let mut env = Env::new(SimConfig {
        density,
        max_steps: 10_000,
        ..Default::default()
    })
    .expect("valid bench config");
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
    SimBench {
        vehicle_steps_per_s: vsps,
        vehicles,
        dt: DT,
        env_steps_per_s: steps as f64 / el,
        integration_only_vehicle_steps_per_s: base,
        ratio_to_integration_only: vsps / base,
    }
}

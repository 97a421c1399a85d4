//! The only wasm-bindgen code: thin wrappers that convert configs (serde objects), bulk data
//! (typed arrays) and errors (`JsError`, through `?` on the core's `Error`) at the edge and call
//! the pure core. Every config, report and info object has a TypeScript type in
//! `pkg/triple_gail.d.ts` (tsify over the core's serde types; the input configs are
//! `Overrides<T>`, any subset of the fields).
//!
//! The module also compiles natively, so that `cargo test`, clippy and rustdoc see it; its
//! functions only work in a wasm build.

mod agent;
mod convert;
mod data;
mod rts;
mod sim;
mod trainer;

pub use agent::Agent;
pub use data::DemoSet;
pub use rts::RtsGame;
pub use sim::Simulator;
pub use trainer::Trainer;

use wasm_bindgen::prelude::*;

use crate::algo::Preset;
use convert::{from_value, to_js};

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** Any subset of the fields of `T`, nested objects included: a config's overrides. */
export type Overrides<T> = {
  [K in keyof T]?: Exclude<T[K], undefined> extends readonly unknown[] ? T[K]
    : Exclude<T[K], undefined> extends object ? Overrides<Exclude<T[K], undefined>> : T[K];
};

/** `T` with every field present, nested objects included: a config as the core reports it (the
 *  declarations mark fields with defaults optional, as they are when passed in). */
export type Complete<T> = {
  [K in keyof T]-?: Exclude<T[K], undefined> extends readonly unknown[] ? Exclude<T[K], undefined>
    : Exclude<T[K], undefined> extends object ? Complete<Exclude<T[K], undefined>> : Exclude<T[K], undefined>;
};

/** `Trainer.act` and `Agent.act`: the selector's argmax label and probabilities, and the
 *  generator's mean action (for the given label, or the argmax). Labels: 0 left, 1 keep, 2 right. */
export interface Decision {
  action: Float32Array;
  label: number;
  probabilities: Float32Array;
}

/** `Agent.step`: a `Decision` whose action the generator took with `label`, the label the
 *  deployment rule (hysteresis) selected; `argmax` is the selector's raw choice. */
export interface AgentStep {
  action: Float32Array;
  label: number;
  argmax: number;
  probabilities: Float32Array;
}

"#;

/// Install the panic hook so that a Rust panic shows a readable trace in the console.
#[cfg_attr(target_arch = "wasm32", wasm_bindgen(start))]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// Acquire the GPU (WebGPU in a browser) for trainers made with `compute: 'gpu'`; await it once,
/// before the first such trainer. Rejects with the reason in a package built without the `gpu`
/// feature (the default package) or where no adapter is available; the CPU needs nothing.
#[wasm_bindgen(js_name = initGpu)]
pub async fn init_gpu() -> Result<(), JsError> {
    crate::nn::compute::init_gpu().await?;
    Ok(())
}

/// Whether this package was built with the GPU backend (`wasm-pack build -- --features gpu`).
#[wasm_bindgen(js_name = gpuCompiled)]
pub fn gpu_compiled() -> bool {
    crate::nn::compute::GPU_COMPILED
}

/// Simulator throughput in this wasm build.
#[wasm_bindgen(js_name = benchSim, unchecked_return_type = "SimBench")]
pub fn bench_sim(density: f64, seconds: f64) -> Result<JsValue, JsError> {
    to_js(&crate::eval::bench::sim_throughput(density, seconds)?)
}

/// Adam steps per second of the web policy's network on a batch of `batch` rows in this wasm
/// build (`make bench` compares TensorFlow.js on the same layers).
#[wasm_bindgen(js_name = benchPolicySteps, unchecked_return_type = "PolicyStepsBench")]
pub fn bench_policy_steps(steps: usize, batch: usize) -> Result<JsValue, JsError> {
    to_js(&crate::eval::bench::policy_steps(steps, batch)?)
}

/// Every training variant the CLI's experiment has, in its tables' order: `[{ name, overrides }]`,
/// the overrides being a training config's fields (`new Trainer({ ...overrides, preset }, demos)`).
#[wasm_bindgen(unchecked_return_type = "{ name: string, overrides: Overrides<TrainConfig> }[]")]
pub fn variants() -> Result<JsValue, JsError> {
    let v: Vec<serde_json::Value> = crate::eval::experiment::variants()
        .into_iter()
        .map(|v| serde_json::json!({ "name": v.name, "overrides": v.overrides }))
        .collect();
    to_js(&v)
}

/// Mini-RTS engine throughput in this wasm build: `games` whole SIMPLE vs HIT_N_RUN games (seed
/// 1), as `triple-gail bench rts` measures natively.
#[wasm_bindgen(js_name = benchRts, unchecked_return_type = "MatchReport")]
pub fn bench_rts(games: usize) -> Result<JsValue, JsError> {
    let mut a = || Box::new(crate::rts::BuiltIn::Simple) as Box<dyn crate::rts::Player>;
    let mut b = || Box::new(crate::rts::BuiltIn::HitNRun) as Box<dyn crate::rts::Player>;
    to_js(&crate::rts::arena::run_match(&mut a, &mut b, games, 1)?)
}

/// Training throughput of `preset` in this wasm build.
#[wasm_bindgen(js_name = benchTrain, unchecked_return_type = "TrainBench")]
pub fn bench_train(
    #[wasm_bindgen(unchecked_param_type = "Preset")] preset: JsValue,
    iterations: usize,
) -> Result<JsValue, JsError> {
    let p: Preset = from_value(preset, "preset")?;
    to_js(&crate::eval::bench::train_throughput(
        p,
        iterations,
        crate::nn::Compute::Cpu,
    )?)
}

//! The only wasm-bindgen code: thin wrappers that convert configs (serde objects), bulk data
//! (typed arrays) and errors (`JsError`, through `?` on the core's `Error`) at the edge and call
//! the pure core. Every config, report and info object has a TypeScript type in
//! `pkg/triple_gail.d.ts` (tsify over the core's serde types; the input configs are
//! `Overrides<T>`, any subset of the fields).
//!
//! The module also compiles natively, so that `cargo test`, clippy and rustdoc see it; its
//! functions only work in a wasm build.

mod agent;
mod controller;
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

/** `DemoSet.benchmark`'s options: a benchmark's name (`layout().benchmarks`) and its builder's
 *  options. */
export type BenchmarkOptions =
  | ({ benchmark?: 'i80-synthetic' } & Overrides<SyntheticConfig>)
  | ({ benchmark: 'i80-intent' } & IntentOptions)
  | ({ benchmark: 'minirts' } & Overrides<RtsDemoConfig>);

/** `T` with every field present, nested objects included: a config as the core reports it (the
 *  declarations mark fields with defaults optional, as they are when passed in). */
export type Complete<T> = {
  [K in keyof T]-?: Exclude<T[K], undefined> extends readonly unknown[] ? Exclude<T[K], undefined>
    : Exclude<T[K], undefined> extends object ? Complete<Exclude<T[K], undefined>> : Exclude<T[K], undefined>;
};

/** `Agent.act` (a trainer's through `trainer.agent()`): the selector's argmax label and probabilities, and the
 *  generator's mean action (for the given label, or the argmax). Labels: 0 left, 1 keep, 2 right. */
export interface Decision {
  action: Float32Array;
  label: number;
  probabilities: Float32Array;
}

/** `Agent.step`: a `Decision`; `label` is the label the deployment rule (hysteresis)
 *  selected, `argmax` the selector's raw choice, and `driven` the label the generator acted
 *  with (`label`, or the command; Mini-RTS's `playRts` has no `driven`). */
export interface AgentStep {
  action: Float32Array;
  label: number;
  argmax: number;
  probabilities: Float32Array;
  driven?: number;
  /** a driving model's onset event this step: -1 began a change left, 1 right, 0 none */
  onset?: number;
}

"#;

/// The flag bits of a vehicle in a draw buffer (`Simulator.vehicles()`).
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct VehicleFlags {
    /// The ego vehicle.
    pub ego: u32,
    /// Changing lane.
    pub changing_lane: u32,
    /// Braking harder than 1 m/s^2.
    pub braking: u32,
    /// Replaying a recorded track.
    pub replayed: u32,
}

/// A range the core validates: `[min, max]`, open at both ends where `open`.
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct FieldRange {
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Both bounds are excluded.
    pub open: bool,
}

/// A benchmark `DemoSet.benchmark` builds: its name and the task it is for.
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct BenchmarkName {
    /// Its name (`DemoSet.benchmark({ benchmark: name })`).
    pub name: &'static str,
    /// The task its demonstrations are for (`'driving'` or `'rts'`).
    pub task: &'static str,
    /// A one-line description for a reader.
    pub title: &'static str,
}

/// The ranges of the training form's fields, as `TrainConfig` validates them.
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct FormRanges {
    /// `iterations`.
    pub iterations: FieldRange,
    /// `omega`.
    pub omega: FieldRange,
}

/// The core's names and layouts a page draws with (`layout()`), so that it copies none of them.
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct Layout {
    /// Driving skill names by label: left, keep, right.
    pub skills: Vec<&'static str>,
    /// Mini-RTS label names by label.
    pub rts_labels: Vec<&'static str>,
    /// Mini-RTS global action names by index (ELF's).
    pub rts_actions: Vec<&'static str>,
    /// The fields of one vehicle in `Simulator.vehicles()`, in order.
    pub vehicle_fields: Vec<&'static str>,
    /// The bits of a vehicle's `flags` field.
    pub vehicle_flags: VehicleFlags,
    /// Through lanes (the on-ramp is lane `throughLanes + 1`).
    pub through_lanes: u8,
    /// The I-80 study area's road (NGSIM's and the synthetic benchmarks'): live traffic on it
    /// records drives that label into demonstrations (`SimConfig.road`).
    #[serde(rename = "i80Road")]
    pub i80_road: crate::sim::road::Road,
    /// The Mini-RTS map's side in cells (square).
    pub rts_map: i32,
    /// The fields of one unit in `RtsGame.units()`, in order.
    pub unit_fields: Vec<&'static str>,
    /// Unit kind names by kind index.
    pub unit_kinds: Vec<&'static str>,
    /// The names of `RtsGame.memory()`'s values, in order.
    pub memory_fields: Vec<&'static str>,
    /// Training algorithms.
    pub algorithms: Vec<&'static str>,
    /// Tasks.
    pub tasks: Vec<&'static str>,
    /// The benchmarks `DemoSet.benchmark` builds by name, with their tasks; the first is its default.
    pub benchmarks: Vec<BenchmarkName>,
    /// The training form's ranges.
    pub ranges: FormRanges,
}

/// The core's names and layouts (`Layout`): skill, label and action names, the vehicle and unit
/// buffers' fields, flag bits, lanes, the map's size, algorithms, tasks and the form's ranges.
#[wasm_bindgen(unchecked_return_type = "Layout")]
pub fn layout() -> Result<JsValue, JsError> {
    use crate::algo::config::validate::{ITERATIONS, OMEGA_OPEN};
    use crate::choice::{names, Choice};
    use crate::sim::world::flags;
    to_js(&Layout {
        skills: crate::data::Skill::ALL.iter().map(|s| s.name()).collect(),
        rts_labels: crate::data::rts_demo::RTS_LABELS.to_vec(),
        rts_actions: crate::rts::rules::Action::ALL
            .iter()
            .map(|a| a.name())
            .collect(),
        vehicle_fields: crate::sim::view::DRAW_FIELDS.to_vec(),
        vehicle_flags: VehicleFlags {
            ego: flags::EGO,
            changing_lane: flags::CHANGING_LANE,
            braking: flags::BRAKING,
            replayed: flags::REPLAYED,
        },
        through_lanes: crate::sim::road::THROUGH_LANES,
        i80_road: crate::data::ngsim::i80_road(),
        rts_map: crate::rts::map::MAP,
        unit_fields: rts::UNIT_FIELD_NAMES.to_vec(),
        unit_kinds: crate::rts::units::Kind::ALL
            .iter()
            .map(|k| k.name())
            .collect(),
        memory_fields: crate::rts::memory::MEMORY_FIELDS.to_vec(),
        algorithms: names::<crate::algo::Algorithm>(),
        tasks: names::<crate::task::TaskKind>(),
        benchmarks: crate::eval::benchmarks::BENCHMARKS
            .iter()
            .map(|b| BenchmarkName {
                name: b.name,
                task: b.task.name(),
                title: b.title,
            })
            .collect(),
        ranges: FormRanges {
            iterations: FieldRange {
                min: ITERATIONS[0] as f64,
                max: ITERATIONS[1] as f64,
                open: false,
            },
            omega: FieldRange {
                min: OMEGA_OPEN[0],
                max: OMEGA_OPEN[1],
                open: true,
            },
        },
    })
}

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

/// Every training variant of the CLI's experiment that a config makes (all but the one that cuts
/// the states' history), in its tables' order: `[{ name, overrides }]`,
/// the overrides being a training config's fields (`new Trainer({ ...overrides, preset }, demos)`).
#[wasm_bindgen(unchecked_return_type = "{ name: string, overrides: Overrides<TrainConfig> }[]")]
pub fn variants() -> Result<JsValue, JsError> {
    let v: Vec<serde_json::Value> = crate::experiment::grid::variants()
        .into_iter()
        // a variant that changes the task's states, not the config, has no overrides to pass
        .filter(|v| v.history.is_none() && v.rts.is_none())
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

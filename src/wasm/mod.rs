//! The only wasm-bindgen code: thin wrappers that convert configs (serde objects), bulk data
//! (typed arrays) and errors (`JsError`) at the edge and call the pure core.

mod data;
mod sim;
mod trainer;

pub use data::DemoSet;
pub use sim::Simulator;
pub use trainer::Trainer;

use wasm_bindgen::prelude::*;

/// Install the panic hook so that a Rust panic shows a readable trace in the console.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// Convert a core error into a JS `Error`.
pub(crate) fn js_err(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// Deserialize an optional serde config; `undefined` or `null` gives the default.
///
/// The object goes through `JSON.stringify` and serde_json rather than serde-wasm-bindgen's
/// deserializer, because that one reads only the fields it knows and so cannot refuse a misspelt
/// field; configs are small plain objects, so the detour costs nothing. Errors name the field.
pub(crate) fn from_js<T: serde::de::DeserializeOwned + Default>(
    v: JsValue,
    what: &str,
) -> Result<T, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(T::default());
    }
    if !v.is_object() || js_sys::Array::is_array(&v) {
        return Err(JsError::new(&format!("invalid {what}: expected an object")));
    }
    let text: String = js_sys::JSON::stringify(&v)
        .map_err(|_| JsError::new(&format!("invalid {what}: not serialisable as JSON")))?
        .into();
    let mut de = serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        // serde_json appends " at line 1 column N" of the JSON text, meaningless to the caller.
        let msg = inner.to_string();
        let msg = msg.split(" at line ").next().unwrap_or(&msg).to_string();
        if path == "." {
            JsError::new(&format!("invalid {what}: {msg}"))
        } else {
            JsError::new(&format!("invalid {what}: field `{path}`: {msg}"))
        }
    })
}

/// Serialize a value into a plain JS object.
pub(crate) fn to_js<T: serde::Serialize>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

/// Read an action `[acceleration, steering]` from a typed array, refusing bad lengths and values.
pub(crate) fn action_from(a: &[f32]) -> Result<[f64; 2], JsError> {
    if a.len() != crate::sim::vehicle::ACTION_SIZE {
        return Err(JsError::new(&format!(
            "action must have 2 values [acceleration, steering], got {}",
            a.len()
        )));
    }
    if let Some(k) = a.iter().position(|v| !v.is_finite()) {
        return Err(JsError::new(&format!(
            "action[{k}] is not a finite number ({})",
            a[k]
        )));
    }
    Ok([a[0] as f64, a[1] as f64])
}

/// Simulator throughput in this wasm build (`{ vehicleStepsPerS, vehicles, dt, ... }`).
#[wasm_bindgen(js_name = benchSim)]
pub fn bench_sim(density: f64, seconds: f64) -> Result<JsValue, JsError> {
    if !(seconds > 0.0 && seconds <= 600.0) {
        return Err(JsError::new(&format!(
            "seconds must be in (0, 600], got {seconds}"
        )));
    }
    if !(density > 0.0 && density <= 150.0) {
        return Err(JsError::new(&format!(
            "density must be in (0, 150], got {density}"
        )));
    }
    to_js(&crate::bench::sim_throughput(density, seconds))
}

/// Training throughput of `preset` ("paper", "web" or "quick") in this wasm build:
/// `{ secondsPerIteration, envStepsPerS, replayEnvStepsPerS, ratioToReplay, ... }`.
#[wasm_bindgen(js_name = benchTrain)]
pub fn bench_train(preset: &str, iterations: usize) -> Result<JsValue, JsError> {
    let p = serde_json::from_value(serde_json::Value::String(preset.into())).map_err(|_| {
        JsError::new(&format!(
            "preset must be \"paper\", \"web\" or \"quick\", got \"{preset}\""
        ))
    })?;
    if !(1..=1000).contains(&iterations) {
        return Err(JsError::new(&format!(
            "iterations must be in 1..=1000, got {iterations}"
        )));
    }
    to_js(&crate::bench::train_throughput(p, iterations).map_err(js_err)?)
}

//! `Simulator`: the highway env exported to JavaScript.

use js_sys::Float32Array;
use wasm_bindgen::prelude::*;

use super::{action_from, from_js, js_err, to_js};
use crate::sim::road::{LANES, RAMP_LANE};
use crate::sim::{Env, SimConfig};

/// A highway episode with reactive (or replayed) traffic around an ego car.
#[wasm_bindgen]
pub struct Simulator {
    env: Env,
    draw: Vec<f32>,
}

impl Simulator {
    /// The wrapped core env (Rust side).
    pub fn env(&self) -> &Env {
        &self.env
    }
    /// Mutable access to the wrapped env (Rust side).
    pub fn env_mut(&mut self) -> &mut Env {
        &mut self.env
    }
}

/// Exported to JavaScript.
#[wasm_bindgen]
impl Simulator {
    /// `new Simulator(config?)`: every field optional (`seed`, `density`, `mode`: "reactive" |
    /// "replay", `rampDensity`, `speedRange`, `maxSteps`, `egoLane`, `egoX`, `egoSpeed`, `road`,
    /// `idm`, `mobil`). Unknown or ill-typed fields throw.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue) -> Result<Simulator, JsError> {
        let config: SimConfig = from_js(config, "Simulator config")?;
        let env = Env::new(config).map_err(js_err)?;
        Ok(Simulator {
            env,
            draw: Vec::new(),
        })
    }

    /// Start a new episode; `seed` (optional) replaces the configured one.
    pub fn reset(&mut self, seed: Option<f64>) -> Result<(), JsError> {
        let seed = match seed {
            Some(s) if s.is_finite() && s >= 0.0 && s.fract() == 0.0 && s <= 9007199254740991.0 => {
                Some(s as u64)
            }
            Some(s) => {
                return Err(JsError::new(&format!(
                    "seed must be a non-negative integer, got {s}"
                )))
            }
            None => None,
        };
        self.env.reset(seed);
        Ok(())
    }

    /// Reset from demonstration `index` of `demos` (Algorithm 1, line 3): the ego at the demo's
    /// start state, every other vehicle replaying the scene, for the demo's horizon.
    /// With `reactive = true` the other vehicles start from the scene and then drive by IDM +
    /// MOBIL, reacting to the ego.
    #[wasm_bindgen(js_name = resetFromDemo)]
    pub fn reset_from_demo(
        &mut self,
        demos: &super::DemoSet,
        index: usize,
        reactive: Option<bool>,
    ) -> Result<(), JsError> {
        if reactive.unwrap_or(false) {
            demos
                .inner
                .reset_env_reactive(&mut self.env, index)
                .map_err(js_err)
        } else {
            demos.inner.reset_env(&mut self.env, index).map_err(js_err)
        }
    }

    /// Advance one step with `action = Float32Array [acceleration m/s^2, steering rad]`; returns
    /// `{ done, outcome, collided, offRoad, success, distanceM, steps }`.
    pub fn step(&mut self, action: &[f32]) -> Result<JsValue, JsError> {
        let a = action_from(action)?;
        to_js(&self.env.step(a))
    }

    /// The current step report, as `step` returns it.
    pub fn info(&self) -> Result<JsValue, JsError> {
        to_js(&self.env.info())
    }

    /// The action of the built-in IDM + MOBIL driver for the ego (`Float32Array` of 2).
    #[wasm_bindgen(js_name = autopilotAction)]
    pub fn autopilot_action(&mut self) -> Float32Array {
        let a = self.env.autopilot_action();
        Float32Array::from(&[a[0] as f32, a[1] as f32][..])
    }

    /// The ego's normalised observation (`Float32Array` of `observationSize`).
    pub fn observation(&self) -> Float32Array {
        Float32Array::from(&self.env.observation()[..])
    }

    /// Length of the observation vector.
    #[wasm_bindgen(getter, js_name = observationSize)]
    pub fn observation_size(&self) -> usize {
        self.env.observation_size()
    }

    /// Every vehicle as 6 floats `[x, y, heading, length, width, flags]`, ego first; flags are
    /// bits 1 ego, 2 changing lane, 4 braking, 8 replayed.
    pub fn vehicles(&mut self) -> Float32Array {
        self.env.draw_buffer(&mut self.draw);
        Float32Array::from(&self.draw[..])
    }

    /// Number of vehicles, ego included.
    #[wasm_bindgen(getter, js_name = vehicleCount)]
    pub fn vehicle_count(&self) -> usize {
        self.env.world().vehicles.len()
    }

    /// Lane geometry for drawing: `{ laneWidthM, lengthM, rampEndM, lanes, rampLane }`.
    pub fn road(&self) -> Result<JsValue, JsError> {
        #[derive(serde::Serialize)]
        #[serde(rename_all = "camelCase")]
        struct RoadView {
            lane_width_m: f64,
            length_m: f64,
            ramp_end_m: f64,
            lanes: usize,
            ramp_lane: u8,
        }
        let r = &self.env.world().road;
        to_js(&RoadView {
            lane_width_m: r.lane_width_m,
            length_m: r.length_m,
            ramp_end_m: r.ramp_end_m,
            lanes: LANES,
            ramp_lane: RAMP_LANE,
        })
    }

    /// Simulation time since reset (s).
    #[wasm_bindgen(getter, js_name = timeS)]
    pub fn time_s(&self) -> f64 {
        self.env.world().time_s
    }

    /// The configuration in effect, as a plain object.
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.env.config())
    }
}

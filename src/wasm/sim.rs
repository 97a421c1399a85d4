//! `Simulator`: the highway env exported to JavaScript.

use js_sys::Float32Array;
use wasm_bindgen::prelude::*;

use super::convert::{from_js, to_js};
use super::data::DemoSet;
use crate::sim::vehicle::action_from;
use crate::sim::{Env, RoadView, SimConfig};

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
    /// `new Simulator(config?)`: every field optional; unknown or ill-typed fields throw.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Overrides<SimConfig> | undefined")] config: JsValue,
    ) -> Result<Simulator, JsError> {
        let config: SimConfig = from_js(config, "Simulator config")?;
        Ok(Simulator {
            env: Env::new(config)?,
            draw: Vec::new(),
        })
    }

    /// Start a new episode; `seed` (a non-negative integer, optional) replaces the configured one.
    pub fn reset(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number | undefined")] seed: JsValue,
    ) -> Result<(), JsError> {
        let seed: Option<u64> = from_js(seed, "seed")?;
        self.env.reset(seed);
        Ok(())
    }

    /// Reset from demonstration `index` of `demos` (Algorithm 1, line 3): the ego at the demo's
    /// start state, every other vehicle replaying the scene, until the destination or the
    /// evaluation time limit (1.5 times the demonstration's duration).
    /// With `reactive = true` the other vehicles start from the scene and then drive by IDM +
    /// MOBIL, reacting to the ego.
    #[wasm_bindgen(js_name = resetFromDemo)]
    pub fn reset_from_demo(
        &mut self,
        demos: &DemoSet,
        index: usize,
        reactive: Option<bool>,
    ) -> Result<(), JsError> {
        let start = demos.driving("resetFromDemo")?.eval_start(index)?;
        if reactive.unwrap_or(false) {
            self.env.reset_reactive(&start);
        } else {
            self.env.reset_replay(&start);
        }
        Ok(())
    }

    /// Advance one step with `action = Float32Array [acceleration m/s^2, steering rad]`.
    #[wasm_bindgen(unchecked_return_type = "StepInfo")]
    pub fn step(&mut self, action: &[f32]) -> Result<JsValue, JsError> {
        let a = action_from(action)?;
        to_js(&self.env.step(a))
    }

    /// The current step report, as `step` returns it.
    #[wasm_bindgen(unchecked_return_type = "StepInfo")]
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

    /// Record the episode from now on (every vehicle and the ego, with the exact actions); a reset
    /// ends the recording.
    #[wasm_bindgen(js_name = startRecording)]
    pub fn start_recording(&mut self) {
        self.env.start_recording();
    }

    /// Frames recorded so far (0 when not recording).
    #[wasm_bindgen(getter, js_name = recordedFrames)]
    pub fn recorded_frames(&self) -> u32 {
        self.env.recorded_frames()
    }

    /// The recording so far as the text of an NGSIM CSV file (feet, `Location` =
    /// `synthetic-i80`), which `DemoSet.fromNgsim` reads back into labelled demonstrations.
    #[wasm_bindgen(js_name = recordingCsv)]
    pub fn recording_csv(&self) -> Result<String, JsError> {
        let scene = self
            .env
            .recording()
            .ok_or_else(|| JsError::new("not recording: call startRecording() first"))?;
        Ok(crate::data::ngsim_csv::write_csv(&scene, "synthetic-i80"))
    }

    /// The ego's position (m), speed (m/s), heading, lane and last action.
    #[wasm_bindgen(unchecked_return_type = "EgoView")]
    pub fn ego(&self) -> Result<JsValue, JsError> {
        to_js(&self.env.ego_view())
    }

    /// The skill the ego has done since it was in lane `startLane`: 0 left, 1 keep, 2 right, or
    /// undefined for more than one lane change (the core's realised label, which every scorer
    /// uses).
    #[wasm_bindgen(js_name = realisedLabel)]
    pub fn realised_label(&self, start_lane: i32) -> Option<u32> {
        crate::task::highway::realised_label(start_lane, i32::from(self.env.ego_view().lane))
            .map(|c| c as u32)
    }

    /// Lane geometry for drawing.
    #[wasm_bindgen(unchecked_return_type = "RoadView")]
    pub fn road(&self) -> Result<JsValue, JsError> {
        to_js(&RoadView::of(self.env.world()))
    }

    /// Simulation time since reset (s).
    #[wasm_bindgen(getter, js_name = timeS)]
    pub fn time_s(&self) -> f64 {
        self.env.world().time_s
    }

    /// The configuration in effect.
    #[wasm_bindgen(unchecked_return_type = "Complete<SimConfig>")]
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.env.config())
    }
}

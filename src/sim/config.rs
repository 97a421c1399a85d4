//! The simulator's configuration, shared by the CLI, JS and tests, and its validation.

use serde::{Deserialize, Serialize};

use super::driver::{DriverModel, DriverVariation};
use super::idm::Idm;
use super::intent::IntentLaw;
use super::mobil::Mobil;
use super::road::{Road, THROUGH_LANES};
use super::traffic::{ReactiveConfig, TrafficMode};
use crate::error::{Error, Result};

/// Simulator configuration shared by the CLI, JS and tests; every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct SimConfig {
    /// Seed of the simulator's RNG.
    pub seed: u64,
    /// Traffic model for a plain reset (`replay` replays a scene recorded from reactive traffic).
    pub mode: TrafficMode,
    /// Vehicles per km per through lane.
    pub density: f64,
    /// Vehicles per km on the on-ramp.
    pub ramp_density: f64,
    /// Desired speeds of cars (m/s).
    pub speed_range: [f64; 2],
    /// Share of trucks.
    pub truck_share: f64,
    /// Seconds of traffic simulated before the episode starts.
    pub warmup_s: f64,
    /// Steps before the episode ends by time limit.
    pub max_steps: u32,
    /// Lane the ego starts in (1..=6).
    pub ego_lane: u8,
    /// Ego start position along the road (m).
    pub ego_x: f64,
    /// Desired speed of the ego autopilot (m/s).
    pub ego_speed: f64,
    /// Road geometry.
    pub road: Road,
    /// Car-following parameters.
    pub idm: Idm,
    /// Lane-change parameters.
    pub mobil: Mobil,
    /// How drivers differ from each other, and the noise on their actions.
    pub drivers: DriverVariation,
    /// Latent intents of the drivers (the `i80-intent` benchmark); none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub intent: Option<IntentLaw>,
}

impl Default for SimConfig {
    fn default() -> Self {
        let r = ReactiveConfig::default();
        SimConfig {
            seed: 0,
            mode: TrafficMode::Reactive,
            density: r.density,
            ramp_density: r.ramp_density,
            speed_range: r.speed_range,
            truck_share: r.truck_share,
            warmup_s: r.warmup_s,
            max_steps: 600,
            ego_lane: 3,
            ego_x: 30.0,
            ego_speed: 27.0,
            road: Road::default(),
            idm: Default::default(),
            mobil: Default::default(),
            drivers: Default::default(),
            intent: None,
        }
    }
}

impl SimConfig {
    /// The reactive-traffic part of this configuration.
    pub fn reactive(&self) -> ReactiveConfig {
        ReactiveConfig {
            density: self.density,
            ramp_density: self.ramp_density,
            speed_range: self.speed_range,
            truck_share: self.truck_share,
            warmup_s: self.warmup_s,
            driver: DriverModel {
                idm: self.idm,
                mobil: self.mobil.clone(),
                intent: self.intent.clone(),
            },
            drivers: self.drivers.clone(),
        }
    }

    /// Check every field; the message names the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, m: String| Err(Error::config(field, m));
        self.road.validate()?;
        self.reactive().validate()?;
        if !(1..=THROUGH_LANES).contains(&self.ego_lane) {
            return bad("egoLane", format!("must be 1..=6, got {}", self.ego_lane));
        }
        if !(self.ego_x.is_finite() && self.ego_x >= 0.0 && self.ego_x < self.road.length_m - 10.0)
        {
            return bad(
                "egoX",
                format!("must be in [0, road length - 10), got {}", self.ego_x),
            );
        }
        if !(self.ego_speed.is_finite() && self.ego_speed > 0.0 && self.ego_speed <= 40.0) {
            return bad(
                "egoSpeed",
                format!("must be in (0, 40] m/s, got {}", self.ego_speed),
            );
        }
        if self.max_steps == 0 || self.max_steps > 1_000_000 {
            return bad(
                "maxSteps",
                format!("must be in 1..=1000000, got {}", self.max_steps),
            );
        }
        Ok(())
    }
}

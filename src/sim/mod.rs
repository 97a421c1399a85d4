//! The highway world, with no learning in it: road, vehicles (kinematic bicycle), IDM, MOBIL,
//! reactive and replay traffic, scenes and their compact replay store, collisions, observations, the episode loop and what a page
//! draws of it. Units are metres, seconds and radians throughout; the step is 0.1 s.

pub mod base;
pub mod collision;
pub mod config;
pub mod driver;
pub mod env;
pub mod idm;
pub mod intent;
mod intent_driving;
pub mod mobil;
pub mod observe;
pub mod record;
pub mod replay;
pub mod road;
pub mod scene;
pub mod store;
pub mod traffic;
pub mod variation;
pub mod vehicle;
pub mod view;
pub mod world;

pub use base::{SimRng, DT};
pub use config::SimConfig;
pub use env::{Env, Outcome, StepInfo};
pub use observe::{KinematicFeatures, ObservationBuilder, OBS_SIZE};
pub use replay::ReplayStart;
pub use scene::{Scene, Track, TrackPoint};
pub use store::ReplayScene;
pub use traffic::TrafficMode;
pub use view::{EgoView, RoadView};

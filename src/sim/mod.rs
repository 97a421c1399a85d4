//! The highway world, with no learning in it: road, vehicles (kinematic bicycle), IDM, MOBIL,
//! reactive and replay traffic, collisions, observations and the episode loop.
//! Units are metres, seconds and radians throughout; the step is 0.1 s.

pub mod collision;
pub mod env;
pub mod idm;
pub mod mobil;
pub mod observe;
pub mod record;
pub mod replay;
pub mod road;
pub mod traffic;
pub mod vehicle;
pub mod world;

pub use env::{Env, Outcome, SimConfig, StepInfo, DT};
pub use observe::{KinematicFeatures, ObservationBuilder, OBS_SIZE};
pub use traffic::TrafficMode;

/// The simulator's RNG: ChaCha8, seeded, identical on every platform.
pub type SimRng = rand_chacha::ChaCha8Rng;

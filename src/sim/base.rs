//! The leaf every part of the world shares: the time step and the seeded random number generator.

/// Simulation step (s): NGSIM's 10 Hz.
pub const DT: f64 = 0.1;

/// The simulator's RNG: ChaCha8, seeded, identical on every platform.
pub type SimRng = rand_chacha::ChaCha8Rng;

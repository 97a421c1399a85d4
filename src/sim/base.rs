//! The leaf every part of the world shares: the time step and the seeded random number generator.

/// Simulation step (s): NGSIM's 10 Hz.
pub const DT: f64 = 0.1;

/// The simulator's RNG: ChaCha8, seeded, identical on every platform.
pub type SimRng = rand_chacha::ChaCha8Rng;

/// A uniform draw in [0, 1) from 64 random bits (their top 53).
pub fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// SplitMix64 of `seed` and `k`: independent, well-mixed seeds (scene k of a benchmark, a
/// driver's own intent stream).
pub fn splitmix(seed: u64, k: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(k + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

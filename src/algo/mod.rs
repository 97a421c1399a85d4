//! Learning algorithms. So far: generalised advantage estimation; the rollout, TRPO, PPO, BC,
//! GAIL and Triple-GAIL trainers follow.

pub mod gae;
pub mod supervised;

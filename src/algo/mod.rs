//! Learning algorithms: the task interface, generalised advantage estimation, TRPO and PPO, the
//! Triple-GAIL trainer, its configuration and its model file, and the supervised selector.

pub mod config;
pub mod gae;
pub mod model_file;
pub mod policy_opt;
pub mod supervised;
pub mod task;
pub mod trainer;

#[cfg(test)]
mod tests;

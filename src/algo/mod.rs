//! Learning algorithms over any [`crate::task::Task`]: the lock-step rollout, GAE, TRPO and PPO,
//! the warm starts, the discriminator and selector updates, the trainer that Algorithm 1 is, its
//! configuration, the model file and the frozen agent it deploys.

pub mod agent;
pub mod bc;
pub mod checkpoint;
pub mod config;
pub mod context;
pub mod gae;
pub mod gail;
pub mod hysteresis;
pub mod metrics;
pub mod minibatch;
pub mod onset;
pub mod parallel;
pub mod players;
pub mod ppo;
pub(crate) mod records;
pub mod rollout;
pub mod samples;
pub mod score;
pub mod selector;
pub mod surrogate;
pub mod trainer;
pub mod training;
pub mod trpo;
pub(crate) mod update;
pub mod value;

pub use agent::{Agent, Decision};
pub use config::{Algorithm, Preset, RewardSource, TrainConfig};
pub use hysteresis::Hysteresis;
pub use metrics::IterationMetrics;
pub use trainer::Trainer;
pub use training::{train, Callback, Iterate, Step, Trained};

#[cfg(test)]
mod end_tests;
#[cfg(test)]
pub(crate) mod tests;

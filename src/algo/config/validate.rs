//! The ranges of every training config field; the error names the first bad one.

use super::{Algorithm, TrainConfig};
use crate::error::{Error, Result};

/// The range of `iterations` (inclusive).
pub const ITERATIONS: [usize; 2] = [1, 100_000];
/// The range of `omega`, open at both ends (the discriminator needs both of its terms).
pub const OMEGA_OPEN: [f64; 2] = [0.0, 1.0];

impl TrainConfig {
    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        fn check(ok: bool, field: &str, v: impl std::fmt::Display, want: &str) -> Result<()> {
            if ok {
                Ok(())
            } else {
                Err(Error::config(
                    field,
                    format!("is out of range: {v} (expected {want})"),
                ))
            }
        }
        let unit = |x: f64| x.is_finite() && x > 0.0 && x < 1.0;
        let pos = |x: f64| x.is_finite() && x > 0.0;
        let nonneg = |x: f64| x.is_finite() && x >= 0.0;
        check(
            (ITERATIONS[0]..=ITERATIONS[1]).contains(&self.iterations),
            "iterations",
            self.iterations,
            "1..=100000",
        )?;
        check(
            (1..=10_000).contains(&self.episodes_per_iteration),
            "episodesPerIteration",
            self.episodes_per_iteration,
            "1..=10000",
        )?;
        check(unit(self.gamma), "gamma", self.gamma, "0 < gamma < 1")?;
        check(
            self.gae_lambda.is_finite() && self.gae_lambda > 0.0 && self.gae_lambda <= 1.0,
            "gaeLambda",
            self.gae_lambda,
            "0 < gaeLambda <= 1",
        )?;
        check(
            pos(self.trpo.max_kl) && self.trpo.max_kl <= 1.0,
            "trpo.maxKl",
            self.trpo.max_kl,
            "0 < maxKl <= 1",
        )?;
        check(
            (1..=100).contains(&self.trpo.cg_iters),
            "trpo.cgIters",
            self.trpo.cg_iters,
            "1..=100",
        )?;
        check(
            (1..=100).contains(&self.trpo.fisher_subsample),
            "trpo.fisherSubsample",
            self.trpo.fisher_subsample,
            "1..=100",
        )?;
        check(
            nonneg(self.trpo.damping),
            "trpo.damping",
            self.trpo.damping,
            ">= 0",
        )?;
        check(
            (1..=50).contains(&self.trpo.backtracks),
            "trpo.backtracks",
            self.trpo.backtracks,
            "1..=50",
        )?;
        check(
            self.trpo.kl_tolerance.is_finite() && self.trpo.kl_tolerance >= 1.0,
            "trpo.klTolerance",
            self.trpo.kl_tolerance,
            ">= 1",
        )?;
        check(
            unit(self.ppo.clip),
            "ppo.clip",
            self.ppo.clip,
            "0 < clip < 1",
        )?;
        check(
            (1..=100).contains(&self.ppo.epochs),
            "ppo.epochs",
            self.ppo.epochs,
            "1..=100",
        )?;
        for (f, v) in [
            ("ppo.lr", self.ppo.lr),
            ("valueLr", self.value_lr),
            ("discLr", self.disc_lr),
            ("selectorLr", self.selector_lr),
            ("bcLr", self.bc_lr),
        ] {
            check(pos(v) && v <= 1.0, f, v, "0 < lr <= 1")?;
        }
        check(
            nonneg(self.entropy_weight),
            "entropyWeight",
            self.entropy_weight,
            ">= 0",
        )?;
        check(
            self.init_log_std.is_finite() && (-5.0..=2.0).contains(&self.init_log_std),
            "initLogStd",
            self.init_log_std,
            "-5..=2",
        )?;
        for (f, v) in [
            ("valueEpochs", self.value_epochs),
            ("discEpochs", self.disc_epochs),
            ("selectorEpochs", self.selector_epochs),
        ] {
            check((1..=100).contains(&v), f, v, "1..=100")?;
        }
        check(
            (1..=1000).contains(&self.bc_epochs) || self.bc_epochs == 0,
            "bcEpochs",
            self.bc_epochs,
            "0..=1000",
        )?;
        check(
            (8..=65_536).contains(&self.minibatch),
            "minibatch",
            self.minibatch,
            "8..=65536",
        )?;
        check(
            self.omega > OMEGA_OPEN[0] && self.omega < OMEGA_OPEN[1],
            "omega",
            self.omega,
            "0 < omega < 1",
        )?;
        check(nonneg(self.lambda_e), "lambdaE", self.lambda_e, ">= 0")?;
        check(
            nonneg(self.lambda_g.max),
            "lambdaG.max",
            self.lambda_g.max,
            ">= 0",
        )?;
        check(
            pos(self.reward_clip) && self.reward_clip <= 100.0,
            "rewardClip",
            self.reward_clip,
            "0 < rewardClip <= 100",
        )?;
        check(
            (1..=100).contains(&self.hysteresis_steps),
            "hysteresisSteps",
            self.hysteresis_steps,
            "1..=100",
        )?;
        for (f, s) in [("generator", &self.generator), ("selector", &self.selector)] {
            let ok = [s.input[0], s.input[1], s.condition, s.joint[0], s.joint[1]]
                .iter()
                .all(|w| (1..=4096).contains(w));
            check(ok, f, format!("{s:?}"), "widths in 1..=4096")?;
        }
        let d = &self.discriminator;
        check(
            [d.branch, d.joint[0], d.joint[1]]
                .iter()
                .all(|w| (1..=4096).contains(w)),
            "discriminator",
            format!("{d:?}"),
            "widths in 1..=4096",
        )?;
        check(
            self.selector_warm_epochs <= 1000,
            "selectorWarmEpochs",
            self.selector_warm_epochs,
            "0..=1000",
        )?;
        check(
            self.algorithm != Algorithm::Cgail || self.selector_warm_epochs > 0,
            "selectorWarmEpochs",
            self.selector_warm_epochs,
            "at least 1 for cgail, whose classifier it trains",
        )?;
        check(
            self.conditioned != Some(false) || !self.has_selector(),
            "conditioned",
            "false",
            "true or null for cgail and triple-gail, whose generator follows a selected label",
        )?;
        check(
            self.conditioned != Some(true) || self.algorithm != Algorithm::Gail,
            "conditioned",
            "true",
            "false or null for gail (conditioned GAIL is cgail)",
        )?;
        check(
            nonneg(self.onset_loss_weight) && self.onset_loss_weight <= 100.0,
            "onsetLossWeight",
            self.onset_loss_weight,
            "0..=100",
        )?;
        if let Some(t) = self.onset_threshold {
            check(
                t.is_finite() && t > 0.0 && t < 1.0,
                "onsetThreshold",
                t,
                "0 < t < 1",
            )?;
        }
        check(
            !self.absorbing || self.reward == super::RewardSource::Discriminator,
            "absorbing",
            "true",
            "false with reward environment: the absorbing state's reward is D's, and the \
             environment's end is worth nothing after it",
        )?;
        Ok(())
    }
}

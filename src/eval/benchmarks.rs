//! The benchmarks a client builds by name (the page's `DemoSet.benchmark`, listed by
//! `layout().benchmarks`): each registered once here, with its task, a title for a reader and
//! its builder, so that a new benchmark needs its generator in `data/` and one entry below.

use std::sync::Arc;

use serde::de::DeserializeOwned;
use serde::Deserialize;

use super::tasks::AnyDemos;
use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};
use crate::data::synthetic::{generate, Benchmark, SyntheticConfig};
use crate::error::{Error, Result};
use crate::task::TaskKind;

/// A benchmark a client can build by name.
#[derive(Clone, Copy, Debug)]
pub struct BenchmarkEntry {
    /// Its name (`DemoSet.benchmark({ benchmark: name })`).
    pub name: &'static str,
    /// The task its demonstrations are for.
    pub task: TaskKind,
    /// A one-line description for a reader (the page's benchmark picker shows it).
    pub title: &'static str,
    /// Build it from its builder's options (a JSON object; `null` for the defaults).
    pub build: fn(serde_json::Value) -> Result<AnyDemos>,
}

/// The benchmarks a client can build by name, the default first: the synthetic I-80 benchmark,
/// the benchmark of latent intents, and the Mini-RTS experts' games.
pub const BENCHMARKS: [BenchmarkEntry; 3] = [
    BenchmarkEntry {
        name: "i80-synthetic",
        task: TaskKind::Driving,
        title: "synthetic I-80 benchmark",
        build: |o| driving(&options::<SyntheticConfig>(o, "i80-synthetic")?),
    },
    BenchmarkEntry {
        name: "i80-intent",
        task: TaskKind::Driving,
        title: "i80-intent (latent intents: one situation, several skills)",
        build: |o| driving(&options::<IntentOptions>(o, "i80-intent")?.config()?),
    },
    BenchmarkEntry {
        name: "minirts",
        task: TaskKind::Rts,
        title: "Mini-RTS experts' games (one targeted expert per built-in AI)",
        build: |o| {
            let config: RtsDemoConfig = options(o, "minirts")?;
            Ok(AnyDemos::Rts(Arc::new(RtsDemoSet::generate(&config)?)))
        },
    },
];

/// The options of `i80-intent`'s builder: the benchmark's seed and intent law.
#[derive(Clone, Debug, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct IntentOptions {
    /// Dataset seed (1, the published benchmark, by default).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub seed: u64,
    /// How strongly the situation sways a driver's intent (1 by default).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub beta: Option<f64>,
    /// Legibility: the drift toward the target lane as a share of 0.4 m (0.5 by default).
    #[cfg_attr(target_arch = "wasm32", tsify(optional))]
    pub kappa: Option<f64>,
}

impl IntentOptions {
    /// The benchmark's configuration these options give.
    ///
    /// # Errors
    /// As [`Benchmark::config`].
    pub fn config(&self) -> Result<SyntheticConfig> {
        Benchmark::I80Intent.config(self.seed, self.beta, self.kappa)
    }
}

impl Default for IntentOptions {
    fn default() -> Self {
        IntentOptions {
            seed: 1,
            beta: None,
            kappa: None,
        }
    }
}

/// The benchmark called `name` built from its builder's `options` (`null` for its defaults).
///
/// # Errors
/// [`Error::Config`] for an unknown name (naming the known ones) or options its builder
/// refuses (naming the field); the builder's own errors.
pub fn build(name: &str, options: serde_json::Value) -> Result<AnyDemos> {
    let entry = BENCHMARKS.iter().find(|b| b.name == name).ok_or_else(|| {
        let known: Vec<&str> = BENCHMARKS.iter().map(|b| b.name).collect();
        Error::config(
            "benchmark",
            format!("must be one of {}, got \"{name}\"", known.join(", ")),
        )
    })?;
    (entry.build)(options)
}

fn driving(config: &SyntheticConfig) -> Result<AnyDemos> {
    Ok(AnyDemos::Driving(Arc::new(generate(
        config,
        &mut |_, _| {},
    )?)))
}

/// `T` from a builder's options: `null` is the defaults; a refused field is named.
fn options<T: DeserializeOwned + Default>(v: serde_json::Value, name: &str) -> Result<T> {
    if v.is_null() {
        return Ok(T::default());
    }
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        let what = e.into_inner();
        if path == "." {
            Error::config("", format!("{name}'s options: {what}"))
        } else {
            Error::config(path, format!("in {name}'s options: {what}"))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_benchmark_builds_by_name_for_its_task_and_bad_options_are_named() {
        let rts = build(
            "minirts",
            serde_json::json!({"train": 2, "validation": 1, "test": 1}),
        )
        .unwrap();
        assert_eq!(rts.kind(), TaskKind::Rts);
        assert_eq!(rts.len(), 8, "2 + 1 + 1 games per label, two labels");
        let e = build("ngsim-101", serde_json::Value::Null).unwrap_err();
        assert!(
            e.to_string()
                .contains("one of i80-synthetic, i80-intent, minirts"),
            "{e}"
        );
        let e = build("i80-intent", serde_json::json!({"seed": 1, "games": 3})).unwrap_err();
        assert!(e.to_string().contains("games"), "{e}");
        let e = build("i80-synthetic", serde_json::json!({"perSkill": -1})).unwrap_err();
        assert!(e.to_string().contains("perSkill"), "{e}");
        for b in BENCHMARKS {
            assert!(b.title.len() > 10, "{} has a title", b.name);
        }
    }
}

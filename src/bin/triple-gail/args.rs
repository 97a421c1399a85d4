//! Small helpers of the command line: output and enum arguments.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use serde::Serialize;
use triple_gail::choice::{names, Choice};

/// Print `v` as JSON, or as Rust debug output.
pub fn print<T: Serialize + std::fmt::Debug>(v: &T, json: bool) {
    if json {
        println!("{}", serde_json::to_string(v).expect("serializable"));
    } else {
        println!("{v:#?}");
    }
}

/// A clap parser for one of the core's named choices: `--help` lists the names, and anything
/// else is refused with them before any work starts.
pub fn choice<T: Choice + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(names::<T>()).map(|s| {
        T::ALL
            .iter()
            .copied()
            .find(|v| v.name() == s)
            .expect("a listed name")
    })
}

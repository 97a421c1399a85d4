//! Small helpers of the command line: output and enum arguments.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use serde::Serialize;
use triple_gail::choice::Choice;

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
    choice_of(T::ALL)
}

/// A clap parser of the values `allowed` of a [`Choice`], by name.
pub fn choice_of<T: Choice + Clone + Send + Sync>(
    allowed: &'static [T],
) -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(allowed.iter().map(|v| v.name())).map(move |s| {
        allowed
            .iter()
            .copied()
            .find(|v| v.name() == s)
            .expect("a listed name")
    })
}

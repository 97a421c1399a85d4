//! Small helpers of the command line: output and enum arguments.

use serde::Serialize;

/// Print `v` as JSON, or as Rust debug output.
pub fn print<T: Serialize + std::fmt::Debug>(v: &T, json: bool) {
    if json {
        println!("{}", serde_json::to_string(v).expect("serializable"));
    } else {
        println!("{v:#?}");
    }
}

/// Parse a kebab/lowercase serde enum from a command-line value.
pub fn enum_arg<T: serde::de::DeserializeOwned>(
    v: &str,
    flag: &str,
    want: &str,
) -> Result<T, triple_gail::Error> {
    serde_json::from_value(serde_json::Value::String(v.into()))
        .map_err(|_| triple_gail::Error::Config(format!("{flag} must be {want}, got \"{v}\"")))
}

//! Closed sets of named choices (presets, algorithms, splits, backends, controllers): each enum
//! names its values once, as configs, the command line and JavaScript spell them, and the edges
//! list and parse them from here.

use crate::error::{Error, Result};

/// An enum whose values have names (the serde names; a test checks that they agree).
pub trait Choice: Copy + PartialEq + 'static {
    /// Every value, in the order lists show them.
    const ALL: &'static [Self];
    /// What the value is called.
    fn name(self) -> &'static str;
}

/// The names of `T`'s values.
pub fn names<T: Choice>() -> Vec<&'static str> {
    T::ALL.iter().map(|v| v.name()).collect()
}

/// The value of `T` called `s`; an error names `what` and lists the names otherwise.
///
/// # Errors
/// [`Error::Config`] when `s` is no value's name.
pub fn parse<T: Choice>(s: &str, what: &str) -> Result<T> {
    T::ALL
        .iter()
        .copied()
        .find(|v| v.name() == s)
        .ok_or_else(|| {
            Error::config(
                what,
                format!("must be one of {}, got \"{s}\"", names::<T>().join(", ")),
            )
        })
}

/// `impl Choice` for an enum from its variants and their names (invoked beside each enum).
macro_rules! choice {
    ($t:ident { $($v:ident => $n:literal),+ $(,)? }) => {
        impl $crate::choice::Choice for $t {
            const ALL: &'static [Self] = &[$(Self::$v),+];
            fn name(self) -> &'static str {
                match self {
                    $(Self::$v => $n),+
                }
            }
        }
    };
}
pub(crate) use choice;

#[cfg(test)]
mod tests {
    use super::*;

    fn serde_agrees<
        T: Choice + serde::Serialize + serde::de::DeserializeOwned + std::fmt::Debug,
    >() {
        for &v in T::ALL {
            assert_eq!(serde_json::to_value(v).unwrap(), v.name(), "{v:?}");
            let back: T = serde_json::from_value(v.name().into()).unwrap();
            assert!(back == v && parse::<T>(v.name(), "x").unwrap() == v);
        }
    }

    #[test]
    fn names_are_the_serde_names_and_others_are_refused_with_the_list() {
        serde_agrees::<crate::algo::Preset>();
        serde_agrees::<crate::algo::RewardSource>();
        serde_agrees::<crate::algo::Algorithm>();
        serde_agrees::<crate::data::Split>();
        serde_agrees::<crate::nn::Compute>();
        serde_agrees::<crate::eval::Controller>();
        serde_agrees::<crate::task::TaskKind>();
        serde_agrees::<crate::data::synthetic::Benchmark>();
        serde_agrees::<crate::eval::LabelSource>();
        serde_agrees::<crate::task::Head>();
        serde_agrees::<crate::task::rts::RtsSelector>();
        let e = parse::<crate::algo::Preset>("huge", "preset")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("preset must be one of paper, web, quick, got \"huge\""),
            "{e}"
        );
    }
}

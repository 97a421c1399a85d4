//! A value per skill label, the shape of every per-skill figure.

use serde::{Deserialize, Serialize};

/// A value per skill label, in the paper's one-hot order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct PerSkill {
    /// Lane change left.
    pub left: f64,
    /// Lane keeping.
    pub keep: f64,
    /// Lane change right.
    pub right: f64,
}

impl PerSkill {
    /// The values `f(0)`, `f(1)`, `f(2)`.
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        PerSkill {
            left: f(0),
            keep: f(1),
            right: f(2),
        }
    }
}

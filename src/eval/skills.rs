//! A value per skill label, the shape of every per-skill figure, and the hindsight rule that
//! reads a label from the lateral displacement.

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

/// Half a lane (m): the hindsight rule calls a lateral displacement beyond it a lane change.
pub const RULE_THRESHOLD_M: f64 = 1.85;

/// The hindsight rule's label for a lateral displacement `dy` (m) since the episode's start:
/// left beyond -1.85 m, right beyond +1.85 m, keep otherwise. It reads the label once a lane
/// change has happened, for free.
pub fn rule_label(dy: f64) -> usize {
    if dy < -RULE_THRESHOLD_M {
        0
    } else if dy > RULE_THRESHOLD_M {
        2
    } else {
        1
    }
}

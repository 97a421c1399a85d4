//! The lines a live training chart draws for what learns nothing: for the validation selection
//! accuracy a trainer reports each iteration, chance, always naming the most frequent label and
//! the benchmark's rule-based label readers, measured on the same validation demonstrations.

use serde::{Deserialize, Serialize};

use super::evaluate::label_rule_accuracy;
use super::rts_selection::selection_baselines;
use crate::data::Split;
use crate::error::Result;
use crate::task::{HighwayTask, RtsTask, Task};

/// One reference line of a chart.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct Reference {
    /// The metric it belongs to (an `IterationMetrics` field, camelCase).
    pub metric: String,
    /// Its value.
    pub value: f64,
    /// What it is.
    pub label: String,
}

fn line(value: f64, label: &str) -> Reference {
    Reference {
        metric: "selectionAccuracy".into(),
        value,
        label: label.into(),
    }
}

/// The share of the validation decisions that carry the most frequent label.
fn most_frequent(labels: &[usize], k: usize) -> f64 {
    let mut n = vec![0usize; k];
    for &c in labels {
        n[c.min(k - 1)] += 1;
    }
    *n.iter().max().unwrap_or(&0) as f64 / labels.len().max(1) as f64
}

/// Driving: chance, the most frequent label, and the rule that reads the label from the lateral
/// displacement so far (hindsight), per step on the validation demonstrations; chance alone for
/// a set without them (a single recorded drive), where nothing is measured.
pub fn driving_references(task: &HighwayTask) -> Vec<Reference> {
    let k = task.spec().labels;
    let e = task.expert(Split::Validation);
    if e.labels.is_empty() {
        return vec![line(1.0 / k as f64, "chance")];
    }
    vec![
        line(1.0 / k as f64, "chance"),
        line(most_frequent(&e.labels, k), "most frequent label"),
        line(
            label_rule_accuracy(task, Split::Validation, 1).raw,
            "displacement rule",
        ),
    ]
}

/// Mini-RTS: chance, always anti-SIMPLE, the sighting rule remembering its last sighting and the
/// fogged ceiling, pooled over the validation games' decisions (as the trainer's accuracy is).
///
/// # Errors
/// As [`selection_baselines`].
pub fn rts_references(task: &RtsTask) -> Result<Vec<Reference>> {
    let b = selection_baselines(task, Split::Validation)?;
    Ok(vec![
        line(0.5, "chance"),
        line(b[0].pooled(), "always anti-SIMPLE"),
        line(b[2].pooled(), "sighting rule"),
        line(b[3].pooled(), "fogged ceiling"),
    ])
}

//! Teacher-forced diagnostics of the onset head on the experts' own states: whether the event
//! fires where the experts decided to change lane, and whether the generator then steers as
//! they did. They keep the failure the head was built against (a generator that blends a
//! change into lane keeping) from coming back silently.

use serde::{Deserialize, Serialize};

use crate::algo::Agent;
use crate::data::Split;
use crate::error::{Error, Result};
use crate::task::{Task, ONSET_EVENTS};

/// What [`onset_diagnostics`] measures on one split.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct OnsetDiagnostics {
    /// Per direction (left, right): the area under the ROC curve of the event's probability
    /// toward that direction at the experts' decision steps against every other step that
    /// allows it (0.5: no better than chance; `null` without decisions).
    pub auc: [Option<f64>; 2],
    /// The event's mean probability at the experts' decision steps.
    pub at_decision: f64,
    /// Its mean probability at the other steps that allow an event.
    pub elsewhere: f64,
    /// The generator's mean steering toward the target at the first step of the experts'
    /// changes (the manoeuvre phase just on), as a share of the experts' (1: the impulse is
    /// captured; near 0: blended away).
    pub steering_capture: f64,
    /// Decision steps measured.
    pub decisions: usize,
}

/// Rank AUC of `pos` against `neg` (ties count half); `None` if either is empty.
pub fn auc(pos: &[f32], neg: &[f32]) -> Option<f64> {
    if pos.is_empty() || neg.is_empty() {
        return None;
    }
    let mut all: Vec<(f32, bool)> = pos
        .iter()
        .map(|&p| (p, true))
        .chain(neg.iter().map(|&n| (n, false)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    // average ranks over ties
    let mut rank_sum = 0.0;
    let mut i = 0;
    while i < all.len() {
        let mut j = i;
        while j < all.len() && all[j].0 == all[i].0 {
            j += 1;
        }
        let mean_rank = (i + j + 1) as f64 / 2.0;
        rank_sum += mean_rank * all[i..j].iter().filter(|x| x.1).count() as f64;
        i = j;
    }
    let (np, nn) = (pos.len() as f64, neg.len() as f64);
    Some((rank_sum - np * (np + 1.0) / 2.0) / (np * nn))
}

/// The onset head's diagnostics of `agent` on `task`'s experts of `split`, the generator told
/// each demonstration's label; [`Error::Config`] for an agent without the head.
pub fn onset_diagnostics<T: Task>(
    agent: &Agent,
    task: &T,
    split: Split,
) -> Result<OnsetDiagnostics> {
    if !agent.has_onset() {
        return Err(Error::config(
            "onset",
            "the diagnostics measure the onset head, which this model does not have",
        ));
    }
    let spec = agent.spec();
    let (sd, ad, g) = (spec.state_size, spec.action_size, spec.gaussian_dims());
    let e = task.expert(split);
    if e.is_empty() {
        return Ok(OnsetDiagnostics::default());
    }
    let s = agent.normalise(&e.states);
    let p = agent.onset_probabilities(&s, &e.labels);
    let means = agent.means(&s, &e.labels);
    let (mut pos, mut neg): ([Vec<f32>; 2], [Vec<f32>; 2]) = Default::default();
    let (mut at, mut other) = (Vec::new(), Vec::new());
    let (mut model_steer, mut expert_steer) = (0.0f64, 0.0f64);
    let allowed = agent.allowed(&s, &e.labels);
    for i in 0..e.len() {
        let a = &e.actions[i * ad..(i + 1) * ad];
        let event = (0..ONSET_EVENTS).find(|&k| a[g + k] > 0.5);
        for k in 0..ONSET_EVENTS {
            if allowed[i * ONSET_EVENTS + k] < 0.5 {
                continue;
            }
            let pk = p[3 * i + 1 + k];
            if event == Some(k) {
                pos[k].push(pk);
                at.push(pk);
            } else {
                neg[k].push(pk);
                other.push(pk);
            }
        }
        // the step after a decision, in the same episode: the first of the change
        if let Some(k) = event.filter(|_| i + 1 < e.len() && e.episode[i + 1] == e.episode[i]) {
            let sign = if k == 0 { -1.0 } else { 1.0 };
            let j = i + 1;
            model_steer += sign * f64::from(means[j * ad + 1]);
            expert_steer += sign * f64::from(e.actions[j * ad + 1] * spec.action_scale[1]);
        }
    }
    let _ = sd;
    let mean = |v: &[f32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len().max(1) as f64;
    Ok(OnsetDiagnostics {
        auc: [auc(&pos[0], &neg[0]), auc(&pos[1], &neg[1])],
        at_decision: mean(&at),
        elsewhere: mean(&other),
        steering_capture: if expert_steer.abs() > 0.0 {
            model_steer / expert_steer
        } else {
            0.0
        },
        decisions: pos[0].len() + pos[1].len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auc_ranks_and_splits_ties() {
        assert_eq!(auc(&[0.9, 0.8], &[0.1, 0.2, 0.3]), Some(1.0));
        assert_eq!(auc(&[0.1], &[0.9]), Some(0.0));
        assert_eq!(auc(&[0.5], &[0.5]), Some(0.5));
        assert_eq!(auc(&[0.5, 0.9], &[0.5, 0.1]), Some(0.875));
        assert_eq!(auc(&[], &[0.1]), None);
    }

    /// Behaviour cloning with the onset head learns where the experts decide: on a small
    /// `i80-intent` set, teacher-forced on its training demonstrations, the event's probability
    /// ranks the decision steps above the others in both directions and sits well above its
    /// level elsewhere, and the generator steers into the change's first step; on the mean of
    /// three seeds and on most of them.
    #[test]
    fn behaviour_cloning_learns_the_onset_on_a_small_intent_set() {
        use crate::algo::tests::{burn_lock, majority, mean_of, LEARNING_SEEDS};
        use crate::algo::{Preset, TrainConfig, Trainer};
        use crate::task::HighwayTask;
        let _g = burn_lock();
        let set = crate::data::synthetic::small_intent_set(14);
        let task = HighwayTask::new(set).unwrap().with_onset().unwrap();
        let runs: Vec<OnsetDiagnostics> = LEARNING_SEEDS[..3]
            .iter()
            .map(|&seed| {
                let mut c = TrainConfig::preset(Preset::Quick);
                (c.algorithm, c.conditioned, c.seed, c.iterations) =
                    (crate::algo::Algorithm::Bc, Some(true), seed, 40);
                let mut t = Trainer::new(task.clone(), c).unwrap();
                for _ in 0..40 {
                    t.iterate().unwrap();
                }
                onset_diagnostics(&t.agent(), &task, Split::Train).unwrap()
            })
            .collect();
        eprintln!("{runs:?}");
        let worst = |d: &OnsetDiagnostics| d.auc[0].unwrap().min(d.auc[1].unwrap());
        assert!(mean_of(&runs, worst) > 0.8, "{runs:?}");
        let (n, most) = majority(&runs, |d| {
            worst(d) > 0.75 && d.at_decision > 2.0 * d.elsewhere && d.steering_capture > 0.5
        });
        assert!(most, "{n} of 3 seeds learned the onset: {runs:?}");
    }
}

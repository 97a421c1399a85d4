//! Selection by phase of a demonstration of an intent: before the expert's decision (the
//! target lane changes), from the decision to the lane crossing, and after the crossing. A
//! selector right only after the crossing reads the outcome; before the decision nothing but
//! the situation (and, at kappa > 0, the drift) can tell the intent.
//!
//! Each phase is scored by accuracy (argmax against the intent), negative log-likelihood of the
//! intent, and expected calibration error (10 equal-width bins of the argmax probability):
//! - **teacher-forced**: the selector on the expert's own states and previous actions;
//! - **closed-loop**: the selector on the agent's own rollouts (phases by the expert's decision
//!   frame and the rollout's own crossing);
//! - **law**: p(c | s) at the commit point, the distribution the intent was drawn from, on the
//!   expert's steps. It is the Bayes ceiling where the history carries no cue of the intent (at
//!   beta = 0, the prior): before the commit point, and at kappa = 0 up to the decision. After
//!   the commit point at kappa > 0 the drift tells the intent, and a reader can beat it.

use serde::{Deserialize, Serialize};

use super::commanded::crossing_step;
use super::deploy::Deployed;
use super::skills::rule_label;
use crate::algo::samples::argmax;
use crate::algo::Agent;
use crate::data::Split;
use crate::task::{HighwayTask, Task};

/// Bins of the calibration error.
const BINS: usize = 10;
/// Probabilities are floored here in the log-likelihood.
const P_FLOOR: f64 = 1e-6;

/// One phase's scores.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct PhaseScore {
    /// Steps scored.
    pub steps: usize,
    /// Share of steps whose argmax is the intent.
    pub accuracy: f64,
    /// Mean negative log-likelihood of the intent (nats).
    pub nll: f64,
    /// Expected calibration error of the argmax probability.
    pub calibration_error: f64,
}

/// The three phases' scores.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct SelectionByPhase {
    /// Before the expert's decision (every step of a demonstration without one).
    pub before_decision: PhaseScore,
    /// From the decision to the lane crossing.
    pub decision_to_crossing: PhaseScore,
    /// From the crossing on.
    pub after_crossing: PhaseScore,
}

/// Selection by phase: the selector teacher-forced and closed-loop (for a model with one),
/// beside the rows that learn nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[cfg_attr(target_arch = "wasm32", tsify(missing_as_null))]
#[serde(rename_all = "camelCase")]
pub struct PhaseReport {
    /// The selector on the expert's states.
    pub teacher_forced: Option<SelectionByPhase>,
    /// The selector on the agent's own rollouts.
    pub closed_loop: Option<SelectionByPhase>,
    /// p(c | s) at the commit point on the expert's states (see the module).
    pub law: SelectionByPhase,
    /// The hindsight rule on the expert's states: the label from the lateral displacement since
    /// the start (its probabilities one-hot, so its NLL is large wherever it is wrong).
    pub hindsight_rule: SelectionByPhase,
}

/// Accumulates one phase.
#[derive(Clone, Copy, Debug, Default)]
struct Acc {
    n: usize,
    correct: usize,
    nll: f64,
    /// Per bin: steps, summed confidence, correct steps.
    bins: [(usize, f64, usize); BINS],
}

impl Acc {
    fn add(&mut self, p: &[f64], label: usize) {
        let c = argmax_f64(p);
        let right = usize::from(c == label);
        self.n += 1;
        self.correct += right;
        self.nll -= p[label].max(P_FLOOR).ln();
        let conf = p[c];
        let b = ((conf * BINS as f64) as usize).min(BINS - 1);
        self.bins[b].0 += 1;
        self.bins[b].1 += conf;
        self.bins[b].2 += right;
    }

    fn score(&self) -> PhaseScore {
        if self.n == 0 {
            return PhaseScore::default();
        }
        let n = self.n as f64;
        let ece = self
            .bins
            .iter()
            .filter(|b| b.0 > 0)
            .map(|&(m, conf, right)| {
                (m as f64 / n) * (conf / m as f64 - right as f64 / m as f64).abs()
            })
            .sum();
        PhaseScore {
            steps: self.n,
            accuracy: self.correct as f64 / n,
            nll: self.nll / n,
            calibration_error: ece,
        }
    }
}

fn argmax_f64(p: &[f64]) -> usize {
    let f: Vec<f32> = p.iter().map(|&x| x as f32).collect();
    argmax(&f)
}

/// The phase (0 before the decision, 1 decision to crossing, 2 after the crossing) of step `t`.
pub fn phase(t: usize, decision: Option<usize>, crossing: Option<usize>) -> usize {
    if crossing.is_some_and(|x| t >= x) {
        2
    } else if decision.is_some_and(|d| t >= d) {
        1
    } else {
        0
    }
}

/// Scores per phase of per-step probabilities.
#[derive(Clone, Copy, Debug, Default)]
pub struct PhaseScorer {
    acc: [Acc; 3],
}

impl PhaseScorer {
    /// Score the probabilities `p` of the true `label` at a step of phase `phase`.
    pub fn add(&mut self, phase: usize, p: &[f64], label: usize) {
        self.acc[phase].add(p, label);
    }

    /// The phases' scores.
    pub fn phases(&self) -> SelectionByPhase {
        SelectionByPhase {
            before_decision: self.acc[0].score(),
            decision_to_crossing: self.acc[1].score(),
            after_crossing: self.acc[2].score(),
        }
    }
}

/// The expert's decision step in episode `ep`, if it made one.
fn decision_step(task: &HighwayTask, ep: usize) -> Option<usize> {
    let d = &task.demos().demos[ep];
    d.intent
        .and_then(|it| it.decision_frame)
        .map(|f| f.saturating_sub(d.start_frame) as usize)
}

/// Selection by phase on the demonstrations `episodes` of `split`: the law's and the hindsight
/// rule's, and with `model` (an agent with a selector and a deployment of it on the same
/// episodes, in order) its selector's, teacher-forced and closed-loop.
pub fn phase_report(
    task: &HighwayTask,
    split: Split,
    episodes: &[usize],
    model: Option<(&Agent, &Deployed)>,
) -> PhaseReport {
    let keep: std::collections::HashSet<usize> = episodes.iter().copied().collect();
    let e = task.expert(split);
    let k = task.spec().labels;
    let p = model.map(|(a, _)| a.probabilities(&a.normalise(&e.states), &e.prev_actions));
    let (mut tf, mut law, mut rule) = (
        PhaseScorer::default(),
        PhaseScorer::default(),
        PhaseScorer::default(),
    );
    let (mut t, mut ys) = (0, Vec::new());
    for i in 0..e.len() {
        let ep = e.episode[i];
        if i == 0 || ep != e.episode[i - 1] {
            t = 0;
            ys = task.expert_positions(ep);
        }
        if keep.contains(&ep) {
            let ph = phase(t, decision_step(task, ep), task.crossing(ep));
            let label = e.labels[i];
            if let Some(p) = &p {
                let pi: Vec<f64> = p[i * k..(i + 1) * k]
                    .iter()
                    .map(|&x| f64::from(x))
                    .collect();
                tf.add(ph, &pi, label);
            }
            if let Some(prior) = task.label_prior(ep) {
                law.add(ph, &prior, label);
            }
            let dy = ys[t.min(ys.len() - 1)].1 - ys[0].1;
            let mut one_hot = vec![0.0; k];
            one_hot[rule_label(dy)] = 1.0;
            rule.add(ph, &one_hot, label);
        }
        t += 1;
    }
    let closed_loop = model.map(|(_, closed)| {
        let mut cl = PhaseScorer::default();
        for (r, probs) in closed.results.iter().zip(&closed.probabilities) {
            let ys: Vec<f64> = r.positions.iter().map(|q| q.1).collect();
            let (dec, cross) = (decision_step(task, r.episode), crossing_step(&ys));
            for (t, pt) in probs.chunks(k).enumerate() {
                let pt: Vec<f64> = pt.iter().map(|&x| f64::from(x)).collect();
                cl.add(phase(t, dec, cross), &pt, r.label);
            }
        }
        cl.phases()
    });
    PhaseReport {
        teacher_forced: model.map(|_| tf.phases()),
        closed_loop,
        law: law.phases(),
        hindsight_rule: rule.phases(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_split_at_the_decision_and_the_crossing() {
        assert_eq!(phase(0, Some(30), Some(60)), 0);
        assert_eq!(phase(30, Some(30), Some(60)), 1);
        assert_eq!(phase(60, Some(30), Some(60)), 2);
        // a keep window has no decision: every step is before it
        assert_eq!(phase(100, None, None), 0);
        // a rollout that crossed before the expert decided is after its crossing
        assert_eq!(phase(20, Some(30), Some(10)), 2);
    }

    #[test]
    fn scores_are_what_they_say_on_hand_made_probabilities() {
        let mut s = PhaseScorer::default();
        // a confident, always-right selector: accuracy 1, NLL ~0, calibration error ~0
        for _ in 0..100 {
            s.add(0, &[0.0, 1.0, 0.0], 1);
        }
        let b = s.phases().before_decision;
        assert_eq!((b.steps, b.accuracy), (100, 1.0));
        assert!(
            b.nll.abs() < 1e-12 && b.calibration_error.abs() < 1e-12,
            "{b:?}"
        );
        // the prior (0.3, 0.4, 0.3) against labels drawn 3:4:3: right 40% of the time, as
        // confident as it is right (calibrated), and its NLL is the entropy
        for (label, n) in [(0, 30), (1, 40), (2, 30)] {
            for _ in 0..n {
                s.add(1, &[0.3, 0.4, 0.3], label);
            }
        }
        let m = s.phases().decision_to_crossing;
        let entropy = -(0.6 * 0.3f64.ln() + 0.4 * 0.4f64.ln());
        assert!((m.accuracy - 0.4).abs() < 1e-12, "{m:?}");
        assert!(m.calibration_error < 1e-9, "{m:?}");
        assert!((m.nll - entropy).abs() < 1e-9, "{m:?}");
        // confidently wrong: accuracy 0, calibration error 0.9, large NLL
        for _ in 0..10 {
            s.add(2, &[0.9, 0.05, 0.05], 2);
        }
        let a = s.phases().after_crossing;
        assert_eq!(a.accuracy, 0.0);
        assert!(
            (a.calibration_error - 0.9).abs() < 1e-9 && a.nll > 2.9,
            "{a:?}"
        );
    }
}

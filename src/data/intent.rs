//! The windows of the `i80-intent` benchmark: labelled by the driver's latent intent
//! (`sim::intent`), not by what it did, and anchored on the point where the intent was drawn.
//!
//! A window starts `COMMIT_OFFSET` frames (2.5-3.2 s, drawn per vehicle from a stream of its own)
//! before the driver's commit point, so every window holds at least 2.5 s of driving that looks
//! alike under all three intents, and it lasts the rules' 130 frames. Nothing about the label
//! enters where a window starts or whether it is kept, except that a kept window must show its
//! intent or nothing: a keeping driver that changed lanes, a lateral one that went the other way
//! or changed twice, is dropped (rare). A lateral intent that found no gap inside the window is
//! kept, with `realised = keep`. The window starts in the lane the intent was drawn in (no change
//! between its start and the commit point), never slower than the rules' minimum speed, and its
//! last frame's front (less [`DESTINATION_SLACK_M`], the episode's destination) is on the road.

use super::demo::{skill_of, IntentDemo};
use super::label::{track_changes, LabelRules, Skill, Window};
use crate::sim::base::splitmix;
use crate::sim::intent::IntentRecord;
use crate::sim::road::THROUGH_LANES;
use crate::sim::scene::Track;

/// Frames of driving before the commit point a window starts with: at least, at most.
pub const COMMIT_OFFSET: [u32; 2] = [25, 32];

/// How far short of the expert's front at a window's last frame its destination lies (m), so
/// that a replay of the recorded actions (rounded to f32) cannot miss it by a rounding error.
pub const DESTINATION_SLACK_M: f64 = 1.0;

/// A window of a latent intent and what became of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntentWindow {
    /// The window; its skill is the intent.
    pub window: Window,
    /// The intent's record.
    pub intent: IntentDemo,
}

/// The window of `track`'s intent `record` under `rules` on a road `road_length_m` long, if it
/// follows the rules above; `stream` seeds the per-vehicle offset before the commit point.
pub fn intent_window(
    track: &Track,
    record: &IntentRecord,
    rules: &LabelRules,
    road_length_m: f64,
    stream: u64,
) -> Option<IntentWindow> {
    let [lo, hi] = COMMIT_OFFSET;
    let k =
        lo + (splitmix(stream ^ 0x1A7E_C0DE, u64::from(track.id)) % u64::from(hi - lo + 1)) as u32;
    let start = record.commit_frame.checked_sub(k)?;
    let end = start + rules.window; // exclusive
    if start < track.first_frame || end - 1 > track.last_frame() {
        return None;
    }
    let a = (start - track.first_frame) as usize;
    let pts = &track.points[a..a + rules.window as usize];
    if !(1..=THROUGH_LANES).contains(&record.from_lane)
        || pts.iter().any(|p| p.speed < rules.min_speed_mps)
        || pts[..=k as usize]
            .iter()
            .any(|p| p.lane != record.from_lane)
    {
        return None;
    }
    let last = pts[pts.len() - 1];
    let destination_m = last.x + 0.5 * track.length - DESTINATION_SLACK_M;
    if destination_m >= road_length_m {
        return None;
    }
    let destination_m = destination_m as f32;
    // directions -1, 0, +1 are labels 0, 1, 2
    let label = skill_of((record.direction + 1) as usize);
    let inside: Vec<_> = track_changes(track, rules)
        .into_iter()
        .filter(|e| e.frame >= start && e.frame < end)
        .collect();
    let (realised, event_frame) = match inside.as_slice() {
        [] => (Skill::Keep, None),
        [e] if label != Skill::Keep && e.skill() == label && e.frame + rules.min_dwell <= end => {
            (label, Some(e.frame))
        }
        _ => return None,
    };
    // The window ends in the lane its realised skill names.
    if i32::from(last.lane) - i32::from(record.from_lane) != realised.index() as i32 - 1 {
        return None;
    }
    Some(IntentWindow {
        window: Window {
            vehicle: track.id,
            start_frame: start,
            frames: rules.window,
            skill: label,
            event_frame,
        },
        intent: IntentDemo {
            realised,
            start_lane: record.from_lane,
            commit_frame: record.commit_frame,
            decision_frame: record.decision_frame.filter(|&f| f < end),
            probabilities: record.probabilities.map(|p| p as f32),
            destination_m,
        },
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::data::demo::{DemoSet, Split};
    use crate::data::synthetic::{generate, Benchmark};
    use crate::sim::observe::OBS_SIZE;
    use crate::sim::{Env, SimConfig};

    /// `i80-intent` at `beta` and `kappa`.
    pub(crate) fn build(beta: f64, kappa: f64) -> DemoSet {
        let config = Benchmark::I80Intent
            .config(1, Some(beta), Some(kappa))
            .unwrap();
        generate(&config, &mut |_, _| {}).unwrap()
    }

    /// Test demonstrations that start in lanes 2-5, where all three skills are feasible.
    pub(crate) fn headline(set: &DemoSet) -> Vec<&crate::data::demo::Demo> {
        set.demos
            .iter()
            .filter(|d| d.split == Split::Test)
            .filter(|d| (2..=5).contains(&d.intent.unwrap().start_lane))
            .collect()
    }

    /// Share of the most frequent label among `demos`: what always guessing it scores.
    pub(crate) fn prior(demos: &[&crate::data::demo::Demo]) -> f64 {
        let mut n = [0usize; 3];
        for d in demos {
            n[d.skill.index()] += 1;
        }
        *n.iter().max().unwrap() as f64 / demos.len() as f64
    }

    #[test]
    fn the_headline_benchmark_is_deterministic_balanced_replayable_and_current() {
        let set = build(1.0, 0.5);
        for (split, n) in [
            (Split::Train, 50),
            (Split::Validation, 17),
            (Split::Test, 160),
        ] {
            let c = set.counts(Some(split));
            assert_eq!((c.left, c.keep, c.right), (n, n, n), "{split:?}");
        }
        assert!(headline(&set).len() >= 300, "{}", headline(&set).len());
        for d in &set.demos {
            let it = d.intent.expect("every demonstration records its intent");
            assert!(
                it.realised == d.skill || it.realised == Skill::Keep,
                "{d:?}"
            );
            assert_eq!(it.realised != Skill::Keep, d.event_frame.is_some());
            // at least 2.5 s of driving before the commit point, hence before any decision
            assert!(it.commit_frame >= d.start_frame + COMMIT_OFFSET[0]);
            if let (Some(dec), Some(ev)) = (it.decision_frame, d.event_frame) {
                assert!(it.commit_frame <= dec && dec < ev, "{d:?}");
            }
            assert!((it.probabilities.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        }
        let again = build(1.0, 0.5);
        assert_eq!(set.checksum(), again.checksum());
        assert_eq!(
            set.checksum(),
            include_str!("../../datasets/i80-intent/checksum.txt").trim(),
            "datasets/i80-intent is current"
        );
        let mut env = Env::new(SimConfig::default()).unwrap();
        assert_eq!(set.expert_replay_success(&mut env).unwrap(), 1.0);
    }

    /// Softmax regression of the label on the standardised observation `after` frames past the
    /// commit point (`None`: at the window's start), fitted on the training demonstrations: its
    /// accuracy on `test`.
    fn classifier(set: &DemoSet, test: &[&crate::data::demo::Demo], after: Option<u32>) -> f64 {
        let x = |d: &crate::data::demo::Demo| -> (Vec<f64>, usize) {
            let t = after.map_or(0, |a| {
                (d.intent.unwrap().commit_frame + a - d.start_frame) as usize
            });
            let f = d.obs[t * OBS_SIZE..(t + 1) * OBS_SIZE]
                .iter()
                .map(|&v| f64::from(v))
                .collect();
            (f, d.skill.index())
        };
        let train: Vec<_> = set
            .demos
            .iter()
            .filter(|d| d.split == Split::Train)
            .map(x)
            .collect();
        let test: Vec<_> = test.iter().map(|d| x(d)).collect();
        softmax_accuracy(&train, &test)
    }

    /// Softmax regression of three labels on standardised features, fitted on `train` (400 steps
    /// of gradient descent, a little weight decay): its accuracy on `test`.
    pub(crate) fn softmax_accuracy(train: &[(Vec<f64>, usize)], test: &[(Vec<f64>, usize)]) -> f64 {
        let dims = train[0].0.len();
        let n = train.len() as f64;
        let mut mean = vec![0.0; dims];
        let mut sd = vec![0.0; dims];
        for (f, _) in train {
            for (m, v) in mean.iter_mut().zip(f) {
                *m += v / n;
            }
        }
        for (f, _) in train {
            for ((s, v), m) in sd.iter_mut().zip(f).zip(&mean) {
                *s += (v - m) * (v - m) / n;
            }
        }
        let z = |f: &[f64]| -> Vec<f64> {
            f.iter()
                .zip(&mean)
                .zip(&sd)
                .map(|((v, m), s)| (v - m) / s.sqrt().max(1e-6))
                .chain([1.0])
                .collect()
        };
        let k = dims + 1;
        let mut w = vec![[0.0f64; 3]; k];
        let scores = |w: &[[f64; 3]], f: &[f64]| -> [f64; 3] {
            let mut s = [0.0; 3];
            for (wi, fi) in w.iter().zip(f) {
                for c in 0..3 {
                    s[c] += wi[c] * fi;
                }
            }
            s
        };
        let feats: Vec<_> = train.iter().map(|(f, y)| (z(f), *y)).collect();
        for _ in 0..400 {
            let mut grad = vec![[0.0f64; 3]; k];
            for (f, y) in &feats {
                let s = scores(&w, f);
                let top = s.iter().cloned().fold(f64::MIN, f64::max);
                let e = s.map(|v| (v - top).exp());
                let total: f64 = e.iter().sum();
                for c in 0..3 {
                    let g = e[c] / total - f64::from(u8::from(c == *y));
                    for (gi, fi) in grad.iter_mut().zip(f) {
                        gi[c] += g * fi / n;
                    }
                }
            }
            for (wi, gi) in w.iter_mut().zip(&grad) {
                for c in 0..3 {
                    wi[c] -= 0.5 * (gi[c] + 1e-3 * wi[c]);
                }
            }
        }
        let right = test
            .iter()
            .filter(|(f, y)| {
                let s = scores(&w, &z(f));
                let best = (0..3).max_by(|&a, &b| s[a].total_cmp(&s[b])).unwrap();
                best == *y
            })
            .count();
        right as f64 / test.len() as f64
    }

    /// The lateral cue: the mean offset off the start lane's centre from 1 s after the commit
    /// point to the decision (or 2.5 s after the commit point), read as left below -8 cm, right
    /// above +8 cm, keep between; its accuracy on `test`.
    fn drift_rule(test: &[&crate::data::demo::Demo]) -> f64 {
        let right = test
            .iter()
            .filter(|d| {
                let it = d.intent.unwrap();
                let from = it.commit_frame + 10;
                let to = it
                    .decision_frame
                    .unwrap_or(it.commit_frame + 25)
                    .min(it.commit_frame + 25);
                let centre = (f64::from(it.start_lane) - 0.5) * 3.7;
                let offsets: Vec<f64> = (from..to.max(from + 1))
                    .map(|f| f64::from(d.positions[2 * (f - d.start_frame) as usize + 1]) - centre)
                    .collect();
                let mean = offsets.iter().sum::<f64>() / offsets.len() as f64;
                let guess = if mean < -0.08 {
                    Skill::Left
                } else if mean > 0.08 {
                    Skill::Right
                } else {
                    Skill::Keep
                };
                guess == d.skill
            })
            .count();
        right as f64 / test.len() as f64
    }

    #[test]
    fn at_beta_0_and_kappa_0_nothing_at_the_start_tells_the_intent_and_at_kappa_half_the_history_does(
    ) {
        let blind = build(0.0, 0.0);
        let test = headline(&blind);
        let base = prior(&test);
        for after in [None, Some(0)] {
            let acc = classifier(&blind, &test, after);
            assert!(
                acc <= base + 0.08,
                "beta 0: classifier {acc:.3}, prior {base:.3}"
            );
        }
        let rule = drift_rule(&test);
        assert!(rule <= base + 0.08, "kappa 0: the drift rule {rule:.3}");
        // The same classifier 3 s past the commit point, when most lateral intents have begun
        // their change, reads them: the check can fail.
        let late = classifier(&blind, &test, Some(30));
        assert!(
            late >= base + 0.1,
            "3 s on: classifier {late:.3}, prior {base:.3}"
        );
        // At kappa 0.5 the lateral history before the decision shows the intent.
        let legible = build(0.0, 0.5);
        let test = headline(&legible);
        let (rule, base) = (drift_rule(&test), prior(&test));
        assert!(
            rule >= base + 0.25,
            "kappa 0.5: the drift rule {rule:.3}, prior {base:.3}"
        );
    }
}

//! Selection on Mini-RTS, reported so that a selector can be told from the benchmark's free
//! answers: per opponent (the fraction of the decisions in games against it that name its label),
//! their mean (balanced accuracy, which "always anti-SIMPLE" puts at 50%), and pooled. The rows
//! that learn nothing read the expert's games of a split, replayed exactly: always anti-SIMPLE,
//! the sighting rule (enemy range units in sight mean HIT_N_RUN, melee SIMPLE, range first;
//! nothing in sight anti-SIMPLE), the same rule remembering its last sighting, and the fogged
//! ceiling (right once an enemy troop trained in the game, whose type names its AI, has ever
//! been in sight; a coin before), and the leak test's one-feature stump on the player's own
//! worker count (three or more: anti-SIMPLE, as that expert keeps three and the other two),
//! which reads the player rather than the opponent. A learned selector is scored on the same games
//! teacher-forced ([`demo_selection`]) and in its own games (`RtsMatch::selection_accuracy`).

use serde::{Deserialize, Serialize};

use super::rts::{DemoSelection, FlagAccuracy};
use crate::algo::Agent;
use crate::data::rts_demo::{replay, replay_crossed};
use crate::data::Split;
use crate::error::Result;
use crate::rts::fog::{visible_enemies, Fog};
use crate::rts::rules::ACTIONS;
use crate::rts::units::Kind;
use crate::task::{RtsTask, Task};

/// One selection row: per label, the fraction of that label's decisions named right.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SelectionRow {
    /// The row's name.
    pub name: String,
    /// Accuracy on the decisions of each label's games.
    pub per_label: [f64; 2],
    /// Decisions of each label.
    pub decisions: [usize; 2],
}

impl SelectionRow {
    /// The mean of the per-label accuracies.
    pub fn balanced(&self) -> f64 {
        (self.per_label[0] + self.per_label[1]) / 2.0
    }

    /// The accuracy over all decisions.
    pub fn pooled(&self) -> f64 {
        let n = (self.decisions[0] + self.decisions[1]).max(1) as f64;
        (self.per_label[0] * self.decisions[0] as f64
            + self.per_label[1] * self.decisions[1] as f64)
            / n
    }
}

/// The rows that learn nothing on the expert's games of `split` (see the module's
/// documentation).
///
/// # Errors
/// None today; kept fallible for tasks whose games cannot be replayed.
pub fn selection_baselines(task: &RtsTask, split: Split) -> Result<Vec<SelectionRow>> {
    rule_rows(task, split, false)
}

/// The same rows on the crossed games of `split` (each AI met by the other label's expert,
/// `RtsDemoSet::crossed`), labelled by the opponent: a rule that reads the opponent scores as
/// on the matched games, one that reads the player does not.
///
/// # Errors
/// As [`selection_baselines`].
pub fn crossed_selection_baselines(task: &RtsTask, split: Split) -> Result<Vec<SelectionRow>> {
    rule_rows(task, split, true)
}

fn rule_rows(task: &RtsTask, split: Split, crossed: bool) -> Result<Vec<SelectionRow>> {
    // right[row][label], n[label]
    let mut right = [[0.0f64; 2]; 5];
    let mut n = [0usize; 2];
    for ep in task.episodes(split) {
        let d = &task.set().demos[ep];
        let label = d.label;
        let (mut last, mut revealed, mut first_id) = (None, false, None::<u32>);
        let play = if crossed { replay_crossed } else { replay };
        play(d, &mut |g, me, _| {
            // units of the starting layout have the smallest ids; later ones were trained
            let start =
                *first_id.get_or_insert_with(|| g.units.iter().map(|u| u.id).max().unwrap_or(0));
            let fog = Fog::of(g, me);
            let seen: Vec<_> = visible_enemies(g, me, &fog).collect();
            let kinds: Vec<Kind> = seen.iter().map(|u| u.kind).collect();
            let now = if kinds.contains(&Kind::Range) {
                Some(1)
            } else if kinds.contains(&Kind::Melee) {
                Some(0)
            } else {
                None
            };
            last = now.or(last);
            revealed |= seen.iter().any(|u| u.kind.troop() && u.id > start);
            right[0][label] += f64::from(u8::from(label == 0));
            right[1][label] += f64::from(u8::from(now.unwrap_or(0) == label));
            right[2][label] += f64::from(u8::from(last.unwrap_or(0) == label));
            right[3][label] += if revealed { 1.0 } else { 0.5 };
            let workers = g
                .units
                .iter()
                .filter(|u| u.owner == me && u.kind == Kind::Worker);
            let own = usize::from(workers.count() < 3);
            right[4][label] += f64::from(u8::from(own == label));
            n[label] += 1;
        });
    }
    let names = [
        "always anti-SIMPLE",
        "sighting rule (troops in sight now)",
        "sighting rule, remembering the last sighting",
        "fogged ceiling (right once a trained enemy troop was seen)",
        "the player's own workers (3 or more: anti-SIMPLE), which read the player",
    ];
    Ok(names
        .iter()
        .zip(right)
        .map(|(name, r)| SelectionRow {
            name: name.to_string(),
            per_label: [0, 1].map(|l| r[l] / n[l].max(1) as f64),
            decisions: n,
        })
        .collect())
}

/// `agent`'s selector on the expert's games of `split`, teacher-forced (see [`DemoSelection`]);
/// `None` without a selector.
///
/// # Errors
/// [`crate::Error::Data`] for a model whose state does not fit the task's.
pub fn demo_selection(
    agent: &Agent,
    task: &RtsTask,
    split: Split,
) -> Result<Option<DemoSelection>> {
    if !agent.has_selector() {
        return Ok(None);
    }
    let e = task.expert(split);
    let s = expert_states(agent, task, &e);
    let zeros = vec![0f32; e.prev_actions.len()];
    let named = |s: &[f32], prev: &[f32], labels: &[usize]| {
        let p = agent.probabilities(s, prev);
        let mut right = [0usize; 2];
        let mut n = [0usize; 2];
        for (t, &label) in labels.iter().enumerate() {
            let named = usize::from(p[2 * t + 1] > p[2 * t]);
            right[label] += usize::from(named == label);
            n[label] += 1;
        }
        [0, 1].map(|l| right[l] as f64 / n[l].max(1) as f64)
    };
    debug_assert_eq!(e.prev_actions.len(), e.labels.len() * ACTIONS);
    let crossed = task.with_set(std::sync::Arc::new(task.set().crossed(split)));
    let x = crossed.expert(split);
    Ok(Some(DemoSelection {
        with_prev: named(&s, &e.prev_actions, &e.labels),
        without_prev: named(&s, &zeros, &e.labels),
        crossed: Some(named(
            &expert_states(agent, &crossed, &x),
            &x.prev_actions,
            &x.labels,
        )),
    }))
}

/// `agent`'s generator teacher-forced on the expert's games of `split`: at every decision, from
/// the recorded state and the expert's previous flag set, told the true label, the share of
/// decisions at which each of the 9 flags of its most likely flag set equals the expert's
/// (`rts::rules::Action` order), and the share at which the whole set does.
///
/// # Errors
/// None today (the expert's states fit every model of the task); kept fallible as
/// [`demo_selection`] is.
pub fn flag_accuracy(agent: &Agent, task: &RtsTask, split: Split) -> Result<FlagAccuracy> {
    let e = task.expert(split);
    // one batch: every decision's generator actions under its true label
    let played = agent.actions(&expert_states(agent, task, &e), &e.labels);
    let mut same = [0usize; ACTIONS];
    let mut whole = 0usize;
    for (mine, expert) in played.chunks(ACTIONS).zip(e.actions.chunks(ACTIONS)) {
        let mut all = true;
        for (k, (a, b)) in mine.iter().zip(expert).enumerate() {
            let ok = (*a > 0.5) == (*b > 0.5);
            same[k] += usize::from(ok);
            all &= ok;
        }
        whole += usize::from(all);
    }
    let n = e.len().max(1) as f64;
    Ok(FlagAccuracy {
        per_flag: same.map(|k| k as f64 / n),
        whole_set: whole as f64 / n,
        decisions: e.len(),
    })
}

/// The expert's recorded states `e`, cut to the model's state (a model without memory reads a
/// prefix) and normalised as `agent` normalises them.
fn expert_states(agent: &Agent, task: &RtsTask, e: &crate::task::ExpertData) -> Vec<f32> {
    let (sd, m) = (task.spec().state_size, agent.spec().state_size);
    let states: Vec<f32> = e
        .states
        .chunks(sd)
        .flat_map(|row| row[..m.min(sd)].iter().copied())
        .collect();
    agent.normalise(&states)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::rts_demo::{RtsDemoConfig, RtsDemoSet};

    #[test]
    fn on_crossed_games_a_rule_that_reads_the_player_falls_and_a_constant_does_not() {
        let set = RtsDemoSet::generate(&RtsDemoConfig {
            seed: 1,
            train: 1,
            validation: 1,
            test: 4,
        })
        .unwrap();
        let task = RtsTask::new(std::sync::Arc::new(set));
        let matched = selection_baselines(&task, Split::Test).unwrap();
        let crossed = crossed_selection_baselines(&task, Split::Test).unwrap();
        assert_eq!(matched.len(), crossed.len());
        // the constant names SIMPLE's games and no other, wherever they are played
        assert_eq!(crossed[0].per_label, [1.0, 0.0]);
        // the own-worker stump reads the player: right on the matched games, wrong on the
        // crossed ones, where each player meets the other AI
        let stump = |rows: &[SelectionRow]| rows.last().unwrap().balanced();
        assert!(stump(&matched) > 0.8, "{}", stump(&matched));
        assert!(stump(&crossed) < 0.3, "{}", stump(&crossed));
        // the crossed games are other games: as many decisions as the crossed set has
        let c = task.set().crossed(Split::Test);
        for label in 0..2 {
            let n: usize = c
                .demos
                .iter()
                .filter(|d| d.label == label)
                .map(|d| d.len())
                .sum();
            assert_eq!(crossed[0].decisions[label], n);
        }
    }
}

//! Mini-RTS demonstrations: games of each instruction expert (`rts::ai::Script`, flag sets every
//! 20 ticks) against its target AI, recorded at every 50-tick agent decision as (state, the
//! 9-flag set the expert names at that tick) and labelled by the expert (0 = anti-SIMPLE, 1 =
//! anti-HIT_N_RUN). The state is the compact observation followed by the expert's memory of the
//! game (`rts::features::agent_state`). Everything follows from the config: game `k` of a label
//! and split has its own seed, the expert plays side `k % 2`, and the set's checksum covers every
//! state and flag set.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::demo::Split;
use crate::error::{Error, Result};
use crate::rts::ai::{BuiltIn, Player, Script, AGENT_FRAME_SKIP};
use crate::rts::features::{agent_state, STATE_SIZE};
use crate::rts::memory::Memory;
use crate::rts::rules::{apply, Action, ActionSet};
use crate::rts::{Game, Outcome};

/// The skill labels of the RTS task: which AI the expert is built to beat.
pub const RTS_LABELS: [&str; 2] = ["anti-simple", "anti-hit-n-run"];

/// How the demonstrations are generated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct RtsDemoConfig {
    /// Seed of the whole set.
    pub seed: u64,
    /// Training games per label.
    pub train: usize,
    /// Validation games per label.
    pub validation: usize,
    /// Test games per label.
    pub test: usize,
}

impl Default for RtsDemoConfig {
    fn default() -> Self {
        RtsDemoConfig {
            seed: 1,
            train: 200,
            validation: 20,
            test: 40,
        }
    }
}

/// One recorded game.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RtsDemo {
    /// Split.
    pub split: Split,
    /// Label (index into [`RTS_LABELS`]).
    pub label: usize,
    /// The game's seed.
    pub seed: u64,
    /// The expert's side.
    pub side: u8,
    /// +1 the expert won, -1 it lost, 0 a tie.
    pub result: i8,
    /// Game length (ticks).
    pub ticks: u32,
    /// `decisions x RTS_STATE_SIZE` states.
    #[serde(skip)]
    pub states: Vec<f32>,
    /// The expert's flag set at each decision (bit i = action i; an empty set is START alone).
    pub flags: Vec<u16>,
}

impl RtsDemo {
    /// Decisions recorded.
    pub fn len(&self) -> usize {
        self.flags.len()
    }
    /// Whether none was.
    pub fn is_empty(&self) -> bool {
        self.flags.is_empty()
    }
    /// The primary flag of decision `t`: the set's highest action (the rule layer applies
    /// actions in index order, so a later one overrides an earlier one's commands), START for an
    /// empty set. The categorical ablation imitates this one action.
    pub fn primary(&self, t: usize) -> Action {
        primary(ActionSet(self.flags[t]))
    }
}

/// A flag set's highest action, START when empty (see [`RtsDemo::primary`]).
pub fn primary(set: ActionSet) -> Action {
    Action::ALL
        .iter()
        .rev()
        .copied()
        .find(|&a| set.has(a))
        .unwrap_or(Action::Start)
}

/// The opponent each label's expert is built for.
pub fn target_of(label: usize) -> BuiltIn {
    if label == 0 {
        BuiltIn::Simple
    } else {
        BuiltIn::HitNRun
    }
}

/// The instruction expert of a label.
pub fn expert_of(label: usize) -> Script {
    if label == 0 {
        Script::anti_simple()
    } else {
        Script::anti_hit_n_run()
    }
}

/// Seed of game `k` of `label` in `split`, for the set seeded `seed`.
pub fn demo_seed(seed: u64, split: Split, label: usize, k: usize) -> u64 {
    let s = match split {
        Split::Train => 0u64,
        Split::Validation => 1,
        Split::Test => 2,
    };
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (s << 40) ^ ((label as u64) << 32) ^ k as u64
}

/// What [`record_game`] returns: states, flag sets, the outcome and the game's length.
pub type RecordedGame = (Vec<f32>, Vec<u16>, Outcome, u32);

/// Play one game of `expert` (side `side`, deciding at its own frame skip) against `opponent`,
/// recording at every 50-tick agent decision the state and the flag set the expert names then.
pub fn record_game(
    seed: u64,
    side: u8,
    expert: &mut dyn Player,
    opponent: &mut dyn Player,
) -> RecordedGame {
    let mut memory = Memory::new();
    let (mut states, mut flags) = (Vec::new(), Vec::new());
    let (outcome, ticks) = play_expert_game(seed, side, expert, opponent, &mut |g, me, set| {
        states.extend(agent_state(&mut memory, g, me));
        flags.push(set.0);
    });
    (states, flags, outcome, ticks)
}

/// Play one game of `expert` (side `side`, deciding at its own frame skip) against `opponent`,
/// calling `on_decision(game, side, flags)` at every 50-tick agent decision with the flag set
/// the expert names then; returns the outcome and the game's length.
pub fn play_expert_game(
    seed: u64,
    side: u8,
    expert: &mut dyn Player,
    opponent: &mut dyn Player,
    on_decision: &mut dyn FnMut(&Game, u8, ActionSet),
) -> (Outcome, u32) {
    let mut g = Game::new(seed);
    while !g.done() {
        for me in [0u8, 1] {
            if me == side {
                let (record, act) = (
                    g.tick % AGENT_FRAME_SKIP == 0,
                    g.tick % expert.frame_skip() == 0,
                );
                if record || act {
                    let set = expert.decide(&g, me);
                    if record {
                        on_decision(&g, me, set);
                    }
                    if act {
                        apply(&mut g, me, set);
                    }
                }
            } else if g.tick % opponent.frame_skip() == 0 {
                let set = opponent.decide(&g, me);
                apply(&mut g, me, set);
            }
        }
        g.step();
    }
    let outcome = g.outcome().expect("the loop ends when the game does");
    (outcome, g.tick)
}

/// Replay demonstration `d`'s game exactly (its expert at its own frame skip), calling
/// `on_decision` at each of its recorded decisions.
pub fn replay(d: &RtsDemo, on_decision: &mut dyn FnMut(&Game, u8, ActionSet)) {
    replay_as(d, d.label, on_decision);
}

/// Replay the crossed game of demonstration `d` ([`RtsDemoSet::crossed`]: the other label's
/// expert against `d`'s opponent), calling `on_decision` at each of its decisions.
pub fn replay_crossed(d: &RtsDemo, on_decision: &mut dyn FnMut(&Game, u8, ActionSet)) {
    replay_as(d, 1 - d.label, on_decision);
}

/// `d`'s game (seed, side, opponent) played by the expert of label `expert`.
fn replay_as(d: &RtsDemo, expert: usize, on_decision: &mut dyn FnMut(&Game, u8, ActionSet)) {
    let mut opp = target_of(d.label);
    play_expert_game(
        d.seed,
        d.side,
        &mut expert_of(expert),
        &mut opp,
        on_decision,
    );
}

/// +1 a win of `side`, -1 a loss, 0 a tie.
fn result_of(outcome: Outcome, side: u8) -> i8 {
    match outcome {
        Outcome::Win(p) if p == side => 1,
        Outcome::Win(_) => -1,
        Outcome::Tie => 0,
    }
}

/// A set of RTS demonstrations.
#[derive(Clone, Debug, PartialEq)]
pub struct RtsDemoSet {
    /// How it was generated.
    pub config: RtsDemoConfig,
    /// The games, by split, then label, then game.
    pub demos: Vec<RtsDemo>,
}

impl RtsDemoSet {
    /// Generate the set of `config`.
    pub fn generate(config: &RtsDemoConfig) -> Result<RtsDemoSet> {
        if config.train == 0 || config.validation == 0 || config.test == 0 {
            return Err(Error::config(
                "train, validation and test",
                "must each be at least one game",
            ));
        }
        let mut demos = Vec::new();
        for (split, n) in [
            (Split::Train, config.train),
            (Split::Validation, config.validation),
            (Split::Test, config.test),
        ] {
            for label in 0..RTS_LABELS.len() {
                for k in 0..n {
                    let seed = demo_seed(config.seed, split, label, k);
                    let side = (k % 2) as u8;
                    let mut opp = target_of(label);
                    let (states, flags, outcome, ticks) =
                        record_game(seed, side, &mut expert_of(label), &mut opp);
                    demos.push(RtsDemo {
                        split,
                        label,
                        seed,
                        side,
                        result: result_of(outcome, side),
                        ticks,
                        states,
                        flags,
                    });
                }
            }
        }
        Ok(RtsDemoSet {
            config: config.clone(),
            demos,
        })
    }

    /// The crossed games of `split`: for each of its demonstrations, the *other* label's expert
    /// playing the same seed and side against the same opponent, labelled by that opponent (the
    /// demonstration's label), its states recorded at the agent's 50-tick decisions as the
    /// demonstrations' are. Beside the matched games they decorrelate the player from the label:
    /// each opponent is met by both experts, so a selector that names the opponent from these
    /// games cannot do it by reading its own player.
    pub fn crossed(&self, split: Split) -> RtsDemoSet {
        let demos = self
            .demos
            .iter()
            .filter(|d| d.split == split)
            .map(|d| {
                let mut opp = target_of(d.label);
                let (states, flags, outcome, ticks) =
                    record_game(d.seed, d.side, &mut expert_of(1 - d.label), &mut opp);
                RtsDemo {
                    result: result_of(outcome, d.side),
                    ticks,
                    states,
                    flags,
                    ..d.clone()
                }
            })
            .collect();
        RtsDemoSet {
            config: self.config.clone(),
            demos,
        }
    }

    /// Indices of the demos of `split`.
    pub fn indices(&self, split: Split) -> Vec<usize> {
        (0..self.demos.len())
            .filter(|&i| self.demos[i].split == split)
            .collect()
    }

    /// SHA-256 over every game's identity, result, states and flag sets.
    pub fn checksum(&self) -> String {
        let mut h = Sha256::new();
        for d in &self.demos {
            let id = format!(
                "{:?}:{}:{}:{}:{}:{};",
                d.split, d.label, d.seed, d.side, d.result, d.ticks
            );
            h.update(id.as_bytes());
            for v in &d.states {
                h.update(v.to_le_bytes());
            }
            for f in &d.flags {
                h.update(f.to_le_bytes());
            }
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The index as CSV: `index,split,label,seed,side,result,ticks,decisions`.
    pub fn index_csv(&self) -> String {
        let mut s = String::from("index,split,label,seed,side,result,ticks,decisions\n");
        for (i, d) in self.demos.iter().enumerate() {
            let split = match d.split {
                Split::Train => "train",
                Split::Validation => "validation",
                Split::Test => "test",
            };
            s += &format!(
                "{i},{split},{},{},{},{},{},{}\n",
                RTS_LABELS[d.label],
                d.seed,
                d.side,
                d.result,
                d.ticks,
                d.len()
            );
        }
        s
    }

    /// Per split and label: games, the expert's win rate (ties excluded) and decisions.
    pub fn summary(&self) -> Vec<RtsSplitSummary> {
        let mut out = Vec::new();
        for split in [Split::Train, Split::Validation, Split::Test] {
            for (label, name) in RTS_LABELS.iter().enumerate() {
                let ds: Vec<&RtsDemo> = self
                    .demos
                    .iter()
                    .filter(|d| d.split == split && d.label == label)
                    .collect();
                let wins = ds.iter().filter(|d| d.result > 0).count();
                let losses = ds.iter().filter(|d| d.result < 0).count();
                out.push(RtsSplitSummary {
                    split,
                    label: name.to_string(),
                    games: ds.len(),
                    win_rate: wins as f64 / (wins + losses).max(1) as f64,
                    decisions: ds.iter().map(|d| d.len()).sum(),
                });
            }
        }
        out
    }
}

/// One row of [`RtsDemoSet::summary`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RtsSplitSummary {
    /// Split.
    pub split: Split,
    /// Label name.
    pub label: String,
    /// Games.
    pub games: usize,
    /// The expert's win rate over them (ties excluded).
    pub win_rate: f64,
    /// Decisions recorded.
    pub decisions: usize,
}

/// Length of a state of the RTS demonstrations (the compact observation, then the memory).
pub const RTS_STATE_SIZE: usize = STATE_SIZE;

#[cfg(test)]
mod tests {
    use super::*;

    /// A small set: two training games per label, one of each other split.
    fn small() -> RtsDemoConfig {
        RtsDemoConfig {
            seed: 5,
            train: 2,
            validation: 1,
            test: 1,
        }
    }

    #[test]
    fn demos_record_every_decision_and_replay_bit_for_bit() {
        let config = small();
        let set = RtsDemoSet::generate(&config).unwrap();
        assert_eq!(set.demos.len(), 8);
        assert_eq!(set.indices(Split::Train).len(), 4);
        for d in &set.demos {
            assert!(!d.is_empty());
            assert_eq!(d.states.len(), d.len() * RTS_STATE_SIZE);
            // a decision every 50 ticks from tick 0 until the game ended
            assert_eq!(d.len() as u32, d.ticks.div_ceil(50));
            assert!(d.flags.iter().all(|&f| f < 1 << 9));
            assert!(d.states.iter().all(|v| v.is_finite()));
        }
        let several = set
            .demos
            .iter()
            .flat_map(|d| &d.flags)
            .filter(|f| f.count_ones() > 1);
        assert!(several.count() > 0, "the experts set several flags at once");
        // a replay passes the same decisions again
        for d in &set.demos {
            let mut flags = Vec::new();
            replay(d, &mut |_, _, f| flags.push(f.0));
            assert_eq!(flags, d.flags);
        }
        let again = RtsDemoSet::generate(&config).unwrap();
        assert_eq!(set.checksum(), again.checksum());
        let other = RtsDemoSet::generate(&RtsDemoConfig { seed: 6, ..config }).unwrap();
        assert_ne!(set.checksum(), other.checksum());
        let bad = RtsDemoConfig {
            validation: 0,
            ..RtsDemoConfig::default()
        };
        let err = RtsDemoSet::generate(&bad).unwrap_err().to_string();
        assert!(err.contains("at least one game"), "{err}");
    }

    #[test]
    fn crossed_games_meet_the_same_opponent_with_the_other_expert() {
        let set = RtsDemoSet::generate(&small()).unwrap();
        let crossed = set.crossed(Split::Train);
        let matched: Vec<&RtsDemo> = set
            .demos
            .iter()
            .filter(|d| d.split == Split::Train)
            .collect();
        assert_eq!(crossed.demos.len(), matched.len());
        for (c, m) in crossed.demos.iter().zip(&matched) {
            // same game, same side, same opponent's label
            assert_eq!(
                (c.split, c.label, c.seed, c.side),
                (m.split, m.label, m.seed, m.side)
            );
            assert_eq!(c.states.len(), c.len() * RTS_STATE_SIZE);
            assert_eq!(c.len() as u32, c.ticks.div_ceil(50));
            // the other expert played it: the first state (tick 0) is the same, the flags are not
            assert_eq!(c.states[..RTS_STATE_SIZE], m.states[..RTS_STATE_SIZE]);
            assert_ne!(c.flags, m.flags);
            // and a crossed replay of the demonstration passes the crossed game's decisions
            let mut flags = Vec::new();
            replay_crossed(m, &mut |_, _, f| flags.push(f.0));
            assert_eq!(flags, c.flags);
        }
        assert_eq!(set.crossed(Split::Train), crossed, "deterministic");
    }

    #[test]
    fn the_committed_dataset_is_current() {
        let config: RtsDemoConfig =
            serde_json::from_str(include_str!("../../datasets/minirts/config.json")).unwrap();
        let set = RtsDemoSet::generate(&config).unwrap();
        assert_eq!(
            set.checksum(),
            include_str!("../../datasets/minirts/checksum.txt").trim(),
            "datasets/minirts is current"
        );
        assert_eq!(
            set.index_csv(),
            include_str!("../../datasets/minirts/demos.csv")
        );
    }
}

//! Mini-RTS demonstrations: games of each targeted expert against its target AI, every decision
//! recorded as (compact state, action) and labelled by the expert (0 = anti-SIMPLE, 1 =
//! anti-HIT_N_RUN). Everything follows from the config: game `k` of a label and split has its own
//! seed, the expert plays side `k % 2`, and the set's checksum covers every state and action.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::demo::Split;
use crate::error::{Error, Result};
use crate::rts::ai::{BuiltIn, Player};
use crate::rts::expert::Expert;
use crate::rts::features::{compact, observe, COMPACT_SIZE};
use crate::rts::rules::apply;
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
    /// `decisions x COMPACT_SIZE` states.
    #[serde(skip)]
    pub states: Vec<f32>,
    /// The expert's action at each decision (0-8).
    pub actions: Vec<u8>,
}

impl RtsDemo {
    /// Decisions recorded.
    pub fn len(&self) -> usize {
        self.actions.len()
    }
    /// Whether none was.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

/// The opponent each label's expert is built for.
pub fn target_of(label: usize) -> BuiltIn {
    if label == 0 {
        BuiltIn::Simple
    } else {
        BuiltIn::HitNRun
    }
}

/// The expert of a label.
pub fn expert_of(label: usize) -> Expert {
    if label == 0 {
        Expert::anti_simple()
    } else {
        Expert::anti_hit_n_run()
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

/// Play one game of `expert` (side `side`) against `opponent`, recording the expert's decisions.
pub fn record_game(
    seed: u64,
    side: u8,
    expert: &mut Expert,
    opponent: &mut dyn Player,
) -> (Vec<f32>, Vec<u8>, Outcome, u32) {
    let mut g = Game::new(seed);
    let (mut states, mut actions) = (Vec::new(), Vec::new());
    while !g.done() {
        for me in [0u8, 1] {
            if me == side {
                if g.tick % expert.frame_skip == 0 {
                    let a = expert.choose(&g, me);
                    states.extend(compact(&observe(&g, me), g.resource[me as usize]));
                    actions.push(a as u8);
                    apply(&mut g, me, crate::rts::ActionSet::one(a));
                }
            } else if g.tick % opponent.frame_skip() == 0 {
                let set = opponent.decide(&g, me);
                apply(&mut g, me, set);
            }
        }
        g.step();
    }
    let outcome = g.outcome().expect("the loop ends when the game does");
    (states, actions, outcome, g.tick)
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
                    let (states, actions, outcome, ticks) =
                        record_game(seed, side, &mut expert_of(label), &mut opp);
                    let result = match outcome {
                        Outcome::Win(p) if p == side => 1,
                        Outcome::Win(_) => -1,
                        Outcome::Tie => 0,
                    };
                    demos.push(RtsDemo {
                        split,
                        label,
                        seed,
                        side,
                        result,
                        ticks,
                        states,
                        actions,
                    });
                }
            }
        }
        Ok(RtsDemoSet {
            config: config.clone(),
            demos,
        })
    }

    /// Indices of the demos of `split`.
    pub fn indices(&self, split: Split) -> Vec<usize> {
        (0..self.demos.len())
            .filter(|&i| self.demos[i].split == split)
            .collect()
    }

    /// SHA-256 over every game's identity, result, states and actions.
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
            h.update(&d.actions);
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

/// Length of a state of the RTS demonstrations.
pub const RTS_STATE_SIZE: usize = COMPACT_SIZE;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demos_record_every_decision_and_replay_bit_for_bit() {
        let config = RtsDemoConfig {
            seed: 5,
            train: 2,
            validation: 1,
            test: 1,
        };
        let set = RtsDemoSet::generate(&config).unwrap();
        assert_eq!(set.demos.len(), 8);
        assert_eq!(set.indices(Split::Train).len(), 4);
        for d in &set.demos {
            assert!(!d.is_empty());
            assert_eq!(d.states.len(), d.len() * RTS_STATE_SIZE);
            // a decision every 50 ticks from tick 0 until the game ended
            assert_eq!(d.len() as u32, d.ticks.div_ceil(50));
            assert!(d.actions.iter().all(|&a| a < 9));
            assert!(d.states.iter().all(|v| v.is_finite()));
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

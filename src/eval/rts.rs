//! Table III's measure: a trained model's win rate against SIMPLE and against HIT_N_RUN over
//! fresh games (not the demonstration games), ties excluded as in ELF, and how often its
//! selector names the AI it faces.

use std::cell::RefCell;
use std::rc::Rc;

use serde::{Deserialize, Serialize};

use crate::algo::{Agent, Hysteresis};
use crate::data::rts_demo::{expert_of, target_of};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::rts::ai::{BuiltIn, Player, AGENT_FRAME_SKIP};
use crate::rts::arena::{run_match_outcomes, MatchReport};
use crate::rts::features::agent_state;
use crate::rts::memory::Memory;
use crate::rts::rules::{Action, ActionSet, ACTIONS};
use crate::rts::Game;

/// Which label the generator plays with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RtsDrive {
    /// The selector's (after the deployment rule).
    #[default]
    Selector,
    /// The true label: the one whose expert was built for the opponent (the "+label" rows).
    TrueLabel,
}

/// Where an [`AgentPlayer`]'s generator gets its label at each 50-tick decision: the
/// deployments of Table III, and the rows that bound what a selector can buy this generator
/// (`eval::rts_bounds`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", tag = "kind")]
pub enum LabelPlan {
    /// The model's selector, after the deployment rule (label 0 for a model without one).
    Selector,
    /// The opponent's label throughout.
    True,
    /// `label` against every opponent.
    Constant {
        /// The label.
        label: usize,
    },
    /// `before` until decision `decision` (0-based), the opponent's label from it on.
    RevealedFrom {
        /// The first decision that plays the true label.
        decision: u32,
        /// The label before it.
        before: usize,
    },
    /// `before` until the player has seen a trained enemy troop in its own fogged view of the
    /// game (its memory), the opponent's label from then on.
    FoggedOracle {
        /// The label before the first sighting.
        before: usize,
    },
    /// The other label than the opponent's throughout (the leak test: a selector that reads the
    /// opponent keeps naming it; one that reads its own player follows the wrong label).
    Wrong,
}

impl LabelPlan {
    /// Whether a decision is scored on the selector's own argmax beside the generator (the
    /// true-label and wrong-label drives, which test the selector) rather than on the label
    /// played (the bound rows).
    pub fn scores_selector(self) -> bool {
        matches!(
            self,
            LabelPlan::Selector | LabelPlan::True | LabelPlan::Wrong
        )
    }
}

/// Match seed of the final evaluation's games.
pub const TEST_SEED: u64 = 1;
/// Match seed of the learning curve's games (none shared with the test games).
pub const VALIDATION_SEED: u64 = 2;

/// The match seed of a split's fresh games: [`TEST_SEED`] or [`VALIDATION_SEED`].
///
/// # Errors
/// [`Error::Config`] for the training split (Mini-RTS plays no training games).
pub fn match_seed(split: Split) -> Result<u64> {
    match split {
        Split::Test => Ok(TEST_SEED),
        Split::Validation => Ok(VALIDATION_SEED),
        Split::Train => Err(Error::config(
            "split",
            "must be test or validation on Mini-RTS (it plays fresh games of their seeds)",
        )),
    }
}

/// What the players of one match share: decisions, right labels, the first error.
#[derive(Debug, Default)]
struct Tally {
    decisions: usize,
    right: usize,
    error: Option<Error>,
}

/// A trained model playing one side of one game: every 50 ticks the selector names a label from
/// the state (with the player's memory of the game, if the model reads it) and the previous
/// action, and the generator's most likely action (or flag set) is played.
pub struct AgentPlayer {
    agent: Rc<Agent>,
    rule: Hysteresis,
    memory: Memory,
    prev: Vec<f32>,
    plan: LabelPlan,
    truth: Option<usize>,
    tally: Rc<RefCell<Tally>>,
}

impl AgentPlayer {
    /// A player of `agent`; with `drive` the generator plays that label.
    pub fn new(agent: Rc<Agent>, drive: Option<usize>) -> Self {
        let plan = drive.map_or(LabelPlan::Selector, |label| LabelPlan::Constant { label });
        Self::with_plan(agent, plan, None)
    }

    /// A player of `agent` whose labels follow `plan`, facing the opponent of label `truth`
    /// (which the plans that reveal it play, and against which its selection is scored).
    pub fn with_plan(agent: Rc<Agent>, plan: LabelPlan, truth: Option<usize>) -> Self {
        let rule = agent.hysteresis();
        AgentPlayer {
            agent,
            rule,
            memory: Memory::new(),
            prev: vec![0.0; ACTIONS],
            plan,
            truth,
            tally: Rc::default(),
        }
    }

    /// The label `plan` forces at the decision just observed (`None`: the selector's).
    fn forced(&self) -> Option<usize> {
        let truth = |before: usize| self.truth.unwrap_or(before);
        match self.plan {
            LabelPlan::Selector => None,
            LabelPlan::True => Some(truth(0)),
            LabelPlan::Constant { label } => Some(label),
            LabelPlan::RevealedFrom { decision, before } => {
                // the memory has counted this decision: it is number decisions() - 1
                let now = self.memory.decisions().saturating_sub(1);
                Some(if now >= decision {
                    truth(before)
                } else {
                    before
                })
            }
            LabelPlan::FoggedOracle { before } => Some(if self.memory.troop_seen() {
                truth(before)
            } else {
                before
            }),
            LabelPlan::Wrong => Some(1 - truth(0).min(1)),
        }
    }

    fn choose(&mut self, g: &Game, me: u8) -> Result<ActionSet> {
        let full = agent_state(&mut self.memory, g, me);
        // the memory has counted this decision: it is number decisions() - 1
        let decision = self.memory.decisions().saturating_sub(1) as usize;
        let mut state = vec![0f32; self.agent.spec().state_size];
        crate::task::rts::lay_out(&full, decision, &mut state);
        let (label, action) = match self.forced() {
            Some(c) => {
                let d = self.agent.act(&state, &self.prev, Some(c))?;
                // a bound row is scored on the labels it plays; the true-label deployment on
                // its selector's argmax beside the generator (which names the opponent or not)
                let played = !self.plan.scores_selector();
                (if played { c } else { d.label }, d.action)
            }
            None if self.agent.has_selector() => {
                let s = self.agent.step(&mut self.rule, &state, &self.prev)?;
                (s.selected, s.decision.action)
            }
            None => {
                let d = self.agent.act(&state, &self.prev, Some(0))?;
                (usize::MAX, d.action)
            }
        };
        let mut t = self.tally.borrow_mut();
        t.decisions += 1;
        t.right += usize::from(Some(label) == self.truth);
        self.prev.copy_from_slice(&action);
        Ok(ActionSet::from_vector(&action))
    }
}

impl Player for AgentPlayer {
    fn decide(&mut self, g: &Game, me: u8) -> ActionSet {
        match self.choose(g, me) {
            Ok(set) => set,
            Err(e) => {
                self.tally.borrow_mut().error.get_or_insert(e);
                ActionSet::one(Action::Start)
            }
        }
    }

    fn frame_skip(&self) -> u32 {
        AGENT_FRAME_SKIP
    }
}

/// One opponent's row of an RTS evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct RtsMatch {
    /// The opponent.
    pub opponent: BuiltIn,
    /// The match, from the model's side.
    pub report: MatchReport,
    /// Fraction of decisions at which the selector named the opponent's label (0 without a
    /// selector).
    pub selection_accuracy: f64,
    /// Every game's outcome from the model's side (+1 win, -1 loss, 0 tie), in game order (game
    /// `k` of every model's match starts the same, so models compare game by game).
    #[serde(default)]
    pub outcomes: Vec<i8>,
}

/// The selector scored on the expert's own games of a split, teacher-forced: at each decision
/// from the recorded state and the expert's previous flag set, and again with the previous
/// action zeroed. Per label (the games of the anti-SIMPLE expert, then anti-HIT_N_RUN's), the
/// fraction of decisions it names the label. If these are high while the accuracy in the
/// model's own games is near chance, the previous action carries the expert's identity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct DemoSelection {
    /// With the expert's previous flag set.
    pub with_prev: [f64; 2],
    /// With the previous action zeroed.
    pub without_prev: [f64; 2],
    /// On the crossed games of the split (each AI met by the *other* label's expert,
    /// `RtsDemoSet::crossed`), labelled by the opponent, with the previous flag set: per
    /// opponent (SIMPLE, then HIT_N_RUN), the fraction of decisions it names the opponent's
    /// label. A selector that reads the opponent scores here as on the matched games; one that
    /// reads its own player falls below a coin. Absent in runs made before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crossed: Option<[f64; 2]>,
}

/// A generator's flags teacher-forced on the expert's games (`eval::rts_selection::flag_accuracy`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct FlagAccuracy {
    /// Per flag, in `rts::rules::Action` order, the share of decisions it matches the expert's.
    pub per_flag: [f64; ACTIONS],
    /// The share of decisions whose whole flag set matches.
    pub whole_set: f64,
    /// Decisions scored.
    pub decisions: usize,
}

/// A model's win rates against both built-in AIs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct RtsEvaluation {
    /// Against SIMPLE.
    pub vs_simple: RtsMatch,
    /// Against HIT_N_RUN.
    pub vs_hit_n_run: RtsMatch,
    /// The selector on the expert's games of the split (absent without a selector, and in
    /// runs made before it was measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub demo_selection: Option<DemoSelection>,
    /// The generator's flags teacher-forced on the expert's games of the split, told the true
    /// label (in the true-label evaluation; absent in runs made before it was measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flag_accuracy: Option<FlagAccuracy>,
}

/// The matched experts' win rates, `[against SIMPLE, against HIT_N_RUN]`: the anti-SIMPLE
/// expert against SIMPLE and the anti-HIT_N_RUN one against HIT_N_RUN, deciding every
/// [`AGENT_FRAME_SKIP`] ticks as the imitators do (their ceiling), over the `games` games of
/// match seed `seed` that [`evaluate_rts`] plays a model on.
///
/// # Errors
/// As [`run_match_outcomes`] (a match of no games).
pub fn matched_experts(games: usize, seed: u64) -> Result<[f64; 2]> {
    experts_against(games, seed, |label| label)
}

/// The win rates of the experts of labels 0 and 1 (in that order), each against the built-in AI
/// of label `opponent(label)`, deciding every [`AGENT_FRAME_SKIP`] ticks, over `games` games of
/// match seed `seed`.
///
/// # Errors
/// As [`run_match_outcomes`].
pub fn experts_against(
    games: usize,
    seed: u64,
    opponent: impl Fn(usize) -> usize,
) -> Result<[f64; 2]> {
    let mut out = [0.0; 2];
    for (label, rate) in out.iter_mut().enumerate() {
        let mut me = || {
            let mut s = expert_of(label);
            s.frame_skip = AGENT_FRAME_SKIP;
            Box::new(s) as Box<dyn Player>
        };
        let them_label = opponent(label);
        let mut them = || Box::new(target_of(them_label)) as Box<dyn Player>;
        *rate = run_match_outcomes(&mut me, &mut them, games, seed)?
            .0
            .win_rate;
    }
    Ok(out)
}

/// Play `games` games of `agent` against each built-in AI (match seed `seed`; the model takes
/// each side in turn).
pub fn evaluate_rts(
    agent: &Agent,
    games: usize,
    seed: u64,
    drive: RtsDrive,
) -> Result<RtsEvaluation> {
    let plan = match drive {
        RtsDrive::Selector => LabelPlan::Selector,
        RtsDrive::TrueLabel => LabelPlan::True,
    };
    evaluate_rts_plan(agent, games, seed, plan)
}

/// [`evaluate_rts`] with the generator's labels following `plan`; the selection accuracy is
/// that of the labels played (of the selector's under [`LabelPlan::Selector`]).
///
/// # Errors
/// [`Error::Config`] for a model of another task; as the model's forward passes.
pub fn evaluate_rts_plan(
    agent: &Agent,
    games: usize,
    seed: u64,
    plan: LabelPlan,
) -> Result<RtsEvaluation> {
    if !agent.spec().discrete() || agent.spec().action_size != ACTIONS {
        return Err(Error::config(
            "model",
            format!("is for task `{}`, not minirts", agent.spec().name),
        ));
    }
    let agent = Rc::new(agent.clone());
    let mut rows = Vec::new();
    for (label, opponent) in [(0, BuiltIn::Simple), (1, BuiltIn::HitNRun)] {
        debug_assert_eq!(target_of(label), opponent);
        let tally: Rc<RefCell<Tally>> = Rc::default();
        let mut me = || {
            let mut p = AgentPlayer::with_plan(agent.clone(), plan, Some(label));
            p.tally = tally.clone();
            Box::new(p) as Box<dyn Player>
        };
        let mut them = || Box::new(opponent) as Box<dyn Player>;
        let (report, outcomes) = run_match_outcomes(&mut me, &mut them, games, seed)?;
        let t = tally.take();
        if let Some(e) = t.error {
            return Err(e);
        }
        // (the labels a bound row plays are scored too; the deployments keep 0 without a selector)
        let bound = !plan.scores_selector();
        let selection_accuracy = if agent.has_selector() || bound {
            t.right as f64 / t.decisions.max(1) as f64
        } else {
            0.0
        };
        rows.push(RtsMatch {
            opponent,
            report,
            selection_accuracy,
            outcomes,
        });
    }
    let vs_hit_n_run = rows.pop().expect("two rows");
    let vs_simple = rows.pop().expect("two rows");
    Ok(RtsEvaluation {
        vs_simple,
        vs_hit_n_run,
        demo_selection: None,
        flag_accuracy: None,
    })
}

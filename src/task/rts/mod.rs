//! The Mini-RTS task: the agent plays one side of a game against a built-in AI, setting flags
//! over the 9 global actions every 50 ticks. The main policy is a factored Bernoulli over the 9
//! flags ([`Head::Flags`], imitating the instruction experts' flag sets); the ablation
//! [`Head::Categorical`] picks one action, the experts' primary flag. An episode starts from a
//! demonstration game's seed, side and opponent (the AI its label's expert was built to beat);
//! the state is the compact observation and the player's own unit counts, followed (unless the
//! input says not) by its memory of the game (`rts::features::agent_state`).
//!
//! Per step: every end of the game (a win, a loss, a tie) is terminal, the demonstration's
//! horizon a truncation; `success` is a win, `failed` a loss or a tie, `distance` the ticks played; positions are not meaningful here (always the
//! origin), and the label is the opponent's identity, which the episode does not realise by
//! itself.

mod input;

use std::sync::Arc;

pub use input::{
    clock, lay_out, state_size, RtsInput, RtsSelector, CLOCK_DECISIONS, OPPONENT_FIELDS,
};

use super::{EnvStep, EpisodeEnd, ExpertData, Head, Horizon, Task, TaskEnv, TaskSpec};
use crate::data::rts_demo::{target_of, RtsDemoSet, RTS_LABELS, RTS_STATE_SIZE};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::rts::ai::{BuiltIn, Player, AGENT_FRAME_SKIP};
use crate::rts::features::agent_state;
use crate::rts::memory::Memory;
use crate::rts::rules::{apply, ActionSet, ACTIONS};
use crate::rts::{Game, Outcome};

/// The RTS task over a set of demonstration games.
#[derive(Clone, Debug)]
pub struct RtsTask {
    set: Arc<RtsDemoSet>,
    input: RtsInput,
}

impl RtsTask {
    /// The task over `set` with the default input (flags and memory).
    pub fn new(set: Arc<RtsDemoSet>) -> Self {
        RtsTask::with_input(set, RtsInput::default())
    }

    /// The task over `set` with `input` (a Gaussian head is taken as flags).
    pub fn with_input(set: Arc<RtsDemoSet>, mut input: RtsInput) -> Self {
        if input.head == Head::Gaussian {
            input.head = Head::Flags;
        }
        RtsTask { set, input }
    }

    /// The same demonstrations (shared, not copied) with `input`.
    pub fn with(&self, input: RtsInput) -> RtsTask {
        RtsTask::with_input(self.set.clone(), input)
    }

    /// Other demonstrations (such as [`RtsDemoSet::crossed`]'s) with the same input.
    pub fn with_set(&self, set: Arc<RtsDemoSet>) -> RtsTask {
        RtsTask::with_input(set, self.input)
    }

    /// Its demonstrations.
    pub fn set(&self) -> &RtsDemoSet {
        &self.set
    }

    /// What its networks see and emit.
    pub fn input(&self) -> RtsInput {
        self.input
    }

    /// Append the games of `split` in `set` (this task's set or its crossed games) to `out`: per
    /// decision the state laid out for this input, the player's action and previous action, the
    /// label; episodes are indices into `set`.
    fn append_games(&self, set: &RtsDemoSet, split: Split, out: &mut ExpertData) {
        let sd = self.input.state_size();
        let mut state = vec![0f32; sd];
        for i in set.indices(split) {
            let d = &set.demos[i];
            let mut prev = [0f32; ACTIONS];
            for t in 0..d.len() {
                lay_out(
                    &d.states[t * RTS_STATE_SIZE..(t + 1) * RTS_STATE_SIZE],
                    t,
                    &mut state,
                );
                out.states.extend_from_slice(&state);
                let a = self.vector_of(ActionSet(d.flags[t]));
                out.actions.extend_from_slice(&a);
                out.prev_actions.extend_from_slice(&prev);
                prev = a;
                out.labels.push(d.label);
                out.episode.push(i);
            }
        }
    }

    /// A flag set as this task's action vector (the categorical head's: its primary flag).
    fn vector_of(&self, set: ActionSet) -> [f32; ACTIONS] {
        match self.input.head {
            Head::Categorical => ActionSet::one(crate::data::rts_demo::primary(set)).to_vector(),
            _ => set.to_vector(),
        }
    }

    /// The expert's action of decision `t` of demonstration `ep` as this task's action vector;
    /// past its last decision (a replay at 50 ticks can outlast the expert's 20-tick game) the
    /// empty set, START.
    fn action_of(&self, ep: usize, t: usize) -> [f32; ACTIONS] {
        let d = &self.set.demos[ep];
        if t >= d.len() {
            return ActionSet::default().to_vector();
        }
        self.vector_of(ActionSet(d.flags[t]))
    }
}

/// One game of the agent (side `side`) against a built-in AI.
#[derive(Clone, Debug)]
pub struct RtsEnv {
    set: Arc<RtsDemoSet>,
    game: Game,
    side: u8,
    opponent: BuiltIn,
    steps: usize,
    limit: usize,
    memory: Memory,
    /// The agent's state at the current decision (with memory; recorded once per decision).
    state: Vec<f32>,
}

impl RtsEnv {
    /// An environment without demonstrations, for games started with [`RtsEnv::start`] (it
    /// cannot be reset from an episode).
    pub fn detached() -> Self {
        RtsEnv {
            set: Arc::new(RtsDemoSet {
                config: Default::default(),
                demos: Vec::new(),
            }),
            game: Game::empty(),
            side: 0,
            opponent: BuiltIn::Simple,
            steps: 0,
            limit: 0,
            memory: Memory::new(),
            state: vec![0.0; RTS_STATE_SIZE],
        }
    }

    /// The built-in AI played against.
    pub fn opponent(&self) -> BuiltIn {
        self.opponent
    }

    /// A game seeded `seed` against `opponent`, the agent on `side`, ending with the game (at most
    /// 30,000 ticks) or after `limit` decisions.
    pub fn start(&mut self, seed: u64, side: u8, opponent: BuiltIn, limit: usize) {
        self.game = Game::new(seed);
        self.side = side;
        self.opponent = opponent;
        self.steps = 0;
        self.limit = limit;
        self.memory = Memory::new();
        self.opponent_first();
        self.observe();
    }

    /// The player's memory of the game so far.
    pub fn memory(&self) -> &Memory {
        &self.memory
    }

    /// The agent's full state at this decision (compact observation, then memory; length
    /// `RTS_STATE_SIZE`).
    pub fn full_state(&self) -> &[f32] {
        &self.state
    }

    /// The state at this decision laid out for a model whose states have `size` values
    /// ([`lay_out`]: the current frame, the memory, the clock).
    pub fn state_of(&self, size: usize) -> Vec<f32> {
        let mut out = vec![0f32; size];
        lay_out(&self.state, self.steps, &mut out);
        out
    }

    /// Record the current decision's state (and the memory's observation of it).
    fn observe(&mut self) {
        if !self.game.done() {
            self.state = agent_state(&mut self.memory, &self.game, self.side);
        }
    }

    /// The game.
    pub fn game(&self) -> &Game {
        &self.game
    }

    /// The agent's side.
    pub fn side(&self) -> u8 {
        self.side
    }

    /// On side 1 the opponent (side 0) decides first on a shared tick, as in `rts::play`.
    fn opponent_first(&mut self) {
        let fs = self.opponent.frame_skip();
        if self.side == 1 && !self.game.done() && self.game.tick % fs == 0 {
            let set = self.opponent.decide(&self.game, 0);
            apply(&mut self.game, 0, set);
        }
    }
}

impl TaskEnv for RtsEnv {
    fn reset(&mut self, episode: usize, horizon: Horizon) -> Result<()> {
        let d = self.set.demos.get(episode).ok_or_else(|| {
            Error::config(
                "episode",
                format!(
                    "{episode} is not in the Mini-RTS set (it has {} games)",
                    self.set.demos.len()
                ),
            )
        })?;
        let limit = match horizon {
            Horizon::Demo => d.len(),
            Horizon::Evaluation => usize::MAX,
        };
        let (seed, side, opp) = (d.seed, d.side, target_of(d.label));
        self.start(seed, side, opp, limit);
        Ok(())
    }

    fn state(&self, out: &mut [f32]) {
        lay_out(&self.state, self.steps, out);
    }

    /// Play `action` (a one-hot choice or 0/1 flags: every entry above 0.5) for 50 ticks.
    fn step(&mut self, action: &[f32]) -> EnvStep {
        let me = self.side;
        let a = ActionSet::from_vector(action);
        let fs = self.opponent.frame_skip();
        let start = self.game.tick;
        while !self.game.done() && self.game.tick < start + AGENT_FRAME_SKIP {
            let t = self.game.tick;
            if me == 0 {
                if t == start {
                    apply(&mut self.game, 0, a);
                }
                if t % fs == 0 {
                    let set = self.opponent.decide(&self.game, 1);
                    apply(&mut self.game, 1, set);
                }
            } else {
                if t == start {
                    apply(&mut self.game, 1, a);
                } else if t % fs == 0 {
                    let set = self.opponent.decide(&self.game, 0);
                    apply(&mut self.game, 0, set);
                }
            }
            self.game.step();
        }
        self.opponent_first();
        self.observe();
        self.steps += 1;
        let outcome = self.game.outcome();
        let won = outcome == Some(Outcome::Win(me));
        // a game's end (won, lost or tied at its tick limit) is terminal; the demonstration's
        // horizon cuts a game that goes on
        let end = if outcome.is_some() {
            Some(EpisodeEnd::Terminated)
        } else {
            (self.steps >= self.limit).then_some(EpisodeEnd::Truncated)
        };
        EnvStep {
            end,
            failed: outcome.is_some() && !won,
            collided: false,
            success: won,
            distance: self.game.tick as f64,
        }
    }

    fn position(&self) -> (f64, f64) {
        (0.0, 0.0)
    }

    fn realised_label(&self) -> Option<usize> {
        None
    }
}

impl Task for RtsTask {
    type Env = RtsEnv;

    fn spec(&self) -> TaskSpec {
        TaskSpec {
            name: "minirts".into(),
            state_size: self.input.state_size(),
            action_size: ACTIONS,
            labels: RTS_LABELS.len(),
            action_scale: vec![1.0; ACTIONS],
            action_range: vec![[0.0, 1.0]; ACTIONS],
            head: self.input.head,
            primitive: false,
            selector_inputs: self.input.selector_inputs(),
        }
    }

    fn fingerprint(&self) -> String {
        self.set.checksum()
    }

    fn episodes(&self, split: Split) -> Vec<usize> {
        self.set.indices(split)
    }

    fn label(&self, ep: usize) -> usize {
        self.set.demos[ep].label
    }

    fn horizon(&self, ep: usize) -> usize {
        self.set.demos[ep].len()
    }

    fn expert(&self, split: Split) -> ExpertData {
        let mut out = ExpertData::default();
        self.append_games(&self.set, split, &mut out);
        out
    }

    /// With the opponent-reading selector: the matched games of `split`, then the crossed ones
    /// ([`RtsDemoSet::crossed`]: the other expert against the same opponent), each labelled by
    /// the opponent (their actions and previous actions are the players', which this selector
    /// does not read).
    fn selector_expert(&self, split: Split) -> Option<ExpertData> {
        if self.input.selector != RtsSelector::Opponent {
            return None;
        }
        let mut out = self.expert(split);
        self.append_games(&self.set.crossed(split), split, &mut out);
        Some(out)
    }

    /// Every demonstration is a whole game, played to its end.
    fn expert_end(&self, _ep: usize) -> EpisodeEnd {
        EpisodeEnd::Terminated
    }

    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)> {
        vec![(0.0, 0.0); self.set.demos[ep].len() + 1]
    }

    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]) {
        out.copy_from_slice(&self.action_of(ep, t));
    }

    fn make_env(&self) -> Result<RtsEnv> {
        Ok(RtsEnv {
            set: self.set.clone(),
            ..RtsEnv::detached()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::rts_demo::{expert_of, record_game, RtsDemoConfig};
    use crate::rts::features::FRAME_SIZE;

    fn task() -> RtsTask {
        let config = RtsDemoConfig {
            seed: 3,
            train: 3,
            validation: 1,
            test: 1,
        };
        RtsTask::new(Arc::new(RtsDemoSet::generate(&config).unwrap()))
    }

    #[test]
    fn the_environment_replays_a_fifty_tick_players_recorded_game() {
        // The demonstrations' experts decide every 20 ticks, so their games cannot be replayed at
        // the agent's 50; the same experts deciding every 50 ticks can, state for state.
        let task = task();
        let spec = task.spec();
        assert_eq!(spec.head, Head::Flags);
        assert_eq!((spec.action_size, spec.labels), (9, 2));
        assert_eq!(spec.state_size, RTS_STATE_SIZE);
        let mut env = task.make_env().unwrap();
        let mut s = vec![0f32; spec.state_size];
        let mut won = 0;
        for (k, label) in [(0usize, 0usize), (1, 1), (2, 0), (3, 1)] {
            let (seed, side) = (100 + k as u64, (k % 2) as u8);
            let mut expert = expert_of(label);
            expert.frame_skip = AGENT_FRAME_SKIP;
            let mut opp = target_of(label);
            let (states, flags, outcome, ticks) = record_game(seed, side, &mut expert, &mut opp);
            env.start(seed, side, target_of(label), usize::MAX);
            let mut last = EnvStep::default();
            for (t, &f) in flags.iter().enumerate() {
                env.state(&mut s);
                assert_eq!(
                    s,
                    states[t * spec.state_size..(t + 1) * spec.state_size],
                    "{k} {t}"
                );
                last = env.step(&ActionSet(f).to_vector());
                assert_eq!(last.done(), t + 1 == flags.len(), "game {k} step {t}");
            }
            assert_eq!(env.game().tick, ticks);
            assert_eq!(last.success, outcome == Outcome::Win(side));
            // every end of a game, a win too, is terminal: nothing to bootstrap
            assert_eq!(
                last.end,
                Some(EpisodeEnd::Terminated),
                "game {k}: {outcome:?}"
            );
            won += usize::from(last.success);
            // cut by a horizon of 3 decisions instead, the game goes on: truncated, and the
            // state after the cut is the fourth decision's, observed for the bootstrap
            env.start(seed, side, target_of(label), 3);
            let mut cut = EnvStep::default();
            for &f in &flags[..3] {
                cut = env.step(&ActionSet(f).to_vector());
            }
            assert_eq!(cut.end, Some(EpisodeEnd::Truncated));
            env.state(&mut s);
            assert_eq!(s, states[3 * spec.state_size..4 * spec.state_size]);
        }
        assert!(won >= 1, "none of the four experts' games was won");
    }

    #[test]
    fn the_opponent_reading_selector_sees_the_opponent_fields_and_the_clock_and_learns_from_crossed_games(
    ) {
        let task = task();
        let input = RtsInput {
            selector: RtsSelector::Opponent,
            clock: true,
            ..RtsInput::default()
        };
        let opp = task.with(input);
        let spec = opp.spec();
        assert_eq!(spec.state_size, RTS_STATE_SIZE + 1);
        let keep = spec.selector_inputs.clone().unwrap();
        // the enemy troops' sightings, the hits from out of sight and the clock; not the frame,
        // not whether the enemy barracks or base were seen
        assert_eq!(keep.len(), 13);
        assert!(keep.iter().all(|&i| i >= FRAME_SIZE));
        assert!(!keep.contains(&(FRAME_SIZE + 10)) && !keep.contains(&(FRAME_SIZE + 11)));
        assert_eq!(*keep.last().unwrap(), RTS_STATE_SIZE);
        assert_eq!(RtsInput::of_spec(&spec), input);
        assert_eq!(RtsInput::of_spec(&task.spec()), RtsInput::default());
        // the state is the paper's with the clock after it, decision / 100
        let (paper, e) = (task.expert(Split::Train), opp.expert(Split::Train));
        let n = paper.labels.len();
        assert_eq!(e.states.len(), n * (RTS_STATE_SIZE + 1));
        let mut t = 0;
        for i in 0..n {
            if i > 0 && paper.episode[i] != paper.episode[i - 1] {
                t = 0;
            }
            let row = &e.states[i * (RTS_STATE_SIZE + 1)..(i + 1) * (RTS_STATE_SIZE + 1)];
            assert_eq!(
                row[..RTS_STATE_SIZE],
                paper.states[i * RTS_STATE_SIZE..(i + 1) * RTS_STATE_SIZE]
            );
            assert_eq!(row[RTS_STATE_SIZE], (t as f32 / 100.0).min(1.0));
            t += 1;
        }
        // the environment lays its states out the same way
        let mut env = opp.make_env().unwrap();
        let ep = opp.episodes(Split::Train)[0];
        env.reset(ep, Horizon::Demo).unwrap();
        let mut s = vec![0f32; spec.state_size];
        for t in 0..3 {
            env.state(&mut s);
            assert_eq!(s[..RTS_STATE_SIZE], *env.full_state());
            assert_eq!(s[RTS_STATE_SIZE], t as f32 / 100.0);
            assert_eq!(env.state_of(spec.state_size), s);
            env.step(&ActionSet::default().to_vector());
        }
        // its own expert data: the matched games, then the crossed ones, labelled by the
        // opponent; the paper's selector has none
        assert!(task.selector_expert(Split::Train).is_none());
        let sel = opp.selector_expert(Split::Train).unwrap();
        let crossed = task.set().crossed(Split::Train);
        let decisions: usize = crossed.demos.iter().map(|d| d.len()).sum();
        assert_eq!(sel.labels.len(), n + decisions);
        assert_eq!(sel.labels[..n], e.labels[..]);
        let mut by_game = crossed
            .demos
            .iter()
            .flat_map(|d| std::iter::repeat_n(d.label, d.len()));
        assert!(sel.labels[n..].iter().all(|&l| Some(l) == by_game.next()));
        // without the clock it reads the memory's fields alone
        let unclocked = RtsInput {
            clock: false,
            ..input
        };
        assert_eq!(unclocked.selector_inputs().unwrap(), keep[..12]);
        assert_eq!(unclocked.state_size(), RTS_STATE_SIZE);
        assert_eq!(RtsInput::of_spec(&task.with(unclocked).spec()), unclocked);
        // without the memory neither can be built
        for bad in [
            RtsInput {
                memory: false,
                ..input
            },
            RtsInput {
                memory: false,
                selector: RtsSelector::Paper,
                ..input
            },
        ] {
            let err = bad.validate().unwrap_err().to_string();
            assert!(err.contains("needs the memory"), "{err}");
        }
        assert!(input.validate().is_ok() && RtsInput::default().validate().is_ok());
    }

    #[test]
    fn expert_data_holds_flag_sets_and_previous_flag_sets() {
        let task = task();
        let e = task.expert(Split::Train);
        let n = e.len();
        let total: usize = task
            .episodes(Split::Train)
            .iter()
            .map(|&i| task.horizon(i))
            .sum();
        assert_eq!(n, total);
        assert_eq!(e.states.len(), n * RTS_STATE_SIZE);
        let mut several = 0;
        for t in 0..n {
            let row = &e.actions[t * 9..(t + 1) * 9];
            assert!(row.iter().all(|&x| x == 0.0 || x == 1.0));
            several += usize::from(row.iter().sum::<f32>() > 1.0);
            let first = t == 0 || e.episode[t] != e.episode[t - 1];
            let prev = &e.prev_actions[t * 9..(t + 1) * 9];
            if first {
                assert!(prev.iter().all(|&x| x == 0.0));
            } else {
                assert_eq!(prev, &e.actions[(t - 1) * 9..t * 9]);
            }
        }
        assert!(several > 0, "flag sets of several actions");
        assert!(e.labels.contains(&0) && e.labels.contains(&1));
        // the categorical ablation: one-hot primary flags, and the current frame only
        let cat = RtsTask::with_input(
            task.set.clone(),
            RtsInput {
                head: Head::Categorical,
                memory: false,
                selector: RtsSelector::Paper,
                clock: false,
            },
        );
        assert_eq!(cat.spec().state_size, FRAME_SIZE);
        let c = cat.expert(Split::Train);
        assert_eq!(c.states.len(), n * FRAME_SIZE);
        assert_eq!(c.states[..FRAME_SIZE], e.states[..FRAME_SIZE]);
        for t in 0..n {
            let row = &c.actions[t * 9..(t + 1) * 9];
            assert_eq!(row.iter().sum::<f32>(), 1.0);
            let hot = row.iter().position(|&x| x == 1.0).unwrap();
            // the primary flag is the highest one set (or START)
            let flags = &e.actions[t * 9..(t + 1) * 9];
            let want = flags.iter().rposition(|&x| x == 1.0).unwrap_or(0);
            assert_eq!(hot, want);
        }
        // training rollouts last the demonstration's decisions
        let mut env = task.make_env().unwrap();
        let ep = task.episodes(Split::Train)[0];
        env.reset(ep, Horizon::Demo).unwrap();
        let mut steps = 0;
        while !env.step(&task.spec().one_hot(0)).done() {
            steps += 1;
        }
        assert!(steps < task.horizon(ep));
        assert!(env.reset(10_000, Horizon::Demo).is_err());
    }
}

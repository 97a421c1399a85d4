//! The Mini-RTS task: the agent plays one side of a game against a built-in AI, choosing one of
//! the 9 global actions every 50 ticks (a one-hot action, so the policy is categorical). An
//! episode starts from a demonstration game's seed, side and opponent (the AI its label's expert
//! was built to beat); the state is the compact observation (`rts::features::compact`).
//!
//! Per step: `success` is a win, `failed` a loss or a tie (the game is over, nothing to
//! bootstrap), `distance` the ticks played; positions are not meaningful here (always the
//! origin), and the label is the opponent's identity, which the episode does not realise by
//! itself.

use std::sync::Arc;

use super::{EnvStep, ExpertData, Horizon, Task, TaskEnv, TaskSpec};
use crate::data::rts_demo::{target_of, RtsDemoSet, RTS_LABELS, RTS_STATE_SIZE};
use crate::data::Split;
use crate::error::{Error, Result};
use crate::rts::ai::{BuiltIn, Player, AGENT_FRAME_SKIP};
use crate::rts::features::{compact, observe};
use crate::rts::rules::{apply, Action, ActionSet, ACTIONS};
use crate::rts::{Game, Outcome};

/// The RTS task over a set of demonstration games.
#[derive(Clone, Debug)]
pub struct RtsTask {
    set: Arc<RtsDemoSet>,
}

impl RtsTask {
    /// The task over `set`.
    pub fn new(set: Arc<RtsDemoSet>) -> Self {
        RtsTask { set }
    }

    /// Its demonstrations.
    pub fn set(&self) -> &RtsDemoSet {
        &self.set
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
        self.opponent_first();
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
        let me = self.side;
        let s = compact(&observe(&self.game, me), self.game.resource[me as usize]);
        out.copy_from_slice(&s);
    }

    fn step(&mut self, action: &[f32]) -> EnvStep {
        let me = self.side;
        let a = (0..ACTIONS)
            .max_by(|&i, &j| action[i].total_cmp(&action[j]).then(j.cmp(&i)))
            .and_then(Action::from_index)
            .unwrap_or(Action::Start);
        let fs = self.opponent.frame_skip();
        let start = self.game.tick;
        while !self.game.done() && self.game.tick < start + AGENT_FRAME_SKIP {
            let t = self.game.tick;
            if me == 0 {
                if t == start {
                    apply(&mut self.game, 0, ActionSet::one(a));
                }
                if t % fs == 0 {
                    let set = self.opponent.decide(&self.game, 1);
                    apply(&mut self.game, 1, set);
                }
            } else {
                if t == start {
                    apply(&mut self.game, 1, ActionSet::one(a));
                } else if t % fs == 0 {
                    let set = self.opponent.decide(&self.game, 0);
                    apply(&mut self.game, 0, set);
                }
            }
            self.game.step();
        }
        self.opponent_first();
        self.steps += 1;
        let outcome = self.game.outcome();
        let won = outcome == Some(Outcome::Win(me));
        EnvStep {
            done: outcome.is_some() || self.steps >= self.limit,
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
            state_size: RTS_STATE_SIZE,
            action_size: ACTIONS,
            labels: RTS_LABELS.len(),
            action_scale: vec![1.0; ACTIONS],
            action_range: vec![[0.0, 1.0]; ACTIONS],
            discrete: true,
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
        for i in self.set.indices(split) {
            let d = &self.set.demos[i];
            out.states.extend_from_slice(&d.states);
            for (t, &a) in d.actions.iter().enumerate() {
                let mut one = [0f32; ACTIONS];
                one[a as usize] = 1.0;
                out.actions.extend_from_slice(&one);
                let mut prev = [0f32; ACTIONS];
                if t > 0 {
                    prev[d.actions[t - 1] as usize] = 1.0;
                }
                out.prev_actions.extend_from_slice(&prev);
                out.labels.push(d.label);
                out.episode.push(i);
            }
        }
        out
    }

    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)> {
        vec![(0.0, 0.0); self.set.demos[ep].len() + 1]
    }

    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]) {
        out.fill(0.0);
        out[self.set.demos[ep].actions[t] as usize] = 1.0;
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
    use crate::data::rts_demo::RtsDemoConfig;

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
    fn replaying_the_experts_actions_replays_their_games() {
        let task = task();
        let spec = task.spec();
        assert!(spec.discrete && spec.action_size == 9 && spec.labels == 2);
        let mut env = task.make_env().unwrap();
        let mut s = vec![0f32; spec.state_size];
        let mut a = vec![0f32; 9];
        for ep in 0..task.set().demos.len() {
            let d = &task.set().demos[ep];
            env.reset(ep, Horizon::Evaluation).unwrap();
            let mut last = EnvStep::default();
            for t in 0..d.len() {
                env.state(&mut s);
                assert_eq!(s, d.states[t * spec.state_size..(t + 1) * spec.state_size]);
                task.expert_action(ep, t, &mut a);
                last = env.step(&a);
                assert_eq!(last.done, t + 1 == d.len(), "episode {ep} step {t}");
            }
            assert_eq!(env.game().tick, d.ticks);
            assert_eq!(last.success, d.result > 0);
            assert_eq!(last.failed, d.result <= 0);
        }
    }

    #[test]
    fn expert_data_holds_one_hot_actions_and_previous_actions() {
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
        for t in 0..n {
            let row = &e.actions[t * 9..(t + 1) * 9];
            assert_eq!(row.iter().sum::<f32>(), 1.0);
            let prev: f32 = e.prev_actions[t * 9..(t + 1) * 9].iter().sum();
            let first = t == 0 || e.episode[t] != e.episode[t - 1];
            assert_eq!(prev, if first { 0.0 } else { 1.0 });
            if !first {
                assert_eq!(
                    e.prev_actions[t * 9..(t + 1) * 9],
                    e.actions[(t - 1) * 9..t * 9]
                );
            }
        }
        assert!(e.labels.contains(&0) && e.labels.contains(&1));
        // training rollouts last the demonstration's decisions
        let mut env = task.make_env().unwrap();
        let ep = task.episodes(Split::Train)[0];
        env.reset(ep, Horizon::Demo).unwrap();
        let mut steps = 0;
        while !env.step(&task.spec().one_hot(0)).done {
            steps += 1;
        }
        assert!(steps < task.horizon(ep));
        assert!(env.reset(10_000, Horizon::Demo).is_err());
    }
}

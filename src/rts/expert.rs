//! The targeted experts: scripted players that, like a learned agent, choose **one** of the 9
//! global actions every 50 ticks, so that their demonstrations are exactly what a categorical
//! policy can imitate. Each is a priority list over the actions, with thresholds tuned against
//! its target AI (see the README's Mini-RTS section for the search and its results).

use serde::{Deserialize, Serialize};

use super::ai::{Census, Player, AGENT_FRAME_SKIP};
use super::game::Game;
use super::rules::{Action, ActionSet};
use super::units::{Kind, Order};

/// A one-action-per-decision strategy. At every decision the first rule that applies wins:
/// 1. an enemy troop near my base or resource (within `alarm` cells), or a live attacker of my
///    economy, with troops of mine not fighting: `respond` (DEFEND or ATTACK_IN_RANGE);
/// 2. fewer than `workers` workers and an idle base: BUILD_WORKER;
/// 3. fewer than `barracks` barracks (after three workers): BUILD_BARRACK;
/// 4. an idle barracks and the resource: train `troop`;
/// 5. at least `attack_at` idle troops (or any, once the enemy has nothing but buildings):
///    ATTACK;
/// 6. at least `harass_at` range units (0: never): HIT_AND_RUN;
/// 7. otherwise START.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Expert {
    /// Workers to keep.
    pub workers: usize,
    /// Barracks to build.
    pub barracks: usize,
    /// The troop to train.
    pub troop: Kind,
    /// Idle troops that launch an attack on the base.
    pub attack_at: usize,
    /// Range units that start harassing; 0 never.
    pub harass_at: usize,
    /// Distance (cells) from my base or resource at which an enemy troop raises the alarm.
    pub alarm: f64,
    /// The answer to an alarm.
    pub respond: Action,
    /// Build the first barracks before further workers, as soon as it is affordable.
    pub barracks_first: bool,
    /// Ticks between decisions.
    pub frame_skip: u32,
}

impl Expert {
    /// The expert targeted at SIMPLE.
    pub fn anti_simple() -> Expert {
        Expert {
            workers: 3,
            barracks: 1,
            troop: Kind::Range,
            attack_at: 5,
            harass_at: 2,
            alarm: 4.0,
            respond: Action::Defend,
            barracks_first: false,
            frame_skip: AGENT_FRAME_SKIP,
        }
    }

    /// The expert targeted at HIT_N_RUN.
    pub fn anti_hit_n_run() -> Expert {
        Expert {
            workers: 2,
            barracks: 1,
            troop: Kind::Range,
            attack_at: 3,
            harass_at: 1,
            alarm: 4.0,
            respond: Action::AttackInRange,
            barracks_first: false,
            frame_skip: AGENT_FRAME_SKIP,
        }
    }

    /// The one action of player `me` now.
    pub fn choose(&self, g: &Game, me: u8) -> Action {
        let c = Census::of(g, me);
        let res = g.resource[me as usize];
        let idle = |k: Kind| {
            g.units
                .iter()
                .any(|u| u.owner == me && u.kind == k && u.order == Order::Idle)
        };
        let troops_free = g
            .units
            .iter()
            .any(|u| u.owner == me && u.kind.troop() && !u.order.is_attack());
        if troops_free && self.alarmed(g, me) {
            return self.respond;
        }
        let gatherer = g
            .units
            .iter()
            .any(|u| u.owner == me && matches!(u.order, Order::Gather { .. }));
        if self.barracks_first && c.barracks == 0 && res >= 200 && gatherer {
            return Action::BuildBarrack;
        }
        let first_saved = self.barracks_first && c.barracks == 0;
        if c.workers < self.workers && res >= 50 && idle(Kind::Base) && !first_saved {
            return Action::BuildWorker;
        }
        if c.workers >= self.workers.min(3) && c.barracks < self.barracks && res >= 200 {
            return Action::BuildBarrack;
        }
        let building_more =
            (c.barracks < self.barracks && c.workers >= self.workers.min(3)) || first_saved;
        if !building_more && res >= 100 && idle(Kind::Barracks) {
            return if self.troop == Kind::Range {
                Action::BuildRange
            } else {
                Action::BuildMelee
            };
        }
        let idle_troops = g
            .units
            .iter()
            .filter(|u| u.owner == me && u.kind.troop() && u.order == Order::Idle)
            .count();
        let enemy_left = c.enemy_melee + c.enemy_range + c.enemy_workers;
        if idle_troops > 0 && (idle_troops >= self.attack_at || enemy_left == 0) {
            return Action::Attack;
        }
        if self.harass_at > 0 && c.range >= self.harass_at {
            return Action::HitAndRun;
        }
        Action::Start
    }

    /// Whether an enemy troop stands within `alarm` of my base or resource, or an attacker of my
    /// economy lives.
    fn alarmed(&self, g: &Game, me: u8) -> bool {
        if !g.economy_attackers(me).is_empty() {
            return true;
        }
        let r2 = self.alarm * self.alarm;
        let homes: Vec<(f64, f64)> = [g.base_of(me), g.resource_of(me)]
            .into_iter()
            .flatten()
            .map(|i| (g.units[i].x, g.units[i].y))
            .collect();
        g.units
            .iter()
            .any(|u| u.owner != me && u.kind.troop() && homes.iter().any(|&(x, y)| u.d2(x, y) < r2))
    }
}

impl Player for Expert {
    fn decide(&mut self, g: &Game, me: u8) -> ActionSet {
        ActionSet::one(self.choose(g, me))
    }

    fn frame_skip(&self) -> u32 {
        self.frame_skip
    }
}

/// A player that learns nothing: one uniformly random action every 50 ticks (Table III's floor;
/// `Start` alone is [`Idle`]).
#[derive(Clone, Debug)]
pub struct RandomPlayer {
    rng: super::game::RtsRng,
}

impl RandomPlayer {
    /// A random player seeded `seed`.
    pub fn new(seed: u64) -> Self {
        use rand::SeedableRng;
        RandomPlayer {
            rng: super::game::RtsRng::seed_from_u64(seed),
        }
    }
}

impl Player for RandomPlayer {
    fn decide(&mut self, _: &Game, _: u8) -> ActionSet {
        use rand::Rng;
        let i = self.rng.random_range(0..super::rules::ACTIONS);
        ActionSet::one(Action::from_index(i).expect("in range"))
    }

    fn frame_skip(&self) -> u32 {
        AGENT_FRAME_SKIP
    }
}

/// A player that only ever plays START: its idle workers gather, nothing else happens.
#[derive(Clone, Copy, Debug, Default)]
pub struct Idle;

impl Player for Idle {
    fn decide(&mut self, _: &Game, _: u8) -> ActionSet {
        ActionSet::one(Action::Start)
    }

    fn frame_skip(&self) -> u32 {
        AGENT_FRAME_SKIP
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rts::ai::BuiltIn;
    use crate::rts::arena::run_match;

    fn rate(e: impl Player + Copy + 'static, b: BuiltIn, games: usize) -> f64 {
        run_match(
            &mut || Box::new(e) as Box<dyn Player>,
            &mut || Box::new(b) as Box<dyn Player>,
            games,
            11,
        )
        .unwrap()
        .win_rate
    }

    #[test]
    fn experts_take_one_action_every_fifty_ticks() {
        let g = Game::new(3);
        for e in [Expert::anti_simple(), Expert::anti_hit_n_run()] {
            let mut e = e;
            assert_eq!(e.frame_skip(), 50);
            let set = e.decide(&g, 0);
            assert_eq!(set.0.count_ones(), 1, "one action: {set:?}");
            assert_eq!(set, ActionSet::one(e.choose(&g, 0)));
        }
    }

    #[test]
    fn each_expert_beats_its_target_more_than_the_other_ai() {
        let n = 300;
        let (s_s, s_h) = (
            rate(Expert::anti_simple(), BuiltIn::Simple, n),
            rate(Expert::anti_simple(), BuiltIn::HitNRun, n),
        );
        let (h_s, h_h) = (
            rate(Expert::anti_hit_n_run(), BuiltIn::Simple, n),
            rate(Expert::anti_hit_n_run(), BuiltIn::HitNRun, n),
        );
        // measured on 1,000 games (README): 69.2 / 44.4 and 56.1 / 61.4
        assert!(
            s_s >= 0.64 && s_s >= s_h + 0.15,
            "anti-SIMPLE {s_s} / {s_h}"
        );
        assert!(h_h >= 0.57 && h_h > h_s, "anti-HIT_N_RUN {h_h} / {h_s}");
    }

    #[test]
    fn instruction_experts_beat_their_target_and_the_other_expert() {
        use crate::rts::ai::Script;
        let n = 300;
        let (a, h) = (Script::anti_simple(), Script::anti_hit_n_run());
        assert_eq!((a.frame_skip, h.frame_skip), (20, 20));
        let (a_s, a_h) = (rate(a, BuiltIn::Simple, n), rate(a, BuiltIn::HitNRun, n));
        let (h_s, h_h) = (rate(h, BuiltIn::Simple, n), rate(h, BuiltIn::HitNRun, n));
        // measured on 1,000 games of match seeds 1-5 (README): 86-89 / 42 and 68 / 72-75
        assert!(a_s >= 0.80, "anti-SIMPLE vs SIMPLE {a_s}");
        assert!(h_h >= 0.66, "anti-HIT_N_RUN vs HIT_N_RUN {h_h}");
        assert!(a_s >= h_s + 0.10, "SIMPLE's column: {a_s} against {h_s}");
        assert!(h_h >= a_h + 0.20, "HIT_N_RUN's column: {h_h} against {a_h}");
    }
}

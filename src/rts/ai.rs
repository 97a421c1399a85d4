//! Players: the built-in AIs SIMPLE and HIT_N_RUN (ELF `game_MC/rule_ai.h`), which see the enemy's
//! unit lists without fog and decide every 20 ticks, and the loop that plays a game between two
//! players.

use serde::{Deserialize, Serialize};

use super::fog::{visible_enemies, Fog};
use super::game::{Game, Outcome};
use super::rules::{apply, Action, ActionSet};
use super::units::{Kind, Order};

/// Ticks between two decisions of a built-in AI (ELF's default).
pub const AI_FRAME_SKIP: u32 = 20;
/// Ticks between two decisions of a learned agent (ELF's default).
pub const AGENT_FRAME_SKIP: u32 = 50;

/// Anything that decides for one side of a game.
pub trait Player {
    /// The decision of player `me` now.
    fn decide(&mut self, game: &Game, me: u8) -> ActionSet;
    /// Ticks between two decisions.
    fn frame_skip(&self) -> u32;
}

/// The built-in AIs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum BuiltIn {
    /// Builds melee units and attacks with five of them; defends what it sees.
    Simple,
    /// Builds range units and harasses with two or more.
    HitNRun,
}

/// What both built-in AIs count before deciding.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Census {
    /// My workers.
    pub workers: usize,
    /// My barracks, built or being built.
    pub barracks: usize,
    /// My melee units.
    pub melee: usize,
    /// My range units.
    pub range: usize,
    /// Enemy workers, melee and range units (no fog).
    pub enemy_workers: usize,
    /// Enemy melee units.
    pub enemy_melee: usize,
    /// Enemy range units.
    pub enemy_range: usize,
    /// Whether an enemy is visible or has attacked my economy and lives.
    pub threatened: bool,
}

impl Census {
    /// Count for player `me`.
    pub fn of(g: &Game, me: u8) -> Census {
        let mut c = Census::default();
        for u in &g.units {
            let mine = u.owner == me;
            match (mine, u.kind) {
                (true, Kind::Worker) => {
                    c.workers += 1;
                    if matches!(u.order, Order::Build { .. }) {
                        c.barracks += 1;
                    }
                }
                (true, Kind::Barracks) => c.barracks += 1,
                (true, Kind::Melee) => c.melee += 1,
                (true, Kind::Range) => c.range += 1,
                (false, Kind::Worker) => c.enemy_workers += 1,
                (false, Kind::Melee) => c.enemy_melee += 1,
                (false, Kind::Range) => c.enemy_range += 1,
                _ => {}
            }
        }
        let fog = Fog::of(g, me);
        let seen = visible_enemies(g, me, &fog).next().is_some();
        c.threatened = seen || !g.economy_attackers(me).is_empty();
        c
    }
}

impl BuiltIn {
    /// Parse `simple` or `hit-n-run`.
    pub fn parse(s: &str) -> Option<BuiltIn> {
        match s {
            "simple" => Some(BuiltIn::Simple),
            "hit-n-run" => Some(BuiltIn::HitNRun),
            _ => None,
        }
    }
}

impl Player for BuiltIn {
    /// ELF's `GetActSimpleState` / `GetActHitAndRunState`: each flag checks affordability on the
    /// resource as it stands (the rule layer then spends it in action order).
    fn decide(&mut self, g: &Game, me: u8) -> ActionSet {
        let c = Census::of(g, me);
        let mut set = ActionSet::default();
        let res = g.resource[me as usize];
        let affordable = |k: Kind| res >= k.stats().cost;
        if c.workers < 3 && affordable(Kind::Worker) {
            set.add(Action::BuildWorker);
        }
        if c.workers >= 3 && c.barracks == 0 && affordable(Kind::Barracks) {
            set.add(Action::BuildBarrack);
        }
        let built = g.count(me, Kind::Barracks);
        match self {
            BuiltIn::Simple => {
                if built >= 1 && affordable(Kind::Melee) {
                    set.add(Action::BuildMelee);
                }
                if c.melee >= 5 {
                    set.add(Action::Attack);
                }
                if c.threatened {
                    set.add(Action::AttackInRange);
                    set.add(Action::Defend);
                }
            }
            BuiltIn::HitNRun => {
                if built >= 1 && affordable(Kind::Range) {
                    set.add(Action::BuildRange);
                }
                if c.range >= 2 {
                    if c.enemy_melee + c.enemy_range + c.enemy_workers == 0 {
                        set.add(Action::Attack);
                    } else {
                        set.add(Action::HitAndRun);
                    }
                }
                if c.threatened {
                    set.add(Action::Defend);
                }
            }
        }
        set
    }

    fn frame_skip(&self) -> u32 {
        AI_FRAME_SKIP
    }
}

/// A scripted strategy that, like the built-in AIs, sets several of the 9 global actions at once
/// (the targeted experts, `expert::Expert`, take one action per decision, as a learned agent does).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Script {
    /// Workers to keep.
    pub workers: usize,
    /// Barracks to build.
    pub barracks: usize,
    /// The troop to train (melee or range).
    pub troop: Kind,
    /// Attack the enemy base once this many troops stand ready.
    pub attack_at: usize,
    /// Harass (HIT_AND_RUN) once this many range units stand ready; 0 never.
    pub harass_at: usize,
    /// Turn on what threatens the economy.
    pub defend: bool,
    /// Troops fight what they see.
    pub attack_in_range: bool,
    /// Ticks between two decisions.
    pub frame_skip: u32,
}

impl Script {
    /// The instruction expert targeted at SIMPLE (`examples/rts_instruction_search.rs`, match
    /// seed 23): three workers, range units that harass from three on, attack at five, and both
    /// answers to a threat.
    pub fn anti_simple() -> Script {
        Script {
            workers: 3,
            barracks: 1,
            troop: Kind::Range,
            attack_at: 5,
            harass_at: 3,
            defend: true,
            attack_in_range: true,
            frame_skip: AI_FRAME_SKIP,
        }
    }

    /// The instruction expert targeted at HIT_N_RUN (same search): two workers, range units that
    /// harass from the first one, attack at three, no answer to a threat.
    pub fn anti_hit_n_run() -> Script {
        Script {
            workers: 2,
            barracks: 1,
            troop: Kind::Range,
            attack_at: 3,
            harass_at: 1,
            defend: false,
            attack_in_range: false,
            frame_skip: AI_FRAME_SKIP,
        }
    }
}

impl Player for Script {
    fn decide(&mut self, g: &Game, me: u8) -> ActionSet {
        let c = Census::of(g, me);
        let mut set = ActionSet::default();
        let mut res = g.resource[me as usize];
        if c.workers < self.workers && res >= 50 {
            set.add(Action::BuildWorker);
            res -= 50;
        }
        if c.workers >= self.workers.min(3) && c.barracks < self.barracks && res >= 200 {
            set.add(Action::BuildBarrack);
            res -= 200;
        }
        // Troops wait while the resource is saved for a further barracks.
        let saving = c.barracks < self.barracks && c.workers >= self.workers.min(3);
        if c.barracks >= 1 && !saving && res >= 100 {
            set.add(if self.troop == Kind::Range {
                Action::BuildRange
            } else {
                Action::BuildMelee
            });
        }
        let troops = c.melee + c.range;
        let enemy_left = c.enemy_melee + c.enemy_range + c.enemy_workers;
        if troops >= self.attack_at || (troops > 0 && enemy_left == 0) {
            set.add(Action::Attack);
        } else if self.harass_at > 0 && c.range >= self.harass_at {
            set.add(Action::HitAndRun);
        }
        if c.threatened {
            if self.attack_in_range {
                set.add(Action::AttackInRange);
            }
            if self.defend {
                set.add(Action::Defend);
            }
        }
        set
    }

    fn frame_skip(&self) -> u32 {
        self.frame_skip
    }
}

/// Play `game` to its end between `players[0]` and `players[1]`; each decides on the ticks its
/// frame skip divides.
pub fn play(game: &mut Game, players: [&mut dyn Player; 2]) -> Outcome {
    let [a, b] = players;
    let mut ps: [&mut dyn Player; 2] = [a, b];
    while !game.done() {
        for (me, p) in ps.iter_mut().enumerate() {
            if game.tick % p.frame_skip() == 0 {
                let set = p.decide(game, me as u8);
                apply(game, me as u8, set);
            }
        }
        game.step();
    }
    game.outcome().expect("the loop ends when the game does")
}

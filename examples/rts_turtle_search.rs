//! A second family of one-action-per-decision strategies, searched after the targeted experts
//! (`rts_expert_search`) stayed short of 90%: never harass; train one troop type from one
//! barracks after `workers` workers; answer any enemy troop in sight with `respond`; attack the
//! base only with `attack_at` idle troops while the enemy has at most `enemy_troops` troops (or
//! nothing left but buildings). Every combination plays `N` games (default 100, seed 7) against
//! SIMPLE and HIT_N_RUN, deciding every 50 ticks (the agent's rate) and every 20 (the built-in
//! AIs'); the best eight per target are printed with both win rates.
//!
//! `cargo run --release --example rts_turtle_search -- 100` (about five minutes).

use triple_gail::rts::ai::Census;
use triple_gail::rts::arena::run_match;
use triple_gail::rts::fog::{visible_enemies, Fog};
use triple_gail::rts::units::Order;
use triple_gail::rts::{Action, ActionSet, BuiltIn, Game, Kind, Player};

#[derive(Clone, Copy, Debug)]
struct Turtle {
    workers: usize,
    troop: Kind,
    attack_at: usize,
    enemy_troops: usize,
    respond: Action,
    frame_skip: u32,
}

impl Turtle {
    fn choose(&self, g: &Game, me: u8) -> Action {
        let c = Census::of(g, me);
        let res = g.resource[me as usize];
        let mine = |f: &dyn Fn(&triple_gail::rts::units::Unit) -> bool| {
            g.units.iter().filter(|u| u.owner == me && f(u)).count()
        };
        let idle = |k: Kind| mine(&|u| u.kind == k && u.order == Order::Idle) > 0;
        let idle_troops = mine(&|u| u.kind.troop() && u.order == Order::Idle);
        let fog = Fog::of(g, me);
        if idle_troops > 0 && visible_enemies(g, me, &fog).any(|u| u.kind.troop()) {
            return self.respond;
        }
        let saving = c.workers >= 3 && c.barracks == 0;
        if c.workers < self.workers && res >= 50 && idle(Kind::Base) && !saving {
            return Action::BuildWorker;
        }
        if c.workers >= self.workers.min(3) && c.barracks == 0 && res >= 200 {
            return Action::BuildBarrack;
        }
        if res >= 100 && idle(Kind::Barracks) {
            return match self.troop {
                Kind::Range => Action::BuildRange,
                _ => Action::BuildMelee,
            };
        }
        let troops = c.enemy_melee + c.enemy_range;
        let ready = idle_troops >= self.attack_at && troops <= self.enemy_troops;
        if idle_troops > 0 && (ready || troops + c.enemy_workers == 0) {
            return Action::Attack;
        }
        if c.workers < self.workers && res >= 50 && idle(Kind::Base) {
            return Action::BuildWorker;
        }
        Action::Start
    }
}

impl Player for Turtle {
    fn decide(&mut self, g: &Game, me: u8) -> ActionSet {
        ActionSet::one(self.choose(g, me))
    }
    fn frame_skip(&self) -> u32 {
        self.frame_skip
    }
}

fn main() {
    let games: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("games: a number"))
        .unwrap_or(100);
    let mut rows = vec![];
    for frame_skip in [50, 20] {
        for troop in [Kind::Range, Kind::Melee] {
            for workers in [3, 4, 5, 6] {
                for attack_at in [2, 3, 4, 6, 8] {
                    for enemy_troops in [0, 1, 2, 9] {
                        for respond in [Action::AttackInRange, Action::Defend] {
                            let t = Turtle {
                                workers,
                                troop,
                                attack_at,
                                enemy_troops,
                                respond,
                                frame_skip,
                            };
                            let rate = |b: BuiltIn| {
                                run_match(
                                    &mut || Box::new(t) as Box<dyn Player>,
                                    &mut || Box::new(b) as Box<dyn Player>,
                                    games,
                                    7,
                                )
                                .expect("games >= 1")
                                .win_rate
                            };
                            rows.push((t, [rate(BuiltIn::Simple), rate(BuiltIn::HitNRun)]));
                        }
                    }
                }
            }
        }
    }
    for (i, name) in ["SIMPLE", "HIT_N_RUN"].into_iter().enumerate() {
        for fs in [50, 20] {
            rows.sort_by(|a, b| b.1[i].total_cmp(&a.1[i]));
            println!("best vs {name}, deciding every {fs} ticks (vs SIMPLE, vs HIT_N_RUN):");
            for (t, r) in rows.iter().filter(|r| r.0.frame_skip == fs).take(8) {
                println!("  {:.3} {:.3} {t:?}", r[0], r[1]);
            }
        }
    }
}

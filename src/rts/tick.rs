//! The tick (ELF `game_state.cc PostAct`): bullets move, every unit's order runs, then the tick's
//! damage, spawns and removals apply and the winner is checked.

use super::combat::{hit, move_bullets, run_attack};
use super::game::{Effect, Game};
use super::orders::{place, run, spawn_near};

impl Game {
    /// Advance one tick (the players' decisions for this tick must already be applied).
    pub fn step(&mut self) {
        if self.outcome.is_some() {
            return;
        }
        move_bullets(self);
        for i in 0..self.units.len() {
            if self.units[i].order.is_attack() {
                run_attack(self, i);
            } else {
                run(self, i);
            }
        }
        let effects = std::mem::take(&mut self.effects);
        for e in &effects {
            match *e {
                Effect::Damage { target, from, att } => hit(self, target, from, att),
                Effect::Spawn {
                    owner,
                    kind,
                    near,
                    refund,
                } => {
                    spawn_near(self, owner, kind, near, refund);
                }
                Effect::Place {
                    owner,
                    kind,
                    x,
                    y,
                    refund,
                } => {
                    place(self, owner, kind, x, y, refund);
                }
            }
        }
        self.effects = effects;
        self.effects.clear();
        self.units.retain(|u| u.hp > 0);
        self.tick += 1;
        self.check_end();
    }
}

//! The rule layer the 9 global actions act through, for learned agents and built-in AIs alike
//! (ELF `engine/rule_actor.cc`, `game_MC/mc_rule_actor.cc`). A decision is a set of actions; an
//! agent's is one action. Every decision also sends idle workers to gather, and when a player's
//! resource patch is gone all its units attack the enemy base and nothing else runs.

use serde::{Deserialize, Serialize};

use super::fog::{visible_enemies, Fog};
use super::game::Game;
use super::map::{barracks_site, MAP};
use super::units::{GatherPhase, Kind, Order};

/// The 9 global actions (ELF's `AIState`), in index order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Action {
    /// No-op (idle workers still gather).
    Start = 0,
    /// The idle base trains a worker.
    BuildWorker = 1,
    /// The first gathering worker builds barracks near the base.
    BuildBarrack = 2,
    /// The first idle barracks trains a melee unit.
    BuildMelee = 3,
    /// The first idle barracks trains a range unit.
    BuildRange = 4,
    /// Idle troops attack the enemy base.
    Attack = 5,
    /// Idle troops attack the first visible enemy.
    AttackInRange = 6,
    /// Range units harass, by the enemy's composition.
    HitAndRun = 7,
    /// Every unit not attacking turns on the nearest threat to the economy.
    Defend = 8,
}

/// Number of global actions.
pub const ACTIONS: usize = 9;

impl Action {
    /// All actions, in index order.
    pub const ALL: [Action; ACTIONS] = [
        Action::Start,
        Action::BuildWorker,
        Action::BuildBarrack,
        Action::BuildMelee,
        Action::BuildRange,
        Action::Attack,
        Action::AttackInRange,
        Action::HitAndRun,
        Action::Defend,
    ];

    /// The action of index `i`.
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }
}

/// A set of actions (bit i = action i).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ActionSet(pub u16);

impl ActionSet {
    /// The set of one action.
    pub fn one(a: Action) -> ActionSet {
        ActionSet(1 << a as u16)
    }
    /// Add an action.
    pub fn add(&mut self, a: Action) {
        self.0 |= 1 << a as u16;
    }
    /// Whether it holds `a`.
    pub fn has(&self, a: Action) -> bool {
        self.0 & (1 << a as u16) != 0
    }
}

/// Index of the first unit of `owner` matching `f`.
fn first(g: &Game, owner: u8, f: impl Fn(&super::units::Unit) -> bool) -> Option<usize> {
    g.units.iter().position(|u| u.owner == owner && f(u))
}

/// Apply `me`'s decision `set` to the game (before its tick runs).
pub fn apply(g: &mut Game, me: u8, set: ActionSet) {
    let enemy = 1 - me;
    let (Some(_), Some(enemy_base)) = (g.base_of(me), g.base_of(enemy)) else {
        return;
    };
    let enemy_base_id = g.units[enemy_base].id;
    let Some(res) = g.resource_of(me) else {
        for u in g
            .units
            .iter_mut()
            .filter(|u| u.owner == me && u.armed() && u.kind.mobile())
        {
            u.order = Order::Attack {
                target: enemy_base_id,
            };
        }
        return;
    };
    let resource_id = g.units[res].id;
    for u in g.units.iter_mut() {
        if u.owner == me && u.kind == Kind::Worker && u.order == Order::Idle {
            u.order = Order::Gather {
                resource: resource_id,
                phase: GatherPhase::ToResource,
            };
        }
    }
    let tick = g.tick;
    for a in Action::ALL.into_iter().filter(|&a| set.has(a)) {
        match a {
            Action::Start => {}
            Action::BuildWorker => train(g, me, Kind::Base, Kind::Worker, tick),
            Action::BuildBarrack => {
                let cost = Kind::Barracks.stats().cost;
                let worker = first(g, me, |u| {
                    u.kind == Kind::Worker && matches!(u.order, Order::Gather { .. })
                });
                let base = g.base_of(me).expect("checked above");
                let (bx, by) = g.units[base].cell();
                if let (true, Some(w), Some((x, y))) = (
                    g.resource[me as usize] >= cost,
                    worker,
                    barracks_site(&g.units, bx, by),
                ) {
                    g.units[w].order = Order::Build {
                        x,
                        y,
                        done_at: None,
                    };
                }
            }
            Action::BuildMelee => train(g, me, Kind::Barracks, Kind::Melee, tick),
            Action::BuildRange => train(g, me, Kind::Barracks, Kind::Range, tick),
            Action::Attack => {
                for u in idle_troops(g, me) {
                    g.units[u].order = Order::Attack {
                        target: enemy_base_id,
                    };
                }
            }
            Action::AttackInRange => {
                let fog = Fog::of(g, me);
                let seen = visible_enemies(g, me, &fog).next().map(|u| u.id);
                if let Some(t) = seen {
                    for u in idle_troops(g, me) {
                        g.units[u].order = Order::Attack { target: t };
                    }
                }
            }
            Action::HitAndRun => hit_and_run(g, me),
            Action::Defend => defend(g, me),
        }
    }
}

/// The first idle `builder` of `me` trains `what`, paying now, if affordable.
fn train(g: &mut Game, me: u8, builder: Kind, what: Kind, tick: u32) {
    let cost = what.stats().cost;
    if g.resource[me as usize] < cost {
        return;
    }
    if let Some(b) = first(g, me, |u| u.kind == builder && u.order == Order::Idle) {
        g.resource[me as usize] -= cost;
        let t = g.units[b].kind.stats().build_cd;
        g.units[b].order = Order::Train {
            kind: what,
            done_at: tick + t,
        };
    }
}

fn idle_troops(g: &Game, me: u8) -> Vec<usize> {
    (0..g.units.len())
        .filter(|&i| {
            let u = &g.units[i];
            u.owner == me && u.kind.troop() && u.order == Order::Idle
        })
        .collect()
}

/// The HIT_AND_RUN action: against enemy range units, idle troops attack the first of them;
/// otherwise each range unit harasses the enemy melee units, or the workers when the enemy has
/// no troops.
fn hit_and_run(g: &mut Game, me: u8) {
    let enemy = 1 - me;
    let of = |k: Kind| -> Vec<usize> {
        (0..g.units.len())
            .filter(|&i| g.units[i].owner == enemy && g.units[i].kind == k)
            .collect()
    };
    let (ranges, melees, workers) = (of(Kind::Range), of(Kind::Melee), of(Kind::Worker));
    if let Some(&r) = ranges.first() {
        let t = g.units[r].id;
        for u in idle_troops(g, me) {
            g.units[u].order = Order::Attack { target: t };
        }
        return;
    }
    let targets = if !melees.is_empty() { melees } else { workers };
    if targets.is_empty() {
        return;
    }
    let mine: Vec<usize> = (0..g.units.len())
        .filter(|&i| g.units[i].owner == me && g.units[i].kind == Kind::Range)
        .collect();
    for i in mine {
        let (ux, uy) = (g.units[i].x, g.units[i].y);
        let (t, d2) = targets
            .iter()
            .map(|&t| (t, g.units[t].d2(ux, uy)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("non-empty");
        let tid = g.units[t].id;
        if d2 > 6.0 {
            g.units[i].order = Order::Attack { target: tid };
        } else if d2 < 4.0 {
            g.units[i].order = match retreat_cell(g, &targets, ux, uy) {
                Some((x, y)) => Order::Move {
                    x: x as f64,
                    y: y as f64,
                },
                None => Order::Attack { target: tid },
            };
        }
    }
}

/// The cell nearest `(ux, uy)` among those exactly 10 steps (4-neighbour, on the open map:
/// Manhattan distance) from the nearest of `targets`.
fn retreat_cell(g: &Game, targets: &[usize], ux: f64, uy: f64) -> Option<(i32, i32)> {
    let cells: Vec<(i32, i32)> = targets.iter().map(|&t| g.units[t].cell()).collect();
    let mut best: Option<((i32, i32), f64)> = None;
    for y in 0..MAP {
        for x in 0..MAP {
            let d = cells
                .iter()
                .map(|&(cx, cy)| (cx - x).abs() + (cy - y).abs())
                .min()
                .unwrap_or(0);
            if d != 10 {
                continue;
            }
            let e = (x as f64 - ux).powi(2) + (y as f64 - uy).powi(2);
            if best.is_none_or(|(_, b)| e < b) {
                best = Some(((x, y), e));
            }
        }
    }
    best.map(|(c, _)| c)
}

/// DEFEND: the threat is, by rising priority, an enemy within d^2 < 6 of my resource, one within
/// d^2 < 4 of my base, the last attacker of my economy; every armed mobile unit of mine without
/// an attack order attacks it.
fn defend(g: &mut Game, me: u8) {
    let enemy_near = |g: &Game, at: Option<usize>, lim: f64| -> Option<u32> {
        let at = at?;
        let (x, y) = (g.units[at].x, g.units[at].y);
        g.units
            .iter()
            .find(|u| u.owner != me && u.kind != Kind::Resource && u.d2(x, y) < lim)
            .map(|u| u.id)
    };
    let mut target = enemy_near(g, g.resource_of(me), 6.0);
    if let Some(t) = enemy_near(g, g.base_of(me), 4.0) {
        target = Some(t);
    }
    if let Some(t) = g.economy_attacker[me as usize].filter(|&t| g.index_of(t).is_some()) {
        target = Some(t);
    }
    let Some(t) = target else {
        return;
    };
    for u in g.units.iter_mut() {
        if u.owner == me && u.armed() && u.kind.mobile() && !u.order.is_attack() {
            u.order = Order::Attack { target: t };
        }
    }
}

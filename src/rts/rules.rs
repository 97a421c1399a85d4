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

    /// ELF's name of the action (`START`, `BUILD_WORKER`, ...).
    pub fn name(self) -> &'static str {
        [
            "START",
            "BUILD_WORKER",
            "BUILD_BARRACK",
            "BUILD_MELEE",
            "BUILD_RANGE",
            "ATTACK",
            "ATTACK_IN_RANGE",
            "HIT_AND_RUN",
            "DEFEND",
        ][self as usize]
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
    /// The set of a learned policy's action vector (length [`ACTIONS`]): every entry above 0.5,
    /// so a one-hot vector is one action and a 0/1 flag vector its flags.
    pub fn from_vector(v: &[f32]) -> ActionSet {
        let mut set = ActionSet::default();
        for (i, &x) in v.iter().take(ACTIONS).enumerate() {
            if x > 0.5 {
                set.0 |= 1 << i;
            }
        }
        set
    }
    /// The set as a 0/1 vector of [`ACTIONS`] flags.
    pub fn to_vector(self) -> [f32; ACTIONS] {
        std::array::from_fn(|i| f32::from(u8::from(self.0 & (1 << i) != 0)))
    }
}

/// One decision's commands, collected as ELF's rule actor does (`rule_actor.cc`): every check
/// of a unit's order ("idle", "gathering", "not attacking") reads the orders as they were before
/// the decision, each command goes into a per-unit slot that a later action of the same decision
/// overwrites, and an attack on the unit's current target is not re-issued. Nothing changes
/// until `send`.
struct Plan {
    me: u8,
    /// The orders before the decision.
    before: Vec<Order>,
    /// The command of each unit, if any.
    slot: Vec<Option<Order>>,
    /// The resource as the decision spends it (ELF's `Preload::_resource`).
    res: i32,
}

impl Plan {
    fn new(g: &Game, me: u8) -> Plan {
        Plan {
            me,
            before: g.units.iter().map(|u| u.order).collect(),
            slot: vec![None; g.units.len()],
            res: g.resource[me as usize],
        }
    }

    fn idle(&self, i: usize) -> bool {
        self.before[i] == Order::Idle
    }

    /// ELF's `store_cmd`.
    fn store(&mut self, i: usize, o: Order) {
        if let (Order::Attack { target: a }, Order::Attack { target: b }) = (self.before[i], o) {
            if a == b {
                return;
            }
        }
        self.slot[i] = Some(o);
    }

    /// ELF's `batch_store_cmds` for an attack: units without an order, or (preemptive) without
    /// an attack order.
    fn batch(&mut self, units: &[usize], o: Order, preemptive: bool) {
        for &i in units {
            if self.idle(i) || (preemptive && !self.before[i].is_attack()) {
                self.store(i, o);
            }
        }
    }

    /// Send the commands (ELF's `RTSAction::Send`): a unit takes only the orders its type allows,
    /// and a busy building takes none. Training pays its cost now, or is dropped if the
    /// resource no longer covers it.
    fn send(self, g: &mut Game) {
        for (i, o) in self.slot.into_iter().enumerate() {
            let Some(o) = o else { continue };
            let kind = g.units[i].kind;
            let allowed = match o {
                Order::Idle => false,
                Order::Attack { .. } | Order::Move { .. } => kind.mobile() && g.units[i].armed(),
                Order::Gather { .. } | Order::Build { .. } => kind == Kind::Worker,
                Order::Train { kind: what, .. } => super::units::can_build(kind, what),
            };
            let busy_building = !kind.mobile() && self.before[i] != Order::Idle;
            if !allowed || busy_building {
                continue;
            }
            if let Order::Train { kind: what, .. } = o {
                let cost = what.stats().cost;
                if g.resource[self.me as usize] < cost {
                    continue;
                }
                g.resource[self.me as usize] -= cost;
            }
            g.units[i].order = o;
        }
    }
}

/// Indices of `owner`'s units matching `f`, in id order.
fn all(g: &Game, owner: u8, f: impl Fn(&super::units::Unit) -> bool) -> Vec<usize> {
    (0..g.units.len())
        .filter(|&i| g.units[i].owner == owner && f(&g.units[i]))
        .collect()
}

/// Index of the first unit of `owner` matching `f`.
fn first(g: &Game, owner: u8, f: impl Fn(&super::units::Unit) -> bool) -> Option<usize> {
    g.units.iter().position(|u| u.owner == owner && f(u))
}

/// Apply `me`'s decision `set` to the game (before its tick runs), as ELF's
/// `MCRuleActor::ActByState` does: the actions are taken in index order into one plan of
/// commands, one slot per unit, so a later action overrides an earlier one for the same unit
/// (DEFEND last of all); checks read the orders from before the decision.
pub fn apply(g: &mut Game, me: u8, set: ActionSet) {
    let enemy = 1 - me;
    let (Some(base), Some(enemy_base)) = (g.base_of(me), g.base_of(enemy)) else {
        return;
    };
    let enemy_base_id = g.units[enemy_base].id;
    let mut plan = Plan::new(g, me);
    let Some(res) = g.resource_of(me) else {
        // The resource is gone: everyone attacks the enemy base, nothing else runs.
        let everyone = all(g, me, |_| true);
        plan.batch(
            &everyone,
            Order::Attack {
                target: enemy_base_id,
            },
            true,
        );
        plan.send(g);
        return;
    };
    let resource_id = g.units[res].id;
    let tick = g.tick;
    let of_kind = |g: &Game, owner: u8, k: Kind| all(g, owner, |u| u.kind == k);
    let (melee, range) = (of_kind(g, me, Kind::Melee), of_kind(g, me, Kind::Range));
    if set.has(Action::BuildWorker) && plan.idle(base) && plan.res >= Kind::Worker.stats().cost {
        plan.res -= Kind::Worker.stats().cost;
        plan.store(base, train_order(g, base, Kind::Worker, tick));
    }
    for w in of_kind(g, me, Kind::Worker) {
        if plan.idle(w) {
            plan.store(
                w,
                Order::Gather {
                    resource: resource_id,
                    phase: GatherPhase::ToResource,
                },
            );
        }
    }
    if set.has(Action::BuildBarrack) && plan.res >= Kind::Barracks.stats().cost {
        let worker = first(g, me, |u| {
            u.kind == Kind::Worker && matches!(u.order, Order::Gather { .. })
        });
        let (bx, by) = g.units[base].cell();
        if let (Some(w), Some((x, y))) = (worker, barracks_site(&g.units, bx, by)) {
            plan.store(
                w,
                Order::Build {
                    x,
                    y,
                    done_at: None,
                },
            );
            plan.res -= Kind::Barracks.stats().cost;
        }
    }
    for (a, troop) in [
        (Action::BuildMelee, Kind::Melee),
        (Action::BuildRange, Kind::Range),
    ] {
        if set.has(a) && plan.res >= troop.stats().cost {
            let idle_barracks = (0..g.units.len()).find(|&i| {
                g.units[i].owner == me && g.units[i].kind == Kind::Barracks && plan.idle(i)
            });
            if let Some(b) = idle_barracks {
                plan.store(b, train_order(g, b, troop, tick));
                plan.res -= troop.stats().cost;
            }
        }
    }
    if set.has(Action::Attack) {
        let o = Order::Attack {
            target: enemy_base_id,
        };
        plan.batch(&melee, o, false);
        plan.batch(&range, o, false);
    }
    if set.has(Action::HitAndRun) {
        hit_and_run(g, &mut plan, &melee, &range);
    }
    // the visible enemies, which only these two actions read
    let in_range: Vec<usize> = if set.has(Action::AttackInRange) || set.has(Action::Defend) {
        let fog = Fog::of(g, me);
        visible_enemies(g, me, &fog)
            .map(|u| g.index_of(u.id).expect("a listed unit"))
            .collect()
    } else {
        Vec::new()
    };
    if set.has(Action::AttackInRange) {
        if let Some(&t) = in_range.first() {
            let o = Order::Attack {
                target: g.units[t].id,
            };
            plan.batch(&melee, o, false);
            plan.batch(&range, o, false);
        }
    }
    if set.has(Action::Defend) {
        let everyone = all(g, me, |_| true);
        let near = |at: usize, lim: f64| -> Option<u32> {
            let (x, y) = (g.units[at].x, g.units[at].y);
            let mut best: Option<(u32, f64)> = None;
            for &e in &in_range {
                let d2 = g.units[e].d2(x, y);
                if d2 < best.map_or(lim, |b| b.1) {
                    best = Some((g.units[e].id, d2));
                }
            }
            best.map(|b| b.0)
        };
        let threats = [
            near(res, 6.0),
            near(base, 4.0),
            g.economy_attackers(me).first().copied(),
        ];
        for t in threats.into_iter().flatten() {
            plan.batch(&everyone, Order::Attack { target: t }, true);
        }
    }
    plan.send(g);
}

/// The order for builder `b` to train `what` (paid when the plan is sent).
fn train_order(g: &Game, b: usize, what: Kind, tick: u32) -> Order {
    Order::Train {
        kind: what,
        done_at: tick + g.units[b].kind.stats().build_cd,
    }
}

/// HIT_AND_RUN (ELF `ActByState` and `RuleActor::hit_and_run`), by the enemy's composition, the
/// three cases in turn: against workers alone, each range unit harasses the workers; against
/// melee units, each range unit harasses them; and troops without an order attack the first
/// enemy range unit.
fn hit_and_run(g: &Game, plan: &mut Plan, melee: &[usize], range: &[usize]) {
    let enemy = 1 - plan.me;
    let of = |k: Kind| all(g, enemy, |u| u.kind == k);
    let (e_range, e_melee, e_workers) = (of(Kind::Range), of(Kind::Melee), of(Kind::Worker));
    if e_melee.is_empty() && e_range.is_empty() && !e_workers.is_empty() {
        for &i in range {
            harass(g, plan, i, &e_workers);
        }
    }
    if !e_melee.is_empty() {
        for &i in range {
            harass(g, plan, i, &e_melee);
        }
    }
    if let Some(&r) = e_range.first() {
        let o = Order::Attack {
            target: g.units[r].id,
        };
        plan.batch(melee, o, false);
        plan.batch(range, o, false);
    }
}

/// One range unit's hit and run: find the nearest target; farther than d^2 = 6, attack it;
/// nearer than d^2 = 4, step back to a cell 10 steps from the targets (or attack if none).
fn harass(g: &Game, plan: &mut Plan, i: usize, targets: &[usize]) {
    let (ux, uy) = (g.units[i].x, g.units[i].y);
    let mut best: Option<(usize, f64)> = None;
    for &t in targets {
        let d2 = g.units[t].d2(ux, uy);
        if best.is_none_or(|b| d2 < b.1) {
            best = Some((t, d2));
        }
    }
    let Some((t, d2)) = best else { return };
    let tid = g.units[t].id;
    if d2 > 6.0 {
        plan.store(i, Order::Attack { target: tid });
    }
    if d2 < 4.0 {
        let o = match retreat_cell(g, targets, ux, uy) {
            Some((x, y)) => Order::Move {
                x: x as f64,
                y: y as f64,
            },
            None => Order::Attack { target: tid },
        };
        plan.store(i, o);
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

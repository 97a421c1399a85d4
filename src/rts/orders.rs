//! Unit orders and how they run each tick: moving (a straight step, or a 90 degree sidestep when
//! blocked), gathering and building (ELF `engine/cmd.cc`, `cmd_specific.cc`). Attacks are in
//! the `combat` module.

use super::game::{Effect, Game};
use super::map::{clear, on_map, spawn_cell, MAP};
use super::units::{GatherPhase, Kind, Order};

/// Resource a worker takes per trip.
pub const GATHER_AMOUNT: i32 = 5;

/// Move unit `i` one step toward `(tx, ty)`. A step that would collide tries the two
/// perpendicular directions; if both are blocked the unit waits. Returns whether it moved.
pub fn step_toward(g: &mut Game, i: usize, tx: f64, ty: f64) -> bool {
    let u = &g.units[i];
    let speed = u.kind.stats().speed;
    let (dx, dy) = (tx - u.x, ty - u.y);
    let d = (dx * dx + dy * dy).sqrt();
    if d < 1e-9 || speed == 0.0 {
        return false;
    }
    let s = speed.min(d);
    let (ux, uy) = (dx / d * s, dy / d * s);
    let id = u.id;
    for (mx, my) in [(ux, uy), (-uy, ux), (uy, -ux)] {
        let (nx, ny) = (u.x + mx, u.y + my);
        let inside =
            (0.0..=(MAP - 1) as f64).contains(&nx) && (0.0..=(MAP - 1) as f64).contains(&ny);
        if inside && clear(&g.units, nx, ny, Some(id)) {
            let u = &mut g.units[i];
            u.x = nx;
            u.y = ny;
            return true;
        }
    }
    g.failed_moves += 1;
    false
}

/// Run the non-combat order of unit `i` for one tick.
pub fn run(g: &mut Game, i: usize) {
    let tick = g.tick;
    match g.units[i].order {
        Order::Idle | Order::Attack { .. } => {}
        Order::Move { x, y } => {
            if g.units[i].d2(x, y) < 1e-6 || !step_toward(g, i, x, y) && g.units[i].d2(x, y) < 0.25
            {
                g.units[i].order = Order::Idle;
            }
        }
        Order::Gather { resource, phase } => gather(g, i, resource, phase),
        Order::Train { kind, done_at } => {
            if tick >= done_at {
                let u = &g.units[i];
                g.effects.push(Effect::Spawn {
                    owner: u.owner,
                    kind,
                    near: u.cell(),
                    refund: kind.stats().cost,
                });
                g.units[i].order = Order::Idle;
            }
        }
        Order::Build { x, y, done_at } => {
            let (fx, fy) = (x as f64, y as f64);
            match done_at {
                None => {
                    if g.units[i].d2(fx, fy) <= 1.0 {
                        let cost = Kind::Barracks.stats().cost;
                        let owner = g.units[i].owner as usize;
                        if g.resource[owner] >= cost {
                            g.resource[owner] -= cost;
                            let build = g.units[i].kind.stats().build_cd;
                            g.units[i].order = Order::Build {
                                x,
                                y,
                                done_at: Some(tick + build),
                            };
                        } else {
                            g.units[i].order = Order::Idle;
                        }
                    } else {
                        step_toward(g, i, fx, fy);
                    }
                }
                Some(t) if tick >= t => {
                    let owner = g.units[i].owner;
                    g.effects.push(Effect::Place {
                        owner,
                        kind: Kind::Barracks,
                        x,
                        y,
                        refund: Kind::Barracks.stats().cost,
                    });
                    g.units[i].order = Order::Idle;
                }
                Some(_) => {}
            }
        }
    }
}

fn gather(g: &mut Game, i: usize, resource: u32, phase: GatherPhase) {
    let tick = g.tick;
    let owner = g.units[i].owner;
    let r = g.index_of(resource);
    match (phase, r) {
        (GatherPhase::ToResource, Some(r)) => {
            let (rx, ry) = (g.units[r].x, g.units[r].y);
            if g.units[i].d2(rx, ry) < 1.0 {
                let cd = g.units[i].kind.stats().gather_cd;
                g.units[i].order = Order::Gather {
                    resource,
                    phase: GatherPhase::Harvest(tick + cd),
                };
            } else {
                step_toward(g, i, rx, ry);
            }
        }
        (GatherPhase::Harvest(t), Some(r)) => {
            if tick >= t {
                let take = GATHER_AMOUNT.min(g.units[r].hp);
                g.units[r].hp -= take;
                g.units[i].order = Order::Gather {
                    resource,
                    phase: GatherPhase::ToBase(take),
                };
            }
        }
        (GatherPhase::ToBase(carrying), _) => {
            let Some(b) = g.base_of(owner) else {
                g.units[i].order = Order::Idle;
                return;
            };
            let (bx, by) = (g.units[b].x, g.units[b].y);
            if g.units[i].d2(bx, by) < 1.0 {
                g.resource[owner as usize] += carrying;
                g.units[i].order = if r.is_some() {
                    Order::Gather {
                        resource,
                        phase: GatherPhase::ToResource,
                    }
                } else {
                    Order::Idle
                };
            } else {
                step_toward(g, i, bx, by);
            }
        }
        // The resource is gone.
        (_, None) => g.units[i].order = Order::Idle,
    }
}

/// Place a new unit of `kind` next to cell `near` for `owner`, or refund its cost when there is
/// no free cell; `true` if placed.
pub fn spawn_near(g: &mut Game, owner: u8, kind: Kind, near: (i32, i32), refund: i32) -> bool {
    match spawn_cell(&g.units, near.0, near.1) {
        Some((x, y)) => {
            g.add_unit(owner, kind, x as f64, y as f64);
            true
        }
        None => {
            g.resource[owner as usize] += refund;
            false
        }
    }
}

/// Place a building on its site, or refund its cost if the site is taken at completion.
pub fn place(g: &mut Game, owner: u8, kind: Kind, x: i32, y: i32, refund: i32) -> bool {
    let free = on_map(x, y) && clear(&g.units, x as f64, y as f64, None);
    if free {
        g.add_unit(owner, kind, x as f64, y as f64);
    } else {
        g.resource[owner as usize] += refund;
    }
    free
}

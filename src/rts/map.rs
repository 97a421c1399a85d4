//! The 20x20 open map: cells, free-cell searches, and the mirrored random start of a game
//! (ELF `engine/map.cc`, `game_MC/cmd_specific.cc CmdGenerateUnit`).

use rand::Rng;

use super::units::{Kind, Unit};

/// Width and height of the map (cells).
pub const MAP: i32 = 20;
/// Two units collide when their centres are closer than this (disks of radius 0.25).
pub const COLLISION_DIST: f64 = 0.5;
/// Resource each player starts with.
pub const START_RESOURCE: i32 = 200;

/// Whether cell `(x, y)` is on the map.
pub fn on_map(x: i32, y: i32) -> bool {
    (0..MAP).contains(&x) && (0..MAP).contains(&y)
}

/// Whether any unit stands on cell `(x, y)` (by the map's `int(x + 0.5)` cell rule).
pub fn occupied(units: &[Unit], x: i32, y: i32) -> bool {
    units.iter().any(|u| u.cell() == (x, y))
}

/// Whether a unit could stand at `(x, y)` without colliding with any unit but `except`.
pub fn clear(units: &[Unit], x: f64, y: f64, except: Option<u32>) -> bool {
    let lim = COLLISION_DIST * COLLISION_DIST;
    units
        .iter()
        .all(|u| Some(u.id) == except || u.d2(x, y) >= lim)
}

/// The first free neighbour of cell `(cx, cy)` where a trained unit appears: left, right, up,
/// down, the diagonals, then the same at distance 2 (ELF `CmdCreate`).
pub fn spawn_cell(units: &[Unit], cx: i32, cy: i32) -> Option<(i32, i32)> {
    const N1: [(i32, i32); 8] = [
        (-1, 0),
        (1, 0),
        (0, -1),
        (0, 1),
        (-1, -1),
        (1, -1),
        (-1, 1),
        (1, 1),
    ];
    [1, 2]
        .iter()
        .flat_map(|&k| N1.iter().map(move |&(dx, dy)| (cx + k * dx, cy + k * dy)))
        .find(|&(x, y)| {
            on_map(x, y) && !occupied(units, x, y) && clear(units, x as f64, y as f64, None)
        })
}

/// The barracks site near a base at cell `(bx, by)`: the first free cell of the 7x7 square
/// around it that is at least 2 cells from the map's edge, scanned as ELF's
/// `FindEmptyPlaceNearby` does: x outer and y inner, each from the side facing the map's centre
/// to the side away from it, so the barracks usually lands at the base's corner facing the
/// centre.
pub fn barracks_site(units: &[Unit], bx: i32, by: i32) -> Option<(i32, i32)> {
    // the direction away from the centre: the scan's offsets run from -3 of it to +3
    let away = |c: i32| if c < MAP / 2 { -1 } else { 1 };
    let (sx, sy) = (away(bx), away(by));
    for dx in (-3..=3).map(|k| k * sx) {
        for dy in (-3..=3).map(|k| k * sy) {
            let (x, y) = (bx + dx, by + dy);
            let inner = (2..MAP - 2).contains(&x) && (2..MAP - 2).contains(&y);
            if inner && !occupied(units, x, y) && clear(units, x as f64, y as f64, None) {
                return Some((x, y));
            }
        }
    }
    None
}

/// One unit of a game's starting layout (before ids are given).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Owner.
    pub owner: u8,
    /// Type.
    pub kind: Kind,
    /// Cell.
    pub x: i32,
    /// Cell.
    pub y: i32,
}

/// The starting layout: per player a base at `int(rand(20) / 3 + 40 i / 3)` on each axis, its
/// resource within 4 cells of it, and extra units tried near `rand(6) + 10 i + 2` (a worker three
/// times with p = 0.5, barracks with p = 0.2, melee and range with p = 0.5 each); then two coin
/// flips mirror x and y for every unit. A unit whose cell is taken is skipped, as in ELF.
pub fn starting_layout(rng: &mut impl Rng) -> Vec<Placement> {
    let mut out: Vec<Placement> = Vec::new();
    let taken = |out: &[Placement], x: i32, y: i32| out.iter().any(|p| p.x == x && p.y == y);
    for owner in 0..2u8 {
        let i = owner as i32;
        let bx = rng.random_range(0..MAP) / 3 + i * 40 / 3;
        let by = rng.random_range(0..MAP) / 3 + i * 40 / 3;
        out.push(Placement {
            owner,
            kind: Kind::Base,
            x: bx,
            y: by,
        });
        // The resource: a random nearby free cell that is not the base's.
        loop {
            let rx = bx + rng.random_range(0..9) - 4;
            let ry = by + rng.random_range(0..9) - 4;
            if on_map(rx, ry) && !taken(&out, rx, ry) {
                out.push(Placement {
                    owner,
                    kind: Kind::Resource,
                    x: rx,
                    y: ry,
                });
                break;
            }
        }
        let mut extra = |kind: Kind, p: f64, out: &mut Vec<Placement>| {
            let x = rng.random_range(0..6) + 10 * i + 2;
            let y = rng.random_range(0..6) + 10 * i + 2;
            if rng.random_bool(p) && !taken(out, x, y) {
                out.push(Placement { owner, kind, x, y });
            }
        };
        for _ in 0..3 {
            extra(Kind::Worker, 0.5, &mut out);
        }
        extra(Kind::Barracks, 0.2, &mut out);
        extra(Kind::Melee, 0.5, &mut out);
        extra(Kind::Range, 0.5, &mut out);
    }
    let (fx, fy) = (rng.random_bool(0.5), rng.random_bool(0.5));
    for p in &mut out {
        if fx {
            p.x = MAP - 1 - p.x;
        }
        if fy {
            p.y = MAP - 1 - p.y;
        }
    }
    out
}

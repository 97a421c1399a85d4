//! The observation (ELF `game_MC/state_feature.cc`, feature type ORIGINAL): 22 planes of 20x20
//! cells, indexed `(c * 20 + y) * 20 + x`, each a per-cell mean over the units the player sees
//! through the fog, a unit in cell `(int(x), int(y))`:
//! - 0-5: presence of each unit type (resource, worker, melee, range, barracks, base);
//! - 6: affiliation, the mean of 1 for own units and 2 for enemy units;
//! - 7: mean hp / max hp;
//! - 8-16: base hp, time decay and age bins, which ELF leaves at 0 under ORIGINAL (kept, zero);
//! - 17-21: the player's resource as a one-hot whole plane, slot `min(resource / 50, 4)`.
//!
//! [`compact`] is the reduction the learning task uses: the eight informative planes 2x2
//! average-pooled, and the resource slot and amount as numbers; [`agent_state`] follows it with
//! the player's own unit counts ([`own_counts`], which pooling blurs) and its [`Memory`] of the
//! game.

use super::fog::Fog;
use super::game::Game;
use super::map::MAP;
use super::memory::{Memory, MEMORY_SIZE};
use super::units::{Kind, Order, KINDS};

/// Planes of the observation.
pub const PLANES: usize = 22;
/// Cells per plane.
pub const CELLS: usize = (MAP * MAP) as usize;
/// Length of an observation.
pub const OBS_SIZE: usize = PLANES * CELLS;
/// Informative spatial planes (types, affiliation, hp).
pub const SPATIAL: usize = KINDS + 2;
/// Side of a pooled plane.
pub const POOLED: usize = MAP as usize / 2;
/// Length of a [`compact`] state: pooled planes, five resource slots, resource / 1000.
pub const COMPACT_SIZE: usize = SPATIAL * POOLED * POOLED + 6;

/// Length of [`own_counts`].
pub const OWN_SIZE: usize = 4;
/// Length of the current frame's part of an [`agent_state`]: the compact observation and the
/// own unit counts.
pub const FRAME_SIZE: usize = COMPACT_SIZE + OWN_SIZE;
/// Length of an [`agent_state`]: the current frame, then the memory.
pub const STATE_SIZE: usize = FRAME_SIZE + MEMORY_SIZE;

/// Player `me`'s own units, which it always sees: workers / 5, barracks built or being built /
/// 2, melee / 5 and range / 5.
pub fn own_counts(g: &Game, me: u8) -> [f32; OWN_SIZE] {
    let mut n = [0u32; OWN_SIZE];
    for u in g.units.iter().filter(|u| u.owner == me) {
        match u.kind {
            Kind::Worker => {
                n[0] += 1;
                n[1] += u32::from(matches!(u.order, Order::Build { .. }));
            }
            Kind::Barracks => n[1] += 1,
            Kind::Melee => n[2] += 1,
            Kind::Range => n[3] += 1,
            _ => {}
        }
    }
    [
        n[0] as f32 / 5.0,
        n[1] as f32 / 2.0,
        n[2] as f32 / 5.0,
        n[3] as f32 / 5.0,
    ]
}

/// The learning task's state at a decision of player `me`: records the decision in `memory`
/// (once per decision, from tick 0 of the game on), then returns the [`compact`] observation,
/// the [`own_counts`] and the memory's features (length [`STATE_SIZE`]).
pub fn agent_state(memory: &mut Memory, g: &Game, me: u8) -> Vec<f32> {
    memory.observe(g, me);
    let mut s = compact(&observe(g, me), g.resource[me as usize]);
    s.extend_from_slice(&own_counts(g, me));
    s.extend_from_slice(&memory.features());
    s
}

/// The 22-plane observation of player `me` (length [`OBS_SIZE`]).
pub fn observe(g: &Game, me: u8) -> Vec<f32> {
    let mut out = vec![0.0f32; OBS_SIZE];
    let fog = Fog::of(g, me);
    let mut count = [0u32; CELLS];
    let at = |c: usize, cell: usize| c * CELLS + cell;
    for u in &g.units {
        let (x, y) = (u.x as i32, u.y as i32);
        let own = u.owner == me;
        if !(0..MAP).contains(&x) || !(0..MAP).contains(&y) || (!own && !fog.sees(x, y)) {
            continue;
        }
        let cell = (y * MAP + x) as usize;
        count[cell] += 1;
        out[at(u.kind as usize, cell)] += 1.0;
        out[at(6, cell)] += if own { 1.0 } else { 2.0 };
        out[at(7, cell)] += u.hp as f32 / u.kind.stats().hp as f32;
    }
    for (cell, &n) in count.iter().enumerate().filter(|(_, &n)| n > 1) {
        for c in 0..SPATIAL {
            out[at(c, cell)] /= n as f32;
        }
    }
    let slot = (g.resource[me as usize].max(0) / 50).min(4) as usize;
    out[at(17 + slot, 0)..at(18 + slot, 0)].fill(1.0);
    out
}

/// The learning task's state from an observation: planes 0-7 average-pooled 2x2 (10x10 each),
/// then the resource slot one-hot (5) and `resource / 1000` (length [`COMPACT_SIZE`]).
pub fn compact(obs: &[f32], resource: i32) -> Vec<f32> {
    debug_assert_eq!(obs.len(), OBS_SIZE);
    let side = MAP as usize;
    let mut out = Vec::with_capacity(COMPACT_SIZE);
    for c in 0..SPATIAL {
        for py in 0..POOLED {
            for px in 0..POOLED {
                let mut s = 0.0;
                for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    s += obs[c * CELLS + (2 * py + dy) * side + 2 * px + dx];
                }
                out.push(s / 4.0);
            }
        }
    }
    for slot in 0..5 {
        out.push(obs[(17 + slot) * CELLS]);
    }
    out.push(resource.max(0) as f32 / 1000.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rts::units::Kind;

    fn plane(obs: &[f32], c: usize, x: usize, y: usize) -> f32 {
        obs[(c * MAP as usize + y) * MAP as usize + x]
    }

    #[test]
    fn planes_show_what_the_fog_lets_through() {
        let mut g = Game::empty();
        g.add_unit(0, Kind::Worker, 3.2, 4.7); // cell (3, 4) for features
        let melee = g.add_unit(0, Kind::Melee, 3.9, 4.1);
        g.add_unit(1, Kind::Range, 5.0, 4.0); // Manhattan 2 from the worker: seen
        g.add_unit(1, Kind::Base, 18.0, 18.0); // far: hidden
        let i = g.index_of(melee).unwrap();
        g.units[i].hp = 50;
        g.resource = [260, 0];
        let obs = observe(&g, 0);
        assert_eq!(obs.len(), OBS_SIZE);
        // two own units share cell (3, 4): type planes are means, affiliation 1, hp mean
        assert_eq!(plane(&obs, Kind::Worker as usize, 3, 4), 0.5);
        assert_eq!(plane(&obs, Kind::Melee as usize, 3, 4), 0.5);
        assert_eq!(plane(&obs, 6, 3, 4), 1.0);
        assert_eq!(plane(&obs, 7, 3, 4), 0.75);
        // the visible enemy: affiliation 2
        assert_eq!(plane(&obs, Kind::Range as usize, 5, 4), 1.0);
        assert_eq!(plane(&obs, 6, 5, 4), 2.0);
        // the hidden base is absent
        assert_eq!(plane(&obs, Kind::Base as usize, 18, 18), 0.0);
        // the other player sees its own base but not our worker
        let theirs = observe(&g, 1);
        assert_eq!(plane(&theirs, Kind::Base as usize, 18, 18), 1.0);
        assert_eq!(plane(&theirs, 6, 18, 18), 1.0);
        // planes 8-16 stay zero; resource 260 -> slot 4 (capped), a whole plane of ones
        assert!(obs[8 * CELLS..17 * CELLS].iter().all(|&v| v == 0.0));
        assert!(obs[21 * CELLS..].iter().all(|&v| v == 1.0));
        assert!(obs[17 * CELLS..21 * CELLS].iter().all(|&v| v == 0.0));
        g.resource = [120, 0];
        let obs = observe(&g, 0);
        assert!(
            obs[19 * CELLS..20 * CELLS].iter().all(|&v| v == 1.0),
            "120 -> slot 2"
        );
    }

    #[test]
    fn the_compact_state_pools_and_keeps_the_resource() {
        let mut g = Game::empty();
        g.add_unit(0, Kind::Worker, 3.2, 4.7);
        g.resource = [120, 0];
        let s = compact(&observe(&g, 0), 120);
        assert_eq!(s.len(), COMPACT_SIZE);
        // cell (3, 4) falls in pooled cell (1, 2), a quarter of a worker
        let worker = Kind::Worker as usize * POOLED * POOLED;
        assert_eq!(s[worker + 2 * POOLED + 1], 0.25);
        let total: f32 = s[worker..worker + POOLED * POOLED].iter().sum();
        assert_eq!(total, 0.25);
        let tail = &s[SPATIAL * POOLED * POOLED..];
        assert_eq!(tail, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.12]);
    }

    #[test]
    fn own_counts_count_every_own_unit_and_a_barracks_being_built() {
        let mut g = Game::empty();
        let w = g.add_unit(0, Kind::Worker, 3.0, 3.0);
        g.add_unit(0, Kind::Worker, 4.0, 3.0);
        g.add_unit(0, Kind::Range, 5.0, 5.0);
        g.add_unit(1, Kind::Melee, 6.0, 6.0); // not ours
        assert_eq!(own_counts(&g, 0), [0.4, 0.0, 0.0, 0.2]);
        let i = g.index_of(w).unwrap();
        g.units[i].order = crate::rts::units::Order::Build {
            x: 6,
            y: 6,
            done_at: None,
        };
        assert_eq!(own_counts(&g, 0), [0.4, 0.5, 0.0, 0.2]);
        assert_eq!(own_counts(&g, 1), [0.0, 0.0, 0.2, 0.0]);
    }
}

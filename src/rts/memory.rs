//! What a player remembers of its own observation stream over one game, for a selector that must
//! name the opponent long after its troops were last in sight. Everything comes from what the fog
//! lets through at the player's decisions and from its own units' hit points: nothing is read
//! from the engine's bookkeeping (no attacker lists, no enemy unit lists).
//!
//! [`Memory::features`] (length [`MEMORY_SIZE`]), per enemy troop type (melee, then range):
//! ever seen, most seen at once / 5, seen now / 5, decisions since last seen / 20 (capped at 1;
//! 1 if never), the first-seen decision / 100 (capped at 1; 1 if never); then enemy barracks ever
//! seen, enemy base ever seen, an own unit ever lost hit points with no enemy in its own sight,
//! and the share of the last 20 decisions at which one did.

use super::fog::Fog;
use super::game::Game;
use super::units::Kind;

/// Length of [`Memory::features`].
pub const MEMORY_SIZE: usize = 14;
/// Names of [`Memory::features`], in order.
pub const MEMORY_FIELDS: [&str; MEMORY_SIZE] = [
    "melee ever seen",
    "melee most at once",
    "melee seen now",
    "melee since seen",
    "melee first seen",
    "range ever seen",
    "range most at once",
    "range seen now",
    "range since seen",
    "range first seen",
    "barracks ever seen",
    "base ever seen",
    "hit unseen ever",
    "hit unseen recently",
];
/// Decisions the recent "hit from out of sight" share looks back over.
pub const BLIND_WINDOW: usize = 20;

/// The enemy troop types remembered, in feature order.
const TROOPS: [Kind; 2] = [Kind::Melee, Kind::Range];

/// Sightings of one enemy troop type.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sightings {
    most: usize,
    now: usize,
    first: Option<u32>,
    last: Option<u32>,
}

/// One player's memory of a game; [`Memory::observe`] once per decision.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Memory {
    decisions: u32,
    troops: [Sightings; 2],
    barracks_seen: bool,
    base_seen: bool,
    /// Own units' hit points at the previous decision, by id.
    hp: Vec<(u32, i32)>,
    blind_ever: bool,
    /// Whether each of the last decisions (ring of [`BLIND_WINDOW`]) saw a blind hit.
    blind_recent: [bool; BLIND_WINDOW],
}

impl Memory {
    /// A memory of nothing (a new game).
    pub fn new() -> Self {
        Memory::default()
    }

    /// Whether a trained enemy troop (melee or range) has been seen in the game so far.
    pub fn troop_seen(&self) -> bool {
        self.troops.iter().any(|s| s.first.is_some())
    }

    /// Decisions observed so far.
    pub fn decisions(&self) -> u32 {
        self.decisions
    }

    /// Record what player `me` sees now, as one decision.
    pub fn observe(&mut self, g: &Game, me: u8) {
        let t = self.decisions;
        let fog = Fog::of(g, me);
        let seen: Vec<_> = g
            .units
            .iter()
            .filter(|u| u.owner != me && u.kind != Kind::Resource && fog.sees_unit(u))
            .collect();
        for (k, kind) in TROOPS.iter().enumerate() {
            let s = &mut self.troops[k];
            s.now = seen.iter().filter(|u| u.kind == *kind).count();
            if s.now > 0 {
                s.most = s.most.max(s.now);
                s.first.get_or_insert(t);
                s.last = Some(t);
            }
        }
        self.barracks_seen |= seen.iter().any(|u| u.kind == Kind::Barracks);
        self.base_seen |= seen.iter().any(|u| u.kind == Kind::Base);
        // An own unit that lost hit points since the last decision with no enemy within its own
        // Manhattan vision now.
        let mut blind = false;
        let mut hp = Vec::new();
        for u in g.units.iter().filter(|u| u.owner == me) {
            let before = self.hp.iter().find(|(id, _)| *id == u.id).map(|&(_, h)| h);
            if before.is_some_and(|h| u.hp < h) {
                let (cx, cy) = u.cell();
                let r = u.kind.stats().vision;
                let near = seen.iter().any(|e| {
                    let (x, y) = e.cell();
                    (x - cx).abs() + (y - cy).abs() <= r
                });
                blind |= !near;
            }
            hp.push((u.id, u.hp));
        }
        self.hp = hp;
        self.blind_ever |= blind;
        self.blind_recent[t as usize % BLIND_WINDOW] = blind;
        self.decisions += 1;
    }

    /// The remembered features (see the module's documentation).
    pub fn features(&self) -> [f32; MEMORY_SIZE] {
        let mut out = [0f32; MEMORY_SIZE];
        let now = self.decisions.saturating_sub(1);
        for (k, s) in self.troops.iter().enumerate() {
            let f = &mut out[5 * k..5 * k + 5];
            f[0] = f32::from(u8::from(s.first.is_some()));
            f[1] = s.most as f32 / 5.0;
            f[2] = s.now as f32 / 5.0;
            f[3] = s.last.map_or(1.0, |l| ((now - l) as f32 / 20.0).min(1.0));
            f[4] = s.first.map_or(1.0, |d| (d as f32 / 100.0).min(1.0));
        }
        out[10] = f32::from(u8::from(self.barracks_seen));
        out[11] = f32::from(u8::from(self.base_seen));
        out[12] = f32::from(u8::from(self.blind_ever));
        let window = (self.decisions as usize).clamp(1, BLIND_WINDOW);
        let recent = self.blind_recent.iter().filter(|&&b| b).count();
        out[13] = recent as f32 / window as f32;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Own base at (2, 2) and a worker beside it; the enemy's base far away.
    fn game() -> Game {
        let mut g = Game::empty();
        g.add_unit(0, Kind::Base, 2.0, 2.0);
        g.add_unit(0, Kind::Worker, 3.0, 2.0);
        g.add_unit(1, Kind::Base, 17.0, 17.0);
        g
    }

    #[test]
    fn memory_sees_only_what_the_fog_shows_and_keeps_it() {
        let mut g = game();
        // an enemy range unit out of every own unit's sight
        let r = g.add_unit(1, Kind::Range, 12.0, 12.0);
        let mut m = Memory::new();
        m.observe(&g, 0);
        let f = m.features();
        assert_eq!(f, {
            let mut want = [0f32; MEMORY_SIZE];
            want[3] = 1.0;
            want[4] = 1.0;
            want[8] = 1.0;
            want[9] = 1.0;
            want
        });
        // it walks into the worker's vision (Manhattan 3): seen now, first at decision 1
        let i = g.index_of(r).unwrap();
        g.units[i].x = 5.0;
        g.units[i].y = 3.0;
        m.observe(&g, 0);
        let f = m.features();
        assert_eq!(&f[5..10], &[1.0, 0.2, 0.2, 0.0, 0.01]);
        assert_eq!(&f[0..5], &[0.0, 0.0, 0.0, 1.0, 1.0], "no melee seen");
        // it leaves again: remembered, not seen now, one decision since
        g.units[i].x = 12.0;
        m.observe(&g, 0);
        let f = m.features();
        assert_eq!(&f[5..10], &[1.0, 0.2, 0.0, 0.05, 0.01]);
        assert_eq!(f[11], 0.0, "the enemy base was never in sight");
        // the other player's memory of the same game is its own: its units see none of ours
        let mut theirs = Memory::new();
        theirs.observe(&g, 1);
        assert_eq!(theirs.features(), Memory::new().features());
    }

    #[test]
    fn a_hit_from_out_of_sight_is_remembered_and_fades_from_the_window() {
        let mut g = game();
        let mut m = Memory::new();
        m.observe(&g, 0);
        // the worker loses hit points with no enemy in its sight
        let w = g.units.iter().position(|u| u.kind == Kind::Worker).unwrap();
        g.units[w].hp -= 5;
        m.observe(&g, 0);
        assert_eq!((m.features()[12], m.features()[13]), (1.0, 0.5));
        // a hit with the attacker in sight is not blind
        let e = g.add_unit(1, Kind::Melee, 4.0, 2.0);
        g.units[w].hp -= 5;
        m.observe(&g, 0);
        assert_eq!(m.features()[13], 1.0 / 3.0);
        let i = g.index_of(e).unwrap();
        g.units.remove(i);
        for _ in 0..BLIND_WINDOW {
            m.observe(&g, 0);
        }
        assert_eq!((m.features()[12], m.features()[13]), (1.0, 0.0));
        // a new game's memory is empty
        assert_eq!(Memory::new().features()[12], 0.0);
    }
}

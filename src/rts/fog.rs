//! Fog of war (ELF `player.cc ComputeFOW`): a cell is visible to a player when it is within the
//! Manhattan vision of one of its units' cells. There is no memory, so computing it when asked is
//! the same as recomputing it every tick.

use super::game::Game;
use super::map::MAP;
use super::units::{Kind, Unit};

/// The cells one player sees.
#[derive(Clone, Debug, PartialEq)]
pub struct Fog {
    visible: [bool; (MAP * MAP) as usize],
}

impl Fog {
    /// What `player` sees in `game` now.
    pub fn of(game: &Game, player: u8) -> Fog {
        let mut visible = [false; (MAP * MAP) as usize];
        for u in game.units.iter().filter(|u| u.owner == player) {
            let r = u.kind.stats().vision;
            if r == 0 {
                continue;
            }
            let (cx, cy) = u.cell();
            for y in (cy - r).max(0)..=(cy + r).min(MAP - 1) {
                let k = r - (y - cy).abs();
                for x in (cx - k).max(0)..=(cx + k).min(MAP - 1) {
                    visible[(y * MAP + x) as usize] = true;
                }
            }
        }
        Fog { visible }
    }

    /// Whether cell `(x, y)` is visible.
    pub fn sees(&self, x: i32, y: i32) -> bool {
        (0..MAP).contains(&x) && (0..MAP).contains(&y) && self.visible[(y * MAP + x) as usize]
    }

    /// Whether `unit` stands in a visible cell.
    pub fn sees_unit(&self, unit: &Unit) -> bool {
        let (x, y) = unit.cell();
        self.sees(x, y)
    }
}

/// The enemy units (not resources) `player` sees: the built-in AIs' "in range" list.
pub fn visible_enemies<'a>(
    game: &'a Game,
    player: u8,
    fog: &'a Fog,
) -> impl Iterator<Item = &'a Unit> {
    game.units
        .iter()
        .filter(move |u| u.owner != player && u.kind != Kind::Resource && fog.sees_unit(u))
}

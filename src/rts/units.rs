//! Mini-RTS unit types and their table (ELF `game_MC/gamedef.cc`), and the unit state with its
//! order (how orders run is in the `orders` and `combat` modules).

use serde::{Deserialize, Serialize};

/// The six unit types, in the feature planes' order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// A resource patch (1000 units, 5 per trip).
    Resource = 0,
    /// Gathers, builds barracks, fights weakly.
    Worker = 1,
    /// Close combat, slow, tough.
    Melee = 2,
    /// Range 5, fast, fragile.
    Range = 3,
    /// Trains melee and range units.
    Barracks = 4,
    /// Trains workers; losing it loses the game.
    Base = 5,
}

/// Number of unit types.
pub const KINDS: usize = 6;

impl Kind {
    /// The kind's name, as it serialises (`resource`, `worker`, ...).
    pub fn name(self) -> &'static str {
        ["resource", "worker", "melee", "range", "barracks", "base"][self as usize]
    }

    /// All kinds, in plane order.
    pub const ALL: [Kind; KINDS] = [
        Kind::Resource,
        Kind::Worker,
        Kind::Melee,
        Kind::Range,
        Kind::Barracks,
        Kind::Base,
    ];

    /// The kind's row of the unit table.
    pub fn stats(self) -> &'static Stats {
        &STATS[self as usize]
    }

    /// Whether it moves.
    pub fn mobile(self) -> bool {
        self.stats().speed > 0.0
    }

    /// Whether it is a fighting unit (melee or range).
    pub fn troop(self) -> bool {
        matches!(self, Kind::Melee | Kind::Range)
    }
}

/// One row of the unit table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stats {
    /// Resource cost.
    pub cost: i32,
    /// Hit points.
    pub hp: i32,
    /// Defence, subtracted from every hit.
    pub def: i32,
    /// Cells moved per tick.
    pub speed: f64,
    /// Attack damage.
    pub att: i32,
    /// Attack range (cells).
    pub range: i32,
    /// Vision (Manhattan cells).
    pub vision: i32,
    /// Ticks between two attacks.
    pub attack_cd: u32,
    /// Ticks a harvest takes.
    pub gather_cd: u32,
    /// Ticks a build takes (for a builder: the time of what it builds).
    pub build_cd: u32,
}

/// The unit table, indexed by [`Kind`].
pub const STATS: [Stats; KINDS] = [
    // RESOURCE
    Stats {
        cost: 0,
        hp: 1000,
        def: 1000,
        speed: 0.0,
        att: 0,
        range: 0,
        vision: 0,
        attack_cd: 0,
        gather_cd: 0,
        build_cd: 0,
    },
    // WORKER
    Stats {
        cost: 50,
        hp: 50,
        def: 0,
        speed: 0.1,
        att: 2,
        range: 1,
        vision: 3,
        attack_cd: 10,
        gather_cd: 40,
        build_cd: 40,
    },
    // MELEE_ATTACKER
    Stats {
        cost: 100,
        hp: 100,
        def: 1,
        speed: 0.1,
        att: 15,
        range: 1,
        vision: 3,
        attack_cd: 15,
        gather_cd: 0,
        build_cd: 0,
    },
    // RANGE_ATTACKER
    Stats {
        cost: 100,
        hp: 50,
        def: 0,
        speed: 0.2,
        att: 10,
        range: 5,
        vision: 5,
        attack_cd: 10,
        gather_cd: 0,
        build_cd: 0,
    },
    // BARRACKS
    Stats {
        cost: 200,
        hp: 200,
        def: 1,
        speed: 0.0,
        att: 0,
        range: 0,
        vision: 5,
        attack_cd: 0,
        gather_cd: 0,
        build_cd: 50,
    },
    // BASE
    Stats {
        cost: 0,
        hp: 500,
        def: 2,
        speed: 0.0,
        att: 0,
        range: 0,
        vision: 5,
        attack_cd: 0,
        gather_cd: 0,
        build_cd: 50,
    },
];

/// What each builder may build: a base trains workers, barracks train troops, workers build
/// barracks.
pub fn can_build(builder: Kind, what: Kind) -> bool {
    matches!(
        (builder, what),
        (Kind::Base, Kind::Worker)
            | (Kind::Barracks, Kind::Melee)
            | (Kind::Barracks, Kind::Range)
            | (Kind::Worker, Kind::Barracks)
    )
}

/// Where a gathering worker is in its trip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GatherPhase {
    /// Walking to the resource.
    ToResource,
    /// Harvesting, done at this tick.
    Harvest(u32),
    /// Carrying this much of the harvest home.
    ToBase(i32),
}

/// A unit's one order; a new order replaces the old.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Order {
    /// No order.
    Idle,
    /// Walk to a point.
    Move {
        /// Target x.
        x: f64,
        /// Target y.
        y: f64,
    },
    /// Attack a unit until it dies.
    Attack {
        /// The target's id.
        target: u32,
    },
    /// Gather from a resource for the owner's base, trip after trip.
    Gather {
        /// The resource's id.
        resource: u32,
        /// Where in the trip.
        phase: GatherPhase,
    },
    /// A building trains a unit, done at `done_at`.
    Train {
        /// What it trains.
        kind: Kind,
        /// Completion tick.
        done_at: u32,
    },
    /// A worker builds barracks at a cell: it walks there, then builds for the build time.
    Build {
        /// Site cell.
        x: i32,
        /// Site cell.
        y: i32,
        /// Completion tick, once building has begun.
        done_at: Option<u32>,
    },
}

impl Order {
    /// Whether the order is an attack.
    pub fn is_attack(&self) -> bool {
        matches!(self, Order::Attack { .. })
    }
}

/// A unit on the map.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// Unique id within a game (never reused).
    pub id: u32,
    /// Owning player (0 or 1).
    pub owner: u8,
    /// Type.
    pub kind: Kind,
    /// Position (cells, float).
    pub x: f64,
    /// Position (cells, float).
    pub y: f64,
    /// Hit points left (for a resource: the resource left).
    pub hp: i32,
    /// Tick of the last attack (`None` if it never attacked).
    pub last_attack: Option<u32>,
    /// Current order.
    pub order: Order,
    /// The unit that last damaged it, if any.
    pub attacked_by: Option<u32>,
}

impl Unit {
    /// A fresh unit of `kind` at `(x, y)` for `owner`.
    pub fn new(id: u32, owner: u8, kind: Kind, x: f64, y: f64) -> Unit {
        Unit {
            id,
            owner,
            kind,
            x,
            y,
            hp: kind.stats().hp,
            last_attack: None,
            order: Order::Idle,
            attacked_by: None,
        }
    }

    /// Squared distance to `(x, y)`.
    pub fn d2(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = (self.x - x, self.y - y);
        dx * dx + dy * dy
    }

    /// The map cell of the unit for map logic (`int(x + 0.5)`).
    pub fn cell(&self) -> (i32, i32) {
        ((self.x + 0.5) as i32, (self.y + 0.5) as i32)
    }

    /// Whether its attack cooldown has passed at `tick`.
    pub fn attack_ready(&self, tick: u32) -> bool {
        self.last_attack
            .is_none_or(|t| tick >= t + self.kind.stats().attack_cd)
    }

    /// Whether it can attack at all.
    pub fn armed(&self) -> bool {
        self.kind.stats().att > 0
    }
}

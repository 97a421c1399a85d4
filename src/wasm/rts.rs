//! `RtsGame`: a Mini-RTS game against a built-in AI, exported to JavaScript.

use js_sys::{Float32Array, Uint8Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::convert::from_js;
use crate::data::rts_demo::expert_of;
use crate::rts::ai::BuiltIn;
use crate::rts::ai::Player;
use crate::rts::features::observe;
use crate::rts::fog::Fog;
use crate::rts::map::MAP;
use crate::rts::rules::{ActionSet, ACTIONS};
use crate::rts::Outcome;
use crate::task::rts::RtsEnv;
use crate::task::TaskEnv;

/// Options of `new RtsGame`; every field optional.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
struct RtsGameOptions {
    /// Seed of the game (map, starting units).
    seed: u64,
    /// The built-in AI played against.
    opponent: BuiltIn,
    /// The player's side (0 or 1).
    side: u8,
}

impl Default for RtsGameOptions {
    fn default() -> Self {
        RtsGameOptions {
            seed: 1,
            opponent: BuiltIn::Simple,
            side: 0,
        }
    }
}

/// The fields of a unit in `units()`, in order: id, owner, kind, x, y, hp / max hp, and whether
/// the player sees it (its own units always; the others through the fog).
pub const UNIT_FIELD_NAMES: [&str; 7] = ["id", "owner", "kind", "x", "y", "hp", "visible"];

/// Floats per unit in `units()`.
pub const UNIT_FIELDS: usize = UNIT_FIELD_NAMES.len();

/// A game of the player against SIMPLE or HIT_N_RUN: the player chooses one of the 9 global
/// actions (`step`) or a set of them (`stepFlags`) per 50 ticks, the AI decides every 20 ticks.
#[wasm_bindgen]
pub struct RtsGame {
    env: RtsEnv,
}

impl RtsGame {
    /// The learning task's state with memory (Rust side; a current-frame model reads its start).
    pub fn state_vec(&self) -> Vec<f32> {
        self.env.full_state().to_vec()
    }

    /// The state laid out for a model whose states have `size` values (the current frame, the
    /// memory, the clock: `task::rts::lay_out`).
    pub fn state_of(&self, size: usize) -> Vec<f32> {
        self.env.state_of(size)
    }
}

#[wasm_bindgen]
impl RtsGame {
    /// `new RtsGame({ seed, opponent: 'simple' | 'hit-n-run', side: 0 | 1 })`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(
            unchecked_param_type = "{ seed?: number, opponent?: 'simple' | 'hit-n-run', side?: number } | undefined"
        )]
        options: JsValue,
    ) -> Result<RtsGame, JsError> {
        let o: RtsGameOptions = from_js(options, "RtsGame options")?;
        if o.side > 1 {
            return Err(JsError::new(&format!(
                "invalid RtsGame options: side must be 0 or 1, got {}",
                o.side
            )));
        }
        let mut env = RtsEnv::detached();
        env.start(o.seed, o.side, o.opponent, usize::MAX);
        Ok(RtsGame { env })
    }

    /// Play action `action` (0-8: START, BUILD_WORKER, BUILD_BARRACK, BUILD_MELEE, BUILD_RANGE,
    /// ATTACK, ATTACK_IN_RANGE, HIT_AND_RUN, DEFEND) for the next 50 ticks; returns whether the
    /// game is over.
    pub fn step(&mut self, action: u32) -> Result<bool, JsError> {
        if action as usize >= ACTIONS {
            return Err(JsError::new(&format!("action must be 0-8, got {action}")));
        }
        if self.env.game().done() {
            return Err(JsError::new("the game is over"));
        }
        let mut one = [0f32; ACTIONS];
        one[action as usize] = 1.0;
        Ok(self.env.step(&one).done())
    }

    /// Play the flag set `flags` (bit i = action i, as `stepExpert` returns; 0 is START alone)
    /// for the next 50 ticks; returns whether the game is over.
    #[wasm_bindgen(js_name = stepFlags)]
    pub fn step_flags(&mut self, flags: u32) -> Result<bool, JsError> {
        if flags >= 1 << ACTIONS {
            return Err(JsError::new(&format!(
                "flags must be a 9-bit set (0-511), got {flags}"
            )));
        }
        if self.env.game().done() {
            return Err(JsError::new("the game is over"));
        }
        Ok(self.env.step(&ActionSet(flags as u16).to_vector()).done())
    }

    /// Let the instruction expert of `label` (0 = anti-SIMPLE, 1 = anti-HIT_N_RUN) set the
    /// player's flags for the next 50 ticks (it decides every 20 ticks in its demonstrations, so
    /// this is its 50-tick execution, the imitators' ceiling); returns the flag set it chose.
    #[wasm_bindgen(js_name = stepExpert)]
    pub fn step_expert(&mut self, label: u32) -> Result<u32, JsError> {
        if label > 1 {
            return Err(JsError::new(&format!(
                "label must be 0 (anti-SIMPLE) or 1 (anti-HIT_N_RUN), got {label}"
            )));
        }
        let set = expert_of(label as usize).decide(self.env.game(), self.env.side());
        self.step_flags(u32::from(set.0))?;
        Ok(u32::from(set.0))
    }

    /// The player's memory of the game (14 values, `layout().memoryFields`): per enemy troop
    /// type (melee, range) ever seen, most seen at once / 5, seen now / 5, decisions since last
    /// seen / 20, first-seen decision / 100; enemy barracks and base ever seen; an own unit ever
    /// hit from out of sight, and the share of the last 20 decisions at which one was.
    pub fn memory(&self) -> Float32Array {
        Float32Array::from(&self.env.memory().features()[..])
    }

    /// The player's 22 x 20 x 20 feature planes (fog applied), indexed `(c * 20 + y) * 20 + x`.
    pub fn observation(&self) -> Float32Array {
        let g = self.env.game();
        Float32Array::from(&observe(g, self.env.side())[..])
    }

    /// The learning task's state (824 values: the 806 of the compact observation, 4 own unit
    /// counts, then the 14 of `memory()`) for `Agent.act` (`trainer.agent().act` for a trainer;
    /// a current-frame model reads the first 810).
    pub fn state(&self) -> Float32Array {
        Float32Array::from(&self.state_vec()[..])
    }

    /// Every unit, 7 floats each (`layout().unitFields`): id, owner, kind (0 resource, 1 worker,
    /// 2 melee, 3 range, 4 barracks, 5 base), x, y, hp / max hp, and 1 if the player sees it (its
    /// own units, and the others the fog shows), else 0.
    pub fn units(&self) -> Float32Array {
        let g = self.env.game();
        let fog = Fog::of(g, self.env.side());
        let mut v = Vec::with_capacity(g.units.len() * UNIT_FIELDS);
        for u in &g.units {
            let seen = u.owner == self.env.side() || fog.sees_unit(u);
            v.extend_from_slice(&[
                u.id as f32,
                u.owner as f32,
                u.kind as usize as f32,
                u.x as f32,
                u.y as f32,
                u.hp as f32 / u.kind.stats().hp as f32,
                f32::from(u8::from(seen)),
            ]);
        }
        Float32Array::from(&v[..])
    }

    /// The cells the player sees (20 x 20, row-major, 1 = visible).
    pub fn visible(&self) -> Uint8Array {
        let fog = Fog::of(self.env.game(), self.env.side());
        let v: Vec<u8> = (0..MAP * MAP)
            .map(|i| u8::from(fog.sees(i % MAP, i / MAP)))
            .collect();
        Uint8Array::from(&v[..])
    }

    /// `null` while the game runs, then `'win'`, `'loss'` or `'tie'` from the player's side.
    #[wasm_bindgen(getter, unchecked_return_type = "'win' | 'loss' | 'tie' | null")]
    pub fn outcome(&self) -> JsValue {
        match self.env.game().outcome() {
            None => JsValue::NULL,
            Some(Outcome::Win(p)) if p == self.env.side() => "win".into(),
            Some(Outcome::Win(_)) => "loss".into(),
            Some(Outcome::Tie) => "tie".into(),
        }
    }

    /// Ticks played.
    #[wasm_bindgen(getter)]
    pub fn tick(&self) -> u32 {
        self.env.game().tick
    }

    /// The resource of player `player` (0 or 1).
    pub fn resource(&self, player: u8) -> Result<i32, JsError> {
        self.env
            .game()
            .resource
            .get(player as usize)
            .copied()
            .ok_or_else(|| JsError::new("player must be 0 or 1"))
    }

    /// The player's side.
    #[wasm_bindgen(getter)]
    pub fn side(&self) -> u8 {
        self.env.side()
    }

    /// The opponent: `'simple'` or `'hit-n-run'`.
    #[wasm_bindgen(getter)]
    pub fn opponent(&self) -> String {
        match self.env.opponent() {
            BuiltIn::Simple => "simple".into(),
            BuiltIn::HitNRun => "hit-n-run".into(),
        }
    }
}

//! How a driving evaluation episode runs besides the model: the other cars ([`EvalTraffic`]) and,
//! as a diagnostic, parts of the model's action handed to the experts' law ([`LawPart`]).

use serde::{Deserialize, Serialize};

use crate::sim::Env;

/// The other cars of an evaluation episode (training always replays the demonstration's scene).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum EvalTraffic {
    /// They follow their recorded tracks (the paper's replay simulator); the recorded follower
    /// in the expert's target lane reacts from the expert's decision, which a policy can read.
    #[default]
    Replay,
    /// They start from the scene and then drive by the benchmark's own law (IDM + MOBIL, and on
    /// `i80-intent` intents of their own): nothing in them tells what the expert did.
    Reactive,
}

crate::choice::choice!(EvalTraffic { Replay => "replay", Reactive => "reactive" });

/// A diagnostic on a benchmark of intents: which part of a generator's action the experts' law
/// (the intent autopilot, told the demonstration's own label, driving from wherever the model
/// has brought the ego) takes over, so that a report says what each part of a model costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "kebab-case")]
pub enum LawPart {
    /// The onset event (models with the onset head): a change begins when the law decides one.
    Onset,
    /// The acceleration: the law's car following.
    Acceleration,
    /// Both: with the lane-change primitive, the law's own driving.
    Both,
}

crate::choice::choice!(LawPart { Onset => "onset", Acceleration => "acceleration", Both => "both" });

impl LawPart {
    /// Whether the law decides the onset event.
    pub fn onset(self) -> bool {
        matches!(self, LawPart::Onset | LawPart::Both)
    }

    /// Whether the law gives the acceleration.
    pub fn acceleration(self) -> bool {
        matches!(self, LawPart::Acceleration | LawPart::Both)
    }

    /// Overwrite the parts of `action` (`[acceleration, steering, begin left, begin right]`, or
    /// the first two alone) that the law takes over, for an ego told `direction` (-1 left, 0
    /// keep, +1 right) on `env`; `changing`: a change is under way (the law begins none then).
    /// The law is asked every step, so that its intent and gap acceptance follow the ego.
    pub fn apply(self, env: &mut Env, direction: i8, changing: bool, action: &mut [f32]) {
        let lane = env.ego_view().lane;
        let (law, target) = env.intent_autopilot_decision(direction);
        if self.acceleration() {
            action[0] = law[0] as f32;
        }
        if self.onset() && action.len() >= 4 {
            let begin = !changing && target != lane;
            action[2] = f32::from(u8::from(begin && target < lane));
            action[3] = f32::from(u8::from(begin && target > lane));
        }
    }
}

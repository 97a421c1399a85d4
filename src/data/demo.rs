//! Demonstrations: labelled 13 s windows of one vehicle in a scene, with the observations and
//! actions the policy sees, the train/test split, and env resets from a demonstration
//! (Algorithm 1, line 3).

use std::sync::Arc;

use crate::sim::intent::IntentLaw;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::label::{Skill, SKILLS};
use crate::error::{DataFault, Error, Result};
use crate::sim::observe::OBS_SIZE;
use crate::sim::vehicle::Vehicle;
use crate::sim::{Env, ReplayScene, ReplayStart, StepInfo};

/// An evaluated episode may take this many times its demonstration's duration to reach the
/// destination.
pub const TIME_LIMIT_FACTOR: f64 = 1.5;

/// Which part of a dataset a demonstration belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// Used for training.
    Train,
    /// Held out for tuning and training logs.
    Validation,
    /// Held out for evaluation; read by `eval` and the experiment only.
    Test,
}

crate::choice::choice!(Split { Train => "train", Validation => "validation", Test => "test" });

/// One labelled demonstration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Demo {
    /// Index of its scene in the set.
    pub scene: usize,
    /// The demonstrating vehicle (the ego).
    pub vehicle: u32,
    /// First frame.
    pub start_frame: u32,
    /// Number of frames (states); the episode horizon is `frames - 1` steps.
    pub frames: u32,
    /// The skill label.
    pub skill: Skill,
    /// Frame of the lane change, for lane-change demos.
    pub event_frame: Option<u32>,
    /// Train or test.
    pub split: Split,
    /// The ego's recorded state at the first frame, exactly (the replay store keeps traffic
    /// quantised).
    pub start: Vehicle,
    /// `frames x OBS_SIZE` observations, row-major.
    pub obs: Vec<f32>,
    /// `frames x 2` actions `[acceleration, steering]`, the one applied at each frame.
    pub actions: Vec<f32>,
    /// `frames x 2` recorded centre positions (x, y) for drawing and the KL metric.
    pub positions: Vec<f32>,
    /// On a benchmark of latent intents (`i80-intent`): the label is the intent, and this is
    /// what became of it.
    pub intent: Option<IntentDemo>,
}

/// What a demonstration of a latent intent records beside its label (the intent).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "camelCase")]
pub struct IntentDemo {
    /// The skill the window shows: the intent, or keep where it found no gap in the window.
    pub realised: Skill,
    /// The lane the window starts in.
    pub start_lane: u8,
    /// The frame from which the intent was drawn (the driver's front at the commit point).
    pub commit_frame: u32,
    /// The frame from which the driver steered for its target lane, if it did in the window.
    pub decision_frame: Option<u32>,
    /// The generator's p(c | s) at the commit point: left, keep, right (rounded to f32, so that
    /// the last bits of `exp`, which differ between platforms' maths libraries, do not reach
    /// the dataset).
    pub probabilities: [f32; 3],
    /// Where the episode succeeds: the expert's front at the window's last frame, less
    /// `data::intent::DESTINATION_SLACK_M` (m; f32, as the observations: the trajectories' last
    /// bits differ between platforms' maths libraries).
    pub destination_m: f32,
}

impl Demo {
    /// Episode horizon in steps.
    pub fn horizon(&self) -> u32 {
        self.frames - 1
    }
}

/// Counts per skill.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct SkillCounts {
    /// Lane change left.
    pub left: usize,
    /// Lane keeping.
    pub keep: usize,
    /// Lane change right.
    pub right: usize,
}

impl SkillCounts {
    /// Count of `skill`.
    pub fn get(&self, s: Skill) -> usize {
        [self.left, self.keep, self.right][s.index()]
    }
    fn add(&mut self, s: Skill) {
        match s {
            Skill::Left => self.left += 1,
            Skill::Keep => self.keep += 1,
            Skill::Right => self.right += 1,
        }
    }
    /// Total.
    pub fn total(&self) -> usize {
        self.left + self.keep + self.right
    }
}

/// A set of demonstrations over shared scenes.
#[derive(Clone, Debug)]
pub struct DemoSet {
    /// Name (dataset or file).
    pub name: String,
    /// The traffic of the scenes the demonstrations are cut from, as replay keeps it.
    pub scenes: Vec<Arc<ReplayScene>>,
    /// The demonstrations.
    pub demos: Vec<Demo>,
    /// The intent law its drivers followed (`i80-intent`), which evaluation gives the other
    /// cars of reactive traffic and the intent autopilot; `None` for every other set.
    pub intent_law: Option<IntentLaw>,
}

impl DemoSet {
    /// Observation length.
    pub fn obs_size(&self) -> usize {
        OBS_SIZE
    }

    /// Bytes the set holds on the heap (scenes' tracks and the demonstrations' arrays), a
    /// lower bound that ignores allocator overhead; `demos --json` reports it as `heapBytes`.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let scenes: usize = self.scenes.iter().map(|s| s.heap_bytes()).sum();
        let demos: usize = self
            .demos
            .iter()
            .map(|d| size_of::<Demo>() + 4 * (d.obs.len() + d.actions.len() + d.positions.len()))
            .sum();
        scenes + demos
    }

    /// Counts per skill, over the demonstrations of `split` (or all).
    pub fn counts(&self, split: Option<Split>) -> SkillCounts {
        let mut c = SkillCounts::default();
        for d in self
            .demos
            .iter()
            .filter(|d| split.is_none_or(|s| d.split == s))
        {
            c.add(d.skill);
        }
        c
    }

    /// Indices of the demonstrations of `split`.
    pub fn indices(&self, split: Split) -> Vec<usize> {
        (0..self.demos.len())
            .filter(|&i| self.demos[i].split == split)
            .collect()
    }

    /// Demonstration `i`, or an error naming the valid range.
    ///
    /// # Errors
    /// [`Error::Data`] of kind `OutOfRange` for `i` past the set.
    pub fn get(&self, i: usize) -> Result<&Demo> {
        self.demos.get(i).ok_or_else(|| {
            Error::data(
                DataFault::OutOfRange,
                format!(
                    "demo index {i} out of range (the set has {})",
                    self.demos.len()
                ),
            )
        })
    }

    /// The ego's recorded state at the demonstration's start.
    pub fn start_state(&self, i: usize) -> Result<Vehicle> {
        Ok(self.get(i)?.start)
    }

    /// Where demonstration `i`'s episode starts (Algorithm 1, line 3): its scene and first frame,
    /// the ego's recorded state there, the demonstrating vehicle (left out of the replay) and the
    /// demonstration's horizon.
    pub fn start(&self, i: usize) -> Result<ReplayStart> {
        let ego = self.start_state(i)?;
        let d = &self.demos[i];
        Ok(ReplayStart {
            scene: self.scenes[d.scene].clone(),
            start_frame: d.start_frame,
            ego,
            exclude_id: Some(d.vehicle),
            horizon: d.horizon(),
            destination_m: d.intent.map(|i| f64::from(i.destination_m)),
        })
    }

    /// The evaluation time limit of demonstration `i` (steps): half as long again as the
    /// demonstration ([`TIME_LIMIT_FACTOR`]), at most until its scene ends. An evaluated episode
    /// succeeds only by reaching the destination within it.
    pub fn time_limit(&self, i: usize) -> Result<u32> {
        let d = self.get(i)?;
        let left = self.scenes[d.scene]
            .last_frame
            .saturating_sub(d.start_frame);
        let limit = (d.horizon() as f64 * TIME_LIMIT_FACTOR).ceil() as u32;
        Ok(limit.min(left).max(d.horizon()))
    }

    /// [`start`](Self::start) with the evaluation time limit as horizon.
    pub fn eval_start(&self, i: usize) -> Result<ReplayStart> {
        let mut start = self.start(i)?;
        start.horizon = self.time_limit(i)?;
        Ok(start)
    }

    /// Reset `env` from demonstration `i`: the ego at the demo's start state, every other vehicle
    /// replaying the scene, for the demo's horizon.
    pub fn reset_env(&self, env: &mut Env, i: usize) -> Result<()> {
        env.reset_replay(&self.start(i)?);
        Ok(())
    }

    /// Reset `env` from demonstration `i` with reactive traffic around the ego: the other vehicles
    /// start where the scene has them and then drive by IDM + MOBIL, reacting to the ego.
    pub fn reset_env_reactive(&self, env: &mut Env, i: usize) -> Result<()> {
        env.reset_reactive(&self.start(i)?);
        Ok(())
    }

    /// Replay demonstration `i`'s own actions from its start; the episode's final report.
    pub fn replay_expert(&self, env: &mut Env, i: usize) -> Result<StepInfo> {
        self.reset_env(env, i)?;
        let d = &self.demos[i];
        let mut info = env.info();
        for t in 0..d.horizon() as usize {
            info = env.step([d.actions[2 * t] as f64, d.actions[2 * t + 1] as f64]);
            if info.done {
                break;
            }
        }
        Ok(info)
    }

    /// Share of demonstrations whose replayed actions succeed (no collision, on the road).
    pub fn expert_replay_success(&self, env: &mut Env) -> Result<f64> {
        if self.demos.is_empty() {
            return Ok(0.0);
        }
        let mut ok = 0;
        for i in 0..self.demos.len() {
            ok += usize::from(self.replay_expert(env, i)?.success);
        }
        Ok(ok as f64 / self.demos.len() as f64)
    }

    /// SHA-256 over every demonstration's identity, label, observations and actions (hex).
    pub fn checksum(&self) -> String {
        let mut h = Sha256::new();
        for d in &self.demos {
            h.update(
                format!(
                    "{}:{}:{}:{}:{:?}:{:?};",
                    d.scene, d.vehicle, d.start_frame, d.frames, d.skill, d.split
                )
                .as_bytes(),
            );
            for v in d.obs.iter().chain(&d.actions) {
                h.update(v.to_le_bytes());
            }
            // (a set without intents keeps the checksum it had before they existed)
            if let Some(i) = &d.intent {
                h.update(format!("{i:?};").as_bytes());
            }
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    /// One set of the demonstrations of `sets`, their scenes in turn (a benchmark of several
    /// NGSIM files, one scene each).
    pub fn merge(name: &str, sets: Vec<DemoSet>) -> DemoSet {
        let mut out = DemoSet {
            name: name.into(),
            scenes: Vec::new(),
            demos: Vec::new(),
            intent_law: sets.first().and_then(|s| s.intent_law.clone()),
        };
        for s in sets {
            let offset = out.scenes.len();
            out.scenes.extend(s.scenes);
            out.demos.extend(s.demos.into_iter().map(|mut d| {
                d.scene += offset;
                d
            }));
        }
        out
    }

    /// Total number of frames over all demonstrations.
    pub fn frames(&self) -> usize {
        self.demos.iter().map(|d| d.frames as usize).sum()
    }
}

/// Skill of label index `k`, for loops over `0..SKILLS`.
pub fn skill_of(k: usize) -> Skill {
    debug_assert!(k < SKILLS);
    Skill::from_index(k).expect("label index < 3")
}

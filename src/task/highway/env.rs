//! The environment of a [`HighwayTask`](super::HighwayTask): the simulator with the ego's
//! history, the manoeuvre of the onset head and the law's parts, and the realised-label rule.

use std::sync::Arc;

use super::super::highway_state::{LateralHistory, Manoeuvre, StateLayout};
use super::{EvalTraffic, LawPart};
use crate::data::DemoSet;
use crate::error::Result;
use crate::sim::{Env, Outcome};
use crate::task::{EnvStep, EpisodeEnd, Horizon, TaskEnv};

/// An environment of [`HighwayTask`](super::HighwayTask).
pub struct HighwayEnv {
    pub(super) set: Arc<DemoSet>,
    pub(super) traffic: EvalTraffic,
    pub(super) env: Env,
    pub(super) history: LateralHistory,
    pub(super) layout: StateLayout,
    pub(super) manoeuvre: Manoeuvre,
    pub(super) primitive: bool,
    pub(super) start_lane: i32,
    pub(super) law: Option<LawPart>,
    pub(super) direction: i8,
}

impl TaskEnv for HighwayEnv {
    fn reset(&mut self, episode: usize, horizon: Horizon) -> Result<()> {
        match horizon {
            Horizon::Demo => self.set.reset_env(&mut self.env, episode)?,
            Horizon::Evaluation => {
                let start = self.set.eval_start(episode)?;
                match self.traffic {
                    EvalTraffic::Replay => self.env.reset_replay(&start),
                    EvalTraffic::Reactive => self.env.reset_reactive(&start),
                }
            }
        }
        self.history.reset(&self.env);
        self.manoeuvre = Manoeuvre::default();
        self.start_lane = self.lane();
        self.direction = self.set.demos[episode].skill.index() as i8 - 1;
        Ok(())
    }

    fn state(&self, out: &mut [f32]) {
        self.history
            .state(&self.env, self.layout, self.manoeuvre.phase(), out);
    }

    /// With the onset head an event (`action[2]` begin left, `action[3]` begin right, above
    /// 0.5) begins a lane change, unless one is under way or the lane does not exist; with the
    /// primitive, a change under way is steered by the lane tracker (`action[1]` ignored).
    fn step(&mut self, action: &[f32]) -> EnvStep {
        let mut law = [0f32; 4];
        let action = match self.law {
            Some(part) => {
                let own = &mut law[..action.len()];
                own.copy_from_slice(action);
                part.apply(&mut self.env, self.direction, self.manoeuvre.active(), own);
                &law[..action.len()]
            }
            None => action,
        };
        let steer = if self.layout.phase {
            self.manoeuvre
                .before_step(&self.env, action, self.primitive)
        } else {
            f64::from(action[1])
        };
        let info = self.env.step([f64::from(action[0]), steer]);
        self.history.record(&self.env);
        let road = &self.env.config().road;
        self.manoeuvre.after_step(self.env.ego().y, road);
        let end = info.outcome.map(|o| match o {
            Outcome::TimeLimit => EpisodeEnd::Truncated,
            Outcome::Collided | Outcome::OffRoad | Outcome::ReachedEnd => EpisodeEnd::Terminated,
        });
        EnvStep {
            end,
            failed: info.collided || info.off_road,
            collided: info.collided,
            success: info.success,
            distance: info.distance_m,
        }
    }

    fn position(&self) -> (f64, f64) {
        let e = self.env.ego();
        (e.x, e.y)
    }

    fn realised_label(&self) -> Option<usize> {
        realised_label(self.start_lane, self.lane())
    }
}

/// The skill an episode did from lane `start` to lane `end` (lanes numbered from the left): 0
/// left, 1 keep, 2 right, `None` for more than one lane change. Every scorer uses this rule, and
/// the page reads it through `Simulator.realisedLabel`.
pub fn realised_label(start: i32, end: i32) -> Option<usize> {
    match end - start {
        -1 => Some(0),
        0 => Some(1),
        1 => Some(2),
        _ => None,
    }
}

impl HighwayEnv {
    /// The experts' law's whole action for the ego now, in the task's action layout: DAgger's
    /// expert query (a diagnostic on `i80-intent`: call it once per step, before
    /// [`TaskEnv::step`]). The intent autopilot is told the episode's label and asked from
    /// wherever the ego is, the trajectory's lane taken as its own (a change under way is its
    /// change; with none, it decides afresh at every step whether to begin one, its intent kept
    /// from the commit point): [`LawPart::Both`], its acceleration (within the vehicle's range)
    /// and with the onset head its event. The steering is the experts' tracker toward the lane
    /// the episode is headed for: the ego's own lane while no change is under way (the experts'
    /// decision step steers no differently from the steps before it), the change's target once
    /// one is (a change the policy began is continued, not undone); with the primitive a change
    /// under way is not the policy's to steer (0, as the demonstrations record it).
    ///
    /// # Errors
    /// [`crate::Error::Config`] on a benchmark without an intent law.
    pub fn law_action(&mut self, out: &mut [f32]) -> Result<()> {
        if self.set.intent_law.is_none() {
            return Err(crate::Error::config("law", super::LAW_NEEDS_INTENTS));
        }
        // the law continues a change under way and otherwise decides afresh from the ego's lane
        let headed = self.manoeuvre.target().unwrap_or(self.env.ego_view().lane);
        self.env.set_ego_target_lane(headed);
        let changing = self.manoeuvre.active();
        LawPart::Both.apply(&mut self.env, self.direction, changing, out);
        let (accel, steer) = (
            crate::sim::vehicle::ACCEL_RANGE,
            crate::sim::vehicle::STEER_RANGE,
        );
        out[0] = f64::from(out[0]).clamp(accel.0, accel.1) as f32;
        out[1] = self.env.tracker_steering(headed).clamp(steer.0, steer.1) as f32;
        if self.primitive && changing {
            out[crate::task::PRIMITIVE_DIM] = 0.0;
        }
        Ok(())
    }

    fn lane(&self) -> i32 {
        self.env.ego_view().lane as i32
    }
    /// The simulator.
    pub fn env(&self) -> &Env {
        &self.env
    }
    /// The simulator, to ask its built-in drivers for an action.
    pub fn env_mut(&mut self) -> &mut Env {
        &mut self.env
    }
}

#[cfg(test)]
mod law_tests {
    use crate::data::synthetic::small_intent_set;
    use crate::data::Split;
    use crate::sim::vehicle::{ACCEL_RANGE, STEER_RANGE};
    use crate::task::{HighwayTask, Horizon, Task, TaskEnv};

    /// Along the experts' own trajectories the law's answers are actions the vehicle can take,
    /// it asks for a change only under a lateral label, toward the label's side, and never to
    /// undo a change the trajectory made.
    #[test]
    fn the_law_asked_along_the_experts_trajectories_answers_in_range_and_continues_their_changes() {
        let task = HighwayTask::new(small_intent_set(4))
            .unwrap()
            .with_onset()
            .unwrap();
        let mut env = task.make_env().unwrap();
        let (mut a, mut law) = ([0f32; 4], [0f32; 4]);
        let (mut asked, mut lateral_steps) = (0, 0);
        for ep in task.episodes(Split::Train) {
            let c = task.label(ep);
            env.reset(ep, Horizon::Demo).unwrap();
            for t in 0..task.horizon(ep) {
                env.law_action(&mut law).unwrap();
                assert!(
                    (ACCEL_RANGE.0..=ACCEL_RANGE.1).contains(&f64::from(law[0])),
                    "{law:?}"
                );
                assert!(
                    (STEER_RANGE.0..=STEER_RANGE.1).contains(&f64::from(law[1])),
                    "{law:?}"
                );
                let begins = [law[2] > 0.5, law[3] > 0.5];
                match c {
                    1 => assert_eq!(begins, [false, false], "keep: ep {ep} t {t}"),
                    _ => {
                        lateral_steps += 1;
                        // the label's side only (0 left, 2 right); never back once changed
                        assert!(!begins[usize::from(c == 0)], "ep {ep} t {t}: {law:?}");
                        asked += usize::from(begins[0] || begins[1]);
                    }
                }
                task.expert_action(ep, t, &mut a);
                if env.step(&a).end.is_some() {
                    break;
                }
            }
        }
        // the law does decide changes along them (a check that can fail)
        assert!(
            asked > 0 && asked < lateral_steps,
            "{asked} of {lateral_steps}"
        );
        // a benchmark without an intent law has no law to ask
        let config = crate::data::synthetic::SyntheticConfig {
            per_skill: 1,
            validation_per_skill: 1,
            test_per_skill: 1,
            ..Default::default()
        };
        let set = crate::data::synthetic::generate(&config, &mut |_, _| {}).unwrap();
        let plain = HighwayTask::new(std::sync::Arc::new(set)).unwrap();
        let e = plain.make_env().unwrap().law_action(&mut law).unwrap_err();
        assert!(e.to_string().contains("i80-intent"), "{e}");
    }
}

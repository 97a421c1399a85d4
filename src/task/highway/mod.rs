//! The driving task: demonstrations of a [`DemoSet`] replayed in the highway simulator.
//!
//! States are laid out as `task::highway_state` says: the simulator's 37 observation features,
//! the ego's lateral displacement over the last 5..130 steps (four lags on `i80-intent`), and on
//! `i80-intent` the route features; actions are `[acceleration m/s^2, steering rad]`; labels are
//! 0 left, 1 keep, 2 right.

use std::sync::Arc;

mod env;

pub use super::highway_eval::{EvalTraffic, LawPart};
use super::highway_state::{
    observed_lane, onset_direction, state_layout, LateralHistory, Manoeuvre, StateLayout,
};
use super::{ExpertData, Task, TaskSpec};
use crate::data::{DemoSet, Split};
use crate::error::{DataFault, Error, ModelFault, Result};
use crate::sim::observe::OBS_SIZE;
use crate::sim::vehicle::{ACCEL_RANGE, STEER_RANGE};
use crate::sim::{Env, SimConfig};
pub use env::{realised_label, HighwayEnv};

/// What asking for the experts' law on a benchmark without one is answered.
const LAW_NEEDS_INTENTS: &str =
    "the experts' law drives only on a benchmark of intents (i80-intent)";

/// Scale of actions in the networks' units: acceleration / 3 m/s^2, steering / 0.02 rad.
pub const ACTION_SCALE: [f32; 2] = [1.0 / 3.0, 1.0 / 0.02];

/// The driving task: demonstrations of a [`DemoSet`] replayed in the highway simulator, states of
/// `37 + history` features (the history: all six lags, or four on `i80-intent`), actions `[acceleration m/s^2, steering rad]`, three labels.
#[derive(Clone)]
pub struct HighwayTask {
    set: Arc<DemoSet>,
    sim: SimConfig,
    layout: StateLayout,
    traffic: EvalTraffic,
    primitive: bool,
    law: Option<LawPart>,
}

impl HighwayTask {
    /// A task over `set`; the simulator uses its default configuration (replayed traffic).
    ///
    /// # Errors
    /// [`Error::Data`]: `Empty` for a set without demonstrations, `Shape` for observations of
    /// another width than the simulator's.
    pub fn new(set: Arc<DemoSet>) -> Result<Self> {
        if set.demos.is_empty() {
            return Err(Error::data(DataFault::Empty, "the demo set is empty"));
        }
        if set.obs_size() != OBS_SIZE {
            return Err(Error::data(
                DataFault::Shape,
                format!(
                    "demonstrations have {} features per observation, the simulator {OBS_SIZE}",
                    set.obs_size()
                ),
            ));
        }
        // on a benchmark of intents, the other cars of reactive traffic and the intent autopilot
        // follow its law
        let sim = SimConfig {
            intent: set.intent_law.clone(),
            ..Default::default()
        };
        Ok(HighwayTask {
            layout: state_layout(&set),
            set,
            sim,
            traffic: EvalTraffic::Replay,
            primitive: false,
            law: None,
        })
    }

    /// The same task with `part` of the model's action taken over by the experts' law in every
    /// episode (a diagnostic, [`LawPart`]; `None`: the model's own).
    ///
    /// # Errors
    /// [`Error::Config`] on a benchmark without an intent law, or for the onset on a task without
    /// the onset head.
    pub fn with_law(mut self, part: Option<LawPart>) -> Result<Self> {
        if part.is_some() && self.set.intent_law.is_none() {
            return Err(Error::config("law", LAW_NEEDS_INTENTS));
        }
        if part.is_some_and(LawPart::onset) && !self.layout.phase {
            return Err(Error::config(
                "law",
                "the onset is a part of the onset head's models only",
            ));
        }
        self.law = part;
        Ok(self)
    }

    /// The same task with evaluation episodes in `traffic`.
    pub fn with_traffic(mut self, traffic: EvalTraffic) -> Self {
        self.traffic = traffic;
        self
    }

    /// The same task with only the first `lags` history features of [`super::highway_state::HISTORY_LAGS`] (an
    /// ablation: without the 80- and 130-step lags, on 129-step windows the displacement since
    /// the start); [`Error::Config`] if `lags` is more than the task has.
    pub fn with_history(mut self, lags: usize) -> Result<Self> {
        let have = self.layout.lags;
        if lags > have {
            let why = format!("{lags} lags asked; this benchmark's states have {have}");
            return Err(Error::config("history", why));
        }
        self.layout.lags = lags;
        Ok(self)
    }

    /// The number of history features of its states.
    pub fn history(&self) -> usize {
        self.layout.lags
    }

    /// The layout of its states.
    pub fn layout(&self) -> StateLayout {
        self.layout
    }

    /// The same task with the onset head ([`crate::task::Head::GaussianOnset`]): actions
    /// `[acceleration, steering, begin left, begin right]`, the last two an onset event the
    /// policy chooses (at most one 1), and states that end with the manoeuvre phase. The
    /// experts' event is their decision to change lane, one step before their first steering
    /// toward the target lane (the demonstration's decision frame); [`Error::Data`] on
    /// demonstrations that do not record it (only `i80-intent`'s do).
    pub fn with_onset(mut self) -> Result<Self> {
        if self.set.demos.iter().any(|d| d.intent.is_none()) {
            return Err(Error::data(
                DataFault::Unsupported,
                "the onset head learns the experts' decision to change lane, which only \
                 demonstrations of latent intents record (i80-intent)",
            ));
        }
        self.layout.phase = true;
        Ok(self)
    }

    /// Whether the task has the onset head.
    pub fn onset(&self) -> bool {
        self.layout.phase
    }

    /// The same task with the onset head ([`HighwayTask::with_onset`]) and the lane-change
    /// primitive: once a change begins, the simulator's lane tracker (the experts' own,
    /// [`Env::tracker_steering`]) steers it to the target lane and the policy keeps the
    /// acceleration ([`TaskSpec::primitive`]).
    pub fn with_primitive(self) -> Result<Self> {
        let mut task = self.with_onset()?;
        task.primitive = true;
        Ok(task)
    }

    /// Whether a change, once begun, is steered by the lane-change primitive.
    pub fn primitive(&self) -> bool {
        self.primitive
    }

    /// The same task as a model of `spec` was trained on: its head (the onset head or not) and
    /// its history lags; [`Error::Model`] for a spec of another task or other states.
    pub fn for_spec(self, spec: &TaskSpec) -> Result<Self> {
        let onset = spec.head == crate::task::Head::GaussianOnset;
        let task = match (onset, spec.primitive) {
            (true, true) => self.with_primitive()?,
            (true, false) => self.with_onset()?,
            (false, _) => self,
        };
        let layout = StateLayout::of_size(spec.state_size, onset)?;
        let task = if layout.lags < task.layout.lags {
            task.with_history(layout.lags)?
        } else {
            task
        };
        let mine = task.spec();
        if spec.name != mine.name
            || spec.state_size != mine.state_size
            || spec.head != mine.head
            || spec.primitive != mine.primitive
        {
            return Err(Error::model(
                ModelFault::Mismatch,
                format!(
                    "the model was trained on task `{}` with {} state features ({:?} head); these \
                 demonstrations give `{}` with {} ({:?})",
                    spec.name, spec.state_size, spec.head, mine.name, mine.state_size, mine.head
                ),
            ));
        }
        Ok(task)
    }

    /// The step of demonstration `ep` whose action carries the expert's onset event, and its
    /// direction (-1 left, +1 right): the step before the decision frame, where the expert decided.
    fn expert_onset(&self, ep: usize) -> Option<(usize, i8)> {
        let d = &self.set.demos[ep];
        let frame = d.intent?.decision_frame?;
        let step = frame.checked_sub(d.start_frame + 1)? as usize;
        let dir = match d.skill.index() {
            0 => -1,
            2 => 1,
            _ => return None,
        };
        (step < d.horizon() as usize).then_some((step, dir))
    }

    /// The traffic of evaluation episodes.
    pub fn traffic(&self) -> EvalTraffic {
        self.traffic
    }

    /// The demonstrations.
    pub fn demos(&self) -> &Arc<DemoSet> {
        &self.set
    }
}

impl Task for HighwayTask {
    type Env = HighwayEnv;

    fn spec(&self) -> TaskSpec {
        let mut scale = ACTION_SCALE.to_vec();
        let mut range = vec![
            [ACCEL_RANGE.0 as f32, ACCEL_RANGE.1 as f32],
            [STEER_RANGE.0 as f32, STEER_RANGE.1 as f32],
        ];
        let head = if self.layout.phase {
            scale.extend([1.0, 1.0]);
            range.extend([[0.0, 1.0], [0.0, 1.0]]);
            crate::task::Head::GaussianOnset
        } else {
            crate::task::Head::Gaussian
        };
        TaskSpec {
            name: "highway".into(),
            state_size: self.layout.size(),
            action_size: scale.len(),
            labels: 3,
            action_scale: scale,
            action_range: range,
            head,
            primitive: self.primitive,
            selector_inputs: None,
        }
    }

    fn fingerprint(&self) -> String {
        self.set.checksum()
    }

    fn episodes(&self, split: Split) -> Vec<usize> {
        self.set.indices(split)
    }

    fn label(&self, ep: usize) -> usize {
        self.set.demos[ep].skill.index()
    }

    fn horizon(&self, ep: usize) -> usize {
        self.set.demos[ep].horizon() as usize
    }

    fn expert(&self, split: Split) -> ExpertData {
        let mut out = ExpertData::default();
        let mut state = vec![0f32; self.layout.size()];
        let commit = self.sim.intent.as_ref().map_or(0.0, |l| l.commit_x_m);
        let ad = self.spec().action_size;
        let (mut a, mut prev) = (vec![0f32; ad], vec![0f32; ad]);
        for i in self.set.indices(split) {
            let d = &self.set.demos[i];
            let ys: Vec<f32> = d.positions.chunks(2).map(|p| p[1]).collect();
            let half = 0.5 * d.start.length;
            let mut m = Manoeuvre::default();
            prev.fill(0.0);
            for t in 0..d.horizon() as usize {
                let front = f64::from(d.positions[2 * t]) + half;
                let obs = &d.obs[t * OBS_SIZE..(t + 1) * OBS_SIZE];
                self.layout.write(obs, &ys[..=t], front, commit, &mut state);
                if let Some(k) = self.layout.phase_index() {
                    state[k] = m.phase();
                }
                out.states.extend_from_slice(&state);
                self.expert_action(i, t, &mut a);
                if self.primitive && m.active() {
                    // the primitive's steering is not the policy's to imitate
                    a[super::PRIMITIVE_DIM] = 0.0;
                }
                if self.layout.phase {
                    m.begin(observed_lane(obs), onset_direction(&a));
                    m.after_step(f64::from(ys[t + 1]), &self.sim.road);
                }
                out.actions.extend_from_slice(&a);
                out.prev_actions.extend_from_slice(&prev);
                prev.copy_from_slice(&a);
                out.labels.push(d.skill.index());
                out.episode.push(i);
            }
        }
        out
    }

    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)> {
        let d = &self.set.demos[ep];
        d.positions
            .chunks(2)
            .map(|p| (p[0] as f64, p[1] as f64))
            .collect()
    }

    fn scene(&self, ep: usize) -> usize {
        self.set.demos[ep].scene
    }

    fn label_prior(&self, ep: usize) -> Option<Vec<f64>> {
        self.set.demos[ep]
            .intent
            .map(|it| it.probabilities.iter().map(|&p| f64::from(p)).collect())
    }

    fn crossing(&self, ep: usize) -> Option<usize> {
        let d = &self.set.demos[ep];
        d.event_frame
            .map(|f| f.saturating_sub(d.start_frame) as usize)
    }

    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]) {
        out[..2].copy_from_slice(&self.set.demos[ep].actions[2 * t..2 * t + 2]);
        if self.layout.phase {
            out[2..4].fill(0.0);
            if let Some((_, dir)) = self.expert_onset(ep).filter(|&(s, _)| s == t) {
                out[if dir < 0 { 2 } else { 3 }] = 1.0;
            }
        }
    }

    fn make_env(&self) -> Result<HighwayEnv> {
        Ok(HighwayEnv {
            set: self.set.clone(),
            traffic: self.traffic,
            env: Env::new(self.sim.clone())?,
            history: LateralHistory::default(),
            layout: self.layout,
            manoeuvre: Manoeuvre::default(),
            primitive: self.primitive,
            start_lane: 0,
            law: self.law,
            direction: 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::small_intent_set as intent_set;
    use crate::sim::Outcome;
    use crate::task::{EpisodeEnd, Horizon, TaskEnv};

    /// On `i80-intent` states stop at the 40-step lag and end with the route features; the
    /// expert's states are the ones an environment replaying its actions observes.
    #[test]
    fn states_on_i80_intent_stop_at_the_40_step_lag_and_end_with_the_route() {
        use crate::task::highway_state::{
            history_features, route_features, state_from, HISTORY_LAGS, INTENT_HISTORY,
            INTENT_STATE_SIZE, ROUTE_FEATURES,
        };
        let set = intent_set(3);
        let task = HighwayTask::new(set.clone()).unwrap();
        let sd = task.spec().state_size;
        assert_eq!(sd, INTENT_STATE_SIZE);
        let e = task.expert(Split::Train);
        assert_eq!(e.states.len(), e.labels.len() * sd);
        // the same history features as the full history's first four
        let ep = e.episode[0];
        let d = &set.demos[ep];
        let ys: Vec<f32> = d.positions.chunks(2).map(|p| p[1]).collect();
        let mut full = [0f32; HISTORY_LAGS.len()];
        history_features(&ys, 0, &mut full);
        assert_eq!(
            &e.states[OBS_SIZE..OBS_SIZE + INTENT_HISTORY],
            &full[..INTENT_HISTORY]
        );
        // then the route features of the observation and the front's position
        let commit = set.intent_law.as_ref().unwrap().commit_x_m;
        let mut route = [0f32; ROUTE_FEATURES];
        let front = |t: usize| f64::from(d.positions[2 * t]) + 0.5 * d.start.length;
        route_features(&d.obs[..OBS_SIZE], front(0), commit, &mut route);
        assert_eq!(&e.states[OBS_SIZE + INTENT_HISTORY..sd], &route);
        assert!(route[0] < 0.0, "a window starts before the commit point");
        let s = state_from(&d.obs[..OBS_SIZE], &ys[..60], Some(250.0), sd).unwrap();
        history_features(&ys, 59, &mut full);
        assert_eq!(
            &s[OBS_SIZE..OBS_SIZE + INTENT_HISTORY],
            &full[..INTENT_HISTORY]
        );
        // an environment replaying the expert's actions observes the expert's states
        let mut env = task.make_env().unwrap();
        env.reset(ep, Horizon::Demo).unwrap();
        let mut st = vec![0f32; sd];
        let mut a = [0f32; 2];
        for t in 0..60 {
            env.state(&mut st);
            let want = &e.states[t * sd..(t + 1) * sd];
            let worst = st
                .iter()
                .zip(want)
                .fold(0f32, |m, (p, q)| m.max((p - q).abs()));
            assert!(worst < 1e-3, "step {t}: {worst}\n{st:?}\n{want:?}");
            task.expert_action(ep, t, &mut a);
            env.step(&a);
        }
    }

    /// A reached destination, a collision and leaving the road end the episode in a terminal
    /// state; the demonstration's horizon and the evaluation's time limit only cut it.
    #[test]
    fn a_reached_destination_terminates_and_the_horizon_truncates() {
        let task = HighwayTask::new(crate::algo::tests::benchmark()).unwrap();
        let mut env = task.make_env().unwrap();
        let mut seen = Vec::new();
        for ep in task.episodes(Split::Test).into_iter().take(6) {
            for horizon in [Horizon::Evaluation, Horizon::Demo] {
                env.reset(ep, horizon).unwrap();
                let step = loop {
                    let a = env.env_mut().autopilot_action();
                    let step = env.step(&[a[0] as f32, a[1] as f32]);
                    if step.done() {
                        break step;
                    }
                };
                let outcome = env.env().info().outcome.unwrap();
                let want = if outcome == Outcome::TimeLimit {
                    EpisodeEnd::Truncated
                } else {
                    EpisodeEnd::Terminated
                };
                assert_eq!(
                    step.end,
                    Some(want),
                    "episode {ep} {horizon:?}: {outcome:?}"
                );
                seen.push(outcome);
            }
        }
        // the autopilot arrives within most demonstrations' horizons and is cut in the others
        for o in [Outcome::ReachedEnd, Outcome::TimeLimit] {
            assert!(seen.contains(&o), "no {o:?} among {seen:?}");
        }
    }

    /// At beta 0 and kappa 0 the label is a pure route intent with no cue: a softmax regression
    /// on the whole state (observation, history and route features) tells it no better than the
    /// most frequent label, at the window's start and at the commit point; 3 s past the commit
    /// point, when most lateral intents have begun their change, the same regression reads them
    /// (the check can fail).
    #[test]
    fn at_beta_0_and_kappa_0_the_whole_state_tells_nothing_before_the_decision() {
        use crate::data::intent::tests::{build, headline, prior, softmax_accuracy};
        let set = Arc::new(build(0.0, 0.0));
        let task = HighwayTask::new(set.clone()).unwrap();
        let sd = task.spec().state_size;
        let test = headline(&set);
        let base = prior(&test);
        let rows = |split: Split, after: Option<u32>| -> Vec<(Vec<f64>, usize)> {
            let e = task.expert(split);
            let mut first = std::collections::BTreeMap::new();
            for (i, &ep) in e.episode.iter().enumerate() {
                first.entry(ep).or_insert(i);
            }
            first
                .into_iter()
                .filter(|(ep, _)| {
                    split != Split::Test
                        || (2..=5).contains(&set.demos[*ep].intent.unwrap().start_lane)
                })
                .map(|(ep, i0)| {
                    let d = &set.demos[ep];
                    let t = after.map_or(0, |a| {
                        (d.intent.unwrap().commit_frame + a - d.start_frame) as usize
                    });
                    let row = &e.states[(i0 + t) * sd..(i0 + t + 1) * sd];
                    (row.iter().map(|&v| f64::from(v)).collect(), e.labels[i0])
                })
                .collect()
        };
        for after in [None, Some(0)] {
            let test_rows = rows(Split::Test, after);
            assert_eq!(test_rows.len(), test.len());
            let acc = softmax_accuracy(&rows(Split::Train, after), &test_rows);
            eprintln!("{after:?}: whole state {acc:.3}, prior {base:.3}");
            assert!(
                acc <= base + 0.08,
                "{after:?}: whole state {acc:.3}, prior {base:.3}"
            );
        }
        let late = softmax_accuracy(&rows(Split::Train, Some(30)), &rows(Split::Test, Some(30)));
        assert!(late >= base + 0.1, "3 s on: {late:.3}, prior {base:.3}");
    }

    /// With the onset head the expert's event is its decision, one step before its first
    /// steering toward the target lane, and the manoeuvre phase is on from that steering until
    /// it has settled in the target lane; an environment replaying the expert's actions, events
    /// included, observes the same phase (the same rule on the same trajectory), and masks what
    /// a state does not allow.
    #[test]
    fn the_onset_head_marks_the_decision_and_the_phase_follows_the_change() {
        use crate::task::highway_state::{onset_mask, MANOEUVRE_MAX_STEPS};
        let set = intent_set(4);
        let plain = HighwayTask::new(set.clone()).unwrap();
        assert!(
            HighwayTask::new(crate::algo::tests::benchmark())
                .unwrap()
                .with_onset()
                .is_err(),
            "i80-synthetic records no decisions"
        );
        let task = plain.clone().with_onset().unwrap();
        let spec = task.spec();
        assert_eq!(spec.head, crate::task::Head::GaussianOnset);
        assert_eq!(
            (spec.action_size, spec.state_size),
            (4, plain.spec().state_size + 1)
        );
        let layout = task.layout();
        let phase = layout.phase_index().unwrap();
        let e = task.expert(Split::Train);
        let (sd, ad) = (spec.state_size, spec.action_size);
        let mut checked = 0;
        let mut env = task.make_env().unwrap();
        for ep in task.episodes(Split::Train) {
            let d = &set.demos[ep];
            let rows: Vec<usize> = (0..e.len()).filter(|&i| e.episode[i] == ep).collect();
            let events: Vec<usize> = rows
                .iter()
                .copied()
                .filter(|&i| e.actions[i * ad + 2] + e.actions[i * ad + 3] > 0.5)
                .collect();
            let decision = d.intent.unwrap().decision_frame;
            match (d.skill.index(), decision) {
                (1, _) | (_, None) => assert!(events.is_empty(), "{ep}: {events:?}"),
                (c, Some(f)) => {
                    assert_eq!(events.len(), 1, "{ep}");
                    let t = events[0] - rows[0];
                    assert_eq!(
                        t as u32 + 1,
                        f - d.start_frame,
                        "one step before the decision"
                    );
                    assert_eq!(e.actions[events[0] * ad + if c == 0 { 2 } else { 3 }], 1.0);
                    // the event's state allows it; the phase is off before and on after it
                    let s = &e.states[events[0] * sd..(events[0] + 1) * sd];
                    assert!(onset_mask(s, layout, Some(c))[if c == 0 { 0 } else { 1 }]);
                    assert_eq!(s[phase], 0.0);
                    let on: Vec<usize> = rows
                        .iter()
                        .copied()
                        .filter(|&i| e.states[i * sd + phase] > 0.5)
                        .collect();
                    assert_eq!(on.first(), Some(&(events[0] + 1)), "{ep}");
                    assert!(on.len() < MANOEUVRE_MAX_STEPS as usize + 1);
                    assert!(on.windows(2).all(|w| w[1] == w[0] + 1), "one stretch");
                    // while it is on, no event is allowed
                    let busy = &e.states[on[0] * sd..(on[0] + 1) * sd];
                    assert_eq!(onset_mask(busy, layout, Some(c)), [false, false]);
                    checked += 1;
                }
            }
            // replayed with the expert's actions, events included, the environment observes the
            // expert's states, the phase with them
            env.reset(ep, Horizon::Demo).unwrap();
            let mut st = vec![0f32; sd];
            for &i in &rows {
                env.state(&mut st);
                assert_eq!(st[phase], e.states[i * sd + phase], "{ep} row {i}");
                env.step(&e.actions[i * ad..(i + 1) * ad]);
            }
        }
        assert!(checked >= 3, "{checked} decisions checked");
    }

    /// With the lane-change primitive the environment steers a change once begun: the expert
    /// data records no steering of the policy's (0) exactly while the phase is on, and those
    /// rows' steering weighs 0 in the log-probability; replayed as recorded, the expert's events
    /// with that zero steering still bring the ego into the expert's target lane, while the same
    /// actions without the primitive leave it in its own.
    #[test]
    fn the_primitive_steers_a_begun_change_into_the_target_lane() {
        let set = intent_set(4);
        let onset = HighwayTask::new(set.clone()).unwrap().with_onset().unwrap();
        let task = HighwayTask::new(set.clone())
            .unwrap()
            .with_primitive()
            .unwrap();
        let spec = task.spec();
        assert!(spec.primitive && !onset.spec().primitive);
        let phase = task.layout().phase_index().unwrap();
        let (sd, ad, g) = (spec.state_size, spec.action_size, spec.gaussian_dims());
        let e = task.expert(Split::Train);
        let weights = spec.gaussian_weights(&e.states);
        for i in 0..e.len() {
            let on = e.states[i * sd + phase] > 0.5;
            let steer = e.actions[i * ad + super::super::PRIMITIVE_DIM];
            assert!(
                !on || steer == 0.0,
                "row {i}: the primitive's steering recorded"
            );
            assert_eq!(weights[i * g + 1], if on { 0.0 } else { 1.0 }, "row {i}");
            assert_eq!(weights[i * g], 1.0, "the acceleration stays the policy's");
        }
        let mut checked = 0;
        let (mut with, mut without) = (task.make_env().unwrap(), onset.make_env().unwrap());
        for ep in task.episodes(Split::Train) {
            let c = task.label(ep);
            if c == 1 || task.expert_onset(ep).is_none() {
                continue;
            }
            let rows: Vec<usize> = (0..e.len()).filter(|&i| e.episode[i] == ep).collect();
            let mut realised = Vec::new();
            for env in [&mut with, &mut without] {
                env.reset(ep, Horizon::Demo).unwrap();
                for &i in &rows {
                    if env.step(&e.actions[i * ad..(i + 1) * ad]).done() {
                        break;
                    }
                }
                realised.push(env.realised_label());
            }
            assert_eq!(realised, [Some(c), Some(1)], "episode {ep}, label {c}");
            checked += 1;
        }
        assert!(checked >= 3, "{checked} changes checked");
    }
}

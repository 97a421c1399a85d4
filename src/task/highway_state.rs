//! What a driving policy sees: the simulator's observation, the ego's lateral history, and on a
//! benchmark of latent intents the route features (`task::tracker` builds these states for
//! clients that step a simulator themselves).
//!
//! A state is laid out as [`StateLayout`] says:
//!
//! | indices | features |
//! |---|---|
//! | 0..37 | the observation (`sim::observe`) |
//! | 37..37 + lags | the lateral displacement over the last 5, 10, 20, 40, 80 and 130 steps ([`HISTORY_LAGS`]), / 3.7 m: all six, or four on `i80-intent` |
//! | then, on `i80-intent`, 9 | the route features ([`route_features`]) |
//! | last, with the onset head, 1 | the manoeuvre phase: 1 while a lane change the policy began is under way ([`Manoeuvre`]) |
//!
//! The route features are label-independent functions of where the ego is and of the gaps it
//! could take: how far its front is past the commit point (where the benchmark's drivers draw
//! their intent), and per adjacent lane the time gaps to the leader and to the follower and the
//! times to close on them. They are in the observation's gaps and speeds already, but as the
//! products and ratios gap acceptance reads, which a small network does not find from the few
//! lane-change onsets of a training set.

use crate::data::DemoSet;
use crate::error::{DataFault, Error, Result};
use crate::sim::intent::IntentLaw;
use crate::sim::observe::{NEIGHBOUR_RANGE_M, OBS_SIZE};
use crate::sim::road::{Road, THROUGH_LANES};
use crate::sim::Env;

/// Lags (steps) of the history features appended to the highway observation.
pub const HISTORY_LAGS: [usize; 6] = [5, 10, 20, 40, 80, 130];
/// History features on a benchmark of latent intents (`i80-intent`): the lags up to 40 steps
/// only. On 129-step windows the lags of 80 and 130 are the displacement since the start, a
/// copy in hindsight of the label, where the label is an intent rather than what was done.
pub const INTENT_HISTORY: usize = 4;
/// The route features of a state on a benchmark of latent intents ([`route_features`]).
pub const ROUTE_FEATURES: usize = 9;
/// Length of a highway state: the kinematic observation plus the history features.
pub const HIGHWAY_STATE_SIZE: usize = OBS_SIZE + HISTORY_LAGS.len();
/// Length of a state on a benchmark of latent intents ([`StateLayout::intent`]).
pub const INTENT_STATE_SIZE: usize = OBS_SIZE + INTENT_HISTORY + ROUTE_FEATURES;
/// Lane width used to scale the history features (m).
const HISTORY_SCALE_M: f32 = 3.7;
/// Times of the route features are capped at this many seconds (and scaled by it): beyond it a
/// gap is as good as free.
pub const ROUTE_TIME_CAP_S: f32 = 6.0;
/// The distance past the commit point is scaled by this (m) and clamped to +-1.
pub const ROUTE_DISTANCE_SCALE_M: f32 = 100.0;

/// What a driving state holds after the observation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateLayout {
    /// How many of [`HISTORY_LAGS`].
    pub lags: usize,
    /// Whether the route features follow.
    pub route: bool,
    /// Whether the manoeuvre phase ends the state (the onset head's tasks).
    pub phase: bool,
}

impl StateLayout {
    /// All six lags, no route features (`i80-synthetic`, NGSIM).
    pub const FULL: StateLayout = StateLayout {
        lags: HISTORY_LAGS.len(),
        route: false,
        phase: false,
    };

    /// A benchmark of latent intents: four lags, then the route features.
    pub fn intent() -> Self {
        StateLayout {
            lags: INTENT_HISTORY,
            route: true,
            phase: false,
        }
    }

    /// Values in a state.
    pub fn size(&self) -> usize {
        OBS_SIZE + self.lags + if self.route { ROUTE_FEATURES } else { 0 } + usize::from(self.phase)
    }

    /// The layout of a state of `size` values (`phase`: a model with the onset head, whose
    /// states end with the manoeuvre phase): 37 to 43 are the observation and 0 to 6 lags,
    /// [`INTENT_STATE_SIZE`] the layout of a benchmark of intents.
    pub fn of_size(size: usize, phase: bool) -> Result<Self> {
        let rest = size.saturating_sub(usize::from(phase));
        let layout = if rest == INTENT_STATE_SIZE {
            Ok(StateLayout::intent())
        } else if (OBS_SIZE..=HIGHWAY_STATE_SIZE).contains(&rest) {
            Ok(StateLayout {
                lags: rest - OBS_SIZE,
                route: false,
                phase: false,
            })
        } else {
            Err(Error::data(
                DataFault::Shape,
                format!(
                    "a driving state has {OBS_SIZE} to {HIGHWAY_STATE_SIZE} values, or \
                 {INTENT_STATE_SIZE} on a benchmark of intents (one more with the onset head's \
                 manoeuvre phase), not {size}"
                ),
            ))
        };
        layout.map(|l| StateLayout { phase, ..l })
    }

    /// Index of the manoeuvre phase in a state, if it has one.
    pub fn phase_index(&self) -> Option<usize> {
        self.phase.then(|| self.size() - 1)
    }

    /// Write the state (length [`size`](Self::size)) of an observation, the ego's lateral
    /// positions since the episode's start (the last one current), its front's position along
    /// the road and the commit point (m).
    /// The manoeuvre phase, if the layout has one, is left as it is: the caller writes it
    /// ([`StateLayout::phase_index`]).
    pub fn write(&self, obs: &[f32], ys: &[f32], front_x: f64, commit_x: f64, out: &mut [f32]) {
        out[..OBS_SIZE].copy_from_slice(obs);
        let lags_end = OBS_SIZE + self.lags;
        history_features(ys, ys.len() - 1, &mut out[OBS_SIZE..lags_end]);
        if self.route {
            route_features(
                obs,
                front_x,
                commit_x,
                &mut out[lags_end..lags_end + ROUTE_FEATURES],
            );
        }
    }
}

/// The layout of the states of a task on `set`: [`StateLayout::intent`] on a set of latent
/// intents (four lags and the route features), all six lags otherwise.
pub fn state_layout(set: &DemoSet) -> StateLayout {
    if set.demos.iter().any(|d| d.intent.is_some()) {
        StateLayout::intent()
    } else {
        StateLayout::FULL
    }
}

/// The number of history features of states on `set` ([`state_layout`]).
pub fn history_size(set: &DemoSet) -> usize {
    state_layout(set).lags
}

/// The history features of step `t` given the ego's lateral positions `ys[0..=t]` since the
/// episode start: `(y_t - y_{max(t - k, 0)}) / 3.7 m` for the first `out.len()` lags k of
/// [`HISTORY_LAGS`]. They
/// carry the recent lateral motion (the paper feeds its networks state sequences t-k..t), without
/// which the label of a step after a completed lane change cannot be told from the state.
pub fn history_features(ys: &[f32], t: usize, out: &mut [f32]) {
    for (o, &k) in out.iter_mut().zip(&HISTORY_LAGS) {
        *o = (ys[t] - ys[t.saturating_sub(k)]) / HISTORY_SCALE_M;
    }
}

/// The [`ROUTE_FEATURES`] route features of an observation `obs` (`sim::observe`'s layout) of
/// an ego whose front is at `front_x` on a road whose drivers commit at `commit_x` (m):
///
/// | index | feature |
/// |---|---|
/// | 0 | the front's distance past the commit point, / 100 m, clamped to +-1 |
/// | 1, 5 | left, right lane: the time gap to the leader, its gap over the ego's speed |
/// | 2, 6 | the time gap of the follower, its gap over its own speed |
/// | 3, 7 | the time to close on the leader (gap over the closing speed, if the ego is faster) |
/// | 4, 8 | the time the follower takes to close (if it is faster) |
///
/// Times are in seconds, capped at [`ROUTE_TIME_CAP_S`] and divided by it; a lane without a car
/// within the observation's range (or without a lane) reads 1 (free).
pub fn route_features(obs: &[f32], front_x: f64, commit_x: f64, out: &mut [f32]) {
    let cap = ROUTE_TIME_CAP_S;
    let time = |num: f32, den: f32| {
        if den > 1e-3 {
            (num / den).clamp(0.0, cap) / cap
        } else {
            1.0
        }
    };
    out[0] = ((front_x - commit_x) as f32 / ROUTE_DISTANCE_SCALE_M).clamp(-1.0, 1.0);
    let v = obs[0] * 30.0;
    // slots: ahead left, own, right; behind left, own, right (4 values each from index 13)
    let slot = |k: usize| &obs[13 + 4 * k..17 + 4 * k];
    for (side, (ahead, behind)) in [(0usize, 3usize), (2, 5)].into_iter().enumerate() {
        let o = &mut out[1 + 4 * side..5 + 4 * side];
        let (a, b) = (slot(ahead), slot(behind));
        let range = NEIGHBOUR_RANGE_M as f32;
        if a[0] > 0.5 {
            let (gap, lead) = (a[1] * range, v + a[2] * 30.0);
            o[0] = time(gap, v);
            o[2] = time(gap, v - lead);
        } else {
            (o[0], o[2]) = (1.0, 1.0);
        }
        if b[0] > 0.5 {
            let (gap, follow) = (b[1] * range, v + b[2] * 30.0);
            o[1] = time(gap, follow);
            o[3] = time(gap, follow - v);
        } else {
            (o[1], o[3]) = (1.0, 1.0);
        }
    }
}

/// Steps after which a lane change the policy began ends, settled or not (an abort).
pub const MANOEUVRE_MAX_STEPS: u32 = 80;
/// A lane change has settled once the ego is in its target lane within this of its centre (m).
pub const SETTLE_M: f64 = 0.2;

/// A lane change the policy began with its onset event: under way from the step after the
/// event until the ego has settled in the target lane ([`SETTLE_M`]) or
/// [`MANOEUVRE_MAX_STEPS`] have passed. The same rule gives the experts' phase (from their
/// decision frame) and the policy's (from its event), so the phase input means the same in both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Manoeuvre {
    target: Option<u8>,
    steps: u32,
}

impl Manoeuvre {
    /// Whether a change is under way.
    pub fn active(&self) -> bool {
        self.target.is_some()
    }

    /// The phase input: 1 while a change is under way, 0 otherwise.
    pub fn phase(&self) -> f32 {
        f32::from(u8::from(self.active()))
    }

    /// The lane a change under way goes to.
    pub fn target(&self) -> Option<u8> {
        self.target
    }

    /// Begin a change from `lane` one lane in `direction` (-1 left, +1 right), unless one is
    /// under way or there is no such lane; whether it began.
    pub fn begin(&mut self, lane: u8, direction: i8) -> bool {
        let to = i16::from(lane) + i16::from(direction);
        if self.active() || direction == 0 || !(1..=i16::from(THROUGH_LANES)).contains(&to) {
            return false;
        }
        (self.target, self.steps) = (Some(to as u8), 0);
        true
    }

    /// Before a step of `env` with `action`: the steering to apply (with the lane-change
    /// `primitive`, the lane tracker's toward the target of a change under way; otherwise the
    /// action's), and a change begun by the action's onset event.
    pub fn before_step(&mut self, env: &Env, action: &[f32], primitive: bool) -> f64 {
        let steer = match self.target.filter(|_| primitive) {
            Some(lane) => env.tracker_steering(lane),
            None => f64::from(action[1]),
        };
        self.begin(env.ego_view().lane, onset_direction(action));
        steer
    }

    /// After a step that left the ego at lateral position `y` on `road`.
    pub fn after_step(&mut self, y: f64, road: &Road) {
        if let Some(t) = self.target {
            self.steps += 1;
            let settled = road.lane_at(y) == t && (y - road.lane_center(t)).abs() < SETTLE_M;
            if settled || self.steps >= MANOEUVRE_MAX_STEPS {
                self.target = None;
            }
        }
    }
}

/// The direction of an onset action's event: -1 begin left, +1 begin right, 0 none.
pub fn onset_direction(action: &[f32]) -> i8 {
    match action.get(2..4) {
        Some(&[l, _]) if l > 0.5 => -1,
        Some(&[_, r]) if r > 0.5 => 1,
        _ => 0,
    }
}

/// The lane of an observation (its lane one-hot, indices 3..=9; lane 1 leftmost).
pub fn observed_lane(obs: &[f32]) -> u8 {
    (0..7)
        .find(|&l| obs[3 + l] > 0.5)
        .map_or(1, |l| l as u8 + 1)
}

/// Which onset events a raw state of `layout` allows, `[begin left, begin right]`: none while a
/// change is under way, none toward a lane that does not exist (left of lane 1, right of lane 6
/// or into the ramp), and for a generator told `label` (0 left, 1 keep, 2 right) only toward
/// its lane (none for keep); `None` for an unconditioned generator, which may begin either.
pub fn onset_mask(state: &[f32], layout: StateLayout, label: Option<usize>) -> [bool; 2] {
    let busy = layout.phase_index().is_some_and(|i| state[i] > 0.5);
    let lane = observed_lane(&state[..OBS_SIZE]);
    let left = !busy && lane >= 2 && label.is_none_or(|c| c == 0);
    let right = !busy && lane < THROUGH_LANES && label.is_none_or(|c| c == 2);
    [left, right]
}

/// The commit point of `env`'s drivers: its intent law's, or the headline benchmark's where it
/// has none (a page's live traffic).
pub fn commit_point(env: &Env) -> f64 {
    env.config()
        .intent
        .as_ref()
        .map_or(IntentLaw::default().commit_x_m, |l| l.commit_x_m)
}

/// The ego's lateral positions since the episode's start, from which a state's history
/// features are built; one entry per state.
#[derive(Clone, Debug, Default)]
pub struct LateralHistory {
    ys: Vec<f32>,
}

impl LateralHistory {
    /// Start over at `env`'s current state (right after a reset).
    pub fn reset(&mut self, env: &Env) {
        self.ys.clear();
        self.ys.push(env.ego().y as f32);
    }

    /// Add `env`'s current state (after a step).
    pub fn record(&mut self, env: &Env) {
        self.ys.push(env.ego().y as f32);
    }

    /// States recorded since the reset.
    pub fn len(&self) -> usize {
        self.ys.len()
    }

    /// Whether nothing has been recorded.
    pub fn is_empty(&self) -> bool {
        self.ys.is_empty()
    }

    /// Write the state of `env` now, laid out as `layout` says, into `out` (with `phase`, the
    /// manoeuvre phase, where the layout has one).
    pub fn state(&self, env: &Env, layout: StateLayout, phase: f32, out: &mut [f32]) {
        let mut obs = [0f32; OBS_SIZE];
        env.observe(&mut obs);
        let e = env.ego();
        let front = e.x + 0.5 * e.length;
        layout.write(&obs, &self.ys, front, commit_point(env), out);
        if let Some(k) = layout.phase_index() {
            out[k] = phase;
        }
    }
}

/// A state of `state_size` values from an observation and the ego's lateral positions y (m)
/// since the episode's start (the last one current), for clients that keep the history
/// themselves; a state with route features also needs the ego's front position along the road
/// (`front_x`, m; the commit point is the headline benchmark's).
///
/// # Errors
/// [`Error::Data`]: `Shape` for an observation or `state_size` of the wrong size, `Empty`
/// for no lateral position, `Missing` for route features without `front_x`, `NotFinite` for a
/// non-finite `front_x`.
pub fn state_from(
    observation: &[f32],
    lateral_positions: &[f32],
    front_x: Option<f64>,
    state_size: usize,
) -> Result<Vec<f32>> {
    let layout = StateLayout::of_size(state_size, false)?;
    if observation.len() != OBS_SIZE {
        return Err(Error::data(
            DataFault::Shape,
            format!(
                "observation must have {OBS_SIZE} values, got {}",
                observation.len()
            ),
        ));
    }
    if lateral_positions.is_empty() {
        return Err(Error::data(
            DataFault::Empty,
            "lateralPositions must hold at least the current y",
        ));
    }
    let front = match (layout.route, front_x) {
        (true, None) => {
            return Err(Error::data(
                DataFault::Missing,
                format!(
                    "a state of {state_size} values has route features: give the ego's front \
                 position along the road (frontX, m)"
                ),
            ))
        }
        (_, x) => x.unwrap_or(0.0),
    };
    if !front.is_finite() {
        return Err(Error::data(
            DataFault::NotFinite,
            format!("frontX must be finite, got {front}"),
        ));
    }
    let mut s = vec![0f32; state_size];
    let commit = IntentLaw::default().commit_x_m;
    layout.write(observation, lateral_positions, front, commit, &mut s);
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An observation with the ego at 20 m/s and the four adjacent slots set by hand.
    fn scene() -> [f32; OBS_SIZE] {
        let mut o = [0f32; OBS_SIZE];
        o[0] = 20.0 / 30.0;
        let mut put = |k: usize, gap: f32, rel: f32| {
            o[13 + 4 * k..17 + 4 * k].copy_from_slice(&[1.0, gap / 100.0, rel / 30.0, 0.0]);
        };
        put(0, 30.0, -5.0); // left leader 30 m ahead at 15 m/s
        put(3, 10.0, 5.0); // left follower 10 m behind at 25 m/s
        put(2, 50.0, 2.0); // right leader 50 m ahead at 22 m/s (pulling away)
        o[13 + 4 * 5..17 + 4 * 5].copy_from_slice(&[0.0, 1.0, 0.0, 0.0]); // nobody behind right
        o
    }

    #[test]
    fn route_features_on_a_hand_made_scene() {
        let mut f = [0f32; ROUTE_FEATURES];
        route_features(&scene(), 250.0, 230.0, &mut f);
        let close = |a: f32, b: f32| (a - b).abs() < 1e-5;
        let cap = ROUTE_TIME_CAP_S;
        assert!(close(f[0], 0.2), "20 m past the commit point: {f:?}");
        // left: leader 30 m at 20 m/s is 1.5 s; closing at 5 m/s, 6 s (the cap)
        assert!(close(f[1], 1.5 / cap) && close(f[3], 1.0), "{f:?}");
        // left follower: 10 m at its 25 m/s is 0.4 s; it closes at 5 m/s: 2 s
        assert!(close(f[2], 0.4 / cap) && close(f[4], 2.0 / cap), "{f:?}");
        // right: leader 50 m at 20 m/s is 2.5 s, and it pulls away (never closes)
        assert!(close(f[5], 2.5 / cap) && close(f[7], 1.0), "{f:?}");
        // nobody behind on the right: free
        assert!(close(f[6], 1.0) && close(f[8], 1.0), "{f:?}");
        // far before and far past the commit point the distance is clamped
        route_features(&scene(), 0.0, 230.0, &mut f);
        assert_eq!(f[0], -1.0);
        route_features(&scene(), 900.0, 230.0, &mut f);
        assert_eq!(f[0], 1.0);
    }

    #[test]
    fn layouts_follow_from_the_state_size() {
        assert_eq!(StateLayout::of_size(43, false).unwrap(), StateLayout::FULL);
        assert_eq!(StateLayout::of_size(41, false).unwrap().lags, 4);
        assert!(!StateLayout::of_size(41, false).unwrap().route);
        let onset = StateLayout::of_size(INTENT_STATE_SIZE + 1, true).unwrap();
        assert!(onset.route && onset.phase && onset.lags == INTENT_HISTORY);
        assert_eq!(onset.phase_index(), Some(INTENT_STATE_SIZE));
        assert_eq!(
            StateLayout::of_size(INTENT_STATE_SIZE, false).unwrap(),
            StateLayout::intent()
        );
        assert_eq!(StateLayout::intent().size(), 50);
        for bad in [36, 44, 49, 51] {
            assert!(StateLayout::of_size(bad, false).is_err(), "{bad}");
        }
        let obs = scene();
        let ys = [1.0f32, 1.2, 1.5];
        let s = state_from(&obs, &ys, Some(250.0), INTENT_STATE_SIZE).unwrap();
        assert_eq!(&s[..OBS_SIZE], &obs);
        assert!((s[OBS_SIZE] - 0.5 / 3.7).abs() < 1e-6);
        let mut route = [0f32; ROUTE_FEATURES];
        route_features(&obs, 250.0, IntentLaw::default().commit_x_m, &mut route);
        assert_eq!(&s[OBS_SIZE + INTENT_HISTORY..], &route);
        let e = state_from(&obs, &ys, None, INTENT_STATE_SIZE).unwrap_err();
        assert!(e.to_string().contains("frontX"), "{e}");
        assert!(state_from(&obs, &ys, Some(f64::NAN), INTENT_STATE_SIZE).is_err());
        assert_eq!(state_from(&obs, &ys, None, 41).unwrap().len(), 41);
    }
}

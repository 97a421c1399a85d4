//! A tiny labelled task for tests and for reading how a task is built: a point on a line whose
//! label says go left (to -1), stay (at 0) or go right (to +1), and whose state carries a cue that
//! tells the label from the situation, as the highway's history features do.

use super::{EnvStep, EpisodeEnd, ExpertData, Horizon, Task, TaskEnv, TaskSpec};
use crate::data::Split;
use crate::error::Result;

/// A point on a line: the label says go left, stay or go right, and a cue in the state (the
/// "situation") tells which. Can be told to return NaN states.
#[derive(Clone, Debug, Default)]
pub struct LineTask {
    /// From this step on, states hold a NaN (to test how bad environments are refused).
    pub nan_after: Option<usize>,
}

/// An environment of [`LineTask`].
pub struct LineEnv {
    cue: f32,
    x: f32,
    v: f32,
    t: usize,
    nan_after: Option<usize>,
}

/// Steps of a line episode.
pub const LINE_H: usize = 20;

impl LineEnv {
    fn new(nan_after: Option<usize>) -> Self {
        LineEnv {
            cue: 0.0,
            x: 0.0,
            v: 0.0,
            t: 0,
            nan_after,
        }
    }
}

/// The expert's action for label `c` at position `x` and velocity `v`: a PD controller to
/// `c - 1`.
pub fn line_expert(c: usize, x: f32, v: f32) -> f32 {
    let target = (c as f32 - 1.0) * 1.0;
    (2.0 * (target - x) - 1.5 * v).clamp(-1.0, 1.0)
}

impl TaskEnv for LineEnv {
    fn reset(&mut self, ep: usize, _: Horizon) -> Result<()> {
        self.x = (ep as f32 * 0.37).sin() * 0.1;
        self.cue = (ep % 3) as f32 - 1.0;
        self.v = 0.0;
        self.t = 0;
        Ok(())
    }
    fn state(&self, out: &mut [f32]) {
        let nan = self.nan_after.is_some_and(|k| self.t >= k);
        out[0] = if nan { f32::NAN } else { self.x };
        out[1] = self.v;
        out[2] = self.cue;
    }
    fn step(&mut self, a: &[f32]) -> EnvStep {
        self.v += 0.2 * a[0];
        self.x += 0.2 * self.v;
        self.t += 1;
        let failed = self.x.abs() > 3.0;
        let end = if failed {
            Some(EpisodeEnd::Terminated)
        } else {
            (self.t >= LINE_H).then_some(EpisodeEnd::Truncated)
        };
        let done = end.is_some();
        EnvStep {
            end,
            failed,
            collided: false,
            success: done && !failed,
            distance: self.t as f64,
        }
    }
    fn position(&self) -> (f64, f64) {
        (self.t as f64, self.x as f64)
    }
    fn realised_label(&self) -> Option<usize> {
        Some(if self.x < -0.5 {
            0
        } else if self.x > 0.5 {
            2
        } else {
            1
        })
    }
}

impl Task for LineTask {
    type Env = LineEnv;
    fn spec(&self) -> TaskSpec {
        TaskSpec {
            name: "line".into(),
            state_size: 3,
            action_size: 1,
            labels: 3,
            action_scale: vec![1.0],
            action_range: vec![[-1.0, 1.0]],
            head: crate::task::Head::Gaussian,
            primitive: false,
            selector_inputs: None,
        }
    }
    fn fingerprint(&self) -> String {
        "line".into()
    }
    fn episodes(&self, split: Split) -> Vec<usize> {
        match split {
            Split::Train => (0..9).collect(),
            Split::Test => (9..15).collect(),
            Split::Validation => (15..18).collect(),
        }
    }
    fn label(&self, ep: usize) -> usize {
        ep % 3
    }
    fn horizon(&self, _: usize) -> usize {
        LINE_H
    }
    fn expert(&self, split: Split) -> ExpertData {
        let mut d = ExpertData::default();
        for ep in self.episodes(split) {
            let mut env = LineEnv::new(None);
            env.reset(ep, Horizon::Demo).unwrap();
            let mut prev = 0.0;
            for t in 0..LINE_H {
                let mut s = [0f32; 3];
                env.state(&mut s);
                let mut a = [0f32];
                self.expert_action(ep, t, &mut a);
                d.states.extend_from_slice(&s);
                d.actions.push(a[0]);
                d.prev_actions.push(prev);
                d.labels.push(self.label(ep));
                d.episode.push(ep);
                prev = a[0];
                env.step(&a);
            }
        }
        d
    }
    fn expert_positions(&self, ep: usize) -> Vec<(f64, f64)> {
        let mut env = LineEnv::new(None);
        env.reset(ep, Horizon::Demo).unwrap();
        let mut out = vec![env.position()];
        for _ in 0..LINE_H {
            let a = [line_expert(self.label(ep), env.x, env.v)];
            env.step(&a);
            out.push(env.position());
        }
        out
    }
    fn expert_action(&self, ep: usize, t: usize, out: &mut [f32]) {
        let mut env = LineEnv::new(None);
        env.reset(ep, Horizon::Demo).unwrap();
        for _ in 0..t {
            let a = [line_expert(self.label(ep), env.x, env.v)];
            env.step(&a);
        }
        out[0] = line_expert(self.label(ep), env.x, env.v);
    }
    fn make_env(&self) -> Result<LineEnv> {
        Ok(LineEnv::new(self.nan_after))
    }
}

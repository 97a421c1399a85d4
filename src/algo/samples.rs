//! The samples the networks train on: the expert data prepared for them (normalised states,
//! scaled actions) and one iteration's generated data; row gathers, one-hot labels and the
//! finiteness check every loss goes through.

use crate::error::{Error, Result};
use crate::nn::Normaliser;
use crate::task::{EpisodeEnd, ExpertData, TaskSpec};

/// Expert data prepared for the networks.
pub struct ExpertSamples {
    /// `n x state` normalised states.
    pub s: Vec<f32>,
    /// `n x actions` scaled actions.
    pub a: Vec<f32>,
    /// `n x actions` scaled previous actions.
    pub prev: Vec<f32>,
    /// Labels.
    pub c: Vec<usize>,
    /// The labels the generator and the discriminator see: `c`, or 0 everywhere for an
    /// unconditioned algorithm (a constant label input is no label).
    pub c_net: Vec<usize>,
    /// The episode of each step.
    pub episode: Vec<usize>,
    /// With the onset head, `n x 2` events each step allows the generator (begin left, begin
    /// right: 1 or 0), from the raw state and `c_net`'s label (any for an unconditioned one).
    pub allowed: Vec<f32>,
    /// With the lane-change primitive, `n x g` weights of the Gaussian's dimensions in behaviour
    /// cloning's error ([`TaskSpec::gaussian_weights`]); empty otherwise.
    pub gauss_weights: Vec<f32>,
    /// With the onset head, the weight of a step whose expert began a change in behaviour
    /// cloning's cross entropy: the steps that allow an event but show none per step that
    /// shows one (about 1 / hazard).
    pub onset_weight: f32,
    /// The labels (as `c_net`) of the episodes that end in a terminal state, one each: their
    /// absorbing triples for D under absorbing states (see [`crate::task::Task::expert_end`]).
    pub terminal_labels: Vec<usize>,
}

impl ExpertSamples {
    /// Normalise and scale `d`; `conditioned` says whether the networks see its labels. No
    /// episode is terminal until [`ExpertSamples::with_ends`] says so.
    pub fn new(d: ExpertData, spec: &TaskSpec, norm: &Normaliser, conditioned: bool) -> Self {
        let mut allowed = Vec::new();
        let (mut open, mut begun) = (0usize, 0usize);
        if spec.head == crate::task::Head::GaussianOnset {
            let ad = spec.action_size;
            let told = d.labels.iter().map(|&c| conditioned.then_some(c));
            allowed = spec.onset_masks(&d.states, told);
            for (m, a) in allowed.chunks(2).zip(d.actions.chunks(ad)) {
                let (may, event) = (m[0] > 0.5 || m[1] > 0.5, a[ad - 2] > 0.5 || a[ad - 1] > 0.5);
                open += usize::from(may);
                begun += usize::from(event && may);
            }
        }
        let onset_weight = if begun > 0 {
            (open - begun) as f32 / begun as f32
        } else {
            1.0
        };
        let gauss_weights = spec.gaussian_weights(&d.states);
        let mut s = d.states;
        norm.apply(&mut s);
        let c_net = if conditioned {
            d.labels.clone()
        } else {
            vec![0; d.labels.len()]
        };
        ExpertSamples {
            s,
            a: spec.scale_actions(&d.actions),
            prev: spec.scale_actions(&d.prev_actions),
            c: d.labels,
            c_net,
            episode: d.episode,
            allowed,
            gauss_weights,
            onset_weight,
            terminal_labels: Vec::new(),
        }
    }

    /// These samples with the episodes for which `end` says [`EpisodeEnd::Terminated`] marked
    /// as ending in a terminal state.
    pub fn with_ends(mut self, end: impl Fn(usize) -> EpisodeEnd) -> Self {
        let mut seen = None;
        self.terminal_labels = (0..self.len())
            .filter(|&i| {
                let first = seen != Some(self.episode[i]);
                seen = Some(self.episode[i]);
                first && end(self.episode[i]) == EpisodeEnd::Terminated
            })
            .map(|i| self.c_net[i])
            .collect();
        self
    }
    /// Number of steps.
    pub fn len(&self) -> usize {
        self.c.len()
    }
    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }
}

/// One generated episode within [`Generated`].
pub struct EpisodeSpan {
    /// First step.
    pub start: usize,
    /// Steps.
    pub len: usize,
    /// Why it ended: a terminated episode's return does not bootstrap, a truncated one's does
    /// from `last`.
    pub end: EpisodeEnd,
    /// Ended by a failure (the outcome reward's -1).
    pub failed: bool,
    /// Ended by reaching its goal (a success).
    pub success: bool,
    /// The normalised state after the last step of a truncated episode (`None` when
    /// terminated).
    pub last: Option<Vec<f32>>,
}

/// Generated data of one iteration (normalised states, scaled actions).
#[derive(Default)]
pub struct Generated {
    /// `n x state` normalised states.
    pub s: Vec<f32>,
    /// `n x actions` the policy's samples (scaled, before clipping to the action range).
    pub sample: Vec<f32>,
    /// `n x actions` the actions applied (clipped), scaled.
    pub a: Vec<f32>,
    /// `n x actions` previous actions applied, scaled.
    pub prev: Vec<f32>,
    /// The generating label of each step, as the networks see it (0 when unconditioned).
    pub c: Vec<usize>,
    /// With the onset head, `n x 2` events each step allowed (begin left, begin right: 1 or 0).
    pub allowed: Vec<f32>,
    /// With the lane-change primitive, `n x g` weights of the Gaussian's dimensions
    /// ([`TaskSpec::gaussian_weights`]); empty otherwise.
    pub gauss_weights: Vec<f32>,
    /// The episodes, in order.
    pub episodes: Vec<EpisodeSpan>,
    /// Episodes without failure.
    pub successes: usize,
    /// Sum of the episodes' distances.
    pub distance: f64,
}

impl Generated {
    /// With the onset head and a label-conditioned generator (`conditioned`), the share of the
    /// episodes under a lateral label in which an event (a lane change's beginning) was applied;
    /// `None` otherwise or without such episodes.
    pub fn lateral_onset_share(&self, spec: &TaskSpec, conditioned: bool) -> Option<f64> {
        if spec.head != crate::task::Head::GaussianOnset || !conditioned {
            return None;
        }
        let (ad, gd) = (spec.action_size, spec.gaussian_dims());
        let keep = crate::data::Skill::Keep.index();
        let (mut lateral, mut began) = (0usize, 0usize);
        for ep in &self.episodes {
            if self.c.get(ep.start).is_some_and(|&c| c != keep) {
                lateral += 1;
                let events = &self.a[ep.start * ad..(ep.start + ep.len) * ad];
                began += usize::from(events.chunks(ad).any(|a| a[gd..].iter().any(|&e| e > 0.5)));
            }
        }
        (lateral > 0).then(|| began as f64 / lateral as f64)
    }
}

/// One-hot rows of `labels` over `k` labels.
pub fn onehot(labels: &[usize], k: usize) -> Vec<f32> {
    let mut v = vec![0f32; labels.len() * k];
    for (i, &c) in labels.iter().enumerate() {
        v[i * k + c] = 1.0;
    }
    v
}

/// Rows `idx` of the row-major `src` with `cols` columns.
pub fn gather(src: &[f32], cols: usize, idx: &[usize]) -> Vec<f32> {
    let mut out = Vec::with_capacity(idx.len() * cols);
    for &i in idx {
        out.extend_from_slice(&src[i * cols..(i + 1) * cols]);
    }
    out
}

/// `v`, or a numerical error naming `what` and the (0-based) `iteration`.
pub fn finite(v: f64, what: &str, iteration: usize) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::numeric(format!(
            "{what} is not finite ({v}) at iteration {}",
            iteration + 1
        )))
    }
}

/// Index of the largest value (the first of equals).
pub fn argmax(v: &[f32]) -> usize {
    (0..v.len())
        .max_by(|&a, &b| v[a].total_cmp(&v[b]).then(b.cmp(&a)))
        .unwrap_or(0)
}

/// The choice a uniform draw `u` in [0, 1) picks from probabilities `p` (the last one if rounding
/// leaves `u` above their sum).
pub fn sample_choice(p: &[f32], u: f32) -> usize {
    let mut acc = 0.0;
    for (i, &x) in p.iter().enumerate() {
        acc += x;
        if u < acc {
            return i;
        }
    }
    p.len() - 1
}

//! The beta sweep of `i80-intent`: the same grid on benchmarks whose intent law weighs the
//! situation more or less (beta), each an experiment directory of its own, read back as one
//! table and one figure of `modeTv`, controllability and the abort rate against beta, with
//! skill success beside, where `i80-synthetic` (labels that are what the situation made the
//! experts do) is the large-beta end. It makes "with situational experts a selector adds
//! nothing" falsifiable: the selector's methods would have to gain on GAIL as beta falls.

use std::fmt::Write as _;

use super::stats::estimate;
use super::tables::cell;
use crate::error::{DataFault, Error, Result};
use crate::eval::deployments::{DeploymentKey, ARGMAX};
use crate::eval::metrics::EvalReport;
use crate::experiment::folder::ExperimentDir;
use crate::experiment::records::{Baselines, RunRecord};
use crate::task::EvalTraffic;

/// The models of the sweep, in its order, with their colours.
const MODELS: [(&str, &str); 3] = [
    ("gail", "#ff7f0e"),
    ("cgail", "#1f77b4"),
    ("triple-gail", "#d62728"),
];

/// The rows that learn nothing drawn as reference lines: (baseline name, colour).
const REFERENCES: [(&str, &str); 2] = [
    ("label-blind autopilot", "#777"),
    ("intent autopilot, sampled label", "#2a9d3c"),
];

/// One benchmark of the sweep: its label on the beta axis ("0", "1", "3", or "synthetic"), and
/// its experiment's runs (those of the first `seeds` seeds) and rows that learn nothing.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// Its tick on the axis.
    pub label: String,
    /// The runs.
    pub runs: Vec<RunRecord>,
    /// The rows that learn nothing.
    pub base: Baselines,
}

impl SweepPoint {
    /// The point `label` from the experiment folder `dir`: its runs of seeds 1..=`seeds` and its
    /// rows that learn nothing.
    ///
    /// # Errors
    /// As [`ExperimentDir::read_runs`] and `read_json`; [`Error::Data`] for a folder without a
    /// run of those seeds.
    pub fn read(label: &str, dir: &ExperimentDir, seeds: u64) -> Result<Self> {
        let runs: Vec<RunRecord> = dir
            .read_runs::<RunRecord>()?
            .into_iter()
            .filter(|r| r.seed <= seeds)
            .collect();
        if runs.is_empty() {
            return Err(Error::data(
                DataFault::Missing,
                format!("{}: no runs of seeds 1..={seeds}", dir.root().display()),
            ));
        }
        Ok(SweepPoint {
            label: label.to_string(),
            runs,
            base: dir.read_json("baselines.json")?,
        })
    }
}

/// A measure of the sweep, per run (`None` where the run does not have it).
type Of = fn(&str, &RunRecord) -> Option<f64>;

/// A run's argmax deployment.
fn argmax(r: &RunRecord) -> Option<&EvalReport> {
    r.deployments.get(&ARGMAX)
}

/// A run's stochastic deployment in replayed traffic: a selector's sample-commit, GAIL's
/// sampled actions ([`DeploymentKey::stochastic`]).
fn stochastic(r: &RunRecord) -> Option<&EvalReport> {
    r.deployments.get(&DeploymentKey::stochastic(
        &r.deployments,
        EvalTraffic::Replay,
    )?)
}

/// A measure of a row that learns nothing (`None` where it does not have it).
type OfBase = fn(&EvalReport) -> Option<f64>;

/// The sweep's measures: (name, per run, per row that learns nothing, scale, digits).
const MEASURES: [(&str, Of, OfBase, f64, usize); 5] = [
    (
        "modeTv, argmax",
        |_, r| Some(argmax(r)?.modes.as_ref()?.mode_tv),
        |b| Some(b.modes.as_ref()?.mode_tv),
        1.0,
        3,
    ),
    (
        "modeTv, stochastic",
        |_, r| Some(stochastic(r)?.modes.as_ref()?.mode_tv),
        |_| None,
        1.0,
        3,
    ),
    (
        "controllability min",
        |_, r| argmax(r)?.commanded.as_ref()?.controllability.min,
        |b| b.commanded.as_ref()?.controllability.min,
        1.0,
        2,
    ),
    (
        "abort (%)",
        |_, r| Some(argmax(r)?.modes.as_ref()?.abort_rate),
        |b| Some(b.modes.as_ref()?.abort_rate),
        100.0,
        1,
    ),
    (
        "skill success (%)",
        |_, r| Some(r.test.skill_success_rate),
        |b| Some(b.skill_success_rate),
        100.0,
        1,
    ),
];

/// The row that learns nothing `name` at `p`: the benchmark's own, or on a benchmark without
/// intents (`i80-synthetic`), its label-blind autopilot.
fn reference<'a>(p: &'a SweepPoint, name: &str) -> Option<&'a EvalReport> {
    p.base.intent.get(name).or_else(|| {
        (p.base.intent.is_empty() && name == "label-blind autopilot").then_some(&p.base.autopilot)
    })
}

/// The values of measure `of` over `variant`'s runs at `p`.
fn values(p: &SweepPoint, variant: &str, of: Of) -> Vec<f64> {
    p.runs
        .iter()
        .filter(|r| r.variant == variant)
        .filter_map(|r| of(variant, r))
        .collect()
}

/// The sweep as Markdown: per benchmark and model, every measure's mean over seeds with its 95%
/// t interval, and the rows that learn nothing beside.
pub fn sweep_table(points: &[SweepPoint]) -> String {
    let mut s = String::from("| beta | model | seeds |");
    for (name, ..) in MEASURES {
        s += &format!(" {name} |");
    }
    s += "\n|---|---|---|";
    s += &"---|".repeat(MEASURES.len());
    s += "\n";
    for p in points {
        for (v, _) in MODELS {
            let n = p.runs.iter().filter(|r| r.variant == v).count();
            if n == 0 {
                continue;
            }
            s += &format!("| {} | {v} | {n} |", p.label);
            for (_, of, _, scale, digits) in MEASURES {
                s += &format!(" {} |", cell(&values(p, v, of), scale, digits, false));
            }
            s += "\n";
        }
        for (name, _) in REFERENCES {
            let Some(b) = reference(p, name) else {
                continue;
            };
            s += &format!("| {} | {name} (learns nothing) | - |", p.label);
            for (_, _, of, scale, digits) in MEASURES {
                s += &of(b).map_or(" - |".into(), |x| format!(" {:.*} |", digits, x * scale));
            }
            s += "\n";
        }
    }
    s
}

/// A mean and its interval's ends, scaled.
type Interval = (f64, f64, f64);

/// The sweep as SVG: one panel per measure, the benchmarks along x in the given order, each
/// model's mean over seeds with its 95% interval as a bar, and the rows that learn nothing as
/// dashed lines.
pub fn sweep_figure(points: &[SweepPoint]) -> String {
    let (w, h, left, top) = (230.0, 190.0, 45.0, 30.0);
    let (pw, ph) = (w - left - 15.0, h - top - 35.0);
    let total_w = w * MEASURES.len() as f64;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{total_w:.0}" height="{:.0}" font-family="sans-serif">"#,
        h + 30.0
    );
    for (k, (name, of, base_of, scale, digits)) in MEASURES.iter().enumerate() {
        let x0 = k as f64 * w;
        // the panel's range: every mean, interval and reference, from 0
        let mut hi: f64 = 0.0;
        let mut series: Vec<(&str, Vec<Option<Interval>>)> = Vec::new();
        for (v, colour) in MODELS {
            let pts: Vec<Option<Interval>> = points
                .iter()
                .map(|p| {
                    estimate(&values(p, v, *of))
                        .map(|e| (e.mean * scale, e.low * scale, e.high * scale))
                })
                .collect();
            for &(_, _, high) in pts.iter().flatten() {
                hi = hi.max(high);
            }
            series.push((colour, pts));
        }
        let refs: Vec<(&str, Vec<Option<f64>>)> = REFERENCES
            .iter()
            .map(|(n, c)| {
                let ys = points
                    .iter()
                    .map(|p| reference(p, n).and_then(base_of).map(|x| x * scale))
                    .collect::<Vec<_>>();
                (*c, ys)
            })
            .collect();
        for y in refs.iter().flat_map(|r| r.1.iter().flatten()) {
            hi = hi.max(*y);
        }
        let hi = if hi > 0.0 { hi * 1.1 } else { 1.0 };
        let n = points.len().max(1) as f64;
        let px = |i: usize| x0 + left + (i as f64 + 0.5) / n * pw;
        let py = |y: f64| top + ph - y.clamp(0.0, hi) / hi * ph;
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="18" font-size="12">{name}</text><rect x="{:.1}" y="{top}" width="{pw:.1}" height="{ph:.1}" fill="#fafafa" stroke="#999"/>"##,
            x0 + left,
            x0 + left
        );
        for t in 0..=4 {
            let y = hi * t as f64 / 4.0;
            let _ = write!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="9" text-anchor="end">{:.*}</text>"##,
                x0 + left - 4.0,
                py(y) + 3.0,
                digits.saturating_sub(1),
                y
            );
        }
        for (i, p) in points.iter().enumerate() {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="10" text-anchor="middle">{}</text>"#,
                px(i),
                top + ph + 14.0,
                p.label
            );
        }
        for (colour, ys) in &refs {
            for (i, y) in ys.iter().enumerate() {
                if let Some(y) = y {
                    let _ = write!(
                        s,
                        r#"<line x1="{:.1}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="{colour}" stroke-dasharray="3 2"/>"#,
                        px(i) - 0.4 * pw / n,
                        px(i) + 0.4 * pw / n,
                        y = py(*y)
                    );
                }
            }
        }
        for (m, (colour, pts)) in series.iter().enumerate() {
            let dx = (m as f64 - 1.0) * 8.0;
            let mut line = String::new();
            for (i, e) in pts.iter().enumerate() {
                let Some((mean, low, high)) = e else {
                    continue;
                };
                let x = px(i) + dx;
                let _ = write!(line, "{x:.1},{:.1} ", py(*mean));
                let _ = write!(
                    s,
                    r#"<line x1="{x:.1}" x2="{x:.1}" y1="{:.1}" y2="{:.1}" stroke="{colour}"/><circle cx="{x:.1}" cy="{:.1}" r="2.5" fill="{colour}"/>"#,
                    py(*low),
                    py(*high),
                    py(*mean)
                );
            }
            let _ = write!(
                s,
                r#"<polyline points="{line}" fill="none" stroke="{colour}" stroke-opacity="0.6"/>"#
            );
        }
    }
    let mut key = String::new();
    for (v, c) in MODELS {
        let _ = write!(key, r#"<tspan fill="{c}">{v}</tspan>  "#);
    }
    for (n, c) in REFERENCES {
        let _ = write!(
            key,
            r#"<tspan fill="{c}">- - {n} (learns nothing)</tspan>  "#
        );
    }
    let _ = write!(
        s,
        r#"<text x="45" y="{:.0}" font-size="11">beta along x; mean over seeds with its 95% interval; {key}</text></svg>"#,
        h + 18.0
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::modes::ModeReport;
    use crate::experiment::records::{baselines_of, run_with};

    fn point(label: &str, tv: f64) -> SweepPoint {
        let mut runs = Vec::new();
        for (k, (v, _)) in MODELS.iter().enumerate() {
            for seed in 1..=3 {
                let mut r = run_with(v, seed, None);
                let mut d = r.test.clone();
                d.modes = Some(Box::new(ModeReport {
                    mode_tv: tv + 0.01 * k as f64 + 0.001 * seed as f64,
                    ..Default::default()
                }));
                r.deployments.insert(ARGMAX, d);
                runs.push(r);
            }
        }
        let mut blind = runs[0].test.clone();
        blind.modes = Some(Box::new(ModeReport {
            mode_tv: 0.9,
            ..Default::default()
        }));
        let base = baselines_of(
            &runs[0].test,
            [("label-blind autopilot".to_string(), blind)].into(),
        );
        SweepPoint {
            label: label.into(),
            runs,
            base,
        }
    }

    #[test]
    fn the_sweep_reads_every_benchmark_and_draws_its_references() {
        let points = [point("0", 0.5), point("3", 0.3)];
        let t = sweep_table(&points);
        assert!(
            t.contains("| 0 | triple-gail | 3 | 0.522 [0.520, 0.524] |"),
            "{t}"
        );
        assert!(t.contains("| 3 | gail | 3 | 0.302 [0.300, 0.304] |"), "{t}");
        assert!(
            t.contains("| 3 | label-blind autopilot (learns nothing) | - | 0.900 | - |"),
            "{t}"
        );
        let svg = sweep_figure(&points);
        assert_eq!(
            svg.matches("<polyline").count(),
            MEASURES.len() * MODELS.len()
        );
        // the reference is drawn in the panels that have it: modeTv (argmax), abort, skill success
        assert_eq!(svg.matches("stroke-dasharray").count(), 3 * 2);
        assert!(svg.contains(">3</text>") && svg.ends_with("</svg>"));
    }
}

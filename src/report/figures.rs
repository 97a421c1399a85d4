//! The experiment's figures as plain SVG: Figure 2 (test trajectories on the road, coloured by
//! the label driven with, beside the expert's) and the learning curves (validation skill success
//! and selection accuracy over iterations, mean over seeds).

use std::fmt::Write as _;

use crate::eval::evaluate::Trace;
use crate::experiment::grid::CurvePoint;
use crate::experiment::records::RunRecord;

/// Skill colours, as in the paper's Figure 2: left blue, keep green, right red.
pub const SKILL_COLOURS: [&str; 3] = ["#1f6fd1", "#2a9d3c", "#d62728"];
const PANEL_W: f64 = 300.0;
const PANEL_H: f64 = 150.0;
const DX_MAX: f64 = 400.0;
const DY_MAX: f64 = 8.0;

fn panel(out: &mut String, x0: f64, title: &str, traces: &[Trace], by_label: bool) {
    let px = |dx: f64| x0 + 30.0 + dx.clamp(0.0, DX_MAX) / DX_MAX * (PANEL_W - 40.0);
    // y across the road grows to the right of the driver; up on the page is left
    let py =
        |dy: f64| 30.0 + (dy.clamp(-DY_MAX, DY_MAX) + DY_MAX) / (2.0 * DY_MAX) * (PANEL_H - 40.0);
    let _ = write!(
        out,
        r##"<g><text x="{:.1}" y="18" font-size="13" font-family="sans-serif">{title}</text><rect x="{:.1}" y="30" width="{:.1}" height="{:.1}" fill="#f7f7f7" stroke="#999"/>"##,
        x0 + 30.0,
        x0 + 30.0,
        PANEL_W - 40.0,
        PANEL_H - 40.0
    );
    for lane in [-3.7, 3.7] {
        let _ = write!(
            out,
            r##"<line x1="{:.1}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}" stroke="#ccc" stroke-dasharray="4 3"/>"##,
            px(0.0),
            px(DX_MAX),
            y = py(lane)
        );
    }
    for t in traces {
        let Some(&(x_0, y_0)) = t.points.first() else {
            continue;
        };
        let mut i = 0;
        while i + 1 < t.points.len() {
            let at = |k: usize| {
                if by_label {
                    t.label
                } else {
                    t.selected.get(k).copied().unwrap_or(t.label as u8) as usize
                }
            };
            let c = at(i);
            let mut pts = String::new();
            let mut j = i;
            while j < t.points.len() {
                let (x, y) = t.points[j];
                let _ = write!(
                    pts,
                    "{:.1},{:.1} ",
                    px((x - x_0) as f64),
                    py((y - y_0) as f64)
                );
                if j + 1 >= t.points.len() || at(j) != c {
                    break;
                }
                j += 1;
            }
            let _ = write!(
                out,
                r#"<polyline points="{pts}" fill="none" stroke="{}" stroke-width="1" stroke-opacity="0.7"/>"#,
                SKILL_COLOURS[c.min(2)]
            );
            i = j.max(i + 1);
        }
    }
    let _ = write!(
        out,
        r##"<text x="{:.1}" y="{:.1}" font-size="10" font-family="sans-serif" fill="#555">dis. along the road 0-400 m; across -8..8 m (left up)</text></g>"##,
        x0 + 30.0,
        PANEL_H + 2.0
    );
}

/// Figure 2: one panel per `(title, traces, colour by the demonstration's label)`.
pub fn fig2(panels: &[(String, Vec<Trace>, bool)]) -> String {
    let w = PANEL_W * panels.len() as f64;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{:.0}" viewBox="0 0 {w:.0} {:.0}">"#,
        PANEL_H + 30.0,
        PANEL_H + 30.0
    );
    for (k, (title, traces, by_label)) in panels.iter().enumerate() {
        panel(&mut s, k as f64 * PANEL_W, title, traces, *by_label);
    }
    let _ = write!(
        s,
        r#"<text x="30" y="{:.0}" font-size="11" font-family="sans-serif"><tspan fill="{}">left</tspan> <tspan fill="{}">keep</tspan> <tspan fill="{}">right</tspan>: the label the generator drove with (the selector's, after hysteresis; the demonstration's for the expert and for models without a selector)</text></svg>"#,
        PANEL_H + 22.0,
        SKILL_COLOURS[0],
        SKILL_COLOURS[1],
        SKILL_COLOURS[2]
    );
    s
}

/// Figure 2 on `i80-intent`, commanded: one row per commanded skill (left, keep, right), one
/// column per `(title, traces per commanded label)`; every trace in its row's colour.
pub fn fig2_commanded(columns: &[(String, Vec<Vec<Trace>>)]) -> String {
    let w = PANEL_W * columns.len() as f64;
    let row_h = PANEL_H + 10.0;
    let h = 3.0 * row_h + 30.0;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#
    );
    for (row, skill) in ["left", "keep", "right"].iter().enumerate() {
        let _ = write!(
            s,
            r#"<g transform="translate(0,{:.0})">"#,
            row as f64 * row_h
        );
        for (k, (title, per_label)) in columns.iter().enumerate() {
            // every trace of a row in the row's colour: the label it was told
            let traces: Vec<Trace> = per_label
                .get(row)
                .map_or(&[][..], Vec::as_slice)
                .iter()
                .map(|t| Trace {
                    label: row,
                    ..t.clone()
                })
                .collect();
            let title = format!("{title}, told {skill} ({} starts)", traces.len());
            panel(&mut s, k as f64 * PANEL_W, &title, &traces, true);
        }
        s += "</g>";
    }
    let _ = write!(
        s,
        r#"<text x="30" y="{:.0}" font-size="11" font-family="sans-serif">Each row: the same test starts, every model told the row's skill (<tspan fill="{}">left</tspan>, <tspan fill="{}">keep</tspan>, <tspan fill="{}">right</tspan>); the experts are the benchmark's law given that intent</text></svg>"#,
        h - 8.0,
        SKILL_COLOURS[0],
        SKILL_COLOURS[1],
        SKILL_COLOURS[2]
    );
    s
}

/// Line colours of the learning curves, one per variant in turn.
const LINE_COLOURS: [&str; 10] = [
    "#444", "#999", "#e377c2", "#ff7f0e", "#d62728", "#9467bd", "#8c564b", "#17becf", "#bcbd22",
    "#1f77b4",
];

/// The learning curves: validation skill success (left) and selection accuracy (right) against
/// iterations, the mean over each variant's seeds.
pub fn curves(runs: &[RunRecord], variants: &[&str]) -> String {
    let named: Vec<(&str, &[CurvePoint])> = runs
        .iter()
        .map(|r| (r.variant.as_str(), r.curve.as_slice()))
        .collect();
    curves_of(
        &named,
        variants,
        ["validation skill success", "validation selection accuracy"],
    )
}

/// Learning curves of `(variant, curve)` runs: the curve points' `skill_success` (left) and
/// `selection_accuracy` (right) under `titles`, the mean over each variant's runs. Of
/// `variants` (the order of the lines, their colours and the legend) only those with runs are
/// drawn and named, so a variant added to the grid does not move another's colour.
pub fn curves_of(runs: &[(&str, &[CurvePoint])], variants: &[&str], titles: [&str; 2]) -> String {
    let variants: Vec<&str> = variants
        .iter()
        .copied()
        .filter(|v| runs.iter().any(|r| r.0 == *v))
        .collect();
    let (w, h) = (420.0, 240.0);
    let max_it = runs
        .iter()
        .flat_map(|r| r.1.iter().map(|p| p.iteration))
        .max()
        .unwrap_or(1) as f64;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{:.0}">"#,
        2.0 * w + 160.0,
        h + 40.0
    );
    for (k, title) in titles.iter().enumerate() {
        let x0 = k as f64 * w + 40.0;
        let px = |it: f64| x0 + it / max_it * (w - 60.0);
        let py = |v: f64| 20.0 + (1.0 - v.clamp(0.0, 1.0)) * (h - 40.0);
        let _ = write!(
            s,
            r##"<text x="{x0:.0}" y="14" font-size="12" font-family="sans-serif">{title} (0-1) over {max_it:.0} iterations</text><rect x="{x0:.0}" y="20" width="{:.0}" height="{:.0}" fill="none" stroke="#999"/>"##,
            w - 60.0,
            h - 40.0
        );
        for v in [0.25, 0.5, 0.75] {
            let y = py(v);
            let _ = write!(
                s,
                r##"<line x1="{x0:.0}" x2="{:.0}" y1="{y:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.0}" y="{:.1}" font-size="9" font-family="sans-serif" fill="#777">{v}</text>"##,
                x0 + w - 60.0,
                x0 - 24.0,
                y + 3.0,
            );
        }
        for (vi, name) in variants.iter().enumerate() {
            let of: Vec<&[CurvePoint]> =
                runs.iter().filter(|r| r.0 == *name).map(|r| r.1).collect();
            let Some(first) = of.first() else { continue };
            let mut pts = String::new();
            for (pi, p) in first.iter().enumerate() {
                let vals: Vec<f64> = of
                    .iter()
                    .filter_map(|r| r.get(pi))
                    .filter_map(|q| {
                        if k == 0 {
                            Some(q.skill_success)
                        } else {
                            q.selection_accuracy
                        }
                    })
                    .collect();
                if vals.is_empty() {
                    continue;
                }
                let m = vals.iter().sum::<f64>() / vals.len() as f64;
                let _ = write!(pts, "{:.1},{:.1} ", px(p.iteration as f64), py(m));
            }
            if !pts.is_empty() {
                let _ = write!(
                    s,
                    r#"<polyline points="{pts}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
                    LINE_COLOURS[vi % LINE_COLOURS.len()]
                );
            }
        }
    }
    for (vi, name) in variants.iter().enumerate() {
        let _ = write!(
            s,
            r#"<text x="{:.0}" y="{:.0}" font-size="11" font-family="sans-serif" fill="{}">{name}</text>"#,
            2.0 * w + 30.0,
            30.0 + 16.0 * vi as f64,
            LINE_COLOURS[vi % LINE_COLOURS.len()]
        );
    }
    s + "</svg>"
}

/// One Mini-RTS frame as an SVG group at `x0`: the map (20 x 20 cells of 12 px), cells the
/// player `me` does not see shaded, units by type (squares: base, barracks, resource; circles:
/// worker, melee; triangles: range) and owner, with health bars.
fn rts_frame(out: &mut String, x0: f64, title: &str, g: &crate::rts::Game, me: u8) {
    use crate::rts::units::Kind;
    const C: f64 = 12.0;
    let fog = crate::rts::fog::Fog::of(g, me);
    let _ = write!(
        out,
        r##"<g><text x="{x0:.0}" y="14" font-size="12" font-family="sans-serif">{title}</text><rect x="{x0:.0}" y="20" width="240" height="240" fill="#6b8f5e"/>"##
    );
    for y in 0..20 {
        for x in 0..20 {
            if !fog.sees(x, y) {
                let _ = write!(
                    out,
                    r##"<rect x="{:.0}" y="{:.0}" width="12" height="12" fill="#14181c" fill-opacity="0.55"/>"##,
                    x0 + x as f64 * C,
                    20.0 + y as f64 * C
                );
            }
        }
    }
    for u in &g.units {
        let mine = u.owner == me;
        if !mine && !fog.sees_unit(u) {
            continue;
        }
        let (cx, cy) = (x0 + (u.x + 0.5) * C, 20.0 + (u.y + 0.5) * C);
        let fill = match (u.kind, mine) {
            (Kind::Resource, _) => "#facc15",
            (_, true) => "#3b82f6",
            (_, false) => "#ef4444",
        };
        let shape = match u.kind {
            Kind::Base | Kind::Barracks | Kind::Resource => {
                let s = match u.kind {
                    Kind::Base => 10.0,
                    Kind::Barracks => 8.0,
                    _ => 6.0,
                };
                format!(
                    r#"<rect x="{:.1}" y="{:.1}" width="{s}" height="{s}""#,
                    cx - s / 2.0,
                    cy - s / 2.0
                )
            }
            Kind::Range => format!(
                r#"<polygon points="{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}""#,
                cx,
                cy - 4.0,
                cx + 4.0,
                cy + 3.5,
                cx - 4.0,
                cy + 3.5
            ),
            Kind::Worker | Kind::Melee => format!(
                r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="{}""#,
                if u.kind == Kind::Worker { 2.5 } else { 4.0 }
            ),
        };
        let _ = write!(
            out,
            r##"{shape} fill="{fill}" stroke="#111" stroke-width="0.6"/>"##
        );
        if u.kind != Kind::Resource {
            let hp = (u.hp as f64 / u.kind.stats().hp as f64).clamp(0.0, 1.0);
            let _ = write!(
                out,
                r##"<rect x="{:.1}" y="{:.1}" width="10" height="1.8" fill="#111"/><rect x="{:.1}" y="{:.1}" width="{:.1}" height="1.8" fill="#22c55e"/>"##,
                cx - 5.0,
                cy - 7.5,
                cx - 5.0,
                cy - 7.5,
                10.0 * hp
            );
        }
    }
    let _ = write!(out, "</g>");
}

/// The paper's Fig. 3: frames of one game of the anti-SIMPLE instruction expert (blue, side 0)
/// against SIMPLE at the given ticks (the game's last tick if it ends before), seen from the
/// expert's side.
pub fn rts_frames(seed: u64, ticks: &[u32]) -> String {
    use crate::rts::ai::{BuiltIn, Player, Script};
    use crate::rts::rules::apply;
    let mut g = crate::rts::Game::new(seed);
    let (mut e, mut b) = (Script::anti_simple(), BuiltIn::Simple);
    let w = 260.0;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="280">"#,
        w * ticks.len() as f64
    );
    for (k, &at) in ticks.iter().enumerate() {
        while !g.done() && g.tick < at {
            if g.tick % e.frame_skip() == 0 {
                let set = e.decide(&g, 0);
                apply(&mut g, 0, set);
            }
            if g.tick % b.frame_skip() == 0 {
                let set = b.decide(&g, 1);
                apply(&mut g, 1, set);
            }
            g.step();
        }
        let title = match g.outcome() {
            Some(o) => format!("tick {} (end: {o:?})", g.tick),
            None => format!("tick {}", g.tick),
        };
        rts_frame(&mut s, 10.0 + w * k as f64, &title, &g, 0);
    }
    s + "</svg>"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_name_and_colour_only_the_variants_with_runs() {
        let point = |iteration, v| CurvePoint {
            iteration,
            skill_success: v,
            selection_accuracy: Some(v),
            selector_signal: None,
            d_accuracy: None,
            reward_std: None,
        };
        let (a, b) = (
            [point(10, 0.2), point(20, 0.4)],
            [point(10, 0.6), point(20, 0.8)],
        );
        let runs: Vec<(&str, &[CurvePoint])> = vec![("bc", &a), ("triple-gail", &b)];
        let svg = curves_of(&runs, &["bc", "gail", "triple-gail"], ["left", "right"]);
        // two lines in each panel, two names in the legend, and no name without runs
        assert_eq!(svg.matches("<polyline").count(), 4);
        assert!(svg.contains(">bc</text>") && svg.contains(">triple-gail</text>"));
        assert!(!svg.contains(">gail</text>"), "{svg}");
        // the second drawn variant takes the second colour, whatever was listed between
        let second = format!(r#"stroke="{}" stroke-width"#, LINE_COLOURS[1]);
        assert_eq!(svg.matches(&second).count(), 2, "{svg}");
    }

    #[test]
    fn figure_two_draws_one_coloured_polyline_per_label_run() {
        let t = Trace {
            label: 0,
            points: vec![(0.0, 5.0), (10.0, 5.0), (20.0, 4.0), (30.0, 2.0)],
            selected: vec![1, 1, 0],
        };
        let svg = fig2(&[("model".into(), vec![t.clone()], false)]);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        // keep for two steps, then left
        assert_eq!(svg.matches("<polyline").count(), 2, "{svg}");
        assert!(svg.contains(SKILL_COLOURS[1]) && svg.contains(SKILL_COLOURS[0]));
        // a model without a selector is coloured by the demonstration's label: one run
        let svg = fig2(&[("model".into(), vec![t], true)]);
        assert_eq!(svg.matches("<polyline").count(), 1, "{svg}");
    }

    #[test]
    fn commanded_figure_draws_each_row_in_the_colour_it_was_told() {
        // a trace told right whose selected labels say keep: drawn in right's colour all along
        let t = |y: f32| Trace {
            label: 1,
            points: (0..20).map(|i| (i as f32 * 5.0, y)).collect(),
            selected: vec![1; 19],
        };
        let per_label = vec![vec![t(2.0)], vec![t(5.0), t(6.0)], vec![t(9.0)]];
        let svg = fig2_commanded(&[
            ("experts".into(), per_label.clone()),
            ("Triple-GAIL".into(), per_label),
        ]);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert_eq!(svg.matches("told keep (2 starts)").count(), 2, "{svg}");
        assert_eq!(svg.matches("told left (1 starts)").count(), 2, "{svg}");
        for colour in SKILL_COLOURS {
            assert!(svg.contains(&format!("stroke=\"{colour}\"")), "{colour}");
        }
        // one polyline per trace: 4 traces in each of 2 columns
        assert_eq!(svg.matches("<polyline").count(), 8, "{svg}");
    }

    #[test]
    fn rts_frames_draw_each_tick_with_units_and_fog() {
        let svg = rts_frames(3, &[0, 400, 100_000]);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert_eq!(svg.matches("<g>").count(), 3);
        assert!(svg.contains("tick 0") && svg.contains("tick 400") && svg.contains("(end: "));
        assert!(
            svg.contains("#3b82f6") && svg.contains("#facc15"),
            "own units and resources"
        );
        assert!(svg.contains("fill-opacity=\"0.55\""), "fog shading");
    }
}

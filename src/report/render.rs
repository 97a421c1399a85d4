//! An experiment folder's tables and figures, rendered from its run files
//! (`experiment::folder`): Tables I and II, the differences, on `i80-intent` its tables,
//! Figure 2 and the learning curves for driving; Table III, selection, differences, the
//! diagnosis, the curves and Figure 3 for Mini-RTS. The experts' own panels (Figure 2's expert,
//! the commanded experts, Mini-RTS's rows that learn nothing) are drawn from the benchmark the
//! runs were trained on, and left out when the benchmark given is another.

use super::{figures, intent_tables, rts_tables, tables};
use crate::data::Split;
use crate::error::Result;
use crate::eval::commanded_traces::expert_commanded_traces;
use crate::eval::deployments::ARGMAX;
use crate::eval::expert_traces;
use crate::eval::rts_selection::{crossed_selection_baselines, selection_baselines};
use crate::eval::tasks::AnyDemos;
use crate::experiment::folder::ExperimentDir;
use crate::experiment::grid::{variants, CurvePoint};
use crate::experiment::records::{Baselines, RunRecord};
use crate::experiment::rts::{RtsRunRecord, ScriptedRow, RTS_VARIANTS};
use crate::task::{HighwayTask, RtsTask, Task};

/// Figure 2's panels beside the expert's: (title, variant).
pub const FIG2: [(&str, &str); 4] = [
    ("BC", "bc"),
    ("GAIL", "gail"),
    ("CGAIL", "cgail"),
    ("Triple-GAIL", "triple-gail"),
];

/// What [`render`] wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rendered {
    /// The files written in the folder, by name.
    pub files: Vec<String>,
    /// The main tables as Markdown, for a terminal.
    pub tables: String,
    /// Run files read.
    pub runs: usize,
}

/// Render `dir`'s run files, of a grid on `demos` (the benchmark they were trained on, whose
/// experts' panels are drawn beside them).
///
/// # Errors
/// [`crate::Error::File`] or [`crate::Error::Data`] for a run file, `baselines.json` or
/// `scripted.json` that cannot be read; as the experts' evaluations.
pub fn render(dir: &ExperimentDir, demos: &AnyDemos) -> Result<Rendered> {
    match demos {
        AnyDemos::Driving(set) => driving(dir, &HighwayTask::new(set.clone())?),
        AnyDemos::Rts(set) => rts(dir, &RtsTask::new(set.clone())),
    }
}

fn driving(dir: &ExperimentDir, task: &HighwayTask) -> Result<Rendered> {
    let runs: Vec<RunRecord> = dir.read_runs()?;
    let base: Baselines = dir.read_json("baselines.json")?;
    let mut out = Rendered {
        runs: runs.len(),
        ..Default::default()
    };
    let mut write = |name: &str, text: &str| -> Result<()> {
        dir.write_text(name, text)?;
        out.files.push(name.to_string());
        Ok(())
    };
    let t1 = tables::table1(&runs, &base);
    let t2 = tables::table2(&runs, &base);
    let diffs = super::differences::differences(&runs);
    write("table1.md", &t1)?;
    write("table2.md", &t2)?;
    write("differences.md", &diffs)?;
    let mut printed = String::new();
    if runs.iter().any(|r| r.deployments.contains_key(&ARGMAX)) {
        let it = intent_tables::intent_table(&runs, &base);
        let id = intent_tables::intent_differences(&runs);
        let phases = intent_tables::intent_table2(&runs, &base);
        write("intent.md", &it)?;
        write("intent-differences.md", &id)?;
        write("table2-phases.md", &phases)?;
        printed = format!("{phases}\n{it}\n{id}\n");
    }
    let trained_on = runs
        .first()
        .map(|r| r.fingerprint.clone())
        .unwrap_or_default();
    let same = task.fingerprint() == trained_on;
    let mut panels = Vec::new();
    if same {
        let experts = expert_traces(task, Split::Test);
        panels.push(("expert".to_string(), experts, true));
    }
    for (title, v) in FIG2 {
        if let Some(tr) = runs.iter().find(|r| r.variant == v && r.traces.is_some()) {
            let by_label = !tr.config.has_selector();
            let traces = tr.traces.clone().unwrap_or_default();
            panels.push((title.to_string(), traces, by_label));
        }
    }
    write("fig2.svg", &figures::fig2(&panels))?;
    if runs.iter().any(|r| r.commanded_traces.is_some()) {
        let mut columns = Vec::new();
        if same {
            columns.push(("experts".to_string(), expert_commanded_traces(task)?));
        }
        for (title, v) in FIG2 {
            let run = runs.iter().find(|r| r.variant == v);
            if let Some(tr) = run.and_then(|r| r.commanded_traces.clone()) {
                columns.push((title.to_string(), tr));
            }
        }
        write("fig2-commanded.svg", &figures::fig2_commanded(&columns))?;
    }
    let names: Vec<&str> = variants().iter().map(|v| v.name).collect();
    write("curves.svg", &figures::curves(&runs, &names))?;
    out.tables = format!("{printed}{t1}\n{t2}\n{diffs}");
    Ok(out)
}

fn rts(dir: &ExperimentDir, task: &RtsTask) -> Result<Rendered> {
    let runs: Vec<RtsRunRecord> = dir.read_runs()?;
    let scripted: Vec<ScriptedRow> = dir.read_json("scripted.json")?;
    // the rows that learn nothing read the experts' games the runs were trained on
    let (baselines, crossed) = match runs.first() {
        Some(r) if r.fingerprint == task.fingerprint() => (
            selection_baselines(task, Split::Test)?,
            crossed_selection_baselines(task, Split::Test)?,
        ),
        _ => (Vec::new(), Vec::new()),
    };
    let mut out = Rendered {
        runs: runs.len(),
        ..Default::default()
    };
    let t3 = rts_tables::table3(&runs, &scripted);
    let named: Vec<(&str, &[CurvePoint])> = runs
        .iter()
        .map(|r| (r.variant.as_str(), r.curve.as_slice()))
        .collect();
    let curves = figures::curves_of(
        &named,
        &RTS_VARIANTS,
        [
            "validation win rate (mean of both AIs)",
            "validation selection accuracy",
        ],
    );
    for (name, text) in [
        ("table3.md", t3.clone()),
        (
            "selection.md",
            rts_tables::selection_table(&runs, &baselines, &crossed),
        ),
        ("differences.md", rts_tables::rts_differences(&runs)),
        ("diagnosis.md", rts_tables::diagnosis_table(&runs)),
        ("curves.svg", curves),
        ("fig3.svg", figures::rts_frames(1, &[600, 1500, 30_000])),
    ] {
        dir.write_text(name, &text)?;
        out.files.push(name.to_string());
    }
    out.tables = t3;
    Ok(out)
}

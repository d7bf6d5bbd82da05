//! `report`: one table of the experiments' figures beside the paper's (the `cases` table and
//! `summary.md`, linked as `results/<pipeline>/summary.md`). It reads the `summary` table of
//! each stage it needs; each case names the stage, a label and what the paper reports.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::params::{StageParams, parse};
use super::plan::{Plan, PlanInput};
use super::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::series::{CaseRow, cases_table};
use crate::tables::summary::{Figures, answer, maybe_number, text};

/// One row of the report.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// The stage whose summary it reads (one of `needs`).
    pub stage: String,
    /// What the row is ("110% barrier, strain reading").
    pub label: String,
    /// The paper's rupture velocity, m/s (none where the paper gives none).
    #[serde(default)]
    pub paper_velocity: Option<f64>,
    /// What the paper reports, in words.
    #[serde(default)]
    pub paper: String,
}

/// Parameters of a `report` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReportParams {
    /// A title for summary.md.
    pub title: String,
    /// The rows, in order.
    pub cases: Vec<Case>,
}

impl StageParams for ReportParams {
    fn check(&self) -> Result<(), ParamError> {
        if self.cases.is_empty() {
            return Err(ParamError::new("cases", "name at least one case"));
        }
        for (k, case) in self.cases.iter().enumerate() {
            if let Some(v) = case.paper_velocity {
                super::params::positive(&format!("cases[{k}].paper_velocity"), v)?;
            }
        }
        Ok(())
    }
}

/// The `report` kind.
pub const KIND: StageKind = StageKind {
    name: "report",
    version: 1,
    uses_seed: false,
    names_upstream: true,
    reads: &["summary"],
    writes: &["cases", "summary"],
    figures: &[],
    fields: &["title", "cases"],
    dynamic: false,
    parse: parse::<ReportParams>,
    plan,
    run,
};

/// Each case's stage among the report's needs.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let p: &ReportParams = input.params()?;
    for (k, case) in p.cases.iter().enumerate() {
        if !input.needs.contains(&case.stage) {
            let needs = input.needs.iter().map(String::as_str);
            let hint = crate::words::suggestion(&case.stage, needs);
            return Err(ParamError::new(
                &format!("cases[{k}].stage"),
                format!(
                    "'{}' is not among the report's needs ({}){hint}: add it to 'needs'",
                    case.stage,
                    input.needs.join(", ")
                ),
            ));
        }
    }
    Ok(Plan::default())
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: &ReportParams = input.params()?;
    let mut rows = Vec::new();
    for case in &p.cases {
        let tables = input
            .upstream
            .iter()
            .find(|(n, _)| *n == case.stage)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                StageError::new(format!("report: '{}' is not among its needs", case.stage))
            })?;
        let s = tables
            .iter()
            .find(|t| t.name == "summary")
            .ok_or_else(|| StageError::new(format!("report: '{}' wrote no summary", case.stage)))?;
        let number = |name: &str| maybe_number(s, name);
        let shown = |v: Option<f64>, digits: usize| match v {
            Some(_) => cell(v, digits),
            None => "n/a".to_string(),
        };
        let notes = if let Some(threshold) = number("threshold_offset_elements") {
            format!(
                "second crack propagates from {threshold} elements (farther ones do not: {})",
                text(s, "farther_offsets_do_not_propagate")
            )
        } else if !text(s, "bilateral").is_empty() {
            format!(
                "pairs isolated: {}; bilateral: {}; delay {}; watched reactions rising then dropping: {}",
                text(s, "pairs_stayed_isolated"),
                text(s, "bilateral"),
                number("start_delay_s").map_or("n/a".to_string(), |d| format!("{d:.3} s")),
                shown(number("watched_rise_then_drop"), 0)
            )
        } else {
            format!(
                "{}; late cracks {}, speed alternations {}",
                text(s, "regime"),
                shown(number("late_cracks"), 0),
                shown(number("speed_alternations"), 0)
            )
        };
        let count = |name: &str| number(name).map(|v| v as i64);
        let outcome = text(s, "outcome");
        rows.push(CaseRow {
            stage: case.stage.clone(),
            label: case.label.clone(),
            velocity: number("rupture_velocity_m_per_s"),
            over_vp: number("vr_over_vp"),
            over_measured_p: number("vr_over_measured_p_compression"),
            over_measured_p_tension: number("vr_over_measured_p_tension"),
            error: number("rupture_velocity_relative_error"),
            outcome: (!outcome.is_empty()).then_some(outcome),
            arrested: answer(s, "arrested"),
            arrest_x: number("arrest_x_m"),
            front_x: number("front_x_m"),
            end_distance: number("end_distance_m"),
            tension: count("tension_cracks"),
            shear: count("shear_cracks"),
            notes,
            paper_velocity: case.paper_velocity,
            paper: case.paper.clone(),
        });
    }
    let mut f = Figures::new();
    f.count("cases", rows.len(), "rows of the report")
        .key("{} cases");
    Ok(StageOutput {
        documents: vec![("summary.md".into(), markdown(&p.title, &rows))],
        tables: vec![cases_table(&rows)],
        figures: f,
    })
}

fn cell(v: Option<f64>, digits: usize) -> String {
    match v.filter(|v| v.is_finite()) {
        Some(v) => format!("{v:.digits$}"),
        None => "-".into(),
    }
}

/// A rupture's outcome in words, with where its front got to.
fn outcome_cell(r: &CaseRow) -> String {
    match r.outcome.as_deref().unwrap_or("") {
        "reached_end" => "reached the end".into(),
        "end_effect" => format!(
            "end effect: stopped {} m short of the end",
            cell(r.end_distance, 0)
        ),
        "arrested" => format!("arrested at x = {} m", cell(r.arrest_x, 0)),
        "time_limit" => format!(
            "TIME LIMIT: still cracking at x = {} m when the duration ended",
            cell(r.front_x, 0)
        ),
        "" => "-".into(),
        other => other.into(),
    }
}

fn markdown(title: &str, rows: &[CaseRow]) -> String {
    let mut out = format!("# {title}\n\n");
    out.push_str(
        "| case | stage | Vr (km/s) | Vr/Vp | Vr/measured P, compression / tension | fit rel. error | outcome | tension / shear cracks | paper Vr (km/s) | paper | notes |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} / {} | {} | {} | {} / {} | {} | {} | {} |",
            r.label,
            r.stage,
            cell(r.velocity.map(|v| v / 1e3), 2),
            cell(r.over_vp, 2),
            cell(r.over_measured_p, 2),
            cell(r.over_measured_p_tension, 2),
            cell(r.error, 3),
            outcome_cell(r),
            cell(r.tension.map(|c| c as f64), 0),
            cell(r.shear.map(|c| c as f64), 0),
            cell(r.paper_velocity.map(|v| v / 1e3), 2),
            r.paper,
            r.notes
        );
    }
    out
}

//! `report`: one table of the experiments' figures beside the paper's (the `cases` table and
//! `summary.md`, linked as `results/<pipeline>/summary.md`). It reads the `summary` table of
//! each stage it needs; each case names the stage, a label and what the paper reports.

use std::fmt::Write as _;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};

use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params, resolved,
};
use crate::pipeline::tables::{Figure, Table, summary};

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

impl CheckParams for ReportParams {
    fn check(&self) -> Result<(), ParamError> {
        if self.cases.is_empty() {
            return Err(ParamError::new("cases", "name at least one case"));
        }
        Ok(())
    }
}

/// The `report` kind.
pub const KIND: StageKind = StageKind {
    name: "report",
    version: 1,
    uses_seed: false,
    reads: &["summary"],
    writes: &["cases", "summary"],
    fields: &["title", "cases"],
    parse: parse_params::<ReportParams>,
    run,
};

/// A number from a one-row summary table (NaN when absent; counts as numbers).
pub fn number(t: &Table, name: &str) -> f64 {
    let Some(c) = t.batch.column_by_name(name) else {
        return f64::NAN;
    };
    match c.data_type() {
        DataType::Float64 => c.as_primitive::<Float64Type>().value(0),
        DataType::Int64 => c.as_primitive::<Int64Type>().value(0) as f64,
        _ => f64::NAN,
    }
}

/// A word from a one-row summary table ("" when absent).
pub fn text(t: &Table, name: &str) -> String {
    t.batch
        .column_by_name(name)
        .and_then(|c| c.as_string_opt::<i32>().map(|s| s.value(0).to_string()))
        .unwrap_or_default()
}

struct Row {
    stage: String,
    label: String,
    velocity: f64,
    over_vp: f64,
    error: f64,
    arrested: String,
    arrest_x: f64,
    tension: f64,
    shear: f64,
    other: String,
    paper_velocity: f64,
    paper: String,
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: ReportParams = resolved(input)?;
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
        let threshold = number(s, "threshold_offset_elements");
        let other = if threshold.is_finite() {
            format!(
                "second crack propagates from {threshold} elements (farther ones do not: {})",
                text(s, "farther_offsets_do_not_propagate")
            )
        } else if !text(s, "bilateral").is_empty() {
            format!(
                "pairs isolated: {}; bilateral: {}; delay {:.3} s; watched reactions rising then dropping: {}",
                text(s, "pairs_stayed_isolated"),
                text(s, "bilateral"),
                number(s, "start_delay_s"),
                number(s, "watched_rise_then_drop")
            )
        } else {
            format!(
                "{}; late cracks {}, speed alternations {}",
                text(s, "regime"),
                number(s, "late_cracks"),
                number(s, "speed_alternations")
            )
        };
        rows.push(Row {
            stage: case.stage.clone(),
            label: case.label.clone(),
            velocity: number(s, "rupture_velocity_m_per_s"),
            over_vp: number(s, "vr_over_vp"),
            error: number(s, "rupture_velocity_relative_error"),
            arrested: text(s, "arrested"),
            arrest_x: number(s, "arrest_x_m"),
            tension: number(s, "tension_cracks"),
            shear: number(s, "shear_cracks"),
            other,
            paper_velocity: case.paper_velocity.unwrap_or(f64::NAN),
            paper: case.paper.clone(),
        });
    }
    let markdown = markdown(&p.title, &rows);
    let floats = |f: fn(&Row) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(f)))
    };
    let strings = |f: fn(&Row) -> String| -> ArrayRef {
        Arc::new(StringArray::from_iter_values(rows.iter().map(f)))
    };
    let fields = [
        ("stage", DataType::Utf8),
        ("label", DataType::Utf8),
        ("rupture_velocity_m_per_s", DataType::Float64),
        ("vr_over_vp", DataType::Float64),
        ("relative_error", DataType::Float64),
        ("arrested", DataType::Utf8),
        ("arrest_x_m", DataType::Float64),
        ("tension_cracks", DataType::Float64),
        ("shear_cracks", DataType::Float64),
        ("notes", DataType::Utf8),
        ("paper_velocity_m_per_s", DataType::Float64),
        ("paper", DataType::Utf8),
    ];
    let columns = vec![
        strings(|r| r.stage.clone()),
        strings(|r| r.label.clone()),
        floats(|r| r.velocity),
        floats(|r| r.over_vp),
        floats(|r| r.error),
        strings(|r| r.arrested.clone()),
        floats(|r| r.arrest_x),
        floats(|r| r.tension),
        floats(|r| r.shear),
        strings(|r| r.other.clone()),
        floats(|r| r.paper_velocity),
        strings(|r| r.paper.clone()),
    ];
    let schema = Schema::new(
        fields
            .iter()
            .map(|(n, t)| Field::new(*n, t.clone(), false))
            .collect::<Vec<_>>(),
    );
    let cases = Table::new(
        "cases",
        RecordBatch::try_new(Arc::new(schema), columns).expect("schema"),
    );
    Ok(StageOutput {
        documents: vec![("summary.md".into(), markdown)],
        key_figure: format!("{} cases", rows.len()),
        tables: vec![
            cases,
            summary(&[("cases", Figure::Count(rows.len() as i64))]),
        ],
    })
}

fn cell(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

fn markdown(title: &str, rows: &[Row]) -> String {
    let mut out = format!("# {title}\n\n");
    out.push_str(
        "| case | stage | Vr (km/s) | Vr/Vp | fit rel. error | arrested (x, m) | tension / shear cracks | paper Vr (km/s) | paper | notes |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let arrested = if r.arrested == "yes" {
            format!("yes ({})", cell(r.arrest_x, 0))
        } else {
            r.arrested.clone()
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} / {} | {} | {} | {} |",
            r.label,
            r.stage,
            cell(r.velocity / 1e3, 2),
            cell(r.over_vp, 2),
            cell(r.error, 3),
            if r.arrested.is_empty() {
                "-".into()
            } else {
                arrested
            },
            cell(r.tension, 0),
            cell(r.shear, 0),
            cell(r.paper_velocity / 1e3, 2),
            r.paper,
            r.other
        );
    }
    out
}

//! The paper's figures, drawn from a stage's tables. Each kind declares the figures its stage
//! draws ([`crate::stages::StageKind::figures`]); each figure here is a pure function of the
//! stage's tables, the tables of the stages it needs and its parameters, so `edem-pipe plot`
//! redraws any of them from the cache without running anything. What they draw with is
//! `report::chart`.
//!
//! The code here changes no table, so the stage fingerprints do not cover it
//! (`pipeline/code_parts.rs`); the figures' own fingerprint does, and a run redraws the
//! figures of a cached stage when it changed.

mod calibration;
mod distributions;
mod fronts;
mod maps;
mod series;

use crate::report::chart::Figure;
use crate::tables::summary::maybe_number;
use crate::tables::{Columns, Table, unit_of};

/// What a figure is drawn from.
pub struct Input<'a> {
    /// The stage's name.
    pub stage: &'a str,
    /// Its tables.
    pub tables: &'a [Table],
    /// The tables of the stages it needs, by name, in `needs` order.
    pub upstream: &'a [(String, Vec<Table>)],
    /// Its resolved parameters (the manifest's `params`).
    pub params: &'a serde_json::Value,
}

impl Input<'_> {
    /// Its table `name`, if it wrote one with rows.
    pub fn table(&self, name: &str) -> Option<&Table> {
        Table::find(self.tables, name).filter(|t| t.batch.num_rows() > 0)
    }

    /// The first upstream table `name` with rows.
    pub fn upstream_table(&self, name: &str) -> Option<&Table> {
        self.upstream
            .iter()
            .find_map(|(_, t)| Table::find(t, name))
            .filter(|t| t.batch.num_rows() > 0)
    }

    /// A number of its summary.
    pub fn figure(&self, name: &str) -> Option<f64> {
        self.table("summary").and_then(|s| maybe_number(s, name))
    }
}

/// A figure kind: its name (the file name) and how it is drawn; `None` when the stage's
/// tables hold nothing it could show (no cracks for a crack map).
pub struct FigureKind {
    /// The file name, without extension.
    pub name: &'static str,
    /// What it shows, and the paper's figure it follows.
    pub about: &'static str,
    /// Draws it.
    pub draw: fn(&Input) -> Result<Option<Figure>, String>,
}

/// Every figure kind.
pub static FIGURES: &[FigureKind] = &[
    maps::CRACK_MAP,
    maps::DISPLACEMENTS,
    maps::MODEL_DISPLACEMENT,
    fronts::RUPTURE_FRONT,
    fronts::COLLECTED_FRONTS,
    fronts::WAVE_ARRIVALS,
    series::FORCES,
    series::AREA,
    series::CRACK_COUNTS,
    series::REST_DECAY,
    series::HISTORIES,
    series::TRIALS,
    distributions::EVENT_SIZES,
    distributions::RADII,
    calibration::MISFIT,
];

/// The figure kind called `name`.
pub fn figure_kind(name: &str) -> Option<&'static FigureKind> {
    FIGURES.iter().find(|f| f.name == name)
}

/// Draws the figures `names` of a stage; a figure whose tables hold nothing is left out, one
/// that cannot be drawn is an error naming it.
pub fn draw(names: &[&str], input: &Input) -> Result<Vec<Figure>, String> {
    let mut out = Vec::new();
    for name in names {
        let kind = figure_kind(name).ok_or_else(|| format!("no figure kind '{name}'"))?;
        if let Some(f) = (kind.draw)(input).map_err(|e| format!("figure {name}: {e}"))? {
            out.push(f);
        }
    }
    Ok(out)
}

/// A Float64 column, as an error message when absent.
fn f64s(t: &Table, column: &str) -> Result<Vec<f64>, String> {
    Columns(&t.batch)
        .f64s(column)
        .map_err(|e| format!("table {}: {e}", t.name))
}

/// A Float64 column, missing values left out of nothing: None stays None.
fn opt_f64s(t: &Table, column: &str) -> Result<Vec<Option<f64>>, String> {
    Columns(&t.batch)
        .opt_f64s(column)
        .map_err(|e| format!("table {}: {e}", t.name))
}

/// A Utf8 column.
fn strings(t: &Table, column: &str) -> Result<Vec<String>, String> {
    Columns(&t.batch)
        .strings(column)
        .map_err(|e| format!("table {}: {e}", t.name))
}

/// An axis label: `what, unit` with the column's unit from the table's field metadata.
fn label(t: &Table, column: &str, what: &str) -> String {
    match unit_of(&t.batch, column).as_deref() {
        Some("1") | None => what.to_string(),
        Some(u) => format!("{what}, {u}"),
    }
}

/// The column names of a table.
fn columns(t: &Table) -> Vec<String> {
    t.batch
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect()
}

/// An arrow scale for a title: three significant digits.
fn tick_scale(v: f64) -> String {
    crate::report::chart::tick(float_3(v))
}

fn float_3(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let p = 10f64.powi(2 - v.abs().log10().floor() as i32);
    (v * p).round() / p
}

/// `2780` -> `2,780`: large figures in legends.
fn grouped(v: f64) -> String {
    let s = format!("{:.0}", v.abs());
    let mut out = String::new();
    for (k, c) in s.chars().enumerate() {
        if k > 0 && (s.len() - k).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    if v < 0.0 { format!("-{out}") } else { out }
}

#[cfg(test)]
pub(crate) mod tests;

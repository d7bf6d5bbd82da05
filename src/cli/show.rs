//! `edem-pipe show PIPELINE STAGE`: the stage's manifest, its tables with schemas and row
//! counts, and its figures with their units and meanings.

use std::fmt::Write as _;
use std::path::Path;

use super::{CliError, load, stage_names};
use crate::pipeline::executor::{self, Status, load_tables, read_manifest};
use crate::tables::summary::{self, Declaration, Value};

/// What the cache holds for a stage, as text.
pub fn show(
    pipeline: &Path,
    stage: &str,
    cache: Option<&Path>,
    json: bool,
) -> Result<String, CliError> {
    let loaded = load(pipeline, cache)?;
    let named = stage_names(&loaded, &[stage.to_string()], "show")?;
    if named.len() > 1 || named[0] != stage {
        return show_matrix(&loaded, stage, &named, json);
    }
    let reports = executor::plan(
        &loaded.pipeline,
        &loaded.dag,
        &loaded.store,
        &[stage.to_string()],
    )?;
    let Some(report) = reports.iter().find(|r| r.stage == stage) else {
        return Err(CliError::Usage(format!("no stage '{stage}'")));
    };
    if let Status::WouldRun(reason) = &report.status {
        return Err(CliError::NotCached {
            stage: stage.to_string(),
            reason: reason.to_string(),
        });
    }
    let dir = loaded.store.object_dir(&report.key);
    let io = |error| CliError::Io {
        path: dir.display().to_string(),
        error,
    };
    let manifest = read_manifest(&dir).map_err(io)?;
    let tables = load_tables(&dir).map_err(io)?;
    if json {
        return Ok(show_json(stage, &report.key, &dir, manifest, &tables));
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "stage {stage} ({}), key {}",
        manifest["kind"].as_str().unwrap_or(""),
        report.key
    );
    let _ = writeln!(out, "object {}", dir.display());
    let _ = writeln!(
        out,
        "manifest:\n{}",
        serde_json::to_string_pretty(&manifest).unwrap_or_default()
    );
    for t in &tables {
        let _ = writeln!(out, "table {} ({} rows)", t.name, t.batch.num_rows());
        for f in t.batch.schema().fields() {
            let unit = f.metadata().get(crate::tables::UNIT_KEY);
            let unit = unit.map(|u| format!(" [{u}]")).unwrap_or_default();
            let null = if f.is_nullable() { ", nullable" } else { "" };
            let _ = writeln!(out, "  {:<20} {}{null}{unit}", f.name(), f.data_type());
        }
    }
    let declared: Vec<Declaration> =
        serde_json::from_value(manifest["figures"].clone()).unwrap_or_default();
    if let Some(table) = tables.iter().find(|t| t.name == "summary") {
        out.push_str("figures:\n");
        for f in table.batch.schema().fields() {
            let value = match summary::value(&table.batch, f.name()) {
                Some(Value::Number(v)) => v.to_string(),
                Some(Value::Count(c)) => c.to_string(),
                Some(Value::Text(t)) => t,
                Some(Value::Bool(b)) => summary::yes_no(b).to_string(),
                Some(Value::Missing) => "n/a (not measured)".to_string(),
                None => format!("({})", f.data_type()),
            };
            let d = declared.iter().find(|d| &d.name == f.name());
            let unit = d.map_or("", |d| d.unit.as_str());
            let unit = if unit == "1" { "" } else { unit };
            let meaning = d.map_or("", |d| d.meaning.as_str());
            let _ = writeln!(out, "  {:<40} {value} {unit}", f.name());
            if !meaning.is_empty() {
                let _ = writeln!(out, "  {:<40} {meaning}", "");
            }
        }
    }
    Ok(out)
}

/// `show --json` (`edem-pipe.show/1`): the manifest, each table's columns (name, type,
/// nullable, unit) and rows, and the figures.
fn show_json(
    stage: &str,
    key: &str,
    dir: &Path,
    manifest: serde_json::Value,
    tables: &[crate::tables::Table],
) -> String {
    use serde_json::json;
    let tables: Vec<serde_json::Value> = tables
        .iter()
        .map(|t| {
            let columns: Vec<serde_json::Value> = t
                .batch
                .schema()
                .fields()
                .iter()
                .map(|f| {
                    json!({
                        "name": f.name(),
                        "type": f.data_type().to_string(),
                        "nullable": f.is_nullable(),
                        "unit": f.metadata().get(crate::tables::UNIT_KEY),
                    })
                })
                .collect();
            json!({"name": t.name, "rows": t.batch.num_rows(), "columns": columns})
        })
        .collect();
    let figures = crate::pipeline::figures::of_object(stage, dir);
    super::json::pretty(&json!({
        "format": "edem-pipe.show/1",
        "stage": stage,
        "key": key,
        "object": dir.display().to_string(),
        "manifest": manifest,
        "tables": tables,
        "figures": figures,
    }))
}

/// `show MATRIX`: each expansion of the matrix, cached or why it would run, with its key
/// figure.
fn show_matrix(
    loaded: &super::Loaded,
    base: &str,
    named: &[String],
    json: bool,
) -> Result<String, CliError> {
    let reports = executor::plan(&loaded.pipeline, &loaded.dag, &loaded.store, named)?;
    let rows: Vec<&executor::StageReport> = named
        .iter()
        .filter_map(|n| reports.iter().find(|r| &r.stage == n))
        .collect();
    if json {
        let stages: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                let point = loaded.pipeline.named(&r.stage)[0].matrix.clone();
                let values: serde_json::Map<String, serde_json::Value> = point
                    .map(|p| p.values.into_iter().map(|(k, v)| (k, v.into())).collect())
                    .unwrap_or_default();
                serde_json::json!({
                    "stage": r.stage,
                    "values": values,
                    "cached": !matches!(r.status, Status::WouldRun(_)),
                    "key": r.key,
                    "key_figure": r.key_figure,
                })
            })
            .collect();
        let out =
            serde_json::json!({"format": "edem-pipe.matrix/1", "matrix": base, "stages": stages});
        return Ok(serde_json::to_string_pretty(&out).unwrap_or_default() + "\n");
    }
    let width = named.iter().map(String::len).max().unwrap_or(0);
    let mut out = format!("matrix {base}: {} stages\n", named.len());
    for r in rows {
        let status = match &r.status {
            Status::WouldRun(reason) => format!("would run: {reason}"),
            _ => format!("cached  {}", r.key_figure),
        };
        let _ = writeln!(out, "  {:<width$}  {status}", r.stage);
    }
    Ok(out)
}

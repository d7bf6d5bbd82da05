//! Comparing a pipeline's results with its golden files, and rewriting them on purpose.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_schema::DataType;

use super::file::{GoldenFile, Value};
use crate::pipeline::tables::read_parquet;

/// One figure compared.
#[derive(Clone, Debug)]
pub struct Row {
    /// The golden file.
    pub file: String,
    /// `stage.figure`.
    pub name: String,
    /// The golden value.
    pub golden: Value,
    /// The value now (None if the stage or figure is missing).
    pub now: Option<Value>,
    /// The difference in words.
    pub difference: String,
    /// The tolerance in words.
    pub tolerance: String,
    /// Whether it passes.
    pub pass: bool,
}

/// The golden files in `dir` (`*.yaml`, not its subfolders) that pin `pipeline`, by path.
pub fn golden_files(dir: &Path, pipeline: &str) -> Result<Vec<(PathBuf, GoldenFile)>, String> {
    let mut out = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut paths: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    for path in paths {
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let file: GoldenFile = serde_yaml::from_str(&text).map_err(|e| {
            let at = e
                .location()
                .map(|l| format!(":{}:{}", l.line(), l.column()))
                .unwrap_or_default();
            format!("{}{at}: {e}", path.display())
        })?;
        if file.pipeline == pipeline {
            out.push((path, file));
        }
    }
    Ok(out)
}

/// A figure of a finished stage's object: a column of its summary, or its outputs' hash.
pub fn read_figure(object: &Path, figure: &str) -> Option<Value> {
    if figure == "outputs_sha256" {
        let text = std::fs::read_to_string(object.join("manifest.json")).ok()?;
        let m: serde_json::Value = serde_json::from_str(&text).ok()?;
        return m["outputs_sha256"].as_str().map(|s| Value::Text(s.into()));
    }
    let batch = read_parquet(&object.join("summary.parquet")).ok()?;
    let c = batch.column_by_name(figure)?;
    match c.data_type() {
        DataType::Float64 => Some(Value::Number(c.as_primitive::<Float64Type>().value(0))),
        DataType::Int64 => Some(Value::Number(c.as_primitive::<Int64Type>().value(0) as f64)),
        DataType::Utf8 => Some(Value::Text(c.as_string::<i32>().value(0).to_string())),
        _ => None,
    }
}

/// Compares every figure of `files` with the objects of the stages (`objects`: stage name to
/// object directory).
pub fn compare(files: &[(PathBuf, GoldenFile)], objects: &HashMap<String, PathBuf>) -> Vec<Row> {
    let mut rows = Vec::new();
    for (path, file) in files {
        let shown = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        for f in &file.figures {
            let now = objects
                .get(&f.stage)
                .and_then(|dir| read_figure(dir, &f.figure));
            let (pass, difference) = match &now {
                Some(v) => f.compare(v),
                None => (false, "missing".into()),
            };
            rows.push(Row {
                file: shown.clone(),
                name: format!("{}.{}", f.stage, f.figure),
                golden: f.value.clone(),
                now,
                difference,
                tolerance: f.tolerance(),
                pass,
            });
        }
    }
    rows
}

/// The comparison as a table, one line per figure.
pub fn table(rows: &[Row]) -> String {
    let mut out = format!(
        "{:<48} {:>14} {:>14} {:>24} {:>11}  result\n",
        "figure", "golden", "now", "difference", "tolerance"
    );
    for r in rows {
        let now = r
            .now
            .as_ref()
            .map(|v| v.to_string())
            .unwrap_or_else(|| "missing".into());
        out.push_str(&format!(
            "{:<48} {:>14} {:>14} {:>24} {:>11}  {}\n",
            r.name,
            r.golden.to_string(),
            now,
            r.difference,
            r.tolerance,
            if r.pass { "pass" } else { "FAIL" }
        ));
    }
    out
}

/// Rewrites the values of `file` from `objects`, keeping tolerances and reasons; returns the
/// new file and a line for every figure that moved.
pub fn updated(file: &GoldenFile, objects: &HashMap<String, PathBuf>) -> (GoldenFile, Vec<String>) {
    let mut new = file.clone();
    let mut moved = Vec::new();
    for f in &mut new.figures {
        let Some(now) = objects
            .get(&f.stage)
            .and_then(|dir| read_figure(dir, &f.figure))
        else {
            moved.push(format!(
                "{}.{}: missing, kept {}",
                f.stage, f.figure, f.value
            ));
            continue;
        };
        let same = match (&f.value, &now) {
            (Value::Number(a), Value::Number(b)) => a == b || (a.is_nan() && b.is_nan()),
            (a, b) => a == b,
        };
        if !same {
            moved.push(format!("{}.{}: {} -> {}", f.stage, f.figure, f.value, now));
            f.value = now;
        }
    }
    (new, moved)
}

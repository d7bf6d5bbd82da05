//! A run's figures as one long list: every stage's summary figures with their units and
//! meanings, the paper's value where a report states it, and, where golden files pin them, the golden value, tolerance and outcome. The
//! list is what `results/<pipeline>/figures.parquet` holds, what the run history records and
//! what `edem-pipe diff` compares.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::golden::check::Row;
use super::golden::file::Value as Golden;
use crate::tables::summary::{self, Declaration, Value};
use crate::tables::{Columns, Table, TableBuilder, read_parquet};

/// One figure of one stage.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FigureRow {
    /// The stage.
    pub stage: String,
    /// The figure (a column of the stage's summary table).
    pub figure: String,
    /// Its value, if a number (a count as a number; None if not measured or a word).
    pub value: Option<f64>,
    /// Its value, if a word or an answer (`yes`/`no`).
    pub text: Option<String>,
    /// Its unit (`1` for ratios and counts, empty for words).
    pub unit: String,
    /// What it is.
    pub meaning: String,
    /// The paper's value, where a report states it (a case's Vr).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<f64>,
    /// The golden value, where a golden file pins it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub golden: Option<String>,
    /// The golden tolerance in words.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<String>,
    /// Whether it is within the tolerance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pass: Option<bool>,
}

impl FigureRow {
    /// The value for people: a number with its unit, a word, or `n/a`.
    pub fn shown(&self) -> String {
        match (&self.value, &self.text) {
            // a count, or a ratio that is a whole number: no decimals
            (Some(v), _) if self.unit == "1" && v.fract() == 0.0 && v.abs() < 1e15 => {
                format!("{v:.0}")
            }
            (Some(v), _) => {
                let v = summary::significant(*v, 4);
                match self.unit.as_str() {
                    "" | "1" => v,
                    unit => format!("{v} {unit}"),
                }
            }
            (None, Some(t)) => t.clone(),
            (None, None) => "n/a".into(),
        }
    }
}

/// The figures of the object in `dir` made by stage `stage`, in the summary's order.
pub fn of_object(stage: &str, dir: &Path) -> Vec<FigureRow> {
    let Ok(batch) = read_parquet(&dir.join("summary.parquet")) else {
        return Vec::new();
    };
    let declared: Vec<Declaration> = std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|m| serde_json::from_value(m["figures"].clone()).ok())
        .unwrap_or_default();
    let mut out = Vec::new();
    for d in declared {
        let (value, text) = match summary::value(&batch, &d.name) {
            Some(Value::Number(v)) => (v.is_finite().then_some(v), None),
            Some(Value::Count(c)) => (Some(c as f64), None),
            Some(Value::Text(t)) => (None, Some(t)),
            Some(Value::Bool(b)) => (None, Some(summary::yes_no(b).to_string())),
            Some(Value::Missing) | None => (None, None),
        };
        out.push(FigureRow {
            stage: stage.to_string(),
            figure: d.name,
            value,
            text,
            unit: d.unit,
            meaning: d.meaning,
            paper: None,
            golden: None,
            tolerance: None,
            pass: None,
        });
    }
    out
}

/// The figures of every stage (stage name, object directory), in the order given.
pub fn of_run(objects: &[(String, PathBuf)]) -> Vec<FigureRow> {
    objects
        .iter()
        .flat_map(|(stage, dir)| of_object(stage, dir))
        .collect()
}

/// Adds the paper's value of each case's rupture velocity that a report among `objects`
/// states (its `cases` table: `case_stage`, `paper_velocity_m_per_s`).
pub fn with_paper(rows: &mut [FigureRow], objects: &[(String, PathBuf)]) {
    let mut paper: HashMap<String, f64> = HashMap::new();
    for (_, dir) in objects {
        let Ok(batch) = read_parquet(&dir.join("cases.parquet")) else {
            continue;
        };
        let c = Columns(&batch);
        if let (Ok(stages), Ok(values)) = (
            c.strings("case_stage"),
            c.opt_f64s("paper_velocity_m_per_s"),
        ) {
            for (stage, v) in stages.into_iter().zip(values) {
                if let Some(v) = v {
                    paper.insert(stage, v);
                }
            }
        }
    }
    for row in rows {
        if row.figure == "rupture_velocity_m_per_s" {
            row.paper = paper.get(&row.stage).copied();
        }
    }
}

/// Adds the golden comparison of each pinned figure (rows of `golden check`).
pub fn with_golden(rows: &mut [FigureRow], golden: &[Row]) {
    let by_name: HashMap<&str, &Row> = golden.iter().map(|r| (r.name.as_str(), r)).collect();
    for row in rows {
        if let Some(g) = by_name.get(format!("{}.{}", row.stage, row.figure).as_str()) {
            row.golden = Some(match &g.golden {
                Golden::Number(v) => v.to_string(),
                Golden::Text(t) => t.clone(),
            });
            row.tolerance = Some(g.tolerance.clone());
            row.pass = Some(g.pass);
        }
    }
}

/// The `figures` table: stage, figure, value, text, unit, meaning, paper, golden, tolerance,
/// golden_pass.
pub fn table(rows: &[FigureRow]) -> Table {
    TableBuilder::new("figures")
        .strings("stage", rows.iter().map(|r| r.stage.as_str()))
        .strings("figure", rows.iter().map(|r| r.figure.as_str()))
        .opt_f64s("value", rows.iter().map(|r| r.value))
        .meta("unit", "the row's unit")
        .opt_strings("text", rows.iter().map(|r| r.text.as_deref()))
        .strings("unit", rows.iter().map(|r| r.unit.as_str()))
        .strings("meaning", rows.iter().map(|r| r.meaning.as_str()))
        .opt_f64s("paper", rows.iter().map(|r| r.paper))
        .meta("unit", "the row's unit")
        .opt_strings("golden", rows.iter().map(|r| r.golden.as_deref()))
        .opt_strings("tolerance", rows.iter().map(|r| r.tolerance.as_deref()))
        .opt_bools("golden_pass", rows.iter().map(|r| r.pass))
        .build()
}

/// Writes `dir/figures.parquet`: the figures of `objects` with the paper's values and, where
/// golden files in `golden` pin them, the golden comparison; the pipeline, its file and the
/// code fingerprint on the schema and in the file. Written aside, then renamed.
pub fn write_run_table(
    dir: &Path,
    pipeline: &str,
    file: &Path,
    objects: &[(String, PathBuf)],
    golden: Option<&Path>,
) -> std::io::Result<()> {
    // What the table is made from: the objects and the golden files. A rerun from the same
    // ones (a fully cached run) keeps the file as it is and reads no table.
    let golden_files = golden
        .filter(|d| d.is_dir())
        .and_then(|d| super::golden::check::golden_files(d, pipeline).ok())
        .unwrap_or_default();
    let source = source_digest(objects, &golden_files);
    let path = dir.join("figures.parquet");
    let made_from = crate::tables::file_metadata(&path).ok().and_then(|kv| {
        kv.into_iter()
            .find(|(k, _)| k == "edem_pipe.source")
            .map(|(_, v)| v)
    });
    if made_from.as_deref() == Some(source.as_str()) {
        return Ok(());
    }
    let mut rows = of_run(objects);
    with_paper(&mut rows, objects);
    if !golden_files.is_empty() {
        let map = objects.iter().cloned().collect();
        with_golden(
            &mut rows,
            &super::golden::check::compare(&golden_files, &map),
        );
    }
    let metadata = [
        (
            "edem_pipe.format",
            crate::tables::provenance::FORMAT.to_string(),
        ),
        ("edem_pipe.pipeline", pipeline.to_string()),
        ("edem_pipe.file", file.display().to_string()),
        (
            "edem_pipe.code_fingerprint",
            super::fingerprint::CODE_FINGERPRINT.to_string(),
        ),
        ("edem_pipe.table", "figures".to_string()),
        ("edem_pipe.source", source),
    ];
    let table = table(&rows);
    let on_schema: HashMap<String, String> = metadata
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let schema = table
        .batch
        .schema()
        .as_ref()
        .clone()
        .with_metadata(on_schema);
    let batch = table
        .batch
        .with_schema(std::sync::Arc::new(schema))
        .map_err(std::io::Error::other)?;
    // Two runs of one pipeline at once each write their own, then rename.
    let temp = dir.join(format!(".figures.parquet.{}.tmp", std::process::id()));
    crate::tables::write_parquet(&temp, &Table::new("figures", batch), &metadata)?;
    std::fs::rename(&temp, path)
}

/// sha256 of the objects (stage and directory) and of the golden files' values.
fn source_digest(
    objects: &[(String, PathBuf)],
    golden: &[(PathBuf, super::golden::file::GoldenFile)],
) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for (stage, dir) in objects {
        h.update(stage.as_bytes());
        h.update([0]);
        h.update(dir.to_string_lossy().as_bytes());
        h.update([1]);
    }
    for (path, file) in golden {
        h.update(path.to_string_lossy().as_bytes());
        h.update(format!("{file:?}").as_bytes());
    }
    crate::tables::hex(&h.finalize())
}

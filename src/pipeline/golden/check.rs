//! Comparing a pipeline's results with its golden files, and rewriting them on purpose.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::file::{GoldenFile, Value};
use crate::pipeline::figures;

/// A golden file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum GoldenError {
    /// The folder or a file cannot be read.
    #[error("{path}: {error}")]
    Read {
        /// The path.
        path: String,
        /// Why.
        error: std::io::Error,
    },
    /// A file is not a golden file.
    #[error("{path}{at}: {message}")]
    Parse {
        /// The path.
        path: String,
        /// ":line:column", if known.
        at: String,
        /// What is wrong.
        message: String,
    },
}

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
pub fn golden_files(dir: &Path, pipeline: &str) -> Result<Vec<(PathBuf, GoldenFile)>, GoldenError> {
    fn read(path: &Path) -> impl Fn(std::io::Error) -> GoldenError + '_ {
        move |error| GoldenError::Read {
            path: path.display().to_string(),
            error,
        }
    }
    let mut out = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(read(dir))?;
    let mut paths: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    paths.sort();
    for path in paths {
        let text = std::fs::read_to_string(&path).map_err(read(&path))?;
        let file: GoldenFile = serde_yaml::from_str(&text).map_err(|e| GoldenError::Parse {
            path: path.display().to_string(),
            at: e
                .location()
                .map(|l| format!(":{}:{}", l.line(), l.column()))
                .unwrap_or_default(),
            message: e.to_string(),
        })?;
        if file.pipeline == pipeline {
            out.push((path, file));
        }
    }
    Ok(out)
}

/// The golden value of a figure that was not measured.
pub const NOT_MEASURED: &str = "none";

/// The figures of the stages' objects, each object's read once: one of its figures (as the
/// run's figures table holds it, [`figures::of_object`]) with its declared unit, or its outputs'
/// hash. A number the stage did not measure (null in its summary) is the word `none`, which a
/// golden file pins as such.
struct Now<'a> {
    objects: &'a HashMap<String, PathBuf>,
    read: HashMap<String, Vec<figures::FigureRow>>,
}

impl<'a> Now<'a> {
    fn new(objects: &'a HashMap<String, PathBuf>) -> Now<'a> {
        Now {
            objects,
            read: HashMap::new(),
        }
    }

    /// The value of `stage.figure` now, and its declared unit (None: no such stage or figure).
    fn figure(&mut self, stage: &str, figure: &str) -> Option<(Value, String)> {
        let dir = self.objects.get(stage)?;
        if figure == "outputs_sha256" {
            let m = manifest(dir)?;
            let hash = m["outputs_sha256"].as_str()?;
            return Some((Value::Text(hash.into()), String::new()));
        }
        let rows = self
            .read
            .entry(stage.to_string())
            .or_insert_with(|| figures::of_object(stage, dir));
        let row = rows.iter().find(|r| r.figure == figure)?;
        let value = match (row.value, &row.text) {
            (Some(v), _) => Value::Number(v),
            (None, Some(t)) => Value::Text(t.clone()),
            (None, None) => Value::Text(NOT_MEASURED.into()),
        };
        Some((value, row.unit.clone()))
    }
}

fn manifest(object: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(object.join("manifest.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Compares every figure of `files` with the objects of the stages (`objects`: stage name to
/// object directory).
pub fn compare(files: &[(PathBuf, GoldenFile)], objects: &HashMap<String, PathBuf>) -> Vec<Row> {
    let mut now_of = Now::new(objects);
    let mut rows = Vec::new();
    for (path, file) in files {
        let shown = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        for f in &file.figures {
            let found = now_of.figure(&f.stage, &f.figure);
            let (pass, difference) = match &found {
                Some((_, unit)) if f.figure != "outputs_sha256" && *unit != f.unit => {
                    (false, format!("unit '{}', declared '{unit}'", f.unit))
                }
                Some((v, _)) => f.compare(v),
                None => (false, "missing".into()),
            };
            let now = found.map(|(v, _)| v);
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
    let mut now_of = Now::new(objects);
    let mut new = file.clone();
    let mut moved = Vec::new();
    for f in &mut new.figures {
        let Some((now, _)) = now_of.figure(&f.stage, &f.figure) else {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::summary::Figures;

    #[test]
    fn a_figure_not_measured_reads_as_the_word_none_and_a_measured_one_as_its_number() {
        let dir = std::env::temp_dir().join(format!("edem-golden-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut f = Figures::new();
        f.maybe("rupture_velocity_m_per_s", None, "m/s", "Vr");
        f.number("vr_over_vp", 0.5, "1", "Vr/Vp");
        crate::tables::write_parquet(&dir.join("summary.parquet"), &f.table(), &[]).unwrap();
        let manifest = serde_json::json!({"figures": f.declarations()});
        std::fs::write(dir.join("manifest.json"), manifest.to_string()).unwrap();
        let objects: HashMap<String, PathBuf> = [("cut".to_string(), dir.clone())].into();
        let mut now = Now::new(&objects);
        assert_eq!(
            now.figure("cut", "rupture_velocity_m_per_s"),
            Some((Value::Text(NOT_MEASURED.into()), "m/s".to_string()))
        );
        assert_eq!(
            now.figure("cut", "vr_over_vp"),
            Some((Value::Number(0.5), "1".to_string()))
        );
        assert_eq!(now.figure("cut", "absent"), None);
        assert_eq!(now.figure("other", "vr_over_vp"), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

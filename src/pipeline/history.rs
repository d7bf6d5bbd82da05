//! The run history: every run of a pipeline on a cache recorded (what ran, with which
//! parameters, and every figure), and two runs compared, in the manner of `dvc exp show` and
//! `dvc params diff`. Records live in the cache, `runs/<pipeline>.history/<id>.json`, the id
//! being the run's start in milliseconds since 1970 and its process, so that they sort in the
//! order they ran. A rerun that takes every stage from the cache with the keys of the last
//! recorded run adds no record (nothing to compare; a read-only cache serves it): `LAST` holds
//! the digest of the last record's stages and keys.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::figures::FigureRow;

/// The shape of a record (`format` of the JSON).
pub const FORMAT: &str = "edem-pipe.run/1";

/// One stage of a recorded run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    /// The stage.
    pub stage: String,
    /// Its kind.
    pub kind: String,
    /// `cached`, `ran`, `failed` or `skipped`.
    pub status: String,
    /// Why it ran, in words (empty when cached).
    pub reason: String,
    /// Its key (empty when it did not finish).
    pub key: String,
    /// Wall seconds it took in this run.
    pub seconds: f64,
    /// Its resolved parameters.
    pub params: Value,
}

/// One recorded run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// [`FORMAT`].
    pub format: String,
    /// Its id (file stem).
    #[serde(default)]
    pub id: String,
    /// The pipeline.
    pub pipeline: String,
    /// The pipeline file as the user named it.
    pub file: String,
    /// When it ended, s since 1970.
    pub ended_unix_s: f64,
    /// The code fingerprint of the build that ran it.
    pub code_fingerprint: String,
    /// Its stages, in run order.
    pub stages: Vec<StageRecord>,
    /// Every figure of every stage that finished.
    pub figures: Vec<FigureRow>,
}

fn dir(cache: &Path, pipeline: &str) -> PathBuf {
    cache.join("runs").join(format!("{pipeline}.history"))
}

/// Records a run; returns its id.
pub fn record(cache: &Path, mut run: RunRecord) -> io::Result<String> {
    let dir = dir(cache, &run.pipeline);
    fs::create_dir_all(&dir)?;
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    let id = format!("{:013}-{}", now.as_millis(), std::process::id());
    run.id = id.clone();
    let text = serde_json::to_string_pretty(&run).map_err(io::Error::other)?;
    let temp = dir.join(format!(".{id}.json"));
    fs::write(&temp, text)?;
    fs::rename(&temp, dir.join(format!("{id}.json")))?;
    let last = dir.join(format!(".last.{id}"));
    fs::write(&last, digest(&run.stages))?;
    fs::rename(&last, dir.join("LAST"))?;
    Ok(id)
}

/// sha256 of the stages and their keys: what a fully cached rerun compares with `LAST` (the
/// digest of the last record) to add no record, reading no record.
pub fn digest(stages: &[StageRecord]) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for s in stages {
        h.update(s.stage.as_bytes());
        h.update([0]);
        h.update(s.key.as_bytes());
        h.update([1]);
    }
    crate::tables::hex(&h.finalize())
}

/// The digest of the last record ([`digest`]), if any.
pub fn last_digest(cache: &Path, pipeline: &str) -> Option<String> {
    fs::read_to_string(dir(cache, pipeline).join("LAST")).ok()
}

/// The record files of a pipeline, oldest first.
fn paths(cache: &Path, pipeline: &str) -> Vec<PathBuf> {
    let Ok(entries) = fs::read_dir(dir(cache, pipeline)) else {
        return Vec::new();
    };
    let hidden = |p: &PathBuf| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
    };
    let mut paths: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json") && !hidden(p))
        .collect();
    paths.sort();
    paths
}

fn read(path: &Path) -> Option<RunRecord> {
    let mut r: RunRecord = serde_json::from_str(&fs::read_to_string(path).ok()?).ok()?;
    r.id = path.file_stem()?.to_string_lossy().into_owned();
    (r.format == FORMAT).then_some(r)
}

/// The recorded runs of a pipeline, oldest first (unreadable records are left out).
pub fn list(cache: &Path, pipeline: &str) -> Vec<RunRecord> {
    paths(cache, pipeline)
        .iter()
        .filter_map(|p| read(p))
        .collect()
}

/// A parameter that differs between two runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamChange {
    /// The stage.
    pub stage: String,
    /// The field's path (`barrier.factor`).
    pub field: String,
    /// Before (null: absent).
    pub old: Value,
    /// After (null: absent).
    pub new: Value,
}

/// A figure that differs between two runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FigureChange {
    /// The stage.
    pub stage: String,
    /// The figure.
    pub figure: String,
    /// Its unit.
    pub unit: String,
    /// Before, for people (`n/a` if absent).
    pub old: String,
    /// After.
    pub new: String,
    /// (new - old) / |old|, for two numbers with old not zero.
    pub relative_change: Option<f64>,
}

/// What changed from run `a` to run `b`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Diff {
    /// Stages in `b` only.
    pub added: Vec<String>,
    /// Stages in `a` only.
    pub removed: Vec<String>,
    /// Changed parameters.
    pub params: Vec<ParamChange>,
    /// Changed figures.
    pub figures: Vec<FigureChange>,
}

/// Compares two runs.
pub fn diff(a: &RunRecord, b: &RunRecord) -> Diff {
    let mut out = Diff::default();
    for s in &b.stages {
        match a.stages.iter().find(|o| o.stage == s.stage) {
            None => out.added.push(s.stage.clone()),
            Some(o) => params_diff(&s.stage, "", &o.params, &s.params, &mut out.params),
        }
    }
    for o in &a.stages {
        if !b.stages.iter().any(|s| s.stage == o.stage) {
            out.removed.push(o.stage.clone());
        }
    }
    let before: std::collections::HashMap<(&str, &str), &FigureRow> = a
        .figures
        .iter()
        .map(|o| ((o.stage.as_str(), o.figure.as_str()), o))
        .collect();
    for f in &b.figures {
        let Some(old) = before.get(&(f.stage.as_str(), f.figure.as_str())) else {
            continue;
        };
        if old.value == f.value && old.text == f.text {
            continue;
        }
        let relative_change = match (old.value, f.value) {
            (Some(x), Some(y)) if x != 0.0 => Some((y - x) / x.abs()),
            _ => None,
        };
        out.figures.push(FigureChange {
            stage: f.stage.clone(),
            figure: f.figure.clone(),
            unit: f.unit.clone(),
            old: old.shown(),
            new: f.shown(),
            relative_change,
        });
    }
    out
}

fn params_diff(stage: &str, path: &str, a: &Value, b: &Value, out: &mut Vec<ParamChange>) {
    if a == b {
        return;
    }
    if let (Value::Object(x), Value::Object(y)) = (a, b) {
        let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
        keys.sort();
        keys.dedup();
        for k in keys {
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            let (va, vb) = (x.get(k), y.get(k));
            params_diff(
                stage,
                &sub,
                va.unwrap_or(&Value::Null),
                vb.unwrap_or(&Value::Null),
                out,
            );
        }
        return;
    }
    out.push(ParamChange {
        stage: stage.to_string(),
        field: path.to_string(),
        old: a.clone(),
        new: b.clone(),
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn run(factor: f64, vr: Option<f64>) -> RunRecord {
        RunRecord {
            format: FORMAT.into(),
            id: String::new(),
            pipeline: "p".into(),
            file: "p.yaml".into(),
            ended_unix_s: 0.0,
            code_fingerprint: "c".into(),
            stages: vec![StageRecord {
                stage: "cut".into(),
                kind: "rupture".into(),
                status: "ran".into(),
                reason: String::new(),
                key: "k".into(),
                seconds: 1.0,
                params: json!({"barrier": {"factor": factor, "start": 750.0}}),
            }],
            figures: vec![FigureRow {
                stage: "cut".into(),
                figure: "rupture_velocity_m_per_s".into(),
                value: vr,
                text: None,
                unit: "m/s".into(),
                meaning: String::new(),
                paper: None,
                golden: None,
                tolerance: None,
                pass: None,
            }],
        }
    }

    #[test]
    fn a_diff_lists_the_changed_field_and_figure_with_the_relative_change() {
        let d = diff(&run(1.1, Some(2000.0)), &run(1.2, Some(1500.0)));
        assert_eq!(d.params.len(), 1);
        assert_eq!(d.params[0].field, "barrier.factor");
        assert_eq!(
            (d.params[0].old.clone(), d.params[0].new.clone()),
            (json!(1.1), json!(1.2))
        );
        assert_eq!(d.figures.len(), 1);
        assert_eq!(d.figures[0].relative_change, Some(-0.25));
        assert_eq!(
            (d.figures[0].old.as_str(), d.figures[0].new.as_str()),
            ("2000 m/s", "1500 m/s")
        );
        let gone = diff(&run(1.1, Some(2000.0)), &run(1.1, None));
        assert_eq!(gone.figures[0].new, "n/a");
        assert_eq!(gone.figures[0].relative_change, None);
        assert_eq!(diff(&run(1.1, None), &run(1.1, None)), Diff::default());
    }
}

//! `edem-pipe runs` and `edem-pipe diff`: the recorded runs of a pipeline, and what changed
//! between two of them (parameters and figures, old -> new, with the relative change).

use std::fmt::Write as _;
use std::path::Path;

use serde_json::json;

use super::json::pretty;
use super::{CliError, load};
use crate::pipeline::history::{self, RunRecord};

/// The runs, oldest first: id, when, stages run / cached / failed, code.
pub fn runs(pipeline: &Path, cache: Option<&Path>, json: bool) -> Result<String, CliError> {
    let loaded = load(pipeline, cache)?;
    let runs = history::list(loaded.store.root(), &loaded.pipeline.name);
    if json {
        let list: Vec<_> = runs.iter().map(summary).collect();
        return Ok(pretty(&json!({
            "format": "edem-pipe.runs/1",
            "pipeline": loaded.pipeline.name,
            "runs": list,
        })));
    }
    let mut out = format!(
        "{:<20} {:>5} {:>6} {:>6} {:>7}  code\n",
        "run", "ran", "cached", "failed", "figures"
    );
    for r in &runs {
        let s = summary(r);
        let _ = writeln!(
            out,
            "{:<20} {:>5} {:>6} {:>6} {:>7}  {}",
            r.id,
            s["ran"].as_u64().unwrap_or(0),
            s["cached"].as_u64().unwrap_or(0),
            s["failed"].as_u64().unwrap_or(0),
            r.figures.len(),
            &r.code_fingerprint[..r.code_fingerprint.len().min(12)]
        );
    }
    if runs.is_empty() {
        out.push_str("(no recorded runs)\n");
    }
    Ok(out)
}

fn summary(r: &RunRecord) -> serde_json::Value {
    let count = |w: &str| r.stages.iter().filter(|s| s.status == w).count();
    json!({
        "id": r.id,
        "ended_unix_s": r.ended_unix_s,
        "code_fingerprint": r.code_fingerprint,
        "ran": count("ran"),
        "cached": count("cached"),
        "failed": count("failed"),
        "skipped": count("skipped"),
    })
}

/// The run named `which` (an id, or `-N`: the N-th last) among `runs`.
fn pick<'a>(runs: &'a [RunRecord], which: &str) -> Result<&'a RunRecord, CliError> {
    let found = match which
        .strip_prefix('-')
        .and_then(|n| n.parse::<usize>().ok())
    {
        Some(n) if n >= 1 && n <= runs.len() => runs.get(runs.len() - n),
        Some(_) => None,
        None => runs.iter().find(|r| r.id == which),
    };
    found.ok_or_else(|| {
        CliError::Usage(format!(
            "no recorded run '{which}' ({} runs; `edem-pipe runs` lists them)",
            runs.len()
        ))
    })
}

/// What changed from run A (default: the one before the last) to run B (default: the last).
pub fn diff(
    pipeline: &Path,
    a: Option<&str>,
    b: Option<&str>,
    cache: Option<&Path>,
    json: bool,
) -> Result<String, CliError> {
    let loaded = load(pipeline, cache)?;
    let runs = history::list(loaded.store.root(), &loaded.pipeline.name);
    if runs.len() < 2 && (a.is_none() || b.is_none()) {
        return Err(CliError::Usage(format!(
            "pipeline '{}' has {} recorded runs: diff needs two",
            loaded.pipeline.name,
            runs.len()
        )));
    }
    let old = pick(&runs, a.unwrap_or("-2"))?;
    let new = pick(&runs, b.unwrap_or("-1"))?;
    let d = history::diff(old, new);
    if json {
        return Ok(pretty(&json!({
            "format": "edem-pipe.diff/1",
            "pipeline": loaded.pipeline.name,
            "run_a": old.id,
            "run_b": new.id,
            "diff": d,
        })));
    }
    let mut out = format!("{} -> {}\n", old.id, new.id);
    for s in &d.added {
        let _ = writeln!(out, "stage {s}: added");
    }
    for s in &d.removed {
        let _ = writeln!(out, "stage {s}: removed");
    }
    out.push_str("parameters:\n");
    if d.params.is_empty() {
        out.push_str("  (none changed)\n");
    }
    for p in &d.params {
        let _ = writeln!(out, "  {}.{}: {} -> {}", p.stage, p.field, p.old, p.new);
    }
    out.push_str("figures:\n");
    if d.figures.is_empty() {
        out.push_str("  (none changed)\n");
    }
    let width = d
        .figures
        .iter()
        .map(|f| f.stage.len() + f.figure.len() + 1)
        .max()
        .unwrap_or(0);
    for f in &d.figures {
        let change = f
            .relative_change
            .map(|r| format!(" ({:+.2}%)", 100.0 * r))
            .unwrap_or_default();
        let name = format!("{}.{}", f.stage, f.figure);
        let _ = writeln!(out, "  {name:<width$}  {} -> {}{change}", f.old, f.new);
    }
    Ok(out)
}

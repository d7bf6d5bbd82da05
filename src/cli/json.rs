//! `--json`: the documented, versioned shapes of what `run`, `status`, `dag`, `show`, `runs`,
//! `diff` and `golden check` print (README, "JSON output"). Each has a `format` naming its
//! shape and version (`edem-pipe.run/1`); a change that removes or renames a field bumps it.

use serde_json::{Value, json};

use crate::pipeline::dirty::DirtyReason;
use crate::pipeline::executor::{StageReport, Status};
use crate::pipeline::spec::Pipeline;

/// A status's word and its reason.
fn status(s: &Status) -> (&'static str, Option<&DirtyReason>, Option<&str>) {
    match s {
        Status::Cached => ("cached", None, None),
        Status::CachedByAnotherRun => ("cached_by_another_run", None, None),
        Status::Ran(r) => ("ran", Some(r), None),
        Status::WouldRun(r) => ("would_run", Some(r), None),
        Status::Failed(r, m) => ("failed", Some(r), Some(m.as_str())),
        Status::Skipped => ("skipped", None, None),
    }
}

/// `run --json` and `status --json` (`edem-pipe.run/1`).
pub fn run(pipeline: &Pipeline, reports: &[StageReport], dry_run: bool) -> String {
    let stages: Vec<Value> = reports
        .iter()
        .map(|r| {
            let (word, reason, error) = status(&r.status);
            let kind = pipeline
                .stages
                .iter()
                .find(|s| s.name == r.stage)
                .map(|s| s.kind.name);
            json!({
                "stage": r.stage,
                "kind": kind,
                "status": word,
                "reason": reason.map(ToString::to_string),
                "error": error,
                "seconds": r.seconds,
                "steps_per_second": r.steps_per_second,
                "key": (!r.key.is_empty()).then_some(&r.key),
                "key_figure": (!r.key_figure.is_empty()).then_some(&r.key_figure),
            })
        })
        .collect();
    let count = |w: &str| stages.iter().filter(|s| s["status"] == w).count();
    let out = json!({
        "format": "edem-pipe.run/1",
        "pipeline": pipeline.name,
        "file": pipeline.file,
        "dry_run": dry_run,
        "code_fingerprint": crate::pipeline::fingerprint::CODE_FINGERPRINT,
        "counts": {
            "cached": count("cached") + count("cached_by_another_run"),
            "ran": count("ran"),
            "would_run": count("would_run"),
            "failed": count("failed"),
            "skipped": count("skipped"),
        },
        "stages": stages,
    });
    pretty(&out)
}

/// `dag --json` (`edem-pipe.dag/1`): stages in run order with their kinds and needs.
pub fn dag(loaded: &super::Loaded) -> String {
    let p = &loaded.pipeline;
    let stages: Vec<Value> = loaded
        .dag
        .order
        .iter()
        .map(|&s| {
            let stage = &p.stages[s];
            json!({"stage": stage.name, "kind": stage.kind.name, "needs": stage.needs})
        })
        .collect();
    pretty(&json!({"format": "edem-pipe.dag/1", "pipeline": p.name, "stages": stages}))
}

/// A value as pretty JSON with a final newline.
pub fn pretty(v: &Value) -> String {
    let mut text = serde_json::to_string_pretty(v).unwrap_or_else(|_| "null".into());
    text.push('\n');
    text
}

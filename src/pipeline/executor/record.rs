//! The run's record in the pipeline's history (`pipeline::history`): each stage's status,
//! reason, key and parameters, and every figure of the stages that finished.

use std::io;

use super::{RunOptions, StageReport, Status};
use crate::pipeline::fingerprint::CODE_FINGERPRINT;
use crate::pipeline::spec::Pipeline;
use crate::pipeline::store::Store;
use crate::pipeline::{figures, history};

/// Adds this run to the pipeline's history (its stages, parameters and figures), unless it
/// took every stage from the cache with the keys of the last recorded run: such a rerun adds
/// nothing to compare, and writes nothing, so a read-only cache serves it.
pub(super) fn record_history(
    pipeline: &Pipeline,
    store: &Store,
    options: &RunOptions,
    reports: &[StageReport],
) -> io::Result<()> {
    let mut stages = Vec::new();
    for r in reports {
        let Some(stage) = pipeline.stages.iter().find(|s| s.name == r.stage) else {
            continue;
        };
        let (status, reason) = match &r.status {
            Status::Cached | Status::CachedByAnotherRun => ("cached", String::new()),
            Status::Ran(why) => ("ran", why.to_string()),
            Status::WouldRun(why) => ("would_run", why.to_string()),
            Status::Failed(why, _) => ("failed", why.to_string()),
            Status::Skipped => ("skipped", String::new()),
        };
        stages.push(history::StageRecord {
            stage: r.stage.clone(),
            kind: stage.kind.name.to_string(),
            status: status.to_string(),
            reason,
            key: r.key.clone(),
            seconds: r.seconds,
            params: stage.canonical.clone(),
        });
    }
    let ended = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let all_cached = reports.iter().all(|r| matches!(r.status, Status::Cached));
    if all_cached
        && history::last_digest(store.root(), &pipeline.name)
            .is_some_and(|last| last == history::digest(&stages))
    {
        return Ok(());
    }
    let run = history::RunRecord {
        format: history::FORMAT.to_string(),
        id: String::new(),
        pipeline: pipeline.name.clone(),
        file: options.file.display().to_string(),
        ended_unix_s: ended,
        code_fingerprint: CODE_FINGERPRINT.to_string(),
        stages,
        figures: figures::of_run(&super::finished_objects(store, reports)),
    };
    history::record(store.root(), run).map(|_| ())
}

//! Planning one stage: its key from the outputs of the stages it needs, why it would run (the
//! last run's record compared, or the nearest expansion of its matrix), and whether the cache
//! settles it.

use std::path::PathBuf;

use serde_json::{Value, json};

use super::backend::Task;
use super::board::Board;
use super::object::{self, Done};
use super::{RunError, RunOptions, Status};
use crate::pipeline::dag::Dag;
use crate::pipeline::dirty::{DirtyReason, dirty_reason};
use crate::pipeline::fingerprint::{KeyRecord, code_of, derive_seed};
use crate::pipeline::spec::{Pipeline, Stage};
use crate::pipeline::store::Store;

/// Settles stage `s` without running it where it can: skipped (a stage it needs failed),
/// cached, or planned to run (dry run). Returns what must run.
#[allow(clippy::too_many_arguments)]
pub(super) fn plan_stage(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    last: &serde_json::Map<String, Value>,
    board: &mut Board,
    s: usize,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Option<Task>, RunError> {
    let stage = &pipeline.stages[s];
    if dag.upstream[s].iter().any(|&u| board.failed[u]) {
        board.failed[s] = true;
        board.report(s, &stage.name, Status::Skipped, "");
        return Ok(None);
    }
    let upstream: Vec<&Done> = dag.upstream[s]
        .iter()
        .map(|&u| board.done[u].as_ref().expect("settled"))
        .collect();
    let outputs = upstream.iter().map(|d| d.outputs.clone()).collect();
    let key_record = key_record_of(pipeline, stage, outputs);
    let key = key_record.key();
    let forced = options.force.contains(&stage.name);
    let reason = match last.get(&stage.name) {
        _ if forced => DirtyReason::Forced,
        Some(old) if old.get("key").and_then(Value::as_str) == Some(key.as_str()) => {
            DirtyReason::ObjectMissing
        }
        Some(old) => dirty_reason(
            old.get("record").unwrap_or(&Value::Null),
            &key_record.to_json(),
            &stage.needs,
            &stage.spelling,
            &pipeline.file,
        ),
        None => match nearest_in_matrix(last, stage) {
            Some((nearest, old)) => DirtyReason::NewInMatrix {
                change: Box::new(dirty_reason(
                    old.get("record").unwrap_or(&Value::Null),
                    &key_record.to_json(),
                    &stage.needs,
                    &stage.spelling,
                    &pipeline.file,
                )),
                nearest,
            },
            None => DirtyReason::New,
        },
    };
    if store.has(&key) && !forced {
        board.uses(&key);
        let (done, figure) = object::cached_object(store, &key)?;
        log(&format!("{:<16} cached", stage.name));
        board.report(s, &stage.name, Status::Cached, &key);
        if let Some(r) = board.reports.get_mut(&s) {
            r.key_figure = figure;
        }
        board.record.insert(
            stage.name.clone(),
            json!({"key": key, "record": key_record.to_json()}),
        );
        board.done[s] = Some(done);
        return Ok(None);
    }
    if options.dry_run {
        log(&format!("{:<16} would run: {reason}", stage.name));
        board.report(s, &stage.name, Status::WouldRun(reason), &key);
        // Downstream keys cannot be known without this stage's outputs.
        board.done[s] = Some(Done {
            outputs: format!("pending:{key}"),
            dir: PathBuf::new(),
        });
        return Ok(None);
    }
    Ok(Some(Task {
        s,
        upstream: upstream.iter().map(|d| d.dir.clone()).collect(),
        upstream_keys: upstream
            .iter()
            .map(|d| {
                d.dir
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            })
            .collect(),
        key_record,
        key,
        reason,
        forced,
    }))
}

/// What the key of a stage covers, given the outputs hashes of the stages it needs (in the
/// order of `dag.upstream`).
pub fn key_record_of(pipeline: &Pipeline, stage: &Stage, upstream: Vec<String>) -> KeyRecord {
    KeyRecord {
        kind: stage.kind.name.to_string(),
        kind_version: stage.kind.version,
        params: stage.canonical.clone(),
        upstream,
        seed: stage
            .kind
            .uses_seed
            .then(|| derive_seed(pipeline.seed, stage.seed_name())),
        code: code_of(stage.kind.name).to_string(),
    }
}

/// For a new expansion of a matrix: the expansion of the same matrix in the last run's record
/// that differs from it in the fewest matrix values, the nearest numbers among those (then the
/// first in name order).
fn nearest_in_matrix<'a>(
    last: &'a serde_json::Map<String, Value>,
    stage: &Stage,
) -> Option<(String, &'a Value)> {
    let point = stage.matrix.as_ref()?;
    let prefix = format!("{}[", point.base);
    last.iter()
        .filter(|(name, _)| name.starts_with(&prefix))
        .filter_map(|(name, record)| {
            let values = crate::stages::collect::matrix_values(name);
            (values.len() == point.values.len()).then(|| {
                let differing: Vec<_> = values
                    .iter()
                    .zip(&point.values)
                    .filter(|(a, b)| a != b)
                    .collect();
                // among as many differences, the nearest numbers
                let distance: f64 = differing
                    .iter()
                    .filter_map(|(a, b)| {
                        Some((a.1.parse::<f64>().ok()? - b.1.parse::<f64>().ok()?).abs())
                    })
                    .sum();
                (differing.len(), distance, name, record)
            })
        })
        .min_by(|a, b| {
            (a.0, a.1)
                .partial_cmp(&(b.0, b.1))
                .unwrap_or(std::cmp::Ordering::Equal)
                .then_with(|| a.2.cmp(b.2))
        })
        .map(|(_, _, name, record)| (name.clone(), record))
}

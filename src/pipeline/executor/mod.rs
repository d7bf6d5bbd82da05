//! Running a pipeline: every stage in topological order, from the cache where its key is
//! there, otherwise run in a temporary directory and committed, saying why it ran.
//!
//! Stages whose upstream stages are all done run together, up to `jobs` at a time, sharing one
//! rayon pool of `threads` threads. A stage that fails writes nothing into the cache; the stages
//! after it are skipped.
//!
//! This file schedules; `object.rs` makes and reads a stage's object (its tables, documents
//! and manifest), `diagnostics.rs` keeps the last good state of a stage a guard stopped, and
//! `links.rs` points `results/<pipeline>/<stage>` at the current objects.

mod backend;
mod board;
mod diagnostics;
mod links;
mod local;
mod object;
pub mod pictures;
mod record;
pub mod slurm;
pub mod task;

use std::collections::{BTreeMap, VecDeque};
use std::io;
use std::path::PathBuf;
use std::sync::OnceLock;

use serde_json::{Value, json};

use super::dag::Dag;
use super::dirty::{DirtyReason, dirty_reason};
use super::fingerprint::{KeyRecord, code_of, derive_seed};
use super::spec::{Pipeline, Stage};
use super::store::Store;
use backend::{Backend, Task};
use board::Board;

pub use links::check_owner;
pub use object::{Done, Made, StageFailure, load_tables, read_manifest, table_files};

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Run only these stages (and what they need); empty: all.
    pub only: Vec<String>,
    /// Rerun these stages even if cached.
    pub force: Vec<String>,
    /// Say what would run, run nothing.
    pub dry_run: bool,
    /// Stages at a time.
    pub jobs: usize,
    /// Threads of the shared rayon pool.
    pub threads: usize,
    /// Where `results/<pipeline>/<stage>` views are made (None: none).
    pub results: Option<PathBuf>,
    /// The pipeline file (named as the owner of its results folder).
    pub file: PathBuf,
    /// Where stages run.
    pub executor: Executor,
}

/// Where stages run (`--executor`).
#[derive(Clone, Debug, Default)]
pub enum Executor {
    /// Threads of this process.
    #[default]
    Local,
    /// Jobs on a Slurm cluster that shares the cache directory.
    Slurm(slurm::SlurmOptions),
}

/// What happened to a stage.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Taken from the cache.
    Cached,
    /// Made by another run on the same cache while this one waited for it.
    CachedByAnotherRun,
    /// Run now, for this reason.
    Ran(DirtyReason),
    /// Would run for this reason (dry run or status).
    WouldRun(DirtyReason),
    /// Failed with this message (it ran for the reason given).
    Failed(DirtyReason, String),
    /// Not run because a stage it needs failed.
    Skipped,
}

/// One stage's line of the run table.
#[derive(Clone, Debug)]
pub struct StageReport {
    /// The stage.
    pub stage: String,
    /// What happened.
    pub status: Status,
    /// Wall seconds it took.
    pub seconds: f64,
    /// Time steps per wall second, for a stage that ran now and integrates a model.
    pub steps_per_second: Option<f64>,
    /// Its key figure.
    pub key_figure: String,
    /// Its key.
    pub key: String,
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The store could not be read or written.
    #[error("cache: {0}")]
    Io(#[from] io::Error),
    /// The cluster's scheduler could not be used (a command failed or is missing).
    #[error("slurm: {0}")]
    Slurm(String),
    /// Stopped by Ctrl-C or SIGTERM; what was sent to the cluster was cancelled.
    #[error("interrupted: {0}")]
    Interrupted(String),
}

/// Receives (stage, where it is) as long stages advance, and (stage, None) when one ends.
pub type ProgressFn<'a> = &'a (dyn Fn(&str, Option<crate::stages::Tick>) + Sync);

/// Runs (or, with `dry_run`, plans) a pipeline on the backend the options choose. `log`
/// receives one line per event, `progress` the progress of long stages.
pub fn run(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    progress: ProgressFn,
) -> Result<Vec<StageReport>, RunError> {
    match &options.executor {
        Executor::Local => {
            let pool = OnceLock::new();
            let context = local::Context {
                pipeline,
                dag,
                store,
                options,
                log,
                progress,
                pool: &pool,
            };
            std::thread::scope(|scope| {
                let mut backend = local::Local::new(scope, &context);
                schedule(pipeline, dag, store, options, log, &mut backend)
            })
        }
        Executor::Slurm(slurm) => {
            let mut backend = slurm::Slurm::new(pipeline, store, slurm, log, progress)?;
            schedule(pipeline, dag, store, options, log, &mut backend)
        }
    }
}

/// The scheduler: every stage in topological order, settled from the cache where its key is
/// there, otherwise sent to the backend as soon as the stages it needs are settled and the
/// backend has room.
fn schedule(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    backend: &mut dyn Backend,
) -> Result<Vec<StageReport>, RunError> {
    let selected = selection(pipeline, dag, &options.only);
    let last = store.last_run(&pipeline.name);
    let n = pipeline.stages.len();
    let mut board = Board {
        done: (0..n).map(|_| None).collect(),
        failed: vec![false; n],
        reports: BTreeMap::new(),
        record: last.clone(),
        live: None,
        used: Vec::new(),
    };
    let mut pending: VecDeque<usize> = dag.order.iter().copied().filter(|s| selected[*s]).collect();
    // planned stages that must be made, in run order, waiting for room in the backend
    let mut queue: VecDeque<Task> = VecDeque::new();
    loop {
        // Every stage whose upstream stages are settled is planned: settled from the cache (or
        // skipped) at once, which can make the next ready, or queued to be made.
        loop {
            // they are mostly at the front, so taking them out is cheap (10,000 stages plan
            // in ms)
            let at: Vec<usize> = pending
                .iter()
                .enumerate()
                .filter(|&(_, &s)| dag.upstream[s].iter().all(|&u| board.settled(u)))
                .map(|(i, _)| i)
                .collect();
            let ready: Vec<usize> = at.iter().map(|&i| pending[i]).collect();
            for &i in at.iter().rev() {
                pending.remove(i);
            }
            let mut settled_any = false;
            for s in ready {
                match plan_stage(pipeline, dag, store, options, &last, &mut board, s, log)? {
                    Some(task) => queue.push_back(task),
                    None => settled_any = true,
                }
            }
            if !settled_any {
                break;
            }
        }
        let room = backend.room().min(queue.len());
        if room > 0 {
            board.register(store)?;
            let batch: Vec<Task> = queue.drain(..room).collect();
            if let Err(e) = backend.submit(batch) {
                backend.cancel();
                return Err(e);
            }
        }
        if backend.outstanding() == 0 {
            if queue.is_empty() {
                // nothing out, nothing queued: every selected stage is settled
                break;
            }
            continue;
        }
        let finished = match backend.poll() {
            Ok(f) => f,
            Err(e) => {
                backend.cancel();
                return Err(e);
            }
        };
        for (task, outcome) in finished {
            settle(pipeline, &mut board, task, outcome, log, &*backend);
        }
    }
    if let Some(line) = backend.closing() {
        log(&line);
    }
    finish(pipeline, dag, store, options, log, board, &last)
}

/// Books a task the backend finished: its object, or its failure.
fn settle(
    pipeline: &Pipeline,
    board: &mut Board,
    task: Task,
    outcome: Result<Made, StageFailure>,
    log: &(dyn Fn(&str) + Sync),
    backend: &dyn Backend,
) {
    let (s, reason, key) = (task.s, task.reason, task.key);
    let stage = &pipeline.stages[s];
    match outcome {
        Ok(made) => {
            board.uses(&key);
            let (d, figure, seconds) = (made.done, made.figure, made.seconds);
            let status = if made.by_another_run {
                log(&format!("{:<16} cached (by another run)", stage.name));
                Status::CachedByAnotherRun
            } else {
                log(&format!(
                    "{:<16} ran ({reason}) in {seconds:.2} s: {figure}",
                    stage.name
                ));
                Status::Ran(reason)
            };
            board.reports.insert(
                s,
                StageReport {
                    stage: stage.name.clone(),
                    status,
                    seconds,
                    steps_per_second: made.steps_per_second,
                    key_figure: figure,
                    key: key.clone(),
                },
            );
            board.record.insert(
                stage.name.clone(),
                json!({"key": key, "record": task.key_record.to_json()}),
            );
            board.done[s] = Some(d);
        }
        Err(failure) => {
            let mut message = failure.to_string();
            if let Some(tail) = backend.logs(&key) {
                message = format!("{message}\n{tail}");
            }
            log(&format!("{:<16} FAILED: {message}", stage.name));
            board.failed[s] = true;
            board.report(s, &stage.name, Status::Failed(reason, message), "");
        }
    }
}

/// After the last stage: the run's record, figures of cached objects, results links, history.
fn finish(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    mut board: Board,
    last: &serde_json::Map<String, Value>,
) -> Result<Vec<StageReport>, RunError> {
    if !options.dry_run {
        let all_cached = board
            .reports
            .values()
            .all(|r| matches!(r.status, Status::Cached));
        // A fully cached run of a pipeline the cache already knows writes nothing into it, so
        // a read-only cache (a shared, published one) serves it; one it does not know is
        // recorded if the cache can be written, and noted if it cannot.
        if &board.record != last {
            match store.record_run(&pipeline.name, &board.record) {
                Err(e) if all_cached && read_only(&e) => log(&format!(
                    "the cache is read-only ({e}): this run's record was not kept"
                )),
                other => other?,
            }
        }
        let dirs: Vec<Option<PathBuf>> = board
            .done
            .iter()
            .map(|d| {
                d.as_ref()
                    .filter(|d| !d.dir.as_os_str().is_empty())
                    .map(|d| d.dir.clone())
            })
            .collect();
        pictures::refresh(pipeline, dag, &dirs, log);
        if let Some(results) = &options.results {
            links::link_results(results, pipeline, &options.file, &board.done)?;
        }
    }
    let reports: Vec<StageReport> = dag
        .order
        .iter()
        .filter_map(|s| board.reports.remove(s))
        .collect();
    if !options.dry_run {
        record::record_history(pipeline, store, options, &reports)?;
    }
    Ok(reports)
}

/// The stages of a run that have an object (made or cached), with its directory, in run order.
pub fn finished_objects(store: &Store, reports: &[StageReport]) -> Vec<(String, PathBuf)> {
    reports
        .iter()
        .filter(|r| {
            matches!(
                r.status,
                Status::Cached | Status::CachedByAnotherRun | Status::Ran(_)
            )
        })
        .map(|r| (r.stage.clone(), store.object_dir(&r.key)))
        .collect()
}

/// Whether an error says the cache cannot be written.
fn read_only(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::PermissionDenied | io::ErrorKind::ReadOnlyFilesystem
    )
}

/// Settles stage `s` without running it where it can: skipped (a stage it needs failed),
/// cached, or planned to run (dry run). Returns what must run.
#[allow(clippy::too_many_arguments)]
fn plan_stage(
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

/// Which stages to consider: all, or the `only` ones and everything they need.
fn selection(p: &Pipeline, dag: &Dag, only: &[String]) -> Vec<bool> {
    let n = p.stages.len();
    if only.is_empty() {
        return vec![true; n];
    }
    let mut selected = vec![false; n];
    for name in only {
        if let Some(s) = p.stages.iter().position(|t| &t.name == name) {
            for t in dag.ancestors_and_self(s) {
                selected[t] = true;
            }
        }
    }
    selected
}

/// What a run would do, stage by stage, without running or logging anything: the keys of
/// the stages that are cached (for `show` and `gc`).
pub fn plan(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    only: &[String],
) -> Result<Vec<StageReport>, RunError> {
    let options = RunOptions {
        only: only.to_vec(),
        force: vec![],
        dry_run: true,
        jobs: 1,
        threads: 1,
        results: None,
        file: PathBuf::from(&pipeline.file),
        executor: Executor::Local,
    };
    run(pipeline, dag, store, &options, &|_| {}, &|_, _| {})
}

//! Running a pipeline: every stage in topological order, from the cache where its key is
//! there, otherwise run in a temporary directory and committed, saying why it ran.
//!
//! Stages whose upstream stages are all done run together, up to `jobs` at a time, the one with
//! the most planned work ahead of it first (`priority.rs`), each on a rayon pool of `threads`
//! threads of its own, of which it uses its share (`local.rs`). A stage that fails writes nothing
//! into the cache; the stages after it are skipped.
//!
//! This file schedules; `object.rs` makes and reads a stage's object (its tables, documents
//! and manifest), `diagnostics.rs` keeps the last good state of a stage a guard stopped, and
//! `links.rs` points `results/<pipeline>/<stage>` at the current objects.

mod backend;
mod board;
mod calibration;
mod diagnostics;
mod links;
mod local;
mod object;
pub mod pictures;
mod planning;
mod priority;
mod record;
mod running;
pub mod slurm;
pub mod task;

use std::collections::{BTreeMap, VecDeque};
use std::io;
use std::path::PathBuf;

use serde_json::{Value, json};

use super::dag::Dag;
use super::dirty::DirtyReason;
use super::spec::Pipeline;
use super::store::Store;
use backend::{Backend, Task};
use board::Board;
pub use planning::key_record_of;
use planning::plan_stage;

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
    /// Threads of each stage's rayon pool (a stage uses its share of them while others run).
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
    if calibration::any(pipeline, &options.only) {
        return calibration::run(pipeline, dag, store, options, log, progress);
    }
    execute(pipeline, dag, store, options, log, progress, false)
}

/// Runs (or plans) the selected stages of `pipeline` on the backend the options choose; a
/// `nested` run (a calibration's round) keeps no record, history, figures or results links.
fn execute(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    progress: ProgressFn,
    nested: bool,
) -> Result<Vec<StageReport>, RunError> {
    match &options.executor {
        // a dry run sends nothing anywhere (and so touches no cluster and writes nothing)
        _ if options.dry_run => schedule(
            pipeline,
            dag,
            store,
            options,
            log,
            &mut backend::Nowhere,
            nested,
        ),
        Executor::Local => {
            let context = local::Context {
                pipeline,
                dag,
                store,
                options,
                log,
                progress,
            };
            std::thread::scope(|scope| {
                let mut backend = local::Local::new(scope, &context);
                schedule(pipeline, dag, store, options, log, &mut backend, nested)
            })
        }
        Executor::Slurm(slurm) => {
            let mut backend = slurm::Slurm::new(pipeline, store, slurm, log, progress)?;
            schedule(pipeline, dag, store, options, log, &mut backend, nested)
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
    nested: bool,
) -> Result<Vec<StageReport>, RunError> {
    let selected = selection(pipeline, dag, &options.only);
    let last = store.last_run(&pipeline.name);
    let rank = priority::ranks(pipeline, dag);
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
            priority::order(&mut queue, &rank);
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
    finish(pipeline, dag, store, options, log, board, &last, nested)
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

/// After the last stage: the run's record, figures of cached objects, results links, history
/// (none of them for a `nested` run).
#[allow(clippy::too_many_arguments)]
fn finish(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    mut board: Board,
    last: &serde_json::Map<String, Value>,
    nested: bool,
) -> Result<Vec<StageReport>, RunError> {
    if !options.dry_run && !nested {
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
    if !options.dry_run && !nested {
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

//! A stage made away from its controller (a cluster job): the controller records what the
//! job needs under `tasks/KEY.json` in the store, and `edem-pipe exec-stage --cache DIR KEY`
//! makes exactly that object from it.
//!
//! The record holds the pipeline's text (not its path: the file may be edited while the job
//! waits in the queue), the stage's name, the keys of the objects it needs and the code
//! fingerprint of the controller. The job refuses a key whose record or upstream objects are
//! missing, whose code differs from its own binary's (a stale binary on the cluster must not
//! fill the cache with results of other code), or whose inputs make another key.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::backend::Task;
use super::object::{self, Job, Made, StageFailure};
use crate::pipeline::fingerprint::CODE_FINGERPRINT;
use crate::pipeline::spec::{self, Pipeline};
use crate::pipeline::store::Store;

/// Where the record of `key` lives.
pub fn record_path(store: &Store, key: &str) -> PathBuf {
    store.root().join("tasks").join(format!("{key}.json"))
}

/// Records what a job needs to make the object of `task` (written aside, then renamed).
pub fn write_record(store: &Store, pipeline: &Pipeline, task: &Task) -> io::Result<PathBuf> {
    let stage = &pipeline.stages[task.s];
    let record = json!({
        "key": task.key,
        "pipeline": pipeline.name,
        "pipeline_file": pipeline.file,
        "pipeline_text": &*pipeline.text,
        "stage": stage.name,
        "upstream_keys": task.upstream_keys,
        "code_fingerprint": CODE_FINGERPRINT,
        "forced": task.forced,
    });
    let path = record_path(store, &task.key);
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir)?;
    }
    let aside = path.with_extension(format!("json.{}", std::process::id()));
    let text = serde_json::to_string_pretty(&record).map_err(io::Error::other)?;
    fs::write(&aside, text)?;
    fs::rename(&aside, &path)?;
    Ok(path)
}

/// Why `exec-stage` did not make an object.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    /// The key cannot be made by this binary from what the store holds (exit 2).
    #[error("{0}")]
    Refused(String),
    /// The stage ran and failed, or its object could not be written (exit 1).
    #[error("{0}")]
    Failed(#[from] StageFailure),
}

/// Makes the object of `key` from its record, with a pool of `threads` threads; `log` gets the
/// stage's lines.
pub fn exec_stage(
    store: &Store,
    key: &str,
    threads: usize,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Made, ExecError> {
    let refuse = |why: String| ExecError::Refused(format!("key {key}: {why}"));
    let path = record_path(store, key);
    let text = fs::read_to_string(&path).map_err(|e| {
        refuse(format!(
            "no recorded inputs at {} ({e}): only `edem-pipe run --executor slurm` records them",
            path.display()
        ))
    })?;
    let record: Value = serde_json::from_str(&text)
        .map_err(|e| refuse(format!("{} is not a task record: {e}", path.display())))?;
    let field = |name: &str| record[name].as_str().unwrap_or_default().to_string();
    let code = field("code_fingerprint");
    if code != CODE_FINGERPRINT {
        return Err(refuse(format!(
            "it was recorded by code {code}, and this binary is code {CODE_FINGERPRINT}: \
             build the controller's commit on the cluster (a stale binary must not fill the \
             cache with results of other code)"
        )));
    }
    let pipeline = spec::parse(&field("pipeline_file"), &field("pipeline_text"))
        .map_err(|e| refuse(format!("its recorded pipeline does not parse: {e}")))?;
    let dag = crate::pipeline::dag::build(&pipeline)
        .map_err(|e| refuse(format!("its recorded pipeline has no graph: {e}")))?;
    let name = field("stage");
    let s = pipeline
        .stages
        .iter()
        .position(|t| t.name == name)
        .ok_or_else(|| refuse(format!("its recorded pipeline has no stage '{name}'")))?;
    let upstream_keys: Vec<String> = record["upstream_keys"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|k| k.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default();
    if upstream_keys.len() != dag.upstream[s].len() {
        return Err(refuse(format!(
            "'{name}' needs {} stages and its record names {}",
            dag.upstream[s].len(),
            upstream_keys.len()
        )));
    }
    let mut outputs = Vec::new();
    let mut dirs = Vec::new();
    for (&u, k) in dag.upstream[s].iter().zip(&upstream_keys) {
        let (done, _) = object::cached_object(store, k).map_err(|e| {
            refuse(format!(
                "it needs the object of '{}' (key {k}), which the cache does not hold ({e})",
                pipeline.stages[u].name
            ))
        })?;
        outputs.push(done.outputs);
        dirs.push(done.dir);
    }
    let key_record = super::key_record_of(&pipeline, &pipeline.stages[s], outputs);
    if key_record.key() != key {
        return Err(refuse(format!(
            "its recorded inputs make key {}, not this one",
            key_record.key()
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| refuse(format!("no thread pool: {e}")))?;
    let job = Job {
        pipeline: &pipeline,
        dag: &dag,
        store,
        s,
        key_record: &key_record,
        key,
        forced: record["forced"].as_bool().unwrap_or(false),
        threads,
    };
    Ok(object::make_object(&job, &dirs, &pool, log, &|_, _| {})?)
}

/// Removes the records of keys whose objects exist and that no live controller claims.
pub fn remove_finished_records(store: &Store) -> io::Result<usize> {
    let dir = store.root().join("tasks");
    let mut removed = 0;
    if !dir.is_dir() {
        return Ok(0);
    }
    for entry in fs::read_dir(&dir)? {
        let path = entry?.path();
        let Some(key) = key_of(&path) else { continue };
        if store.has(&key) && !store.claimed(&key) {
            fs::remove_file(&path)?;
            removed += 1;
        }
    }
    Ok(removed)
}

fn key_of(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_string_lossy();
    name.strip_suffix(".json").map(String::from)
}

//! Where stages run: the interface between the scheduler (`mod.rs`), which knows the graph,
//! the cache and why each stage runs, and a backend, which only makes objects: `local.rs`
//! (threads of this process, the default) or `slurm/` (jobs on a cluster).
//!
//! Four calls: `submit` a batch of ready stages, `poll` all that are out in one call (it waits
//! until at least one has finished), `cancel` all of them, and `logs` of one; and `closing`,
//! what the backend spent.

use std::path::PathBuf;

use super::RunError;
use super::object::{Made, StageFailure};
use crate::pipeline::dirty::DirtyReason;
use crate::pipeline::fingerprint::KeyRecord;

/// A stage to make: everything a backend needs, nothing it must look up in the scheduler.
#[derive(Clone, Debug)]
pub struct Task {
    /// The stage's index in the pipeline.
    pub s: usize,
    /// What its key covers.
    pub key_record: KeyRecord,
    /// Its key.
    pub key: String,
    /// Why it runs.
    pub reason: DirtyReason,
    /// The object directories of the stages it needs, in the order of `dag.upstream[s]`.
    pub upstream: Vec<PathBuf>,
    /// The object keys of the stages it needs, in the same order.
    pub upstream_keys: Vec<String>,
    /// `--force` named it: made even if the store has it.
    pub forced: bool,
}

/// A task that finished, and its object or why there is none.
pub type Finished = (Task, Result<Made, StageFailure>);

/// A place where stages run.
pub trait Backend {
    /// How many more tasks it takes now (0: wait for some to finish first).
    fn room(&self) -> usize;
    /// Starts (or sends off) these tasks.
    fn submit(&mut self, tasks: Vec<Task>) -> Result<(), RunError>;
    /// How many tasks are out (submitted, not yet returned by `poll`).
    fn outstanding(&self) -> usize;
    /// Waits until at least one task that is out has finished, checking all of them at once;
    /// returns every finished one.
    fn poll(&mut self) -> Result<Vec<Finished>, RunError>;
    /// Cancels every task that is out (those that cannot be stopped run to their end).
    fn cancel(&mut self);
    /// The end of a task's log, where the backend keeps one apart from the run's own log.
    fn logs(&self, key: &str) -> Option<String>;
    /// When the run is over: what the backend itself spent, in a line, if it says.
    fn closing(&mut self) -> Option<String>;
}

/// The backend of a dry run: nothing is ever sent (planning settles every stage).
pub struct Nowhere;

impl Backend for Nowhere {
    fn room(&self) -> usize {
        usize::MAX
    }

    fn submit(&mut self, tasks: Vec<Task>) -> Result<(), RunError> {
        match tasks.first() {
            None => Ok(()),
            Some(t) => Err(RunError::Io(std::io::Error::other(format!(
                "a dry run was asked to make {}",
                t.key
            )))),
        }
    }

    fn outstanding(&self) -> usize {
        0
    }

    fn poll(&mut self) -> Result<Vec<Finished>, RunError> {
        Ok(Vec::new())
    }

    fn cancel(&mut self) {}

    fn logs(&self, _key: &str) -> Option<String> {
        None
    }

    fn closing(&mut self) -> Option<String> {
        None
    }
}

//! The scheduler's board: what is settled so far in one run (each stage's object, failure and
//! report, the run's record), and the run's registration in the store, made before it makes
//! its first object so that `gc` beside it keeps what it uses.

use std::collections::BTreeMap;
use std::io;

use serde_json::Value;

use super::object::Done;
use super::{StageReport, Status};
use crate::pipeline::store::{LiveRun, Store};

/// The scheduler's view of one run: what is settled so far.
pub(super) struct Board {
    pub(super) done: Vec<Option<Done>>,
    pub(super) failed: Vec<bool>,
    pub(super) reports: BTreeMap<usize, StageReport>,
    pub(super) record: serde_json::Map<String, Value>,
    /// The run's registration in the store, made before it makes its first object (a fully
    /// cached run writes nothing into the cache, so a read-only one serves it).
    pub(super) live: Option<LiveRun>,
    /// The keys used before it registered.
    pub(super) used: Vec<String>,
}

impl Board {
    pub(super) fn settled(&self, s: usize) -> bool {
        self.done[s].is_some() || self.failed[s]
    }

    pub(super) fn uses(&mut self, key: &str) {
        match &self.live {
            Some(live) => live.uses(key),
            None => self.used.push(key.to_string()),
        }
    }

    /// Registers the run before it makes objects, so that `gc` beside it keeps what it uses.
    pub(super) fn register(&mut self, store: &Store) -> io::Result<()> {
        if self.live.is_none() {
            let live = store.register_run()?;
            for key in self.used.drain(..) {
                live.uses(&key);
            }
            self.live = Some(live);
        }
        Ok(())
    }

    pub(super) fn report(&mut self, s: usize, stage: &str, status: Status, key: &str) {
        self.reports.insert(
            s,
            StageReport {
                stage: stage.to_string(),
                status,
                seconds: 0.0,
                steps_per_second: None,
                key_figure: String::new(),
                key: key.to_string(),
            },
        );
    }
}

//! The local backend: each stage on its own thread of this process, up to `--jobs` at once,
//! each with a rayon pool of `--threads` threads of its own (made when the stage starts: a fully
//! cached run starts no threads). The stages running side by side are counted, and each splits
//! its passes into its share of the threads (`kernel::PoolShare`): two stages on two cores each
//! run on one. One pool shared by the stages let a thread that waited in one stage's pass take
//! up a whole other stage, and the first stage's step waited for all of it (the paper's
//! `fault-press` took 7.0 s beside the crust's pre-shear instead of 0.7 s).

use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::Scope;

use super::backend::{Backend, Finished, Task};
use super::object::{self, Job};
use super::{ProgressFn, RunError, RunOptions};
use crate::pipeline::dag::Dag;
use crate::pipeline::spec::Pipeline;
use crate::pipeline::store::Store;

/// What every stage thread borrows.
pub struct Context<'e> {
    pub pipeline: &'e Pipeline,
    pub dag: &'e Dag,
    pub store: &'e Store,
    pub options: &'e RunOptions,
    pub log: &'e (dyn Fn(&str) + Sync),
    pub progress: ProgressFn<'e>,
}

/// Threads of this process.
pub struct Local<'s, 'e> {
    scope: &'s Scope<'s, 'e>,
    context: &'e Context<'e>,
    sender: Sender<Finished>,
    receiver: Receiver<Finished>,
    out: usize,
}

impl<'s, 'e> Local<'s, 'e> {
    pub fn new(scope: &'s Scope<'s, 'e>, context: &'e Context<'e>) -> Local<'s, 'e> {
        let (sender, receiver) = channel();
        Local {
            scope,
            context,
            sender,
            receiver,
            out: 0,
        }
    }
}

impl Backend for Local<'_, '_> {
    fn room(&self) -> usize {
        self.context.options.jobs.max(1).saturating_sub(self.out)
    }

    fn submit(&mut self, tasks: Vec<Task>) -> Result<(), RunError> {
        let c = self.context;
        for task in tasks {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(c.options.threads.max(1))
                .build()
                .map_err(|e| RunError::Io(std::io::Error::other(e.to_string())))?;
            let sender = self.sender.clone();
            self.out += 1;
            self.scope.spawn(move || {
                let job = Job {
                    pipeline: c.pipeline,
                    dag: c.dag,
                    store: c.store,
                    s: task.s,
                    key_record: &task.key_record,
                    key: &task.key,
                    forced: task.forced,
                    threads: c.options.threads,
                };
                let made = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    object::make_object(&job, &task.upstream, &pool, c.log, c.progress)
                }));
                // a panic is a bug; it fails its stage (and says so) rather than the run
                let outcome = made.unwrap_or_else(|panic| {
                    let what = panic
                        .downcast_ref::<&str>()
                        .map(|s| s.to_string())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_default();
                    Err(object::StageFailure::Stage(format!(
                        "the stage panicked (a bug; please report it): {what}"
                    )))
                });
                let _ = sender.send((task, outcome));
            });
        }
        Ok(())
    }

    fn outstanding(&self) -> usize {
        self.out
    }

    fn poll(&mut self) -> Result<Vec<Finished>, RunError> {
        let mut finished = Vec::new();
        if self.out == 0 {
            return Ok(finished);
        }
        match self.receiver.recv() {
            Ok(f) => finished.push(f),
            Err(_) => return Ok(finished),
        }
        finished.extend(self.receiver.try_iter());
        self.out -= finished.len();
        Ok(finished)
    }

    fn cancel(&mut self) {
        // threads of this process run to their end; nothing is committed half-made
    }

    fn logs(&self, _key: &str) -> Option<String> {
        None
    }

    fn closing(&mut self) -> Option<String> {
        None
    }
}

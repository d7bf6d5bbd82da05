//! The Slurm backend: ready stages go to the cluster with `sbatch --parsable`, those of one
//! matrix that are ready together as one job array (throttled by `--max-jobs`); each job runs
//! `edem-pipe exec-stage --cache DIR KEY` (`../task.rs`), which makes one object and commits
//! it to the shared store.
//!
//! The scheduler (`../mod.rs`) tracks the dependencies: a stage is sent when the objects it
//! needs exist, never with Slurm's `--dependency` (a failed job would leave its dependants
//! pending forever). One `squeue` per poll for all jobs, with back-off; `scontrol show job`
//! only for jobs that left the queue without an object; no accounting (`sacct`) needed. A
//! stage is done only when its object's manifest, written last, is in the store; a job that
//! left the queue is given a few polls for the manifest to show through NFS's attribute
//! cache before it counts as failed. Each sent key is claimed (`claims/KEY.lease`) while its
//! job is out, so a second controller on the store waits for that job instead of sending the
//! key again. Ctrl-C or SIGTERM cancels the jobs (`scancel`).

mod commands;
mod dry_run;

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use commands::{Ended, Queued, job_script, parse_job_id, sbatch_args, scontrol, squeue};
pub use commands::{SlurmOptions, check_time};
pub use dry_run::planned;

use super::backend::{Backend, Finished, Task};
use super::object::{Done, Made, StageFailure, read_manifest};
use super::{ProgressFn, RunError, task};
use crate::pipeline::lease::Lease;
use crate::pipeline::spec::Pipeline;
use crate::pipeline::store::Store;
use crate::stages::Tick;

/// Polls left for a job's manifest to show after the job left the queue (NFS attribute caches
/// hold a file's absence for up to a minute by default; polls back off to `MAX_PAUSE`).
const GRACE_POLLS: u32 = 12;
const MIN_PAUSE: Duration = Duration::from_millis(500);
const MAX_PAUSE: Duration = Duration::from_secs(5);
/// How often the store is looked at for the objects of the jobs that are out.
const TICK: Duration = Duration::from_millis(100);

/// A job (or array task) that is out.
struct Sent {
    /// `123` or `123_4`.
    id: String,
    /// The job to `scontrol` and `scancel`: `123`.
    job: String,
    task: Task,
    _claim: Lease,
    state: Option<Queued>,
    /// Polls since it left the queue without an object.
    gone: u32,
    sent_at: Instant,
}

/// What the controller spent, for the closing line.
#[derive(Default)]
struct Spent {
    sbatch_calls: usize,
    sbatch_seconds: f64,
    polls: usize,
    /// Seconds from a job's commit (its manifest's end time) to the controller noticing.
    noticed_after: Vec<f64>,
    done: usize,
    failed: usize,
}

/// Jobs on a Slurm cluster that shares the store.
pub struct Slurm<'a> {
    pipeline: &'a Pipeline,
    store: &'a Store,
    options: &'a SlurmOptions,
    log: &'a (dyn Fn(&str) + Sync),
    progress: ProgressFn<'a>,
    binary: PathBuf,
    cache: PathBuf,
    sent: Vec<Sent>,
    /// Keys another live controller has claimed: waited for, taken over if it gives up.
    elsewhere: Vec<Task>,
    logs: HashMap<String, PathBuf>,
    pause: Duration,
    interrupted: Arc<AtomicBool>,
    batches: usize,
    spent: Spent,
    cpu_at_start: Option<f64>,
}

impl<'a> Slurm<'a> {
    /// A controller for `pipeline` on `store`; stops at Ctrl-C or SIGTERM.
    pub fn new(
        pipeline: &'a Pipeline,
        store: &'a Store,
        options: &'a SlurmOptions,
        log: &'a (dyn Fn(&str) + Sync),
        progress: ProgressFn<'a>,
    ) -> Result<Slurm<'a>, RunError> {
        let interrupted = Arc::new(AtomicBool::new(false));
        for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register(signal, Arc::clone(&interrupted))?;
        }
        fs::create_dir_all(store.root())?;
        Ok(Slurm {
            pipeline,
            store,
            options,
            log,
            progress,
            binary: std::env::current_exe()?,
            cache: fs::canonicalize(store.root())?,
            sent: Vec::new(),
            elsewhere: Vec::new(),
            logs: HashMap::new(),
            pause: MIN_PAUSE,
            interrupted,
            batches: 0,
            spent: Spent::default(),
            cpu_at_start: super::object::cpu_seconds(),
        })
    }

    /// Sends one batch of tasks of one group as a job or a job array.
    fn send(&mut self, group: &str, tasks: Vec<(Task, Lease)>) -> Result<(), RunError> {
        let stamp = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_millis());
        self.batches += 1;
        let dir = self.cache.join("slurm").join(&self.pipeline.name);
        fs::create_dir_all(&dir)?;
        let base = format!("{stamp}-{}-{}", std::process::id(), self.batches);
        let keys = dir.join(format!("{base}.keys"));
        let lines: Vec<&str> = tasks.iter().map(|(t, _)| t.key.as_str()).collect();
        fs::write(&keys, lines.join("\n") + "\n")?;
        let script = dir.join(format!("{base}.sh"));
        fs::write(
            &script,
            job_script(&self.binary, &self.cache, &keys, self.options),
        )?;
        let array = tasks.len() > 1;
        let pattern = if array {
            dir.join(format!("{base}_%a.log"))
        } else {
            dir.join(format!("{base}.log"))
        };
        let name = format!("edem:{}:{group}", self.pipeline.name);
        let args = sbatch_args(
            self.options,
            &name,
            tasks.len(),
            &pattern.to_string_lossy(),
            &script.to_string_lossy(),
        );
        let clock = Instant::now();
        let out = Command::new("sbatch")
            .args(&args)
            .output()
            .map_err(|e| RunError::Slurm(format!("sbatch could not be started: {e}")))?;
        self.spent.sbatch_calls += 1;
        self.spent.sbatch_seconds += clock.elapsed().as_secs_f64();
        let stdout = String::from_utf8_lossy(&out.stdout);
        let job = match (out.status.success(), parse_job_id(&stdout)) {
            (true, Some(id)) => id,
            _ => {
                return Err(RunError::Slurm(format!(
                    "sbatch {} failed ({}): {}",
                    args.join(" "),
                    out.status,
                    String::from_utf8_lossy(&out.stderr).trim()
                )));
            }
        };
        (self.log)(&if array {
            format!(
                "{group:<16} sent {} stages as job array {job} (0-{}%{})",
                tasks.len(),
                tasks.len() - 1,
                self.options.max_jobs.min(tasks.len())
            )
        } else {
            format!("{group:<16} sent as job {job}")
        });
        for (i, (task, claim)) in tasks.into_iter().enumerate() {
            let (id, log) = if array {
                (format!("{job}_{i}"), dir.join(format!("{base}_{i}.log")))
            } else {
                (job.clone(), dir.join(format!("{base}.log")))
            };
            self.logs.insert(task.key.clone(), log);
            self.sent.push(Sent {
                id,
                job: job.clone(),
                task,
                _claim: claim,
                state: None,
                gone: 0,
                sent_at: Instant::now(),
            });
        }
        Ok(())
    }

    /// The jobs whose objects are in the store now (one file's existence each).
    fn committed(&mut self) -> Vec<Finished> {
        let now = unix_now();
        let (done, out): (Vec<Sent>, Vec<Sent>) = std::mem::take(&mut self.sent)
            .into_iter()
            .partition(|j| self.store.has(&j.task.key));
        self.sent = out;
        done.into_iter()
            .map(|j| {
                let made = made(self.store, j.task, false);
                if let Ok(m) = &made.1
                    && let Some(end) = m.ended_unix_s
                {
                    self.spent.noticed_after.push((now - end).max(0.0));
                }
                self.spent.done += 1;
                made
            })
            .collect()
    }

    /// The jobs' states as last seen, to tell whether a look changed anything.
    fn states(&self) -> Vec<(String, Option<Queued>, u32)> {
        self.sent
            .iter()
            .map(|j| (j.id.clone(), j.state, j.gone))
            .collect()
    }

    /// One look at every job: the queue in one `squeue`, `scontrol` for those that left it
    /// without an object. Returns the finished ones.
    fn look(&mut self) -> Result<Vec<Finished>, RunError> {
        let mut finished = Vec::new();
        // keys another controller claimed: its object, or its claim given up (then ours)
        let mut taken_over = Vec::new();
        for t in std::mem::take(&mut self.elsewhere) {
            if self.store.has(&t.key) {
                finished.push(made(self.store, t, true));
            } else if !self.store.claimed(&t.key) && !self.store.locked(&t.key) {
                taken_over.push(t);
            } else {
                self.elsewhere.push(t);
            }
        }
        if !taken_over.is_empty() {
            self.submit(taken_over)?;
        }
        if self.sent.is_empty() {
            return Ok(finished);
        }
        self.spent.polls += 1;
        let queue = match squeue() {
            Ok(q) => q,
            Err(e) => {
                // the controller daemon busy or restarting: say so, look again later
                (self.log)(&format!("slurm: squeue failed, trying again: {e}"));
                return Ok(finished);
            }
        };
        let left: Vec<String> = self
            .sent
            .iter()
            .filter(|j| !queue.contains_key(&j.id) && !self.store.has(&j.task.key))
            .map(|j| j.job.clone())
            .collect();
        let ended = if left.is_empty() {
            HashMap::new()
        } else {
            scontrol(&left)
        };
        for mut j in std::mem::take(&mut self.sent) {
            if let Some(state) = queue.get(&j.id) {
                j.state = Some(*state);
                self.sent.push(j);
                continue;
            }
            if self.store.has(&j.task.key) {
                // committed since `committed` looked: the next tick takes it
                self.sent.push(j);
                continue;
            }
            j.gone += 1;
            let end = ended.get(&j.id);
            let failed_for_sure = end.is_some_and(|e| e.state != "COMPLETED");
            if (failed_for_sure && j.gone >= 2) || j.gone >= GRACE_POLLS {
                self.spent.failed += 1;
                let why = failure(&j.id, end, j.sent_at.elapsed().as_secs_f64());
                finished.push((j.task, Err(StageFailure::Stage(why))));
            } else {
                self.sent.push(j);
            }
        }
        Ok(finished)
    }

    fn show_progress(&self) {
        let queued = self
            .sent
            .iter()
            .filter(|j| j.state != Some(Queued::Running))
            .count()
            + self.elsewhere.len();
        let running = self.sent.len() + self.elsewhere.len() - queued;
        let phase = format!(
            "queued {queued}, running {running}, failed {}, done",
            self.spent.failed
        );
        let total = (self.spent.done + self.spent.failed + queued + running) as u64;
        let tick = Tick {
            phase: &phase,
            ..Tick::units((self.spent.done + self.spent.failed) as u64, total)
        };
        (self.progress)("slurm", Some(tick));
    }

    /// The closing line: what the controller itself spent.
    fn closing_line(&self) -> Option<String> {
        if self.batches == 0 {
            return None;
        }
        let mut noticed = self.spent.noticed_after.clone();
        noticed.sort_by(f64::total_cmp);
        let median = noticed.get(noticed.len() / 2).copied();
        let cpu = super::object::cpu_seconds()
            .zip(self.cpu_at_start)
            .map(|(a, b)| a - b);
        Some(format!(
            "slurm: {} done, {} failed; {} sbatch calls ({:.2} s), {} polls; a commit noticed {} \
             after it; controller CPU {}",
            self.spent.done,
            self.spent.failed,
            self.spent.sbatch_calls,
            self.spent.sbatch_seconds,
            self.spent.polls,
            median.map_or("-".to_string(), |m| format!("{m:.2} s (median)")),
            cpu.map_or("-".to_string(), |c| format!("{c:.2} s")),
        ))
    }
}

impl Backend for Slurm<'_> {
    fn room(&self) -> usize {
        self.options
            .max_jobs
            .saturating_sub(self.sent.len() + self.elsewhere.len())
    }

    fn submit(&mut self, tasks: Vec<Task>) -> Result<(), RunError> {
        let mut groups: BTreeMap<(usize, String), Vec<(Task, Lease)>> = BTreeMap::new();
        for t in tasks {
            if self.interrupted.load(Ordering::Relaxed) {
                return Err(RunError::Interrupted("before sending every stage".into()));
            }
            let Some(claim) = self.store.claim(&t.key)? else {
                (self.log)(&format!(
                    "{:<16} another controller has sent it: waiting for its job",
                    self.pipeline.stages[t.s].name
                ));
                self.elsewhere.push(t);
                continue;
            };
            task::write_record(self.store, self.pipeline, &t)?;
            let group = group_of(self.pipeline, t.s);
            // in the order the groups first appear
            let first = groups
                .iter()
                .find(|((_, g), _)| *g == group)
                .map_or(groups.len(), |((i, _), _)| *i);
            groups.entry((first, group)).or_default().push((t, claim));
        }
        for ((_, group), batch) in groups {
            self.send(&group, batch)?;
        }
        Ok(())
    }

    fn outstanding(&self) -> usize {
        self.sent.len() + self.elsewhere.len()
    }

    fn poll(&mut self) -> Result<Vec<Finished>, RunError> {
        let mut next_look = Instant::now();
        loop {
            if self.interrupted.load(Ordering::Relaxed) {
                return Err(RunError::Interrupted(format!(
                    "{} jobs cancelled",
                    self.sent.len()
                )));
            }
            // the store is looked at often (a file's existence per key), the queue with
            // back-off: a commit is noticed within a tick, a failure within a pause
            let mut finished = self.committed();
            if Instant::now() >= next_look {
                let before = self.states();
                finished.extend(self.look()?);
                if self.states() != before {
                    self.pause = MIN_PAUSE;
                } else {
                    self.pause = (self.pause * 3 / 2).min(MAX_PAUSE);
                }
                next_look = Instant::now() + self.pause;
            }
            self.show_progress();
            if !finished.is_empty() || self.outstanding() == 0 {
                return Ok(finished);
            }
            std::thread::sleep(TICK);
        }
    }

    fn cancel(&mut self) {
        let mut jobs: Vec<String> = self.sent.iter().map(|j| j.job.clone()).collect();
        jobs.sort();
        jobs.dedup();
        if !jobs.is_empty() {
            let ok = Command::new("scancel")
                .args(&jobs)
                .status()
                .is_ok_and(|s| s.success());
            (self.log)(&format!(
                "slurm: {} {} ({})",
                if ok { "cancelled" } else { "could not cancel" },
                jobs.join(" "),
                self.sent.len()
            ));
        }
        (self.progress)("slurm", None);
        // their claims go with them; what a job had half-made stays in tmp/ for gc
        self.sent.clear();
        self.elsewhere.clear();
    }

    fn closing(&mut self) -> Option<String> {
        (self.progress)("slurm", None);
        self.closing_line()
    }

    fn logs(&self, key: &str) -> Option<String> {
        let path = self.logs.get(key)?;
        let text = fs::read_to_string(path).ok()?;
        let lines: Vec<&str> = text.lines().collect();
        let tail = lines[lines.len().saturating_sub(12)..].join("\n    ");
        Some(format!("  its log, {}:\n    {tail}", path.display()))
    }
}

/// The job array a stage goes in: its matrix's name, else its own.
pub fn group_of(pipeline: &Pipeline, s: usize) -> String {
    let stage = &pipeline.stages[s];
    stage
        .matrix
        .as_ref()
        .map_or_else(|| stage.name.clone(), |m| m.base.clone())
}

fn made(store: &Store, task: Task, by_another_run: bool) -> Finished {
    let dir = store.object_dir(&task.key);
    let outcome = read_manifest(&dir)
        .map(|m| {
            let text = |f: &str| m[f].as_str().unwrap_or_default().to_string();
            Made {
                done: Done {
                    outputs: text("outputs_sha256"),
                    dir: dir.clone(),
                },
                figure: text("key_figure"),
                // a job of another controller cost this run nothing
                seconds: if by_another_run {
                    0.0
                } else {
                    m["wall_seconds"].as_f64().unwrap_or(0.0)
                },
                steps_per_second: m["steps_per_second"].as_f64(),
                by_another_run,
                ended_unix_s: m["ended_unix_s"].as_f64(),
            }
        })
        .map_err(StageFailure::Read);
    (task, outcome)
}

fn failure(id: &str, end: Option<&Ended>, seconds: f64) -> String {
    match end {
        Some(e) if e.exit_code == 2 => format!(
            "job {id} refused the stage (exit code 2, {}): see its log",
            e.state
        ),
        Some(e) => format!(
            "job {id} ended {} with exit code {}{} after {seconds:.1} s, and made no object{}",
            e.state,
            e.exit_code,
            if e.signal != 0 {
                format!(" (signal {})", e.signal)
            } else {
                String::new()
            },
            if e.reason != "None" {
                format!(" (Slurm: {})", e.reason)
            } else {
                String::new()
            }
        ),
        None => format!(
            "job {id} left the queue {seconds:.1} s after it was sent and made no object \
             (Slurm no longer knows it: MinJobAge passed?)"
        ),
    }
}

fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

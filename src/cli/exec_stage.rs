//! `--executor slurm`'s options checked before any work, and the hidden `edem-pipe exec-stage`
//! that a cluster job runs.

use std::path::Path;

use super::CliError;
use super::args::{ExecutorArg, SlurmArgs};
use crate::pipeline::executor::Executor;
use crate::pipeline::executor::slurm::{SlurmOptions, check_time};
use crate::pipeline::executor::task::{ExecError, exec_stage as make};
use crate::pipeline::store::Store;

/// The executor the flags ask for; Slurm's options refused with the local executor, a bad
/// `--time` refused, and a Slurm run (not a dry one) refused where `sbatch` is not on PATH.
pub fn executor(kind: ExecutorArg, slurm: SlurmArgs, dry_run: bool) -> Result<Executor, CliError> {
    let given: Vec<&str> = [
        ("--partition", slurm.partition.is_some()),
        ("--time", slurm.time.is_some()),
        ("--cpus-per-stage", slurm.cpus_per_stage.is_some()),
        ("--max-jobs", slurm.max_jobs.is_some()),
    ]
    .into_iter()
    .filter_map(|(flag, set)| set.then_some(flag))
    .collect();
    match kind {
        ExecutorArg::Local if given.is_empty() => Ok(Executor::Local),
        ExecutorArg::Local => Err(CliError::Usage(format!(
            "{} {} for --executor slurm",
            given.join(", "),
            if given.len() == 1 { "is" } else { "are" }
        ))),
        ExecutorArg::Slurm => {
            if let Some(t) = &slurm.time {
                check_time(t).map_err(|e| CliError::Usage(format!("--time: {e}")))?;
            }
            if !dry_run && !on_path("sbatch") {
                return Err(CliError::Usage(
                    "--executor slurm needs Slurm's sbatch, squeue, scontrol and scancel on \
                     PATH, and sbatch is not there (is this a cluster's login node?)"
                        .into(),
                ));
            }
            Ok(Executor::Slurm(SlurmOptions {
                partition: slurm.partition,
                time: slurm.time,
                cpus_per_stage: slurm.cpus_per_stage.unwrap_or(1),
                max_jobs: slurm.max_jobs.unwrap_or(100),
            }))
        }
    }
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}

/// Makes the object of `key` in the cache at `cache` from its recorded inputs: exit 0 made (or
/// found made), 1 the stage failed, 2 refused (no record, other code, missing inputs).
pub fn exec_stage(key: &str, cache: &Path, threads: usize) -> Result<(), CliError> {
    let store = Store::new(cache);
    let log = |line: &str| eprintln!("{line}");
    match make(&store, key, threads, &log) {
        Ok(made) if made.by_another_run => super::print(&format!("{key}: made by another run\n")),
        Ok(made) => super::print(&format!(
            "{key}: made in {:.2} s: {}\n",
            made.seconds, made.figure
        )),
        Err(ExecError::Refused(why)) => Err(CliError::Usage(why)),
        Err(ExecError::Failed(f)) => {
            super::note(&format!("{key}: {f}"));
            Err(CliError::StagesFailed(1))
        }
    }
}

//! `edem-pipe run` and `edem-pipe status`.

use std::path::PathBuf;

use super::{Exit, check_stage_names, load};
use crate::pipeline::executor::{self, RunOptions, Status};

/// Options of `run`.
pub struct RunArgs {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// `--only`.
    pub only: Vec<String>,
    /// `--force`.
    pub force: Vec<String>,
    /// `--dry-run` (and `status`).
    pub dry_run: bool,
    /// `--jobs`.
    pub jobs: usize,
    /// `--threads`.
    pub threads: usize,
    /// `--cache`.
    pub cache: Option<PathBuf>,
    /// `--quiet`.
    pub quiet: bool,
}

/// Runs a pipeline and prints the run table.
pub fn run(args: &RunArgs) -> Exit {
    let loaded = match load(&args.pipeline, args.cache.as_deref()) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::BadInput;
        }
    };
    for (names, option) in [(&args.only, "--only"), (&args.force, "--force")] {
        if let Err(e) = check_stage_names(&loaded, names, option) {
            eprintln!("error: {e}");
            return Exit::BadInput;
        }
    }
    let options = RunOptions {
        only: args.only.clone(),
        force: args.force.clone(),
        dry_run: args.dry_run,
        jobs: args.jobs,
        threads: args.threads,
        results: (!args.dry_run).then(|| PathBuf::from("results")),
    };
    let quiet = args.quiet;
    let log = move |line: &str| {
        if !quiet {
            eprintln!("{line}");
        }
    };
    let progress = super::progress::Progress::new(args.quiet || args.dry_run);
    let advance = |stage: &str, done: u64, total: u64| progress.advance(stage, done, total);
    let reports = match executor::run(
        &loaded.pipeline,
        &loaded.dag,
        &loaded.store,
        &options,
        &log,
        &advance,
    ) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::StageFailed;
        }
    };
    println!(
        "{:<16} {:<10} {:>9}  key figure / reason",
        "stage", "status", "seconds"
    );
    let mut failed = false;
    for r in &reports {
        let (status, detail) = match &r.status {
            Status::Cached => ("cached", r.key_figure.clone()),
            Status::Ran => ("ran", format!("{} ({})", r.key_figure, r.reason)),
            Status::WouldRun => ("would run", r.reason.clone()),
            Status::Skipped => ("skipped", r.reason.clone()),
            Status::Failed(m) => {
                failed = true;
                ("FAILED", m.clone())
            }
        };
        println!(
            "{:<16} {:<10} {:>9.3}  {}",
            r.stage, status, r.seconds, detail
        );
    }
    if failed { Exit::StageFailed } else { Exit::Ok }
}

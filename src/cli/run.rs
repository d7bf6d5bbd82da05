//! `edem-pipe run` and `edem-pipe status`.

use std::fmt::Write as _;
use std::path::PathBuf;

use super::{CliError, load, print, results_dir, stage_names};
use crate::pipeline::executor::{self, RunOptions, StageReport, Status};
use crate::pipeline::input_error::InputError;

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
    /// `--results`.
    pub results: Option<PathBuf>,
    /// `--json`.
    pub json: bool,
    /// `status --exit-code`: stale stages make it exit 1.
    pub exit_code: bool,
    /// `--executor` and its options.
    pub executor: executor::Executor,
}

/// Runs a pipeline and prints the run table; stages that failed make it an error.
pub fn run(args: &RunArgs) -> Result<(), CliError> {
    let loaded = load(&args.pipeline, args.cache.as_deref())?;
    let only = stage_names(&loaded, &args.only, "--only")?;
    let force = stage_names(&loaded, &args.force, "--force")?;
    let options = RunOptions {
        only,
        force,
        dry_run: args.dry_run,
        jobs: args.jobs,
        threads: args.threads,
        results: (!args.dry_run).then(|| results_dir(&args.pipeline, args.results.as_deref())),
        file: args.pipeline.clone(),
        executor: args.executor.clone(),
    };
    if let Some(results) = &options.results
        && let Err(owner) = executor::check_owner(results, &loaded.pipeline, &args.pipeline)
    {
        return Err(CliError::BadInput(
            InputError::at(
                &loaded.pipeline.file,
                loaded.pipeline.name_position,
                format!(
                    "{} belongs to {owner}, which also names its pipeline '{}': give this file \
                     another 'pipeline:' name, or pass --results DIR",
                    results.join(&loaded.pipeline.name).display(),
                    loaded.pipeline.name
                ),
            )
            .on_field("pipeline"),
        ));
    }
    if let (executor::Executor::Slurm(_), Some(c)) = (
        &args.executor,
        loaded
            .pipeline
            .stages
            .iter()
            .find(|s| s.kind.name == "calibrate"),
    ) {
        return Err(CliError::Usage(format!(
            "stage '{}' is a calibration, whose rounds run on this machine: run it with              --executor local (its evaluations are cached like any stage)",
            c.name
        )));
    }
    // `status` and `--dry-run` print their list once, as the table; a run logs each stage as
    // it settles (to stderr), then prints the table.
    let quiet = args.quiet || args.dry_run || args.json;
    let progress = super::progress::Progress::new(quiet);
    let log = |line: &str| {
        if !quiet {
            progress.line(line);
        }
    };
    let advance =
        |stage: &str, tick: Option<crate::stages::Tick<'_>>| progress.advance(stage, tick);
    let reports = executor::run(
        &loaded.pipeline,
        &loaded.dag,
        &loaded.store,
        &options,
        &log,
        &advance,
    )?;
    if let Some(results) = &options.results {
        let golden = results.parent().map(|p| p.join("golden"));
        write_figures(
            results,
            &loaded,
            &args.pipeline,
            &reports,
            golden.as_deref(),
        )?;
    }
    if args.json {
        print(&super::json::run(&loaded.pipeline, &reports, args.dry_run))?;
    } else {
        print(&run_table(&reports))?;
        if let (true, executor::Executor::Slurm(slurm)) = (args.dry_run, &args.executor) {
            print(&executor::slurm::planned(
                &loaded.pipeline,
                &loaded.dag,
                &loaded.store,
                &reports,
                slurm,
            ))?;
        }
    }
    let failed = reports
        .iter()
        .filter(|r| matches!(r.status, Status::Failed(..)))
        .count();
    let stale = reports
        .iter()
        .filter(|r| matches!(r.status, Status::WouldRun(..)))
        .count();
    match (failed, stale) {
        (0, 0) => Ok(()),
        (0, n) if args.exit_code => Err(CliError::Stale(n)),
        (0, _) => Ok(()),
        (n, _) => Err(CliError::StagesFailed(n)),
    }
}

/// `results/<pipeline>/figures.parquet` of the stages that finished, with the golden
/// comparison where the project's `golden/` folder pins them.
pub(super) fn write_figures(
    results: &std::path::Path,
    loaded: &super::Loaded,
    file: &std::path::Path,
    reports: &[StageReport],
    golden: Option<&std::path::Path>,
) -> Result<(), CliError> {
    let dir = results.join(&loaded.pipeline.name);
    let stamp = super::results_stamp::stamp(file, loaded.pipeline.stages.len(), reports, golden);
    if let Some(stamp) = &stamp
        && super::results_stamp::holds(&dir, stamp)
    {
        return Ok(());
    }
    super::results_stamp::forget(&dir);
    let objects = executor::finished_objects(&loaded.store, reports);
    write_report_page(results, loaded, file, reports)?;
    crate::pipeline::figures::write_run_table(
        &results.join(&loaded.pipeline.name),
        &loaded.pipeline.name,
        file,
        &objects,
        golden,
    )
    .map_err(|error| CliError::Io {
        path: dir.join("figures.parquet").display().to_string(),
        error,
    })?;
    if let Some(stamp) = &stamp {
        super::results_stamp::record(&dir, stamp).map_err(|error| CliError::Io {
            path: dir.display().to_string(),
            error,
        })?;
    }
    Ok(())
}

/// `results/<pipeline>/report.{html,md}`: every stage of the pipeline, those this run did not
/// reach (`--only`) as the cache has them.
fn write_report_page(
    results: &std::path::Path,
    loaded: &super::Loaded,
    file: &std::path::Path,
    reports: &[StageReport],
) -> Result<(), CliError> {
    let p = &loaded.pipeline;
    let all: Vec<StageReport> = if reports.len() < p.stages.len() {
        executor::plan(p, &loaded.dag, &loaded.store, &[])?
            .into_iter()
            .map(|planned| {
                reports
                    .iter()
                    .find(|r| r.stage == planned.stage)
                    .cloned()
                    .unwrap_or(planned)
            })
            .collect()
    } else {
        reports.to_vec()
    };
    let objects = executor::finished_objects(&loaded.store, &all);
    let dir = results.join(&p.name);
    let io = |error| CliError::Io {
        path: dir.join("report.html").display().to_string(),
        error,
    };
    let page = crate::pipeline::report_page::gather(p, file, &objects, &all).map_err(io)?;
    crate::pipeline::report_page::write(&dir, &page).map_err(io)?;
    Ok(())
}

/// The run table: stage, status, wall seconds, and the key figure and reason; the stage
/// column as wide as the longest name.
pub fn run_table(reports: &[StageReport]) -> String {
    let width = reports
        .iter()
        .map(|r| r.stage.chars().count())
        .max()
        .unwrap_or(0)
        .max(16);
    let mut out = format!(
        "{:<width$} {:<10} {:>9} {:>9}  key figure / reason\n",
        "stage", "status", "seconds", "steps/s"
    );
    for r in reports {
        let (status, detail) = match &r.status {
            Status::Cached => ("cached", r.key_figure.clone()),
            Status::CachedByAnotherRun => ("cached", format!("{} (by another run)", r.key_figure)),
            Status::Ran(reason) => ("ran", format!("{} ({reason})", r.key_figure)),
            Status::WouldRun(reason) => ("would run", reason.to_string()),
            Status::Skipped => ("skipped", "a stage it needs failed".to_string()),
            Status::Failed(_, message) => ("FAILED", message.clone()),
        };
        let rate = r
            .steps_per_second
            .map_or(String::new(), |v| crate::tables::summary::significant(v, 3));
        let _ = writeln!(
            out,
            "{:<width$} {:<10} {:>9.3} {:>9}  {}",
            r.stage, status, r.seconds, rate, detail
        );
    }
    out
}

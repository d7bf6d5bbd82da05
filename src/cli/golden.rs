//! `edem-pipe golden check|update PIPELINE`: runs the pipeline (through the cache), then
//! compares its figures with the golden files that pin it, or rewrites their values.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::{CliError, load, note, print};
use crate::pipeline::executor::{self, RunOptions, Status};
use crate::pipeline::golden::check::{compare, golden_files, table, updated};
use crate::pipeline::golden::file::GoldenFile;

/// Options of `golden`.
pub struct GoldenArgs {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// The folder of golden files.
    pub golden: PathBuf,
    /// `--cache`.
    pub cache: Option<PathBuf>,
    /// `--threads`.
    pub threads: usize,
    /// Rewrite instead of compare.
    pub update: bool,
    /// `--json`.
    pub json: bool,
}

/// Runs `golden check` or `golden update`.
pub fn golden(args: &GoldenArgs) -> Result<(), CliError> {
    let loaded = load(&args.pipeline, args.cache.as_deref())?;
    let files = golden_files(&args.golden, &loaded.pipeline.name)?;
    if files.is_empty() {
        return Err(CliError::Usage(format!(
            "{}: no golden file pins pipeline '{}'",
            args.golden.display(),
            loaded.pipeline.name
        )));
    }
    let options = RunOptions {
        only: Vec::new(),
        force: Vec::new(),
        dry_run: false,
        jobs: super::cores(),
        threads: args.threads,
        results: Some(super::results_dir(&args.pipeline, None)),
        file: args.pipeline.clone(),
        executor: Default::default(),
    };
    let progress = super::progress::Progress::new(true);
    let advance =
        |stage: &str, tick: Option<crate::stages::Tick<'_>>| progress.advance(stage, tick);
    let reports = executor::run(
        &loaded.pipeline,
        &loaded.dag,
        &loaded.store,
        &options,
        &|_| {},
        &advance,
    )?;
    if let Some(results) = &options.results {
        super::run::write_figures(
            results,
            &loaded,
            &args.pipeline,
            &reports,
            Some(&args.golden),
        )?;
    }
    for r in &reports {
        if let Status::Failed(_, m) = &r.status {
            note(&format!("stage {} failed: {m}", r.stage));
        }
    }
    let objects: HashMap<String, PathBuf> = executor::finished_objects(&loaded.store, &reports)
        .into_iter()
        .collect();
    if args.update {
        return update(&files, &objects);
    }
    let rows = compare(&files, &objects);
    let failed = rows.iter().filter(|r| !r.pass).count();
    if args.json {
        print(&golden_json(&loaded.pipeline.name, &rows, files.len()))?;
    } else {
        print(&format!(
            "{}{} figures in {} golden files: {} pass, {failed} FAIL\n",
            table(&rows),
            rows.len(),
            files.len(),
            rows.len() - failed
        ))?;
    }
    if failed > 0 {
        Err(CliError::GoldenFailed(failed))
    } else {
        Ok(())
    }
}

fn update(
    files: &[(PathBuf, GoldenFile)],
    objects: &HashMap<String, PathBuf>,
) -> Result<(), CliError> {
    for (path, file) in files {
        let (new, moved) = updated(file, objects);
        if moved.is_empty() {
            print(&format!("{}: nothing moved\n", path.display()))?;
            continue;
        }
        let mut text = format!("{}:\n", path.display());
        for line in &moved {
            text.push_str(&format!("  {line}\n"));
        }
        print(&text)?;
        write(path, &new).map_err(|error| CliError::Io {
            path: path.display().to_string(),
            error,
        })?;
    }
    Ok(())
}

/// Writes a golden file through a temporary file and a rename.
fn write(path: &Path, file: &GoldenFile) -> std::io::Result<()> {
    let text = serde_yaml::to_string(file).map_err(std::io::Error::other)?;
    let header = "# Golden figures: edem-pipe golden check compares, edem-pipe golden update rewrites the\n\
                  # values (tolerances and reasons are kept). See README.md, \"Golden files\".\n";
    let temp = path.with_extension("yaml.tmp");
    std::fs::write(&temp, format!("{header}{text}"))?;
    std::fs::rename(&temp, path)
}

/// `golden check --json` (`edem-pipe.golden/1`).
fn golden_json(
    pipeline: &str,
    rows: &[crate::pipeline::golden::check::Row],
    files: usize,
) -> String {
    use crate::pipeline::golden::file::Value;
    let value = |v: &Value| match v {
        Value::Number(x) if x.is_finite() => serde_json::json!(x),
        Value::Number(_) => serde_json::Value::Null,
        Value::Text(t) => serde_json::json!(t),
    };
    let list: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let (stage, figure) = r.name.split_once('.').unwrap_or((&r.name, ""));
            serde_json::json!({
                "file": r.file,
                "stage": stage,
                "figure": figure,
                "golden": value(&r.golden),
                "now": r.now.as_ref().map(value),
                "difference": r.difference,
                "tolerance": r.tolerance,
                "pass": r.pass,
            })
        })
        .collect();
    let failed = rows.iter().filter(|r| !r.pass).count();
    super::json::pretty(&serde_json::json!({
        "format": "edem-pipe.golden/1",
        "pipeline": pipeline,
        "files": files,
        "pass": rows.len() - failed,
        "fail": failed,
        "figures": list,
    }))
}

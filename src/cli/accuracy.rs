//! `edem-pipe accuracy PIPELINE`: the accuracy study of a pipeline that ran
//! (`pipeline/accuracy.rs`), written beside its results and summarised on stdout.

use std::path::Path;

use super::{CliError, load, results_dir};
use crate::pipeline::accuracy::{self, FIGURES};
use crate::pipeline::executor::{self, Status};

/// Writes results/PIPELINE/accuracy.{parquet,md,png}; returns the Markdown.
pub fn accuracy(
    pipeline: &Path,
    figures: &[String],
    cache: Option<&Path>,
) -> Result<String, CliError> {
    let loaded = load(pipeline, cache)?;
    let reports = executor::plan(&loaded.pipeline, &loaded.dag, &loaded.store, &[])?;
    let stale: Vec<&str> = reports
        .iter()
        .filter(|r| matches!(r.status, Status::WouldRun(_)))
        .map(|r| r.stage.as_str())
        .collect();
    if let Some(first) = stale.first() {
        return Err(CliError::Usage(format!(
            "{} stages of {} are not in the cache ({first}, ...): run the pipeline first",
            stale.len(),
            pipeline.display()
        )));
    }
    if !loaded
        .pipeline
        .stages
        .iter()
        .any(|s| s.kind.name == "collect")
    {
        return Err(CliError::Usage(format!(
            "{} has no collect stage: a case of the study is a collect stage of its runs",
            pipeline.display()
        )));
    }
    let asked_default = figures.is_empty();
    let figures: Vec<String> = if asked_default {
        FIGURES.iter().map(|f| f.to_string()).collect()
    } else {
        figures.to_vec()
    };
    let io = |path: String| move |error| CliError::Io { path, error };
    let study = accuracy::gather(&loaded.pipeline, &loaded.store, &reports, &figures)
        .map_err(io(loaded.store.root().display().to_string()))?;
    // a figure asked for by name that no case has a reference for is a typo or a figure
    // these runs do not report
    if let Some(f) = figures
        .iter()
        .find(|f| !study.cases.iter().any(|c| c.figures.contains(f)))
        .filter(|_| !asked_default)
    {
        let known: Vec<&str> = study
            .cases
            .iter()
            .flat_map(|c| c.runs.iter().flat_map(|r| r.figures.iter()))
            .filter(|(_, v)| v.is_some())
            .map(|(k, _)| k.as_str())
            .collect();
        return Err(CliError::Usage(format!(
            "--figures {f}: no case of the study has a reference for it (no verlet run over dt_fraction reports it){}",
            crate::words::suggestion(f, FIGURES.iter().copied().chain(known))
        )));
    }
    let dir = results_dir(pipeline, None).join(&loaded.pipeline.name);
    let written = accuracy::write(&study, &loaded.pipeline.name, &dir)
        .map_err(io(dir.display().to_string()))?;
    let mut out = accuracy::markdown(&study, &loaded.pipeline.name);
    out.push('\n');
    for path in written {
        out.push_str(&format!("wrote {}\n", path.display()));
    }
    Ok(out)
}

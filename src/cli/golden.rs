//! `edem-pipe golden check|update PIPELINE`: runs the pipeline (through the cache), then
//! compares its figures with the golden files that pin it, or rewrites their values.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::{Exit, load};
use crate::golden::check::{compare, golden_files, table, updated};
use crate::pipeline::executor::{self, RunOptions, Status};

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
}

/// Runs `golden check` or `golden update`.
pub fn golden(args: &GoldenArgs) -> Exit {
    let loaded = match load(&args.pipeline, args.cache.as_deref()) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::BadInput;
        }
    };
    let files = match golden_files(&args.golden, &loaded.pipeline.name) {
        Ok(f) if f.is_empty() => {
            eprintln!(
                "error: {}: no golden file pins pipeline '{}'",
                args.golden.display(),
                loaded.pipeline.name
            );
            return Exit::BadInput;
        }
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::BadInput;
        }
    };
    let options = RunOptions {
        only: Vec::new(),
        force: Vec::new(),
        dry_run: false,
        jobs: 1,
        threads: args.threads,
        results: Some(PathBuf::from("results")),
    };
    let progress = super::progress::Progress::new(true);
    let advance = |stage: &str, done: u64, total: u64| progress.advance(stage, done, total);
    let reports = match executor::run(
        &loaded.pipeline,
        &loaded.dag,
        &loaded.store,
        &options,
        &|_| {},
        &advance,
    ) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::StageFailed;
        }
    };
    let mut objects = HashMap::new();
    for r in &reports {
        match &r.status {
            Status::Cached | Status::Ran => {
                objects.insert(r.stage.clone(), loaded.store.object_dir(&r.key));
            }
            Status::Failed(m) => eprintln!("stage {} failed: {m}", r.stage),
            _ => {}
        }
    }
    if args.update {
        return update(&files, &objects);
    }
    let rows = compare(&files, &objects);
    print!("{}", table(&rows));
    let failed = rows.iter().filter(|r| !r.pass).count();
    println!(
        "{} figures in {} golden files: {} pass, {failed} FAIL",
        rows.len(),
        files.len(),
        rows.len() - failed
    );
    if failed > 0 {
        Exit::StageFailed
    } else {
        Exit::Ok
    }
}

fn update(
    files: &[(PathBuf, crate::golden::file::GoldenFile)],
    objects: &HashMap<String, PathBuf>,
) -> Exit {
    for (path, file) in files {
        let (new, moved) = updated(file, objects);
        if moved.is_empty() {
            println!("{}: nothing moved", path.display());
            continue;
        }
        println!("{}:", path.display());
        for line in &moved {
            println!("  {line}");
        }
        if let Err(e) = write(path, &new) {
            eprintln!("error: {}: {e}", path.display());
            return Exit::StageFailed;
        }
    }
    Exit::Ok
}

/// Writes a golden file through a temporary file and a rename.
fn write(path: &Path, file: &crate::golden::file::GoldenFile) -> std::io::Result<()> {
    let text = serde_yaml::to_string(file).map_err(std::io::Error::other)?;
    let header = "# Golden figures: edem-pipe golden check compares, edem-pipe golden update rewrites the\n\
                  # values (tolerances and reasons are kept). See README.md, \"Golden files\".\n";
    let temp = path.with_extension("yaml.tmp");
    std::fs::write(&temp, format!("{header}{text}"))?;
    std::fs::rename(&temp, path)
}

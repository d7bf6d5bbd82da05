//! The command line: one file per verb. Exit codes: 0 ok, 1 a stage failed, 2 bad input.

pub mod dag;
pub mod gc;
pub mod golden;
pub mod progress;
pub mod run;
pub mod show;
pub mod timestep;

use std::path::{Path, PathBuf};

use crate::pipeline::dag::{self as graph, Dag};
use crate::pipeline::input_error::InputError;
use crate::pipeline::spec::{self, Pipeline};
use crate::pipeline::store::Store;

/// Exit codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Everything worked.
    Ok = 0,
    /// A stage failed.
    StageFailed = 1,
    /// Bad input: nothing was written.
    BadInput = 2,
}

/// The environment variable that sets the cache directory.
pub const CACHE_ENV: &str = "EDEM_PIPE_CACHE";

/// A pipeline file read, parsed and checked.
pub struct Loaded {
    /// The pipeline.
    pub pipeline: Pipeline,
    /// Its graph.
    pub dag: Dag,
    /// Its cache.
    pub store: Store,
}

/// Reads, parses and checks a pipeline file; picks its cache (`--cache`, then
/// `EDEM_PIPE_CACHE`, then `.edem-pipe/` beside the file).
pub fn load(path: &Path, cache: Option<&Path>) -> Result<Loaded, InputError> {
    let shown = path.display().to_string();
    let text = std::fs::read(path)
        .map_err(|e| InputError::at(&shown, (0, 0), format!("cannot read: {e}")))?;
    let text = String::from_utf8(text).map_err(|e| {
        InputError::at(
            &shown,
            (0, 0),
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })?;
    let pipeline = spec::parse(&shown, &text)?;
    let dag = graph::build(&pipeline)?;
    let root: PathBuf = match cache {
        Some(c) => c.to_path_buf(),
        None => match std::env::var_os(CACHE_ENV) {
            Some(c) if !c.is_empty() => PathBuf::from(c),
            _ => path.parent().unwrap_or(Path::new(".")).join(".edem-pipe"),
        },
    };
    Ok(Loaded {
        pipeline,
        dag,
        store: Store::new(root),
    })
}

/// Checks that named stages exist (for `--only`, `--force`, `show`).
pub fn check_stage_names(
    loaded: &Loaded,
    names: &[String],
    option: &str,
) -> Result<(), InputError> {
    for name in names {
        if !loaded.pipeline.stages.iter().any(|s| &s.name == name) {
            let hint = crate::pipeline::input_error::suggestion(
                name,
                loaded.pipeline.stages.iter().map(|s| s.name.as_str()),
            );
            return Err(InputError::at(
                &loaded.pipeline.file,
                (0, 0),
                format!("{option} {name}: no such stage{hint}"),
            ));
        }
    }
    Ok(())
}

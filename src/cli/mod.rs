//! The command line: one file per verb, each returning its output as text or a [`CliError`];
//! [`dispatch`] runs the verb, `main.rs` prints the error once and sets the exit code
//! ([`Exit`]). A closed stdout (`edem-pipe status ... | head`) ends the command quietly.

pub mod accuracy;
pub mod args;
pub mod dag;
pub mod exec_stage;
pub mod export;
pub mod gc;
pub mod golden;
pub mod history;
pub mod json;
pub mod plot;
pub mod progress;
pub mod results_stamp;
pub mod run;
pub mod show;
pub mod timestep;

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use self::args::{Command, ExportWhat, GoldenAction, IntegratorArg};
use crate::pipeline::budget;
use crate::pipeline::dag::{self as graph, Dag};
use crate::pipeline::executor::RunError;
use crate::pipeline::golden::check::GoldenError;
use crate::pipeline::input_error::InputError;
use crate::pipeline::spec::{self, Pipeline};
use crate::pipeline::store::Store;
use crate::words::suggestion;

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

/// Why a command did not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A bad pipeline file or option.
    #[error("{0}")]
    BadInput(#[from] InputError),
    /// A bad golden file.
    #[error("{0}")]
    Golden(#[from] GoldenError),
    /// Bad arguments, in words.
    #[error("{0}")]
    Usage(String),
    /// Stages failed (the run table says which and why).
    #[error("{0} of the stages failed")]
    StagesFailed(usize),
    /// Golden figures moved out of their tolerance (the table says which).
    /// `status --exit-code`: this many stages would run.
    #[error("{0} stages would run")]
    Stale(usize),
    #[error("{0} golden figures FAIL")]
    GoldenFailed(usize),
    /// A stage that is not in the cache.
    #[error("stage '{stage}' is not in the cache ({reason}): run it first")]
    NotCached {
        /// The stage.
        stage: String,
        /// Why it would run.
        reason: String,
    },
    /// The cache could not be read or written.
    #[error("{0}")]
    Run(#[from] RunError),
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        error: io::Error,
    },
    /// Whoever read the output stopped reading: nothing more to say.
    #[error("stdout closed")]
    ClosedStdout,
}

impl CliError {
    /// The exit code.
    pub fn exit(&self) -> Exit {
        match self {
            CliError::BadInput(_) | CliError::Golden(_) | CliError::Usage(_) => Exit::BadInput,
            CliError::ClosedStdout => Exit::Ok,
            _ => Exit::StageFailed,
        }
    }

    /// Whether main prints it (the run and golden tables already said what failed; a closed
    /// stdout has no one to tell).
    pub fn worth_printing(&self) -> bool {
        !matches!(self, CliError::ClosedStdout)
    }
}

/// Writes `text` to stdout; a reader that went away is [`CliError::ClosedStdout`], not a panic.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            io::ErrorKind::BrokenPipe => CliError::ClosedStdout,
            _ => CliError::Io {
                path: "stdout".into(),
                error: e,
            },
        })
}

/// Writes a line to stderr, never panicking.
pub fn note(line: &str) {
    let _ = writeln!(io::stderr().lock(), "{line}");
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
    let text = read_bounded(path, &shown)?;
    let text = String::from_utf8(text).map_err(|e| {
        InputError::at(
            &shown,
            (0, 0),
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })?;
    let pipeline = spec::parse(&shown, &text)?;
    let dag = graph::build(&pipeline)?;
    budget::check(&pipeline, &dag)?;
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

/// Reads at most [`spec::MAX_FILE_BYTES`] of a pipeline file: the size is checked before
/// the read (a regular file) and during it (a pipe, `/dev/zero`), so no input makes the
/// whole file sit in memory.
fn read_bounded(path: &Path, shown: &str) -> Result<Vec<u8>, InputError> {
    use std::io::Read as _;
    let cannot = |e: io::Error| InputError::at(shown, (0, 0), format!("cannot read: {e}"));
    let too_big = |size: String| {
        InputError::at(
            shown,
            (0, 0),
            format!(
                "the file is {size} bytes, more than the {} a pipeline may have",
                spec::MAX_FILE_BYTES
            ),
        )
    };
    let file = std::fs::File::open(path).map_err(cannot)?;
    let meta = file.metadata().map_err(cannot)?;
    if meta.is_dir() {
        return Err(InputError::at(
            shown,
            (0, 0),
            "is a directory, not a pipeline file",
        ));
    }
    if meta.is_file() && meta.len() > spec::MAX_FILE_BYTES as u64 {
        return Err(too_big(meta.len().to_string()));
    }
    let mut text = Vec::new();
    file.take(spec::MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut text)
        .map_err(cannot)?;
    if text.len() > spec::MAX_FILE_BYTES {
        return Err(too_big(format!("at least {}", text.len())));
    }
    Ok(text)
}

/// Where a pipeline's `results/` folder goes: `--results`, else beside the project of the
/// pipeline file (the parent of its `pipelines/` folder, else the file's own folder), never
/// under whatever directory the command was started in.
pub fn results_dir(pipeline: &Path, flag: Option<&Path>) -> PathBuf {
    if let Some(dir) = flag {
        return dir.to_path_buf();
    }
    let folder = match pipeline.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let project = match folder.file_name() {
        Some(name) if name == "pipelines" => match folder.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        },
        _ => folder,
    };
    project.join("results")
}

/// The stages that names given on the command line stand for (`--only`, `--force`, `show`):
/// a matrix's name stands for all its expansions. A name that is neither is refused.
pub fn stage_names(
    loaded: &Loaded,
    names: &[String],
    option: &str,
) -> Result<Vec<String>, InputError> {
    let mut out = Vec::new();
    for name in names {
        let stages = loaded.pipeline.named(name);
        if stages.is_empty() {
            let hint = suggestion(name, loaded.pipeline.stages.iter().map(|s| s.name.as_str()));
            return Err(InputError::at(
                &loaded.pipeline.file,
                (0, 0),
                format!("{option} {name}: no such stage{hint}"),
            ));
        }
        out.extend(stages.iter().map(|s| s.name.clone()));
    }
    Ok(out)
}

/// The object folder of each stage of a loaded pipeline that the cache has, by stage index.
pub fn cached_dirs(loaded: &Loaded) -> Result<Vec<Option<std::path::PathBuf>>, CliError> {
    let p = &loaded.pipeline;
    let reports = crate::pipeline::executor::plan(p, &loaded.dag, &loaded.store, &[])?;
    Ok(p.stages
        .iter()
        .map(|s| {
            reports
                .iter()
                .find(|r| {
                    r.stage == s.name
                        && matches!(r.status, crate::pipeline::executor::Status::Cached)
                })
                .map(|r| loaded.store.object_dir(&r.key))
        })
        .collect())
}

/// `--threads` and `--jobs`: as given, else the cores of this machine.
fn threads(t: Option<usize>) -> usize {
    t.unwrap_or_else(cores)
}

/// The cores this process may use.
pub(crate) fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs one verb.
pub fn dispatch(command: Command) -> Result<(), CliError> {
    match command {
        Command::Run {
            pipeline,
            only,
            force,
            dry_run,
            jobs,
            threads: t,
            cache,
            quiet,
            results,
            json,
            executor,
            slurm,
        } => run::run(&run::RunArgs {
            executor: exec_stage::executor(executor, slurm, dry_run)?,
            pipeline,
            only,
            force,
            dry_run,
            jobs: threads(jobs),
            threads: threads(t),
            cache,
            quiet,
            results,
            json,
            exit_code: false,
        }),
        Command::ExecStage {
            key,
            cache,
            threads,
        } => exec_stage::exec_stage(&key, &cache, threads),
        Command::Status {
            pipeline,
            cache,
            exit_code,
            json,
        } => run::run(&run::RunArgs {
            pipeline,
            only: vec![],
            force: vec![],
            dry_run: true,
            jobs: 1,
            threads: 1,
            cache,
            quiet: false,
            results: None,
            json,
            exit_code,
            executor: Default::default(),
        }),
        Command::Dag {
            pipeline,
            dot,
            json,
        } => {
            let loaded = load(&pipeline, None)?;
            print(&if json {
                json::dag(&loaded)
            } else {
                dag::dag(&loaded, dot)
            })
        }
        Command::Show {
            pipeline,
            stage,
            cache,
            json,
        } => print(&show::show(&pipeline, &stage, cache.as_deref(), json)?),
        Command::Runs {
            pipeline,
            cache,
            json,
        } => print(&history::runs(&pipeline, cache.as_deref(), json)?),
        Command::Diff {
            pipeline,
            run_a,
            run_b,
            cache,
            json,
        } => print(&history::diff(
            &pipeline,
            run_a.as_deref(),
            run_b.as_deref(),
            cache.as_deref(),
            json,
        )?),
        Command::Gc {
            pipelines,
            cache,
            dry_run,
        } => print(&gc::gc(&pipelines, cache.as_deref(), dry_run)?),
        Command::Golden { action } => {
            let (pipeline, options, update) = match action {
                GoldenAction::Check { pipeline, options } => (pipeline, options, false),
                GoldenAction::Update { pipeline, options } => (pipeline, options, true),
            };
            golden::golden(&golden::GoldenArgs {
                pipeline,
                golden: options.golden,
                cache: options.cache,
                threads: threads(options.threads),
                update,
                json: options.json,
            })
        }
        Command::Accuracy {
            pipeline,
            figures,
            cache,
        } => print(&accuracy::accuracy(&pipeline, &figures, cache.as_deref())?),
        Command::Export {
            what:
                ExportWhat::Vtk {
                    pipeline,
                    stage,
                    every,
                    out,
                    cache,
                },
        } => print(&export::vtk(
            &pipeline,
            &stage,
            every,
            out.as_deref(),
            cache.as_deref(),
        )?),
        Command::Plot {
            pipeline,
            stage,
            what,
            out,
            cache,
        } => print(&plot::plot(
            &pipeline,
            &stage,
            what.as_deref(),
            out.as_deref(),
            cache.as_deref(),
        )?),
        Command::Timestep {
            pipeline: Some(pipeline),
            stage,
            cache,
            ..
        } => {
            let stage = stage.ok_or_else(|| {
                CliError::Usage("timestep PIPELINE STAGE: name the stage".to_string())
            })?;
            print(&timestep::of_stage(&pipeline, &stage, cache.as_deref())?)
        }
        Command::Timestep {
            rows,
            columns,
            dt,
            integrator,
            ..
        } => print(&timestep::timestep(
            rows,
            columns,
            dt,
            integrator == IntegratorArg::Paper,
        )?),
    }
}

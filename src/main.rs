//! The `edem-pipe` command line: parses, dispatches to one function per verb (src/cli/), and
//! maps the result to an exit code (0 ok, 1 a stage failed, 2 bad input).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use edem_pipe::cli::{self, Exit};

#[derive(Parser)]
#[command(
    name = "edem-pipe",
    version,
    about = "EDEM fracture and rupture experiments as a cached pipeline"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs a pipeline: each stage from the cache or run, saying why.
    Run {
        /// The pipeline file (YAML).
        pipeline: PathBuf,
        /// Run only this stage and what it needs (repeatable).
        #[arg(long)]
        only: Vec<String>,
        /// Rerun this stage even if cached (repeatable).
        #[arg(long)]
        force: Vec<String>,
        /// Say what would run; run nothing.
        #[arg(long)]
        dry_run: bool,
        /// Stages run at the same time.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Threads of the shared rayon pool (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Cache directory (default: $EDEM_PIPE_CACHE, else .edem-pipe/ beside the pipeline).
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Print only the run table.
        #[arg(long)]
        quiet: bool,
    },
    /// What would run and why, without running.
    Status {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
    },
    /// The stages and what they need.
    Dag {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Graphviz dot instead of text.
        #[arg(long)]
        dot: bool,
    },
    /// A cached stage: manifest, tables and schemas, summary row.
    Show {
        /// The pipeline file.
        pipeline: PathBuf,
        /// The stage.
        stage: String,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
    },
    /// Removes objects that none of the given pipelines reference, and leftover temporaries.
    Gc {
        /// The pipelines whose current objects to keep.
        #[arg(required = true)]
        pipelines: Vec<PathBuf>,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Say what would be removed.
        #[arg(long)]
        dry_run: bool,
    },
    /// Compares a pipeline's figures with its golden files, or rewrites them on purpose.
    Golden {
        #[command(subcommand)]
        action: GoldenAction,
    },
    /// Stability bound of the paper's section-6 fault model (Table 6.1) for a time step.
    Timestep {
        /// Rows of the square lattice.
        #[arg(long, default_value_t = 5)]
        rows: usize,
        /// Columns of the square lattice.
        #[arg(long, default_value_t = 300)]
        columns: usize,
        /// The time step to check, s.
        #[arg(long, default_value_t = 1e-4)]
        dt: f64,
        /// The integrator.
        #[arg(long, value_enum, default_value_t = IntegratorArg::Verlet)]
        integrator: IntegratorArg,
    },
}

#[derive(Subcommand)]
enum GoldenAction {
    /// Runs the pipeline (from the cache where it can), compares, prints a table; exit 1 on
    /// any failure.
    Check {
        /// The pipeline file.
        pipeline: PathBuf,
        #[command(flatten)]
        options: GoldenOptions,
    },
    /// Runs the pipeline and rewrites the golden values, keeping tolerances and reasons, and
    /// shows every figure that moved.
    Update {
        /// The pipeline file.
        pipeline: PathBuf,
        #[command(flatten)]
        options: GoldenOptions,
    },
}

#[derive(clap::Args)]
struct GoldenOptions {
    /// The folder of golden files.
    #[arg(long, default_value = "golden")]
    golden: PathBuf,
    /// Threads of the shared rayon pool (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Cache directory (default: $EDEM_PIPE_CACHE, else .edem-pipe/ beside the pipeline).
    #[arg(long)]
    cache: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum IntegratorArg {
    Verlet,
    Paper,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                Exit::BadInput as u8
            } else {
                0
            });
        }
    };
    let threads = |t: Option<usize>| {
        t.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    };
    let exit = match cli.command {
        Command::Run {
            pipeline,
            only,
            force,
            dry_run,
            jobs,
            threads: t,
            cache,
            quiet,
        } => cli::run::run(&cli::run::RunArgs {
            pipeline,
            only,
            force,
            dry_run,
            jobs,
            threads: threads(t),
            cache,
            quiet,
        }),
        Command::Status { pipeline, cache } => cli::run::run(&cli::run::RunArgs {
            pipeline,
            only: vec![],
            force: vec![],
            dry_run: true,
            jobs: 1,
            threads: 1,
            cache,
            quiet: false,
        }),
        Command::Dag { pipeline, dot } => cli::dag::dag(&pipeline, dot),
        Command::Show {
            pipeline,
            stage,
            cache,
        } => cli::show::show(&pipeline, &stage, cache.as_deref()),
        Command::Gc {
            pipelines,
            cache,
            dry_run,
        } => cli::gc::gc(&pipelines, cache.as_deref(), dry_run),
        Command::Golden { action } => {
            let (pipeline, options, update) = match action {
                GoldenAction::Check { pipeline, options } => (pipeline, options, false),
                GoldenAction::Update { pipeline, options } => (pipeline, options, true),
            };
            cli::golden::golden(&cli::golden::GoldenArgs {
                pipeline,
                golden: options.golden,
                cache: options.cache,
                threads: threads(options.threads),
                update,
            })
        }
        Command::Timestep {
            rows,
            columns,
            dt,
            integrator,
        } => cli::timestep::timestep(rows, columns, dt, integrator == IntegratorArg::Paper),
    };
    ExitCode::from(exit as u8)
}

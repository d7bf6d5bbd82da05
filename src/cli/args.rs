//! The command line's arguments (clap): one variant per verb.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// A count from 1 to 1024 (`--jobs`, `--threads`): 0 would run nothing, more than 1024 is a
/// typo that would start thousands of threads.
fn count_1_to_1024(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (1..=1024).contains(&n) => Ok(n),
        Ok(n) => Err(format!("{n} is not in 1..=1024")),
        Err(e) => Err(e.to_string()),
    }
}

/// `--version`: the crate's version and the code fingerprint that the cache keys cover.
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (code fingerprint ",
    env!("EDEM_CODE_FINGERPRINT"),
    ")"
);

/// The `edem-pipe` command line.
#[derive(Parser)]
#[command(
    name = "edem-pipe",
    version = VERSION,
    about = "EDEM fracture and rupture experiments as a cached pipeline"
)]
pub struct Cli {
    /// The verb.
    #[command(subcommand)]
    pub command: Command,
}

/// The verbs.
#[derive(Subcommand)]
pub enum Command {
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
        /// Stages run at the same time, 1 to 1024 (default: all cores; they share the rayon
        /// pool, so a stage that runs alone has every thread).
        #[arg(long, value_parser = count_1_to_1024)]
        jobs: Option<usize>,
        /// Threads of the shared rayon pool, 1 to 1024 (default: all cores).
        #[arg(long, value_parser = count_1_to_1024)]
        threads: Option<usize>,
        /// Cache directory (default: $EDEM_PIPE_CACHE, else .edem-pipe/ beside the pipeline).
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Print only the run table.
        #[arg(long)]
        quiet: bool,
        /// Where `results/<pipeline>/` goes (default: `results/` beside the project: the
        /// parent of the file's `pipelines/` folder, else the file's folder).
        #[arg(long)]
        results: Option<PathBuf>,
        /// Print the run as JSON (README, "JSON output") instead of the run table.
        #[arg(long)]
        json: bool,
        /// Where stages run: threads of this process, or jobs on a Slurm cluster that shares
        /// the cache directory (README, "Running on a Slurm cluster").
        #[arg(long, value_enum, default_value_t = ExecutorArg::Local)]
        executor: ExecutorArg,
        #[command(flatten)]
        slurm: SlurmArgs,
    },
    /// Makes one stage's object from the inputs a Slurm controller recorded (what a cluster
    /// job runs).
    #[command(hide = true)]
    ExecStage {
        /// The stage's cache key.
        key: String,
        /// The shared cache directory.
        #[arg(long)]
        cache: PathBuf,
        /// Threads of the stage's rayon pool, 1 to 1024.
        #[arg(long, default_value_t = 1, value_parser = count_1_to_1024)]
        threads: usize,
    },
    /// What would run and why, without running.
    Status {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Exit 1 if any stage would run (like `git diff --exit-code`).
        #[arg(long)]
        exit_code: bool,
        /// Print the status as JSON.
        #[arg(long)]
        json: bool,
    },
    /// The stages and what they need.
    Dag {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Graphviz dot instead of text.
        #[arg(long, conflicts_with = "json")]
        dot: bool,
        /// Print the graph as JSON.
        #[arg(long)]
        json: bool,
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
        /// Print the stage as JSON.
        #[arg(long)]
        json: bool,
    },
    /// The recorded runs of a pipeline on its cache, oldest first.
    Runs {
        /// The pipeline file.
        pipeline: PathBuf,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Print the runs as JSON.
        #[arg(long)]
        json: bool,
    },
    /// What changed between two recorded runs: parameters and figures, old -> new.
    Diff {
        /// The pipeline file.
        pipeline: PathBuf,
        /// The older run: an id from `runs`, or -N for the N-th last (default: the one before
        /// the last).
        #[arg(allow_hyphen_values = true)]
        run_a: Option<String>,
        /// The newer run (default: the last).
        #[arg(allow_hyphen_values = true)]
        run_b: Option<String>,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Print the differences as JSON.
        #[arg(long)]
        json: bool,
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
    /// What accuracy costs: each `collect` stage of a pipeline that ran is a case; every run's
    /// figures against the dt -> 0 reference, with its wall time, CPU time, peak memory, elements
    /// and steps, and the Pareto front (results/PIPELINE/accuracy.{parquet,md,png}).
    Accuracy {
        /// The pipeline file (run it first: nothing here runs a stage).
        pipeline: PathBuf,
        /// The figures to report, in headline order (default: vr_over_vp, arrest_x_m, cracks,
        /// energy_released_by_cracks_j).
        #[arg(long, value_delimiter = ',')]
        figures: Vec<String>,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
    },
    /// Redraws a stage's figures from the cache (runs nothing): all of them into its
    /// results folder's `figures/`, or one to a file.
    Plot {
        /// The pipeline file (run it first).
        pipeline: PathBuf,
        /// The stage (a matrix's name redraws every expansion).
        stage: String,
        /// The figure (`crack_map`, `rupture_front`, ...; default: every figure of the stage).
        #[arg(long)]
        what: Option<String>,
        /// Write the figure here instead, as PNG or SVG by the extension.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
    },
    /// Exports a stage's model from the cache for other tools (runs nothing).
    Export {
        /// What to export.
        #[command(subcommand)]
        what: ExportWhat,
    },
    /// Stability bound of a pipeline's stage (from the model it starts from, in the cache), or
    /// of the paper's section-6 fault model (Table 6.1) for a time step.
    Timestep {
        /// A pipeline file: give the bound of one of its stages.
        pipeline: Option<PathBuf>,
        /// The stage of the pipeline.
        stage: Option<String>,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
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

/// `--executor`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExecutorArg {
    /// Threads of this process (`--jobs` stages at a time).
    Local,
    /// `sbatch` jobs, job arrays for a matrix's stages.
    Slurm,
}

/// The options of `--executor slurm`.
#[derive(clap::Args)]
pub struct SlurmArgs {
    /// Slurm partition of the jobs (default: the cluster's default).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each job, in Slurm's form (`30`, `1:00:00`, `2-12:00:00`).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs of each job, and the threads of its stage, 1 to 1024.
    #[arg(long, value_parser = count_1_to_1024)]
    pub cpus_per_stage: Option<usize>,
    /// At most this many stages queued or running on the cluster at once, 1 to 1024 (default
    /// 100): a matrix's points that are ready together go as one job array of at most as
    /// many tasks, throttled to as many.
    #[arg(long, value_parser = count_1_to_1024)]
    pub max_jobs: Option<usize>,
}

/// What `export` writes.
#[derive(Subcommand)]
pub enum ExportWhat {
    /// VTK XML PolyData for ParaView: elements, pore springs and cracks per frame, and a .pvd
    /// time series (default folder: results/<pipeline>/vtk/<stage>/).
    Vtk {
        /// The pipeline file (run it first).
        pipeline: PathBuf,
        /// The stage.
        stage: String,
        /// Every Nth recorded frame.
        #[arg(long, default_value_t = 1)]
        every: usize,
        /// The folder to write into.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cache directory.
        #[arg(long)]
        cache: Option<PathBuf>,
    },
}

/// What `golden` does.
#[derive(Subcommand)]
pub enum GoldenAction {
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

/// The options of both `golden` actions.
#[derive(clap::Args)]
pub struct GoldenOptions {
    /// The folder of golden files.
    #[arg(long, default_value = "golden")]
    pub golden: PathBuf,
    /// Threads of the shared rayon pool, 1 to 1024 (default: all cores).
    #[arg(long, value_parser = count_1_to_1024)]
    pub threads: Option<usize>,
    /// Cache directory (default: $EDEM_PIPE_CACHE, else .edem-pipe/ beside the pipeline).
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `--integrator`.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorArg {
    /// Leapfrog.
    Verlet,
    /// The paper's scheme (2.3.3-2.3.5).
    Paper,
}

//! A stage's object: run the stage under its key's lock from the tables of the stages it
//! needs, write its tables (the `summary` made from its figures), documents and manifest into
//! a temporary directory, and commit it to the store; or read a finished one.

use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde_json::{Value, json};
use sha2::{Digest, Sha256};

use super::ProgressFn;
use super::diagnostics::write_diagnostic;
use super::pictures;
use super::running::{Beside, stages_running};
use crate::kernel::PoolShare;
use crate::pipeline::dag::Dag;
use crate::pipeline::fingerprint::{CODE_FINGERPRINT, KeyRecord, canonical};
use crate::pipeline::spec::Pipeline;
use crate::pipeline::store::Store;
use crate::stages::{StageInput, StageOutput};
use crate::tables::provenance::Provenance;
use crate::tables::{Table, content_hash, hex, read_parquet, write_parquet};

/// A finished object: the hash of its outputs and where it is.
pub struct Done {
    /// The sha256 of its files' names and hashes: what downstream keys cover.
    pub outputs: String,
    /// Its directory in the store.
    pub dir: PathBuf,
}

/// Why a stage's object was not made.
#[derive(Debug, thiserror::Error)]
pub enum StageFailure {
    /// The key's lock could not be taken.
    #[error("cache lock: {0}")]
    Lock(io::Error),
    /// The store could not be read (an upstream object, a temporary directory).
    #[error("reading the cache: {0}")]
    Read(io::Error),
    /// The stage itself failed: its message (and where its last good state is, if a guard
    /// stopped it).
    #[error("{0}")]
    Stage(String),
    /// Its tables, documents or manifest could not be written.
    #[error("writing its object: {0}")]
    Write(io::Error),
}

/// One stage to make.
pub struct Job<'a> {
    pub pipeline: &'a Pipeline,
    pub dag: &'a Dag,
    pub store: &'a Store,
    /// The stage's index.
    pub s: usize,
    pub key_record: &'a KeyRecord,
    pub key: &'a str,
    /// `--force` named it: made even if the store has it.
    pub forced: bool,
    /// Threads of the pool, for the manifest.
    pub threads: usize,
}

/// A stage's object, made now or found made by another run while this one waited.
pub struct Made {
    /// The object.
    pub done: Done,
    /// Its key figure.
    pub figure: String,
    /// Wall seconds it took.
    pub seconds: f64,
    /// Time steps per wall second, for a stage that integrates a model.
    pub steps_per_second: Option<f64>,
    /// Whether another run made it (this one waited for its lock, then found it).
    pub by_another_run: bool,
    /// When it was committed, Unix seconds (its manifest's end).
    pub ended_unix_s: Option<f64>,
}

/// Makes the object of a stage, or says what failed.
pub fn make_object(
    job: &Job,
    upstream: &[PathBuf],
    pool: &rayon::ThreadPool,
    log: &(dyn Fn(&str) + Sync),
    progress: ProgressFn,
) -> Result<Made, StageFailure> {
    let stage = &job.pipeline.stages[job.s];
    let store = job.store;
    let _lock = store
        .lock(job.key, || {
            log(&format!(
                "{:<16} waiting: another run is making this object",
                stage.name
            ))
        })
        .map_err(StageFailure::Lock)?;
    if store.has(job.key) && !job.forced {
        // Another run made it while we waited.
        let (done_object, figure) = cached_object(store, job.key).map_err(StageFailure::Read)?;
        return Ok(Made {
            done: done_object,
            figure,
            seconds: 0.0,
            steps_per_second: None,
            by_another_run: true,
            ended_unix_s: None,
        });
    }
    let mut upstream_tables: Vec<(String, Vec<Table>)> = Vec::new();
    for (&u, dir) in job.dag.upstream[job.s].iter().zip(upstream) {
        upstream_tables.push((
            job.pipeline.stages[u].name.clone(),
            load_tables(dir).map_err(StageFailure::Read)?,
        ));
    }
    // The stage's object is made in a temporary directory from the start: a run killed at any
    // point leaves at most a leftover there (removed by `gc`), never a partial object.
    let temp = store.temp_dir(job.key).map_err(StageFailure::Write)?;
    let started = SystemTime::now();
    let clock = Instant::now();
    let beside = Beside::start();
    let cpu_before = cpu_seconds();
    reset_peak_memory();
    let input = StageInput {
        params: &*stage.params,
        seed: job.key_record.seed.unwrap_or(0),
        upstream: upstream_tables
            .iter()
            .map(|(n, t)| (n.as_str(), t.as_slice()))
            .collect(),
        progress: &|tick| progress(&stage.name, Some(tick)),
        pool_share: PoolShare::counted(stages_running()),
    };
    let ran = pool.install(|| (stage.kind.run)(&input));
    // the stage's progress ends here, before its completion line
    progress(&stage.name, None);
    let output = match ran {
        Ok(o) => o,
        Err(e) => {
            let _ = fs::remove_dir_all(&temp);
            return Err(StageFailure::Stage(match &e.diagnostic {
                None => e.message,
                Some(tables) => {
                    let dir = store
                        .root()
                        .join("diagnostics")
                        .join(&job.pipeline.name)
                        .join(&stage.name);
                    write_diagnostic(&dir, &e.message, tables)
                }
            }));
        }
    };
    let timing = Timing {
        started,
        wall: clock.elapsed().as_secs_f64(),
        cpu: cpu_seconds().zip(cpu_before).map(|(a, b)| a - b),
        peak_memory: peak_memory(),
        alone: beside.alone(),
        steps: match output.figures.get("steps").map(|f| &f.value) {
            Some(crate::tables::summary::Value::Count(n)) => Some(*n as u64),
            _ => None,
        },
    };
    let key_figure = output.figures.key_line();
    let result = write_object(&temp, job, &output, &timing).and_then(|outputs| {
        let mut tables: Vec<Table> = output.tables.clone();
        tables.push(output.figures.table());
        let input = crate::stages::figures::Input {
            stage: &stage.name,
            tables: &tables,
            upstream: &upstream_tables,
            params: &stage.canonical,
        };
        let drawn = pictures::draw(&temp, stage.kind, &input)?;
        pictures::report(&stage.name, &drawn, log);
        let dir = store.commit(&temp, job.key)?;
        Ok(Done { outputs, dir })
    });
    match result {
        Ok(done) => Ok(Made {
            done,
            figure: key_figure,
            seconds: timing.wall,
            steps_per_second: timing.steps_per_second(),
            by_another_run: false,
            ended_unix_s: Some(unix_seconds(SystemTime::now())),
        }),
        Err(e) => {
            let _ = fs::remove_dir_all(&temp);
            Err(StageFailure::Write(e))
        }
    }
}

/// When a stage ran and what it took. Only the manifest and the run table hold these: they
/// differ from run to run, the tables never do.
struct Timing {
    started: SystemTime,
    wall: f64,
    cpu: Option<f64>,
    /// The process's peak resident memory while the stage ran, bytes (shared with any stage
    /// that ran beside it: `--jobs 1` gives a stage's own).
    peak_memory: Option<u64>,
    /// Whether no other stage ran in this process while it did ([`Beside`]).
    alone: bool,
    /// Time steps it took (its `steps` figure).
    steps: Option<u64>,
}

impl Timing {
    fn steps_per_second(&self) -> Option<f64> {
        self.steps
            .filter(|&n| n > 0 && self.wall > 0.0)
            .map(|n| n as f64 / self.wall)
    }
}

fn unix_seconds(t: SystemTime) -> f64 {
    t.duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// Writes the tables, the summary (from the figures), the documents and the manifest of a
/// stage into `dir`; returns the hash of its outputs.
fn write_object(
    dir: &Path,
    job: &Job,
    output: &StageOutput,
    timing: &Timing,
) -> io::Result<String> {
    let stage = &job.pipeline.stages[job.s];
    let provenance = Provenance {
        pipeline: job.pipeline.name.clone(),
        stage: stage.name.clone(),
        kind: stage.kind.name.to_string(),
        key: job.key.to_string(),
        seed: job.key_record.seed,
        code: job.key_record.code.clone(),
        params: canonical(&stage.canonical),
    };
    let mut files = serde_json::Map::new();
    let mut contents = serde_json::Map::new();
    let mut rows = serde_json::Map::new();
    let mut lines = Vec::new();
    let summary = output.figures.table();
    for table in output.tables.iter().chain([&summary]) {
        let name = format!("{}.parquet", table.name);
        // Downstream keys cover what the stage computed, not who made it: the provenance
        // (the key, the code fingerprint) changes with every rerun.
        let content = content_hash(table)?;
        let table = &provenance.apply(table);
        // The schema's provenance in the file's metadata too (sorted: deterministic bytes).
        let schema = table.batch.schema();
        let metadata: Vec<(&str, String)> = schema
            .metadata()
            .iter()
            .map(|(k, v)| (k.as_str(), v.clone()))
            .collect();
        let sha = write_parquet(&dir.join(&name), table, &metadata)?;
        lines.push(format!("{name}:{content}"));
        files.insert(name.clone(), json!(sha));
        contents.insert(name, json!(content));
        rows.insert(table.name.clone(), json!(table.batch.num_rows()));
    }
    for (name, text) in &output.documents {
        let path = dir.join(name);
        fs::write(&path, text)?;
        File::open(&path)?.sync_all()?;
        let sha = hex(&Sha256::digest(text.as_bytes()));
        lines.push(format!("{name}:{sha}"));
        files.insert(name.clone(), json!(sha));
    }
    lines.sort();
    let outputs = hex(&Sha256::digest(lines.join("\n").as_bytes()));
    let upstream: Vec<Value> = stage
        .needs
        .iter()
        .zip(&job.key_record.upstream)
        .map(|(n, h)| json!({"stage": n, "outputs_sha256": h}))
        .collect();
    let manifest = json!({
        "stage": stage.name,
        "kind": stage.kind.name,
        "key": job.key,
        "key_record": job.key_record.to_json(),
        "params": stage.canonical,
        "upstream": upstream,
        "code_fingerprint": CODE_FINGERPRINT,
        "crate_version": env!("CARGO_PKG_VERSION"),
        "started_unix_s": unix_seconds(timing.started),
        "ended_unix_s": unix_seconds(SystemTime::now()),
        "wall_seconds": timing.wall,
        "cpu_seconds": timing.cpu,
        "peak_memory_bytes": timing.peak_memory,
        "ran_alone": timing.alone,
        "steps": timing.steps,
        "steps_per_second": timing.steps_per_second(),
        "threads": job.threads,
        "rows": rows,
        "files_sha256": files,
        "content_sha256": contents,
        "outputs_sha256": outputs,
        "key_figure": output.figures.key_line(),
        "figures": output.figures.declarations(),
    });
    let text = serde_json::to_string_pretty(&manifest).map_err(io::Error::other)?;
    let path = dir.join("manifest.json");
    fs::write(&path, text)?;
    File::open(&path)?.sync_all()?;
    Ok(outputs)
}

/// A finished object of the store and its key figure, from its manifest.
pub fn cached_object(store: &Store, key: &str) -> io::Result<(Done, String)> {
    let dir = store.object_dir(key);
    let manifest = read_manifest(&dir)?;
    let text = |field: &str| manifest[field].as_str().unwrap_or_default().to_string();
    Ok((
        Done {
            outputs: text("outputs_sha256"),
            dir,
        },
        text("key_figure"),
    ))
}

/// The manifest of an object.
pub fn read_manifest(dir: &Path) -> io::Result<Value> {
    let text = fs::read_to_string(dir.join("manifest.json"))?;
    serde_json::from_str(&text).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))
}

/// The Parquet files of an object, by name.
pub fn table_files(dir: &Path) -> io::Result<Vec<String>> {
    let mut names: Vec<String> = fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".parquet"))
        .collect();
    names.sort();
    Ok(names)
}

/// Every table of an object.
pub fn load_tables(dir: &Path) -> io::Result<Vec<Table>> {
    table_files(dir)?
        .into_iter()
        .map(|n| {
            Ok(Table::new(
                n.trim_end_matches(".parquet"),
                read_parquet(&dir.join(&n))?,
            ))
        })
        .collect()
}

/// Resets the process's peak resident memory (Linux: `/proc/self/clear_refs`), where the
/// platform lets it.
fn reset_peak_memory() {
    let _ = fs::write("/proc/self/clear_refs", "5");
}

/// The process's peak resident memory since the last reset, bytes, where the platform tells.
fn peak_memory() -> Option<u64> {
    let status = fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// CPU seconds of this process (user + system), where the platform tells.
pub(crate) fn cpu_seconds() -> Option<f64> {
    let stat = fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

//! Running a pipeline: every stage in topological order, from the cache where its key is
//! there, otherwise run in a temporary directory and committed, saying why it ran.
//!
//! Stages whose upstream stages are all done run together, up to `jobs` at a time, sharing one
//! rayon pool of `threads` threads. A stage that fails writes nothing into the cache; the stages
//! after it are skipped.

use std::collections::BTreeMap;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use serde_json::{Value, json};

use super::dag::Dag;
use super::fingerprint::{CODE_FINGERPRINT, KeyRecord, derive_seed, dirty_reason};
use super::spec::Pipeline;
use super::store::Store;
use super::tables::{Table, hex, read_parquet, write_parquet};
use crate::stages::StageInput;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Run only these stages (and what they need); empty: all.
    pub only: Vec<String>,
    /// Rerun these stages even if cached.
    pub force: Vec<String>,
    /// Say what would run, run nothing.
    pub dry_run: bool,
    /// Stages at a time.
    pub jobs: usize,
    /// Threads of the shared rayon pool.
    pub threads: usize,
    /// Where `results/<pipeline>/<stage>` views are made (None: none).
    pub results: Option<PathBuf>,
}

/// What happened to a stage.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    /// Taken from the cache.
    Cached,
    /// Run now.
    Ran,
    /// Would run (dry run or status).
    WouldRun,
    /// Failed with this message.
    Failed(String),
    /// Not run because a stage it needs failed.
    Skipped,
}

/// One stage's line of the run table.
#[derive(Clone, Debug)]
pub struct StageReport {
    /// The stage.
    pub stage: String,
    /// What happened.
    pub status: Status,
    /// Why it ran or would run ("new", "params.beta 1.1 -> 1.05", ...).
    pub reason: String,
    /// Wall seconds it took.
    pub seconds: f64,
    /// Its key figure.
    pub key_figure: String,
    /// Its key.
    pub key: String,
}

/// Why a run stopped.
#[derive(Debug)]
pub enum RunError {
    /// The store could not be read or written.
    Io(io::Error),
}

impl From<io::Error> for RunError {
    fn from(e: io::Error) -> Self {
        RunError::Io(e)
    }
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Io(e) => write!(f, "cache: {e}"),
        }
    }
}

/// A planned stage after running: index, key record, key, reason, and the object or the error.
type Outcome = (
    usize,
    KeyRecord,
    String,
    String,
    Result<(Done, String, f64), String>,
);

struct Done {
    outputs: String,
    dir: PathBuf,
}

/// Receives (stage, done, total) as long stages advance.
pub type ProgressFn<'a> = &'a (dyn Fn(&str, u64, u64) + Sync);

/// Runs (or, with `dry_run`, plans) a pipeline. `log` receives one line per event, `progress`
/// the progress of long stages.
pub fn run(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    progress: ProgressFn,
) -> Result<Vec<StageReport>, RunError> {
    let selected = selection(pipeline, dag, &options.only);
    let last = store.last_run(&pipeline.name);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.max(1))
        .build()
        .map_err(io::Error::other)?;
    let n = pipeline.stages.len();
    let mut done: Vec<Option<Done>> = (0..n).map(|_| None).collect();
    let mut failed = vec![false; n];
    let mut reports: BTreeMap<usize, StageReport> = BTreeMap::new();
    let mut record = last.clone();
    let mut pending: Vec<usize> = dag.order.iter().copied().filter(|s| selected[*s]).collect();
    while !pending.is_empty() {
        // Stages whose upstream stages are settled, in run order, up to `jobs` of them.
        let ready: Vec<usize> = pending
            .iter()
            .copied()
            .filter(|&s| {
                dag.upstream[s]
                    .iter()
                    .all(|&u| done[u].is_some() || failed[u])
            })
            .take(options.jobs.max(1))
            .collect();
        pending.retain(|s| !ready.contains(s));
        let mut plans = Vec::new();
        for &s in &ready {
            let stage = &pipeline.stages[s];
            if dag.upstream[s].iter().any(|&u| failed[u]) {
                failed[s] = true;
                reports.insert(
                    s,
                    report(
                        stage.name.clone(),
                        Status::Skipped,
                        "a stage it needs failed",
                        "",
                    ),
                );
                continue;
            }
            let upstream: Vec<String> = dag.upstream[s]
                .iter()
                .map(|&u| done[u].as_ref().expect("settled").outputs.clone())
                .collect();
            let key_record = KeyRecord {
                kind: stage.kind.name.to_string(),
                kind_version: stage.kind.version,
                params: stage.params.clone(),
                upstream,
                seed: stage
                    .kind
                    .uses_seed
                    .then(|| derive_seed(pipeline.seed, &stage.name)),
                code: CODE_FINGERPRINT.to_string(),
            };
            let key = key_record.key();
            let forced = options.force.contains(&stage.name);
            let names: Vec<String> = stage.needs.clone();
            let reason = match last.get(&stage.name) {
                _ if forced => "forced".to_string(),
                Some(old) if old.get("key").and_then(Value::as_str) == Some(key.as_str()) => {
                    "cache object missing".to_string()
                }
                Some(old) => dirty_reason(
                    old.get("record").unwrap_or(&Value::Null),
                    &key_record.to_json(),
                    &names,
                ),
                None => "new".to_string(),
            };
            if store.has(&key) && !forced {
                let (done_object, figure) = cached_object(store, &key)?;
                log(&format!("{:<16} cached", stage.name));
                reports.insert(
                    s,
                    StageReport {
                        key: key.clone(),
                        ..report(stage.name.clone(), Status::Cached, "", &figure)
                    },
                );
                record.insert(
                    stage.name.clone(),
                    json!({"key": key, "record": key_record.to_json()}),
                );
                done[s] = Some(done_object);
                continue;
            }
            if options.dry_run {
                log(&format!("{:<16} would run: {reason}", stage.name));
                reports.insert(
                    s,
                    StageReport {
                        key: key.clone(),
                        ..report(stage.name.clone(), Status::WouldRun, &reason, "")
                    },
                );
                // Downstream keys cannot be known without this stage's outputs.
                done[s] = Some(Done {
                    outputs: format!("pending:{key}"),
                    dir: PathBuf::new(),
                });
                continue;
            }
            plans.push((s, key_record, key, reason));
        }
        // Run the planned stages, up to `jobs` at once.
        let results: Vec<Outcome> = std::thread::scope(|scope| {
            let handles: Vec<_> = plans
                .into_iter()
                .map(|(s, key_record, key, reason)| {
                    let pool = &pool;
                    let done = &done;
                    scope.spawn(move || {
                        let outcome = make_object(
                            pipeline,
                            dag,
                            store,
                            s,
                            &key_record,
                            &key,
                            done,
                            pool,
                            options,
                            log,
                            progress,
                        );
                        (s, key_record, key, reason, outcome)
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a stage thread panicked"))
                .collect()
        });
        for (s, key_record, key, reason, outcome) in results {
            let stage = &pipeline.stages[s];
            match outcome {
                Ok((d, figure, seconds)) => {
                    log(&format!(
                        "{:<16} ran ({reason}) in {seconds:.2} s: {figure}",
                        stage.name
                    ));
                    reports.insert(
                        s,
                        StageReport {
                            seconds,
                            key: key.clone(),
                            ..report(stage.name.clone(), Status::Ran, &reason, &figure)
                        },
                    );
                    record.insert(
                        stage.name.clone(),
                        json!({"key": key, "record": key_record.to_json()}),
                    );
                    done[s] = Some(d);
                }
                Err(message) => {
                    log(&format!("{:<16} FAILED: {message}", stage.name));
                    failed[s] = true;
                    reports.insert(
                        s,
                        report(stage.name.clone(), Status::Failed(message), &reason, ""),
                    );
                }
            }
        }
    }
    if !options.dry_run {
        store.record_run(&pipeline.name, &record)?;
        if let Some(results) = &options.results {
            link_results(results, pipeline, &done)?;
        }
    }
    Ok(dag.order.iter().filter_map(|s| reports.remove(s)).collect())
}

fn report(stage: String, status: Status, reason: &str, figure: &str) -> StageReport {
    StageReport {
        stage,
        status,
        reason: reason.to_string(),
        seconds: 0.0,
        key_figure: figure.to_string(),
        key: String::new(),
    }
}

/// Which stages to consider: all, or the `only` ones and everything they need.
fn selection(p: &Pipeline, dag: &Dag, only: &[String]) -> Vec<bool> {
    let n = p.stages.len();
    if only.is_empty() {
        return vec![true; n];
    }
    let mut selected = vec![false; n];
    for name in only {
        if let Some(s) = p.stages.iter().position(|t| &t.name == name) {
            for t in dag.ancestors_and_self(s) {
                selected[t] = true;
            }
        }
    }
    selected
}

#[allow(clippy::too_many_arguments)]
fn make_object(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    s: usize,
    key_record: &KeyRecord,
    key: &str,
    done: &[Option<Done>],
    pool: &rayon::ThreadPool,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    progress: ProgressFn,
) -> Result<(Done, String, f64), String> {
    let stage = &pipeline.stages[s];
    let _lock = store
        .lock(key, || {
            log(&format!(
                "{:<16} waiting: another run is making this object",
                stage.name
            ))
        })
        .map_err(|e| format!("cache lock: {e}"))?;
    let forced = options.force.contains(&stage.name);
    if store.has(key) && !forced {
        // Another run made it while we waited.
        let (done_object, figure) = cached_object(store, key).map_err(|e| e.to_string())?;
        return Ok((done_object, figure, 0.0));
    }
    let mut upstream_tables: Vec<(String, Vec<Table>)> = Vec::new();
    for &u in &dag.upstream[s] {
        let d = done[u].as_ref().expect("settled");
        upstream_tables.push((
            pipeline.stages[u].name.clone(),
            load_tables(&d.dir).map_err(|e| e.to_string())?,
        ));
    }
    // The stage's object is made in a temporary directory from the start: a run killed at any
    // point leaves at most a leftover there (removed by `gc`), never a partial object.
    let temp = store.temp_dir(key).map_err(|e| e.to_string())?;
    let started = SystemTime::now();
    let clock = Instant::now();
    let cpu_before = cpu_seconds();
    let input = StageInput {
        params: &stage.params,
        seed: key_record.seed.unwrap_or(0),
        upstream: upstream_tables
            .iter()
            .map(|(n, t)| (n.as_str(), t.as_slice()))
            .collect(),
        progress: &|done, total| progress(&stage.name, done, total),
    };
    let output = match pool.install(|| (stage.kind.run)(&input)) {
        Ok(o) => o,
        Err(e) => {
            let _ = fs::remove_dir_all(&temp);
            let Some(tables) = &e.diagnostic else {
                return Err(e.message);
            };
            let dir = store
                .root()
                .join("diagnostics")
                .join(&pipeline.name)
                .join(&stage.name);
            return Err(match write_diagnostic(&dir, &e.message, tables) {
                Ok(()) => format!(
                    "{} Its last good state is in {} (the state tables in Parquet, with \
                     diagnosis.txt); nothing was written to the cache.",
                    e.message,
                    dir.display()
                ),
                Err(io) => format!(
                    "{} (its last good state could not be written to {}: {io})",
                    e.message,
                    dir.display()
                ),
            });
        }
    };
    let wall = clock.elapsed().as_secs_f64();
    let cpu = cpu_seconds().zip(cpu_before).map(|(a, b)| a - b);
    let result = write_object(
        &temp,
        pipeline,
        s,
        key_record,
        key,
        &output,
        started,
        wall,
        cpu,
        options.threads,
    )
    .and_then(|outputs| {
        let dir = store.commit(&temp, key)?;
        Ok(Done { outputs, dir })
    });
    match result {
        Ok(d) => Ok((d, output.key_figure, wall)),
        Err(e) => {
            let _ = fs::remove_dir_all(&temp);
            Err(format!("writing its object: {e}"))
        }
    }
}

/// The diagnostic folder of a stage a guard stopped: its last good state and the diagnosis,
/// replacing what an earlier failure left there. Outside the object store: never a cache entry.
fn write_diagnostic(dir: &Path, message: &str, tables: &[Table]) -> io::Result<()> {
    if dir.exists() {
        fs::remove_dir_all(dir)?;
    }
    fs::create_dir_all(dir)?;
    for table in tables {
        write_parquet(&dir.join(format!("{}.parquet", table.name)), table, &[])?;
    }
    fs::write(dir.join("diagnosis.txt"), format!("{message}\n"))
}

#[allow(clippy::too_many_arguments)]
fn write_object(
    dir: &Path,
    pipeline: &Pipeline,
    s: usize,
    key_record: &KeyRecord,
    key: &str,
    output: &crate::stages::StageOutput,
    started: SystemTime,
    wall: f64,
    cpu: Option<f64>,
    threads: usize,
) -> io::Result<String> {
    let stage = &pipeline.stages[s];
    let params_text = super::fingerprint::canonical(&stage.params);
    let metadata = [
        ("edem_pipe.kind", stage.kind.name.to_string()),
        ("edem_pipe.params", params_text),
    ];
    let mut files = serde_json::Map::new();
    let mut rows = serde_json::Map::new();
    let mut lines = Vec::new();
    for table in &output.tables {
        let name = format!("{}.parquet", table.name);
        let sha = write_parquet(&dir.join(&name), table, &metadata)?;
        lines.push(format!("{name}:{sha}"));
        files.insert(name, json!(sha));
        rows.insert(table.name.clone(), json!(table.batch.num_rows()));
    }
    for (name, text) in &output.documents {
        let path = dir.join(name);
        fs::write(&path, text)?;
        File::open(&path)?.sync_all()?;
        use sha2::Digest;
        let sha = hex(&sha2::Sha256::digest(text.as_bytes()));
        lines.push(format!("{name}:{sha}"));
        files.insert(name.clone(), json!(sha));
    }
    lines.sort();
    use sha2::Digest;
    let outputs = hex(&sha2::Sha256::digest(lines.join("\n").as_bytes()));
    let manifest = json!({
        "stage": stage.name,
        "kind": stage.kind.name,
        "key": key,
        "key_record": key_record.to_json(),
        "params": stage.params,
        "upstream": stage.needs.iter().zip(&key_record.upstream).map(|(n, h)| json!({"stage": n, "outputs_sha256": h})).collect::<Vec<_>>(),
        "code_fingerprint": CODE_FINGERPRINT,
        "crate_version": env!("CARGO_PKG_VERSION"),
        "started_unix_s": started.duration_since(UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0),
        "ended_unix_s": SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0),
        "wall_seconds": wall,
        "cpu_seconds": cpu,
        "threads": threads,
        "rows": rows,
        "files_sha256": files,
        "outputs_sha256": outputs,
        "key_figure": output.key_figure,
    });
    let text = serde_json::to_string_pretty(&manifest).map_err(io::Error::other)?;
    let path = dir.join("manifest.json");
    fs::write(&path, text)?;
    File::open(&path)?.sync_all()?;
    Ok(outputs)
}

use std::fs::File;

/// A finished object of the store and its key figure, from its manifest.
fn cached_object(store: &Store, key: &str) -> io::Result<(Done, String)> {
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

/// What a run would do, stage by stage, without running or logging anything: the keys of
/// the stages that are cached (for `show` and `gc`).
pub fn plan(
    pipeline: &Pipeline,
    dag: &Dag,
    store: &Store,
    only: &[String],
) -> Result<Vec<StageReport>, RunError> {
    let options = RunOptions {
        only: only.to_vec(),
        force: vec![],
        dry_run: true,
        jobs: 1,
        threads: 1,
        results: None,
    };
    run(pipeline, dag, store, &options, &|_| {}, &|_, _, _| {})
}

/// The manifest of an object.
pub fn read_manifest(dir: &Path) -> io::Result<Value> {
    let text = fs::read_to_string(dir.join("manifest.json"))?;
    serde_json::from_str(&text).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))
}

/// Every table of an object.
pub fn load_tables(dir: &Path) -> io::Result<Vec<Table>> {
    let mut names: Vec<String> = fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".parquet"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|n| {
            Ok(Table::new(
                n.trim_end_matches(".parquet"),
                read_parquet(&dir.join(&n))?,
            ))
        })
        .collect()
}

/// `results/<pipeline>/<stage>` -> the stage's object (a symbolic link, replaced atomically).
fn link_results(results: &Path, p: &Pipeline, done: &[Option<Done>]) -> io::Result<()> {
    let base = results.join(&p.name);
    fs::create_dir_all(&base)?;
    for (s, d) in done.iter().enumerate() {
        let Some(d) = d else { continue };
        if d.dir.as_os_str().is_empty() {
            continue;
        }
        let target = fs::canonicalize(&d.dir)?;
        let link = base.join(&p.stages[s].name);
        if link.is_dir() && !link.is_symlink() {
            fs::remove_dir_all(&link)?;
        }
        link_atomically(&target, &link)?;
        // a stage's documents (a report's summary.md) at results/<pipeline>/<name>
        for entry in fs::read_dir(&target)? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "md")
                && let Some(name) = path.file_name()
            {
                link_atomically(&path, &base.join(name))?;
            }
        }
    }
    Ok(())
}

/// Makes `link` point at `target`, replacing what was there in one rename.
fn link_atomically(target: &Path, link: &Path) -> io::Result<()> {
    let name = link.file_name().unwrap_or_default().to_string_lossy();
    let temp = link.with_file_name(format!(".{name}.{}", std::process::id()));
    let _ = fs::remove_file(&temp);
    #[cfg(unix)]
    std::os::unix::fs::symlink(target, &temp)?;
    #[cfg(not(unix))]
    fs::write(&temp, target.to_string_lossy().as_bytes())?;
    fs::rename(&temp, link)
}

/// CPU seconds of this process (user + system), where the platform tells.
fn cpu_seconds() -> Option<f64> {
    let stat = fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

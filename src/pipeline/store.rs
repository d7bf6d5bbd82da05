//! The content-addressed store.
//!
//! Layout under the cache directory:
//! - `objects/ab/abcdef.../`: one finished object per key: its Parquet tables and
//!   `manifest.json`. An object appears only by a directory rename of a complete temporary
//!   directory, so a killed run never leaves a half-written object.
//! - `tmp/KEY.PID.N/`: objects being made; leftovers of killed runs, removed by `gc`.
//! - `locks/KEY.lock`: one lease per key (`lease.rs`: host, PID, expiry; no `flock`, which NFS
//!   and Lustre do not honour); a process holds it while it makes the object, so two runs on
//!   one cache never make the same object at once (the second waits, then finds it).
//! - `claims/KEY.lease`: a controller that sent the key to a cluster holds this lease while its
//!   job is queued or running, so another controller waits for that job instead of sending the
//!   key again.
//! - `tasks/KEY.json`: what a job needs to make the object of a key (`executor/task.rs`).
//! - `runs/PIPELINE.json`: each stage's key record of the last run, to explain the next rerun.
//! - `live/HOST.PID.N`: one file per run in progress, with a lease beside it (`.lease`) while it
//!   lives: its start time and the keys it has used so far. `gc` keeps those objects and every object made since the
//!   oldest live run started, so collecting garbage beside a run never takes what it uses.

use std::fs::{self, File};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use super::lease::{self, LEASE, Lease};

/// A cache directory.
#[derive(Clone, Debug)]
pub struct Store {
    root: PathBuf,
}

/// A held per-key lock (released on drop).
pub struct KeyLock {
    _lease: Lease,
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A run in progress, registered in the store (unregistered on drop).
pub struct LiveRun {
    file: File,
    path: PathBuf,
    _lease: Lease,
}

impl LiveRun {
    /// Records that the run uses the object of `key` (gc keeps it while the run lives).
    pub fn uses(&self, key: &str) {
        use std::io::Write as _;
        let _ = writeln!(&self.file, "{key}");
    }
}

impl Drop for LiveRun {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// What `gc` must keep for the runs in progress.
#[derive(Debug, Default)]
pub struct LiveUse {
    /// The oldest live run's start (None: no run is live).
    pub oldest_start: Option<SystemTime>,
    /// The keys the live runs use.
    pub keys: Vec<String>,
}

impl Store {
    /// The store at `root` (created on first write).
    pub fn new(root: impl Into<PathBuf>) -> Store {
        Store { root: root.into() }
    }

    /// The cache directory.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the object of `key` lives.
    pub fn object_dir(&self, key: &str) -> PathBuf {
        self.root
            .join("objects")
            .join(&key[..2.min(key.len())])
            .join(key)
    }

    /// Whether the object of `key` is complete in the store.
    pub fn has(&self, key: &str) -> bool {
        self.object_dir(key).join("manifest.json").is_file()
    }

    /// Takes the lock of `key`; calls `waiting` once if another process holds it.
    pub fn lock(&self, key: &str, waiting: impl FnOnce()) -> io::Result<KeyLock> {
        let path = self.lock_path(key);
        match Lease::take(&path, LEASE, waiting, || false)? {
            Some(lease) => Ok(KeyLock { _lease: lease }),
            None => Err(io::Error::other("the lock was not taken")),
        }
    }

    fn lock_path(&self, key: &str) -> PathBuf {
        self.root.join("locks").join(format!("{key}.lock"))
    }

    /// Whether a live process holds the lock of `key` (it is making the object).
    pub fn locked(&self, key: &str) -> bool {
        lease::held(&self.lock_path(key))
    }

    /// Claims `key` for a job this controller sends to a cluster; None if another live
    /// controller holds the claim.
    pub fn claim(&self, key: &str) -> io::Result<Option<Lease>> {
        Lease::try_take(&self.claim_path(key), LEASE)
    }

    /// Whether a live controller holds the claim of `key`.
    pub fn claimed(&self, key: &str) -> bool {
        lease::held(&self.claim_path(key))
    }

    fn claim_path(&self, key: &str) -> PathBuf {
        self.root.join("claims").join(format!("{key}.lease"))
    }

    /// A fresh temporary directory for making the object of `key`.
    pub fn temp_dir(&self, key: &str) -> io::Result<PathBuf> {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = self
            .root
            .join("tmp")
            .join(format!("{key}.{}.{n}", std::process::id()));
        fs::create_dir_all(&dir)?;
        Ok(dir)
    }

    /// Moves a complete temporary directory into place as the object of `key`. If the object
    /// exists already (made by another run), the temporary directory is removed instead.
    pub fn commit(&self, temp: &Path, key: &str) -> io::Result<PathBuf> {
        let target = self.object_dir(key);
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent)?;
        }
        sync_dir(temp)?;
        if target.exists() {
            fs::remove_dir_all(temp)?;
            return Ok(target);
        }
        match fs::rename(temp, &target) {
            Ok(()) => {}
            Err(_) if target.join("manifest.json").is_file() => fs::remove_dir_all(temp)?,
            Err(e) => return Err(e),
        }
        if let Some(parent) = target.parent() {
            sync_dir(parent)?;
        }
        Ok(target)
    }

    /// Reads the last run's record of a pipeline (stage name -> JSON).
    pub fn last_run(&self, pipeline: &str) -> serde_json::Map<String, serde_json::Value> {
        let path = self.root.join("runs").join(format!("{pipeline}.json"));
        fs::read_to_string(path)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v.as_object().cloned())
            .unwrap_or_default()
    }

    /// Records a pipeline's run (atomically: written aside, then renamed).
    pub fn record_run(
        &self,
        pipeline: &str,
        stages: &serde_json::Map<String, serde_json::Value>,
    ) -> io::Result<()> {
        let dir = self.root.join("runs");
        fs::create_dir_all(&dir)?;
        let temp = dir.join(format!(".{pipeline}.{}.json", std::process::id()));
        let text = serde_json::to_string_pretty(&serde_json::Value::Object(stages.clone()))
            .map_err(io::Error::other)?;
        fs::write(&temp, text)?;
        fs::rename(&temp, dir.join(format!("{pipeline}.json")))
    }

    /// Registers a run in progress: a file under `live/` with a lease beside it while it lives.
    pub fn register_run(&self) -> io::Result<LiveRun> {
        use std::io::Write as _;
        let dir = self.root.join("live");
        fs::create_dir_all(&dir)?;
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let name = format!("{}.{}.{n}", lease::host_name(), std::process::id());
        let path = dir.join(&name);
        let lease = Lease::try_take(&dir.join(format!("{name}.lease")), LEASE)?
            .ok_or_else(|| io::Error::other(format!("{name}: registered twice")))?;
        let file = File::options()
            .create(true)
            .truncate(true)
            .write(true)
            .open(&path)?;
        let start = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default();
        writeln!(&file, "{}", start.as_nanos())?;
        Ok(LiveRun {
            file,
            path,
            _lease: lease,
        })
    }

    /// The runs in progress: their oldest start and the keys they use. Files of runs that
    /// died (their lease ran out, or their process on this host is gone) are removed.
    pub fn live_use(&self) -> io::Result<LiveUse> {
        let mut out = LiveUse::default();
        let dir = self.root.join("live");
        if !dir.is_dir() {
            return Ok(out);
        }
        for entry in fs::read_dir(&dir)? {
            let path = entry?.path();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if name.starts_with('.') || name.ends_with(".lease") {
                continue;
            }
            if !lease::held(&dir.join(format!("{name}.lease"))) {
                let _ = fs::remove_file(&path);
                let _ = fs::remove_file(dir.join(format!("{name}.lease")));
                continue;
            }
            let text = fs::read_to_string(&path).unwrap_or_default();
            let mut lines = text.lines();
            let start = lines
                .next()
                .and_then(|l| l.trim().parse::<u128>().ok())
                .and_then(|n| u64::try_from(n / 1_000_000_000).ok())
                .map_or(UNIX_EPOCH, |s| UNIX_EPOCH + Duration::from_secs(s));
            out.oldest_start = Some(out.oldest_start.map_or(start, |o| o.min(start)));
            out.keys.extend(lines.map(|l| l.trim().to_string()));
        }
        Ok(out)
    }

    /// When the object of `key` was made (its manifest's modification time).
    pub fn made_at(&self, key: &str) -> Option<SystemTime> {
        fs::metadata(self.object_dir(key).join("manifest.json"))
            .and_then(|m| m.modified())
            .ok()
    }

    /// Every object key in the store.
    pub fn object_keys(&self) -> io::Result<Vec<String>> {
        let mut keys = Vec::new();
        let objects = self.root.join("objects");
        if !objects.is_dir() {
            return Ok(keys);
        }
        for prefix in fs::read_dir(objects)? {
            for entry in fs::read_dir(prefix?.path())? {
                keys.push(entry?.file_name().to_string_lossy().into_owned());
            }
        }
        keys.sort();
        Ok(keys)
    }

    /// Temporary directories no live run is using (its key's lock can be taken).
    pub fn stale_temps(&self) -> io::Result<Vec<PathBuf>> {
        let mut out = Vec::new();
        let tmp = self.root.join("tmp");
        if !tmp.is_dir() {
            return Ok(out);
        }
        for entry in fs::read_dir(tmp)? {
            let path = entry?.path();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let key = name.split('.').next().unwrap_or("");
            let in_use = self.locked(key);
            if !in_use {
                out.push(path);
            }
        }
        out.sort();
        Ok(out)
    }
}

fn sync_dir(dir: &Path) -> io::Result<()> {
    // Durable directory entries: fsync the directory (a no-op where the platform refuses).
    match File::open(dir) {
        Ok(f) => {
            let _ = f.sync_all();
            Ok(())
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_moves_a_complete_object_into_place_and_keeps_the_first() {
        let root = std::env::temp_dir().join(format!("edem-store-{}", std::process::id()));
        let store = Store::new(&root);
        let key = "ab12cd";
        assert!(!store.has(key));
        let t = store.temp_dir(key).unwrap();
        fs::write(t.join("manifest.json"), "{}").unwrap();
        let dir = store.commit(&t, key).unwrap();
        assert!(store.has(key) && !t.exists());
        let t2 = store.temp_dir(key).unwrap();
        fs::write(t2.join("manifest.json"), "{\"second\":1}").unwrap();
        assert_eq!(store.commit(&t2, key).unwrap(), dir);
        assert_eq!(fs::read_to_string(dir.join("manifest.json")).unwrap(), "{}");
        assert_eq!(store.object_keys().unwrap(), vec![key.to_string()]);
        fs::remove_dir_all(&root).unwrap();
    }
}

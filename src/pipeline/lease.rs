//! Leases: lock files that work on a shared filesystem (NFS, Lustre), where `flock` does not.
//!
//! A lease is a file that names its holder (host, PID, a random token) and the time it runs out.
//! It appears complete or not at all: written aside, then hard-linked into place, and a link
//! fails where the name exists (atomic on NFS too, which `O_EXCL` was not before NFSv3). While
//! the holder lives, one thread per process renews all its leases every third of the lease
//! time. A lease that ran out, or whose holder is a process of this host that is gone, is taken
//! over: renamed aside (only one taker's rename succeeds), checked to be the lease judged
//! expired, removed. Hosts' clocks must agree to well within the lease time (NTP does).

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, Weak};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde_json::json;

/// How long a lease lasts without renewal (the default of a store).
pub const LEASE: Duration = Duration::from_secs(60);

/// Who holds a lease, and until when.
#[derive(Clone, Debug, PartialEq)]
pub struct Holder {
    /// Its host name.
    pub host: String,
    /// Its process id on that host.
    pub pid: u32,
    /// Its token (distinct for every lease taken).
    pub token: String,
    /// When the lease runs out, Unix seconds.
    pub until_unix_s: f64,
}

impl Holder {
    /// Whether the lease still holds: not run out and, on this host, its process alive.
    pub fn live(&self) -> bool {
        if self.until_unix_s < now() {
            return false;
        }
        self.host != host_name() || Path::new(&format!("/proc/{}", self.pid)).exists()
    }
}

struct Inner {
    path: PathBuf,
    token: String,
    duration: Duration,
    lost: Mutex<bool>,
    renewed: Mutex<Instant>,
}

/// A held lease: renewed while it lives, removed on drop.
pub struct Lease {
    inner: Arc<Inner>,
}

impl Lease {
    /// Takes the lease at `path` if no one holds it (taking over one that ran out); None if
    /// someone does.
    pub fn try_take(path: &Path, duration: Duration) -> io::Result<Option<Lease>> {
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir)?;
        }
        for _ in 0..3 {
            let token = new_token();
            let aside = aside(path, &token);
            write_holder(&aside, &token, duration)?;
            let linked = fs::hard_link(&aside, path);
            let _ = fs::remove_file(&aside);
            match linked {
                Ok(()) => return Ok(Some(Lease::held(path, token, duration))),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(e),
            }
            match read_holder(path) {
                Some(h) if h.live() => return Ok(None),
                // being written by its taker (a link is complete, but a reader may see an
                // empty file on some filesystems): held unless the file is old
                None if young(path, duration) => return Ok(None),
                stale => take_over(path, stale.as_ref())?,
            }
        }
        Ok(None)
    }

    /// Takes the lease at `path`, waiting (polling with back-off) while someone holds it, or
    /// until `give_up` says to stop (then None). `waiting` is called once if it had to wait.
    pub fn take(
        path: &Path,
        duration: Duration,
        waiting: impl FnOnce(),
        mut give_up: impl FnMut() -> bool,
    ) -> io::Result<Option<Lease>> {
        let mut waiting = Some(waiting);
        let mut pause = Duration::from_millis(20);
        loop {
            if let Some(lease) = Lease::try_take(path, duration)? {
                return Ok(Some(lease));
            }
            if give_up() {
                return Ok(None);
            }
            if let Some(w) = waiting.take() {
                w();
            }
            std::thread::sleep(pause);
            pause = (pause * 3 / 2).min(Duration::from_secs(1));
        }
    }

    fn held(path: &Path, token: String, duration: Duration) -> Lease {
        let inner = Arc::new(Inner {
            path: path.to_path_buf(),
            token,
            duration,
            lost: Mutex::new(false),
            renewed: Mutex::new(Instant::now()),
        });
        heartbeat(&inner);
        Lease { inner }
    }

    /// Whether another process took the lease over (this one was stopped past its lease).
    pub fn lost(&self) -> bool {
        self.inner.lost.lock().map(|l| *l).unwrap_or(true)
    }
}

impl Drop for Lease {
    fn drop(&mut self) {
        // only our own lease: one taken over is someone else's now
        if read_holder(&self.inner.path).is_some_and(|h| h.token == self.inner.token) {
            let _ = fs::remove_file(&self.inner.path);
        }
    }
}

/// Who holds the lease at `path`, if it can be read.
pub fn read_holder(path: &Path) -> Option<Holder> {
    let text = fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(Holder {
        host: v["host"].as_str()?.to_string(),
        pid: u32::try_from(v["pid"].as_u64()?).ok()?,
        token: v["token"].as_str()?.to_string(),
        until_unix_s: v["until_unix_s"].as_f64()?,
    })
}

/// Whether the lease at `path` is held by a live holder (a file being written counts).
pub fn held(path: &Path) -> bool {
    match read_holder(path) {
        Some(h) => h.live(),
        None => path.exists() && young(path, LEASE),
    }
}

/// This host's name.
pub fn host_name() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".to_string())
}

fn now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

fn young(path: &Path, duration: Duration) -> bool {
    fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| SystemTime::now().duration_since(t).ok())
        .is_some_and(|age| age < duration)
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn new_token() -> String {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let text = format!("{}:{}:{nanos}:{n}", host_name(), std::process::id());
    crate::tables::hex(&<sha2::Sha256 as sha2::Digest>::digest(text.as_bytes()))[..16].to_string()
}

fn aside(path: &Path, token: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{token}"))
}

fn write_holder(path: &Path, token: &str, duration: Duration) -> io::Result<()> {
    let text = json!({
        "host": host_name(),
        "pid": std::process::id(),
        "token": token,
        "until_unix_s": now() + duration.as_secs_f64(),
    })
    .to_string();
    fs::write(path, text)
}

/// Removes a lease judged expired (`stale`: what was read, None: an unreadable old file),
/// unless another taker was first or its holder renewed it meanwhile.
fn take_over(path: &Path, stale: Option<&Holder>) -> io::Result<()> {
    let token = new_token();
    let moved = aside(path, &format!("expired.{token}"));
    match fs::rename(path, &moved) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    }
    let same = read_holder(&moved).as_ref() == stale;
    if !same {
        // not the lease judged expired (renewed, or a new taker's): put it back
        let _ = fs::hard_link(&moved, path);
    }
    fs::remove_file(&moved)
}

/// The process's leases, renewed by one thread.
static LEASES: Mutex<Vec<Weak<Inner>>> = Mutex::new(Vec::new());

fn heartbeat(inner: &Arc<Inner>) {
    let Ok(mut leases) = LEASES.lock() else {
        return;
    };
    let start = leases.is_empty();
    leases.push(Arc::downgrade(inner));
    if start {
        std::thread::spawn(renew_all);
    }
}

/// Renews every live lease of the process a third of the way through its time (looking ten
/// times a second, so that a short lease taken beside long ones is renewed in time); ends when
/// the process holds none.
fn renew_all() {
    loop {
        {
            let Ok(mut leases) = LEASES.lock() else {
                return;
            };
            leases.retain(|w| w.strong_count() > 0);
            if leases.is_empty() {
                return;
            }
            for inner in leases.iter().filter_map(Weak::upgrade) {
                let Ok(mut renewed) = inner.renewed.lock() else {
                    continue;
                };
                if renewed.elapsed() >= inner.duration / 3 {
                    renew(&inner);
                    *renewed = Instant::now();
                }
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn renew(inner: &Inner) {
    let ours = read_holder(&inner.path).is_some_and(|h| h.token == inner.token);
    if !ours {
        if let Ok(mut lost) = inner.lost.lock() {
            *lost = true;
        }
        return;
    }
    let fresh = aside(&inner.path, &format!("renew.{}", inner.token));
    if write_holder(&fresh, &inner.token, inner.duration).is_ok() {
        let _ = fs::rename(&fresh, &inner.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("edem-lease-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_lease_is_taken_once_renewed_and_released_on_drop() {
        let d = dir("once");
        let path = d.join("k.lock");
        let short = Duration::from_millis(300);
        let lease = Lease::try_take(&path, short).unwrap().expect("free");
        assert!(
            Lease::try_take(&path, short).unwrap().is_none(),
            "taken twice"
        );
        let holder = read_holder(&path).unwrap();
        assert_eq!(holder.pid, std::process::id());
        // renewed past its first term: still held
        std::thread::sleep(Duration::from_millis(700));
        assert!(held(&path) && !lease.lost());
        assert!(read_holder(&path).unwrap().until_unix_s > holder.until_unix_s);
        drop(lease);
        assert!(!path.exists());
        assert!(Lease::try_take(&path, short).unwrap().is_some());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_lease_that_ran_out_or_whose_process_is_gone_is_taken_over() {
        let d = dir("over");
        let path = d.join("k.lock");
        // run out: another host's, in the past
        let expired =
            json!({"host": "elsewhere", "pid": 1, "token": "t", "until_unix_s": now() - 1.0});
        fs::write(&path, expired.to_string()).unwrap();
        assert!(!held(&path));
        let lease = Lease::try_take(&path, LEASE).unwrap().expect("taken over");
        assert!(held(&path));
        drop(lease);
        // this host's, of a process that is gone (PIDs are below 2^22 on Linux)
        let gone = json!({"host": host_name(), "pid": 4_194_303u32 + 7, "token": "t", "until_unix_s": now() + 600.0});
        fs::write(&path, gone.to_string()).unwrap();
        assert!(Lease::try_take(&path, LEASE).unwrap().is_some());
        // another host's, still running: held
        let live =
            json!({"host": "elsewhere", "pid": 1, "token": "t", "until_unix_s": now() + 600.0});
        fs::write(&path, live.to_string()).unwrap();
        assert!(Lease::try_take(&path, LEASE).unwrap().is_none());
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_lease_taken_over_is_lost_to_its_old_holder_and_not_removed_by_it() {
        let d = dir("lost");
        let path = d.join("k.lock");
        let short = Duration::from_millis(300);
        let lease = Lease::try_take(&path, short).unwrap().unwrap();
        let other = json!({"host": "elsewhere", "pid": 1, "token": "theirs", "until_unix_s": now() + 600.0});
        fs::write(&path, other.to_string()).unwrap();
        std::thread::sleep(Duration::from_millis(400));
        assert!(lease.lost());
        drop(lease);
        assert_eq!(read_holder(&path).unwrap().token, "theirs");
        fs::remove_dir_all(&d).unwrap();
    }
}

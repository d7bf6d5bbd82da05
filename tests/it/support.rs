//! A temporary project and the `edem-pipe` binary, for pipeline and CLI tests. On a failed
//! expectation the helpers print the command, its output and the cache listing.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Once;
use std::sync::atomic::{AtomicU32, Ordering};

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A directory of this test process under the system's temporary directory,
/// `edem-test-{pid}-{name}`. The projects that statics hold (the shared runs) are never
/// dropped, so the first call also removes what test processes that have ended left there.
pub fn temp_dir(name: &str) -> PathBuf {
    remove_ended();
    std::env::temp_dir().join(format!("edem-test-{}-{name}", std::process::id()))
}

/// Removes every `edem-test-{pid}-...` whose process is gone (where the system says which
/// processes live: Linux's /proc; elsewhere nothing is removed).
fn remove_ended() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| remove_ended_in(&std::env::temp_dir()));
}

/// [`remove_ended`] in `dir`.
pub fn remove_ended_in(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let pid = name
            .to_str()
            .and_then(|n| n.strip_prefix("edem-test-"))
            .and_then(|rest| rest.split('-').next())
            .and_then(|p| p.parse::<u32>().ok());
        if let Some(pid) = pid
            && pid != std::process::id()
            && has_ended(pid)
        {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

fn has_ended(pid: u32) -> bool {
    cfg!(target_os = "linux") && !Path::new(&format!("/proc/{pid}")).exists()
}

pub struct Project {
    pub dir: PathBuf,
}

pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
    pub command: String,
}

impl Run {
    /// The status word of `stage` in the run table.
    pub fn status(&self, stage: &str) -> String {
        self.stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(stage))
            .and_then(|l| {
                let words: Vec<&str> = l.split_whitespace().collect();
                if words.get(1) == Some(&"would") {
                    Some("would run".to_string())
                } else {
                    words.get(1).map(|s| s.to_string())
                }
            })
            .unwrap_or_else(|| panic!("no line for stage '{stage}' in:\n{}", self.describe()))
    }

    pub fn describe(&self) -> String {
        format!(
            "$ {}\nexit {}\n--- stdout\n{}--- stderr\n{}",
            self.command, self.code, self.stdout, self.stderr
        )
    }
}

impl Project {
    pub fn new(name: &str) -> Project {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = temp_dir(&format!("{name}-{n}"));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("pipelines")).unwrap();
        Project { dir }
    }

    pub fn write(&self, relative: &str, text: &str) -> PathBuf {
        let path = self.dir.join(relative);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        path
    }

    pub fn command(&self, args: &[&str]) -> Command {
        let mut c = Command::new(env!("CARGO_BIN_EXE_edem-pipe"));
        c.args(args)
            .current_dir(&self.dir)
            .env_remove("EDEM_PIPE_CACHE");
        c
    }

    pub fn run(&self, args: &[&str]) -> Run {
        let out: Output = self.command(args).output().expect("the binary runs");
        Run {
            code: out.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
            command: format!("edem-pipe {}", args.join(" ")),
        }
    }

    /// Runs and expects exit code 0.
    pub fn ok(&self, args: &[&str]) -> Run {
        let r = self.run(args);
        assert_eq!(r.code, 0, "{}\n{}", r.describe(), self.listing());
        r
    }

    pub fn cache(&self) -> PathBuf {
        self.dir.join("pipelines/.edem-pipe")
    }

    /// Every object key in the cache.
    pub fn objects(&self) -> Vec<String> {
        let mut keys = Vec::new();
        let root = self.cache().join("objects");
        if let Ok(prefixes) = std::fs::read_dir(root) {
            for p in prefixes.flatten() {
                for o in std::fs::read_dir(p.path()).unwrap().flatten() {
                    keys.push(o.file_name().to_string_lossy().into_owned());
                }
            }
        }
        keys.sort();
        keys
    }

    pub fn temps(&self) -> Vec<PathBuf> {
        std::fs::read_dir(self.cache().join("tmp"))
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default()
    }

    pub fn listing(&self) -> String {
        fn walk(p: &Path, out: &mut String) {
            if let Ok(d) = std::fs::read_dir(p) {
                for e in d.flatten() {
                    out.push_str(&format!("{}\n", e.path().display()));
                    walk(&e.path(), out);
                }
            }
        }
        let mut s = String::from("--- files\n");
        walk(&self.dir, &mut s);
        s
    }
}

impl Drop for Project {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Copies a directory tree (a project's cache, for tests that start from another's run).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// pipelines/paper.yaml as committed.
pub const PAPER: &str = include_str!("../../pipelines/paper.yaml");

/// The cache of the shared paper run: kept in the target directory between test runs, so a
/// second `cargo test` with the same code takes the paper's three minutes of simulation from
/// it (the cache's keys cover the code fingerprint: any change to src/ recomputes everything).
/// `EDEM_TEST_FRESH=1` runs the paper pipeline afresh into a temporary cache instead.
pub fn paper_cache() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        if std::env::var_os("EDEM_TEST_FRESH").is_some() {
            temp_dir("paper-cache")
        } else {
            Path::new(env!("CARGO_TARGET_TMPDIR")).join("paper-cache")
        }
    })
    .clone()
}

/// One project with the whole paper pipeline run once, shared by every test that reads its
/// results (the golden check, the rupture and the crust experiments): in one test binary the
/// paper pipeline runs once, its two branches side by side (`--jobs 2`), into
/// [`paper_cache`]. Objects there that the paper pipeline no longer uses (older code, the
/// edited variants of earlier test runs) are removed first.
pub fn paper() -> &'static Project {
    static RUN: std::sync::OnceLock<Project> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let p = Project::new("paper");
        p.write("pipelines/paper.yaml", PAPER);
        let cache = paper_cache();
        let cache = cache.to_str().expect("a UTF-8 target directory");
        p.ok(&["gc", "pipelines/paper.yaml", "--cache", cache]);
        p.ok(&[
            "run",
            "pipelines/paper.yaml",
            "--jobs",
            "2",
            "--quiet",
            "--cache",
            cache,
        ]);
        p
    })
}

/// The summary table of stage `stage` of the shared paper run.
pub fn paper_summary(stage: &str) -> edem_pipe::tables::Table {
    let path = paper().dir.join(format!(
        "results/paper/{}/summary.parquet",
        stage_dir(stage)
    ));
    let batch = edem_pipe::tables::read_parquet(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    edem_pipe::tables::Table::new("summary", batch)
}

/// A project whose cache starts as a copy of the shared paper run's (for a test that edits the
/// paper pipeline and looks at what reruns).
pub fn from_paper(name: &str) -> Project {
    paper();
    let p = Project::new(name);
    copy_dir(&paper_cache(), &p.cache());
    p
}

/// The three-stage pipeline of the incremental tests.
pub const DEMO: &str = "\
pipeline: demo
seed: 7
materials:
  rock:
    preset: paper-table-6-1
stages:
  fault:
    kind: lattice
    material: rock
    rows: 5
    columns: 40
    radius: 2.5
  crust:
    kind: packing
    material: rock
    count: 300
    width: 100
    height: 50
  bonds:
    kind: bond
    needs: [fault]
    alpha: 1.1
";

/// A pipeline on the short fault (5 x 60 elements, 300 m) prepared as the paper's: lattice,
/// bonds, press, pre-shear and the critical beta; `stages` (indented two spaces) follow.
pub fn short_fault(pipeline: &str, stages: &str) -> String {
    format!(
        "\
pipeline: {pipeline}
seed: 3
defaults: {{dt: 1.0e-4}}
materials:
  rock: {{preset: paper-table-6-1, c_en: 2.0e6}}
stages:
  fault: {{kind: lattice, material: rock, rows: 5, columns: 60, radius: 2.5}}
  bonds: {{kind: bond, needs: fault}}
  press: {{kind: press, needs: bonds, displacement: -0.1, rate: 0.5, end_columns: follow}}
  shear: {{kind: preshear, needs: press, displacement: -4.0, rate: 5.0, end_columns: follow}}
  critical: {{kind: critical, needs: shear, apply: [beta], cohesion_otherwise: 5.0e9}}
{stages}"
    )
}

/// A stage's folder under `results/<pipeline>/`: its name, or for a matrix's expansion
/// `base[k=v,...]` the folders `base/k=v/...`.
pub fn stage_dir(stage: &str) -> String {
    match stage.split_once('[') {
        Some((base, rest)) => {
            let values = rest.trim_end_matches(']').replace(',', "/");
            format!("{base}/{values}")
        }
        None => stage.to_string(),
    }
}

/// Of three directories, only the one named for a process that has ended goes (Linux; pid
/// 4,000,000,000 is above any pid_max, so no process has it).
#[test]
#[cfg(target_os = "linux")]
fn the_directories_of_ended_test_processes_are_removed_and_no_others() {
    let root = temp_dir("sweep");
    let ours = root.join(format!("edem-test-{}-a", std::process::id()));
    let ended = root.join("edem-test-4000000000-b-3");
    let other = root.join("edem-other-4000000000");
    for d in [&ours, &ended, &other] {
        std::fs::create_dir_all(d.join("inside")).unwrap();
    }
    remove_ended_in(&root);
    assert!(ours.exists() && other.exists());
    assert!(!ended.exists());
    std::fs::remove_dir_all(&root).unwrap();
}

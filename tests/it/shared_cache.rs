//! A cache shared by several runs and pipelines: `gc` beside a live run keeps what the run
//! makes and uses; a stage another run made while this one waited says so; a fully cached
//! run writes nothing into the cache (so a read-only, published cache serves it); results go
//! beside the project, linked relatively, and one results name has one owner.

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant, SystemTime};

use crate::support::{DEMO, Project};

/// A lattice, then a packing that takes a few seconds.
fn slow() -> String {
    "pipeline: slow\nseed: 3\nmaterials:\n  rock: {preset: paper-table-4-2-2}\nstages:\n  fault: {kind: lattice, material: rock, rows: 3, columns: 10, radius: 2.5}\n  big: {kind: packing, material: rock, count: 400000, width: 10119.0, height: 5059.0}\n".to_string()
}

/// Starts `edem-pipe run` of the slow pipeline and waits until its packing is being made.
fn start_slow(p: &Project) -> Child {
    let mut child = p
        .command(&["run", "pipelines/slow.yaml"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while p.temps().is_empty() || p.objects().is_empty() {
        assert!(started.elapsed() < Duration::from_secs(60), "never started");
        assert!(child.try_wait().unwrap().is_none(), "ended too soon");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

fn output(child: Child) -> (bool, String) {
    let o = child.wait_with_output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    (o.status.success(), text)
}

#[test]
fn gc_beside_a_live_run_keeps_what_it_made_and_the_run_finishes() {
    let p = Project::new("gc-live");
    p.write("pipelines/slow.yaml", &slow());
    p.write("pipelines/demo.yaml", DEMO);
    let run = start_slow(&p);
    let lattice = p.objects();
    assert_eq!(lattice.len(), 1);
    // demo.yaml references none of slow's objects: before, gc removed the lattice the live
    // run had just made, and the run failed with a bare ENOENT when it linked its results
    let gc = p.ok(&[
        "gc",
        "pipelines/demo.yaml",
        "--cache",
        "pipelines/.edem-pipe",
    ]);
    assert!(
        gc.stdout.contains("removed 0 objects") && gc.stdout.contains("for runs in progress"),
        "{}",
        gc.describe()
    );
    let (ok, text) = output(run);
    assert!(ok, "{text}");
    assert_eq!(p.objects().len(), 2, "{}", p.listing());
    // once the run is over, the same gc removes both
    let gc = p.ok(&["gc", "pipelines/demo.yaml"]);
    assert!(gc.stdout.contains("removed 2 objects"), "{}", gc.describe());
}

#[test]
fn a_stage_another_run_made_while_this_one_waited_is_cached_by_another_run() {
    let p = Project::new("by-another");
    p.write("pipelines/slow.yaml", &slow());
    let first = start_slow(&p);
    let second = p.run(&["run", "pipelines/slow.yaml"]);
    let (ok, text) = output(first);
    assert!(ok, "{text}");
    assert_eq!(second.code, 0, "{}", second.describe());
    assert!(
        second
            .stderr
            .contains("big              waiting: another run is making this object"),
        "{}",
        second.describe()
    );
    assert_eq!(second.status("big"), "cached");
    let row = second
        .stdout
        .lines()
        .find(|l| l.starts_with("big "))
        .unwrap();
    assert!(row.ends_with("(by another run)"), "{row}");
    assert!(!second.stdout.contains("ran "), "{}", second.describe());
}

/// Every path under `root` with its size and modification time.
fn tree(root: &Path) -> Vec<(PathBuf, u64, SystemTime)> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        out.push((
            dir.clone(),
            0,
            std::fs::metadata(&dir).unwrap().modified().unwrap(),
        ));
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let m = std::fs::symlink_metadata(e.path()).unwrap();
            if m.is_dir() {
                stack.push(e.path());
            } else {
                out.push((e.path(), m.len(), m.modified().unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// Whether writes under `dir` fail (false for root, whom permissions do not stop).
fn writes_fail(dir: &Path) -> bool {
    std::fs::write(dir.join(".probe"), "x").is_err()
}

#[test]
fn a_fully_cached_run_writes_nothing_into_the_cache_and_a_read_only_cache_serves_it() {
    let p = Project::new("read-only");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    let before = tree(&p.cache());
    std::thread::sleep(Duration::from_millis(20));
    let again = p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(again.stdout.lines().skip(1).all(|l| l.contains(" cached ")));
    assert_eq!(
        before,
        tree(&p.cache()),
        "a cached run wrote into the cache"
    );
    // a cache nobody may write: made read-only where permissions apply
    let set_mode = |mode: u32| {
        use std::os::unix::fs::PermissionsExt;
        for (path, _, _) in tree(&p.cache()) {
            let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(mode));
        }
    };
    set_mode(0o555);
    if writes_fail(&p.cache()) {
        std::fs::remove_dir_all(p.dir.join("results")).unwrap();
        let r = p.ok(&["run", "pipelines/demo.yaml"]);
        assert!(r.stdout.lines().skip(1).all(|l| l.contains(" cached ")));
        assert!(
            p.dir
                .join("results/demo/bonds/pore_springs.parquet")
                .is_file()
        );
    }
    set_mode(0o755);
    let _ = std::fs::remove_file(p.cache().join(".probe"));
}

#[test]
fn results_go_beside_the_project_linked_relatively_and_one_name_has_one_owner() {
    let p = Project::new("results-place");
    p.write("pipelines/demo.yaml", DEMO);
    let file = p.dir.join("pipelines/demo.yaml");
    // started elsewhere: results still go beside the project, not under the current folder
    let elsewhere = Project::new("elsewhere");
    let r = elsewhere.run(&["run", file.to_str().unwrap(), "--quiet"]);
    assert_eq!(r.code, 0, "{}", r.describe());
    assert!(!elsewhere.dir.join("results").exists());
    let link = p.dir.join("results/demo/bonds");
    let target = std::fs::read_link(&link).unwrap();
    assert!(target.is_relative(), "{}", target.display());
    assert!(target.starts_with("../../pipelines/.edem-pipe/objects"));
    // the project moved: its links still resolve
    let moved = p.dir.with_file_name(format!(
        "{}-moved",
        p.dir.file_name().unwrap().to_string_lossy()
    ));
    std::fs::rename(&p.dir, &moved).unwrap();
    assert!(
        moved
            .join("results/demo/bonds/pore_springs.parquet")
            .is_file()
    );
    std::fs::rename(&moved, &p.dir).unwrap();
    // a copy that keeps `pipeline: demo` would overwrite results/demo: refused, nothing run
    p.write("pipelines/copy.yaml", &DEMO.replace("rows: 5", "rows: 4"));
    let r = p.run(&["run", "pipelines/copy.yaml"]);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr
            .starts_with("error: pipelines/copy.yaml:1:1: field 'pipeline': ")
            && r.stderr
                .contains("results/demo belongs to pipelines/demo.yaml")
            && r.stderr.contains("--results DIR"),
        "{}",
        r.describe()
    );
    assert!(!r.stderr.contains("would run") && !r.stderr.contains("ran ("));
    // with its own results folder it runs
    p.ok(&["run", "pipelines/copy.yaml", "--results", "copy-results"]);
    assert!(p.dir.join("copy-results/demo/bonds").exists());
    // the owner gone, its name may be taken over
    std::fs::remove_file(&file).unwrap();
    p.ok(&["run", "pipelines/copy.yaml"]);
}

#[test]
fn a_fully_cached_rerun_rewrites_no_results_made_of_the_same_inputs() {
    let p = Project::new("results-stamp");
    p.write("pipelines/demo.yaml", DEMO);
    let dir = p.dir.join("results/demo");
    let report = || std::fs::read_to_string(dir.join("report.md")).unwrap();
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(report().contains("ran (new)"), "{}", report());
    // the first cached run writes the page of a cached run
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(!report().contains("ran (new)"), "{}", report());
    // the next finds the same inputs and writes nothing
    std::fs::write(dir.join("report.md"), "left as it was").unwrap();
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert_eq!(report(), "left as it was");
    // a comment in the file (no stage changes) and a missing file are new inputs
    p.write("pipelines/demo.yaml", &format!("# a comment\n{DEMO}"));
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(report().contains("cached"), "{}", report());
    std::fs::write(dir.join("report.md"), "left as it was").unwrap();
    std::fs::remove_file(dir.join("figures.parquet")).unwrap();
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(report().contains("cached") && dir.join("figures.parquet").is_file());
    // so is a golden file beside the project
    std::fs::write(dir.join("report.md"), "left as it was").unwrap();
    p.write("golden/demo.yaml", "pipeline: demo\nfigures: {}\n");
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert!(report().contains("cached"), "{}", report());
}

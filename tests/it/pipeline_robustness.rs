//! A killed run loses nothing and corrupts nothing; two runs at once on one cache both finish
//! with the same, correct result; `gc` removes what no pipeline references.

use std::time::{Duration, Instant};

use crate::support::{DEMO, Project};

/// A packing large enough to take a second or more.
fn slow(count: usize) -> String {
    format!(
        "pipeline: slow\nseed: 3\nmaterials:\n  rock: {{preset: paper-table-4-2-2}}\nstages:\n  fault: {{kind: lattice, material: rock, rows: 3, columns: 10, radius: 2.5}}\n  big:\n    kind: packing\n    material: rock\n    count: {count}\n    width: {}\n    height: {}\n",
        (count as f64).sqrt() * 16.0,
        (count as f64).sqrt() * 8.0
    )
}

#[test]
fn a_run_killed_mid_stage_leaves_no_partial_object_and_the_next_run_completes() {
    let p = Project::new("kill");
    p.write("pipelines/slow.yaml", &slow(1_000_000));
    let mut child = p
        .command(&["run", "pipelines/slow.yaml", "--quiet"])
        .spawn()
        .unwrap();
    let started = Instant::now();
    // Wait until the big stage is being made (its temporary directory exists), then kill.
    while p.temps().is_empty() || p.objects().is_empty() {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the stage never started"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert_eq!(
        p.objects().len(),
        1,
        "only the finished lattice is an object:\n{}",
        p.listing()
    );
    assert_eq!(
        p.temps().len(),
        1,
        "the killed stage left its temporary directory"
    );
    let gc = p.ok(&["gc", "pipelines/slow.yaml"]);
    assert!(
        gc.stdout.contains("removed 0 objects and 1 temporaries"),
        "{}",
        gc.describe()
    );
    assert!(p.temps().is_empty());
    let r = p.ok(&["run", "pipelines/slow.yaml"]);
    assert_eq!(r.status("fault"), "cached");
    assert_eq!(r.status("big"), "ran");
    assert_eq!(p.objects().len(), 2);
}

#[test]
fn two_runs_at_once_on_one_cache_both_finish_with_the_same_result() {
    let p = Project::new("concurrent");
    p.write("pipelines/slow.yaml", &slow(150_000));
    let a = p
        .command(&["run", "pipelines/slow.yaml"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let b = p
        .command(&["run", "pipelines/slow.yaml"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let text = |o: &std::process::Output| {
        format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    };
    assert!(a.status.success(), "{}", text(&a));
    assert!(b.status.success(), "{}", text(&b));
    assert_eq!(
        p.objects().len(),
        2,
        "one object per stage:\n{}",
        p.listing()
    );
    assert!(p.temps().is_empty(), "no leftovers");
    // Whoever made it, the object is the one a fresh run in another cache makes.
    let fresh = p.ok(&["run", "pipelines/slow.yaml", "--cache", "fresh"]);
    assert_eq!(fresh.status("big"), "ran");
    let objects = |root: std::path::PathBuf| {
        let mut keys = Vec::new();
        for prefix in std::fs::read_dir(root.join("objects")).unwrap().flatten() {
            for o in std::fs::read_dir(prefix.path()).unwrap().flatten() {
                let bytes = std::fs::read(o.path().join("elements.parquet")).unwrap();
                keys.push((o.file_name(), bytes));
            }
        }
        keys.sort();
        keys
    };
    assert_eq!(objects(p.cache()), objects(p.dir.join("fresh")));
}

#[test]
fn gc_removes_objects_no_given_pipeline_references_and_keeps_the_rest() {
    let p = Project::new("gc");
    p.write("pipelines/demo.yaml", DEMO);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write(
        "pipelines/demo.yaml",
        &DEMO.replace("count: 300", "count: 310"),
    );
    p.ok(&["run", "pipelines/demo.yaml"]);
    assert_eq!(p.objects().len(), 4);
    let dry = p.ok(&["gc", "pipelines/demo.yaml", "--dry-run"]);
    assert!(
        dry.stdout.contains("would remove 1 objects"),
        "{}",
        dry.describe()
    );
    assert_eq!(p.objects().len(), 4);
    let r = p.ok(&["gc", "pipelines/demo.yaml"]);
    assert!(r.stdout.contains("removed 1 objects"), "{}", r.describe());
    assert_eq!(p.objects().len(), 3);
    let again = p.ok(&["run", "pipelines/demo.yaml"]);
    for stage in ["fault", "crust", "bonds"] {
        assert_eq!(again.status(stage), "cached");
    }
}

#[test]
fn dag_and_show_describe_the_pipeline_and_a_cached_stage() {
    let p = Project::new("show");
    p.write("pipelines/demo.yaml", DEMO);
    let dag = p.ok(&["dag", "pipelines/demo.yaml"]);
    assert_eq!(
        dag.stdout,
        "fault (lattice)\ncrust (packing)\nbonds (bond) <- fault\n"
    );
    let dot = p.ok(&["dag", "pipelines/demo.yaml", "--dot"]);
    assert!(
        dot.stdout.contains("\"fault\" -> \"bonds\";"),
        "{}",
        dot.describe()
    );
    let not_yet = p.run(&["show", "pipelines/demo.yaml", "bonds"]);
    assert_eq!(not_yet.code, 1, "{}", not_yet.describe());
    p.ok(&["run", "pipelines/demo.yaml"]);
    let show = p.ok(&["show", "pipelines/demo.yaml", "bonds"]);
    for fragment in [
        "stage bonds (bond)",
        "table pore_springs (",
        "  rest_length          Float64",
        "figures:",
        "  pore_springs ",
        "pore springs set (2.4.1)",
        "\"wall_seconds\"",
        "\"files_sha256\"",
    ] {
        assert!(
            show.stdout.contains(fragment),
            "missing '{fragment}': {}",
            show.describe()
        );
    }
}

#[test]
fn a_failing_stage_exits_1_writes_no_object_and_skips_what_needs_it() {
    let p = Project::new("fail");
    // Random sequential addition jams near a covered fraction of 0.55: 0.85 cannot be placed.
    let text = "pipeline: fail\nseed: 1\nmaterials:\n  rock: {preset: paper-table-6-1}\nstages:\n  crust: {kind: packing, material: rock, count: 400, width: 100, height: 50, area_fraction: 0.86, loose_fraction: 0.85}\n  bonds: {kind: bond, needs: crust}\n  fault: {kind: lattice, material: rock, rows: 3, columns: 4, radius: 2.5}\n";
    p.write("pipelines/fail.yaml", text);
    let r = p.run(&["run", "pipelines/fail.yaml"]);
    assert_eq!(r.code, 1, "{}", r.describe());
    assert_eq!(r.status("crust"), "FAILED");
    assert!(
        r.stdout.contains("could not place disc"),
        "{}",
        r.describe()
    );
    assert_eq!(r.status("bonds"), "skipped");
    assert_eq!(r.status("fault"), "ran", "independent stages still run");
    assert_eq!(
        p.objects().len(),
        1,
        "only the lattice is cached:\n{}",
        p.listing()
    );
    assert!(
        p.temps().is_empty(),
        "the failed stage removed its temporary directory"
    );
}

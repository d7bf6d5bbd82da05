//! `run --executor slurm` against a real single-node Slurm (`.ci/slurm.sh`, started by
//! `.ci/run`): a sweep's results equal a local run's bit for bit; a failing point fails alone
//! and its dependants are skipped; a rerun after the fix sends only the missing points; a
//! hundred points finish with every one cached; a second controller on the store waits for
//! the first one's jobs instead of sending them again; Ctrl-C cancels the jobs and a rerun
//! finishes. Each test says why and returns where Slurm is not there.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::support::{Project, Run};

/// Whether a Slurm controller answers here; says why not (and fails where
/// `EDEM_REQUIRE_SLURM` says it must, as `.ci/run` does).
fn slurm_here() -> bool {
    let here = slurm_answers();
    assert!(
        here || std::env::var_os("EDEM_REQUIRE_SLURM").is_none(),
        "EDEM_REQUIRE_SLURM is set and no Slurm answers"
    );
    here
}

fn slurm_answers() -> bool {
    let answer = Command::new("sinfo")
        .args(["--noheader", "--format=%t"])
        .output();
    match answer {
        Ok(o) if o.status.success() && !o.stdout.is_empty() => true,
        Ok(o) => {
            eprintln!(
                "skipped: sinfo does not answer ({}); .ci/run starts a local Slurm with \
                 .ci/slurm.sh",
                String::from_utf8_lossy(&o.stderr).trim()
            );
            false
        }
        Err(e) => {
            eprintln!("skipped: no Slurm here (sinfo: {e}); .ci/run installs and starts one");
            false
        }
    }
}

fn sweep(displacements: &str) -> String {
    format!(
        "pipeline: sweep\nseed: 1\ndefaults: {{dt: 5.0e-5}}\nmaterials:\n  rock: {{preset: paper-table-6-1}}\n\
         stages:\n  fault: {{kind: lattice, material: rock, rows: 5, columns: 30, radius: 2.5, spacing: 5.0}}\n  \
         bonds: {{kind: bond, needs: fault, alpha: 1.1}}\n  \
         press:\n    kind: press\n    needs: bonds\n    rate: 1.0e4\n    \
         rest: {{damping: 50.0, speed: 4.0e-3, min_time: 0.05, max_time: 5.0}}\n    \
         matrix:\n      displacement: [{displacements}]\n  \
         all: {{kind: collect, needs: press}}\n"
    )
}

/// Each object's table and document hashes, by stage name.
fn files_by_stage(cache: &Path) -> BTreeMap<String, Value> {
    let mut out = BTreeMap::new();
    for prefix in fs::read_dir(cache.join("objects")).unwrap().flatten() {
        for object in fs::read_dir(prefix.path()).unwrap().flatten() {
            let text = fs::read_to_string(object.path().join("manifest.json")).unwrap();
            let m: Value = serde_json::from_str(&text).unwrap();
            out.insert(
                m["stage"].as_str().unwrap().to_string(),
                m["files_sha256"].clone(),
            );
        }
    }
    out
}

fn on_slurm(p: &Project, extra: &[&str]) -> Run {
    let mut args = vec!["run", "pipelines/sweep.yaml", "--executor", "slurm"];
    args.extend_from_slice(extra);
    p.run(&args)
}

fn sent_lines(r: &Run) -> Vec<String> {
    r.stderr
        .lines()
        .filter(|l| l.contains(" sent "))
        .map(String::from)
        .collect()
}

#[test]
fn a_sweep_on_slurm_equals_a_local_run_a_failing_point_fails_alone_and_a_rerun_sends_only_the_missing()
 {
    if !slurm_here() {
        return;
    }
    let text = sweep("-0.01, -0.02, -140.0");
    let local = Project::new("slurm-local");
    local.write("pipelines/sweep.yaml", &text);
    assert_eq!(local.run(&["run", "pipelines/sweep.yaml"]).code, 1);

    let p = Project::new("slurm-sweep");
    p.write("pipelines/sweep.yaml", &text);
    let r = on_slurm(&p, &["--max-jobs", "2"]);
    assert_eq!(r.code, 1, "{}", r.describe());
    for (stage, status) in [
        ("fault", "ran"),
        ("bonds", "ran"),
        ("press[displacement=-0.01]", "ran"),
        ("press[displacement=-0.02]", "ran"),
        ("press[displacement=-140.0]", "FAILED"),
        ("all", "skipped"),
    ] {
        assert_eq!(r.status(stage), status, "{stage}\n{}", r.describe());
    }
    // the failure names the job, its exit code and the end of its log
    let failed = r
        .stdout
        .lines()
        .find(|l| l.starts_with("press[displacement=-140.0]"))
        .unwrap();
    assert!(
        failed.contains("ended FAILED with exit code 1"),
        "{}",
        r.describe()
    );
    assert!(
        r.stdout.contains("its log, ") && r.stdout.contains("guard 'step displacement'"),
        "{}",
        r.describe()
    );
    // at most two out at once: two points as one array, the third when one of them ended
    let press: Vec<String> = sent_lines(&r)
        .into_iter()
        .filter(|l| l.starts_with("press"))
        .collect();
    assert_eq!(press.len(), 2, "{}", r.describe());
    assert!(
        press[0].contains("sent 2 stages as job array") && press[0].ends_with("(0-1%2)"),
        "{}",
        r.describe()
    );
    assert!(press[1].contains("sent as job"), "{}", r.describe());
    assert!(
        r.stderr.contains("slurm: 4 done, 1 failed"),
        "{}",
        r.describe()
    );
    // bit for bit what the local run made
    assert_eq!(files_by_stage(&p.cache()), files_by_stage(&local.cache()));

    // the point fixed: only it and the collect that needs it are sent
    p.write("pipelines/sweep.yaml", &sweep("-0.01, -0.02, -0.03"));
    let r = on_slurm(&p, &[]);
    assert_eq!(r.code, 0, "{}", r.describe());
    assert_eq!(r.status("press[displacement=-0.01]"), "cached");
    assert_eq!(r.status("press[displacement=-0.03]"), "ran");
    assert_eq!(r.status("all"), "ran");
    let sent = sent_lines(&r);
    assert_eq!(sent.len(), 2, "{}", r.describe());
    assert!(sent[0].starts_with("press") && sent[0].contains("sent as job"));
    assert!(sent[1].starts_with("all") && sent[1].contains("sent as job"));
}

#[test]
fn a_hundred_point_sweep_finishes_on_slurm_with_every_point_cached() {
    if !slurm_here() {
        return;
    }
    let alphas: Vec<String> = (0..100)
        .map(|i| format!("{:.3}", 1.05 + 0.004 * i as f64))
        .collect();
    let text = format!(
        "pipeline: sweep\nseed: 2\nmaterials:\n  rock: {{preset: paper-table-6-1}}\nstages:\n  \
         fault: {{kind: lattice, material: rock, rows: 4, columns: 10, radius: 2.5}}\n  \
         bonds:\n    kind: bond\n    needs: fault\n    matrix:\n      alpha: [{}]\n",
        alphas.join(", ")
    );
    let p = Project::new("slurm-hundred");
    p.write("pipelines/sweep.yaml", &text);
    let started = Instant::now();
    let r = on_slurm(&p, &["--max-jobs", "100"]);
    let wall = started.elapsed().as_secs_f64();
    assert_eq!(r.code, 0, "{}", r.describe());
    assert_eq!(p.objects().len(), 101, "{}", r.describe());
    let closing = r
        .stderr
        .lines()
        .find(|l| l.starts_with("slurm: 101 done, 0 failed"))
        .unwrap_or_else(|| panic!("no closing line:\n{}", r.describe()));
    // what the controller spent, for the record (README, "Running on a Slurm cluster")
    eprintln!("hundred points on the local Slurm in {wall:.1} s: {closing}");
    assert!(closing.contains("controller CPU"), "{closing}");
    // one array for the hundred
    assert!(
        sent_lines(&r)
            .iter()
            .any(|l| l.contains("sent 100 stages as job array")),
        "{}",
        r.describe()
    );
    let again = on_slurm(&p, &[]);
    assert_eq!(again.code, 0, "{}", again.describe());
    assert!(sent_lines(&again).is_empty(), "{}", again.describe());
    assert_eq!(
        again
            .stdout
            .lines()
            .filter(|l| l.contains(" cached "))
            .count(),
        101,
        "{}",
        again.describe()
    );
}

/// A packing of a few seconds per point.
fn slow(points: &str) -> String {
    format!(
        "pipeline: slow\nseed: 3\nmaterials:\n  rock: {{preset: paper-table-4-2-2}}\nstages:\n  \
         big:\n    kind: packing\n    material: rock\n    width: 20000.0\n    height: 10000.0\n    \
         matrix:\n      count: [{points}]\n"
    )
}

/// Waits until `squeue` lists a running job whose name is `name`.
fn wait_running(name: &str) {
    let started = Instant::now();
    loop {
        let o = Command::new("squeue")
            .args(["--noheader", "--format=%j|%T", "--name", name])
            .output()
            .unwrap();
        if String::from_utf8_lossy(&o.stdout).contains("RUNNING") {
            return;
        }
        assert!(started.elapsed() < Duration::from_secs(120), "never ran");
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn jobs_named(name: &str) -> usize {
    let o = Command::new("squeue")
        .args(["--noheader", "--format=%i", "--name", name])
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).lines().count()
}

#[test]
fn a_second_controller_waits_for_the_first_ones_jobs_and_ctrl_c_cancels_them() {
    if !slurm_here() {
        return;
    }
    let p = Project::new("slurm-two");
    // a name of its own, so that squeue finds this test's jobs only
    let text = slow("700000, 700001").replace("pipeline: slow", "pipeline: slow-two");
    p.write("pipelines/sweep.yaml", &text);
    let spawn = || {
        p.command(&["run", "pipelines/sweep.yaml", "--executor", "slurm"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let first = spawn();
    wait_running("edem:slow-two:big");
    let second = spawn();
    let (a, b) = (
        first.wait_with_output().unwrap(),
        second.wait_with_output().unwrap(),
    );
    let text_b =
        String::from_utf8_lossy(&b.stderr).into_owned() + &String::from_utf8_lossy(&b.stdout);
    assert!(a.status.success() && b.status.success(), "{text_b}");
    assert!(
        text_b.contains("another controller has sent it: waiting for its job")
            && !text_b.contains("sent as job")
            && !text_b.contains("as job array"),
        "{text_b}"
    );
    assert_eq!(
        text_b.matches("(by another run)").count(),
        4,
        "two log lines and two table rows:\n{text_b}"
    );
    assert_eq!(p.objects().len(), 2);

    // Ctrl-C on a controller cancels its jobs; the store stays valid and a rerun finishes
    let p = Project::new("slurm-ctrl-c");
    let text = slow("700002, 700003").replace("pipeline: slow", "pipeline: slow-int");
    p.write("pipelines/sweep.yaml", &text);
    let child = p
        .command(&["run", "pipelines/sweep.yaml", "--executor", "slurm"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_running("edem:slow-int:big");
    assert!(
        Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success()
    );
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(
        text.contains("slurm: cancelled") && text.contains("interrupted"),
        "{text}"
    );
    let started = Instant::now();
    while jobs_named("edem:slow-int:big") > 0 {
        assert!(started.elapsed() < Duration::from_secs(30), "jobs left");
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(p.objects().is_empty(), "{}", p.listing());
    let r = on_slurm(&p, &[]);
    assert_eq!(r.code, 0, "{}", r.describe());
    assert_eq!(p.objects().len(), 2);
}

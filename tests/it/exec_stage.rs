//! The hidden `edem-pipe exec-stage` that a cluster job runs: it makes exactly the object of
//! its key from the inputs the controller recorded, bit for bit as a local run makes it, and
//! refuses (exit 2, nothing made) a key without a record, recorded by other code, whose
//! upstream objects are missing, or whose inputs make another key. And the flags of
//! `--executor slurm`, checked before any work; its dry run prints the sbatch lines.

use std::fs;
use std::path::Path;

use serde_json::{Value, json};

use crate::support::Project;

const TWO: &str = "\
pipeline: two
seed: 5
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 2.5}
  bonds: {kind: bond, needs: fault}
";

fn code_fingerprint(p: &Project) -> String {
    let v = p.ok(&["--version"]).stdout;
    v.split("code fingerprint ")
        .nth(1)
        .and_then(|t| t.split(')').next())
        .expect("the version names the code fingerprint")
        .to_string()
}

/// The key `status` gives a stage (known once what it needs is cached).
fn key_of(p: &Project, stage: &str) -> String {
    let r = p.ok(&["status", "pipelines/two.yaml", "--json"]);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    v["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["stage"] == stage)
        .and_then(|s| s["key"].as_str())
        .unwrap_or_else(|| panic!("no key for {stage}: {}", r.stdout))
        .to_string()
}

fn write_record(p: &Project, key: &str, code: &str, upstream: &[&str]) {
    let record = json!({
        "key": key,
        "pipeline": "two",
        "pipeline_file": "pipelines/two.yaml",
        "pipeline_text": TWO,
        "stage": "bonds",
        "upstream_keys": upstream,
        "code_fingerprint": code,
        "forced": false,
    });
    p.write(
        &format!("pipelines/.edem-pipe/tasks/{key}.json"),
        &record.to_string(),
    );
}

fn exec(p: &Project, key: &str) -> crate::support::Run {
    let cache = p.cache();
    p.run(&["exec-stage", "--cache", cache.to_str().unwrap(), key])
}

fn files(dir: &Path) -> Value {
    let m: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    m["files_sha256"].clone()
}

#[test]
fn exec_stage_makes_the_recorded_object_bit_for_bit_and_refuses_what_it_cannot_trust() {
    let p = Project::new("exec-stage");
    p.write("pipelines/two.yaml", TWO);
    p.ok(&["run", "pipelines/two.yaml", "--only", "fault"]);
    let fault = key_of(&p, "fault");
    let bonds = key_of(&p, "bonds");
    let code = code_fingerprint(&p);

    // no record
    let r = exec(&p, &bonds);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(r.stderr.contains("no recorded inputs"), "{}", r.describe());
    // recorded by other code
    write_record(&p, &bonds, "0123456789abcdef", &[&fault]);
    let r = exec(&p, &bonds);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr.contains("recorded by code 0123456789abcdef")
            && r.stderr.contains(&format!("this binary is code {code}")),
        "{}",
        r.describe()
    );
    // an upstream object the cache does not hold
    let missing = "ab".repeat(32);
    write_record(&p, &bonds, &code, &[&missing]);
    let r = exec(&p, &bonds);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr.contains("needs the object of 'fault'") && r.stderr.contains(&missing),
        "{}",
        r.describe()
    );
    // inputs that make another key
    let other = "cd".repeat(32);
    write_record(&p, &other, &code, &[&fault]);
    let r = exec(&p, &other);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr
            .contains(&format!("its recorded inputs make key {bonds}")),
        "{}",
        r.describe()
    );
    assert_eq!(
        p.objects(),
        vec![fault.clone()],
        "nothing made by a refusal"
    );

    // the right record: the object a local run makes, bit for bit
    write_record(&p, &bonds, &code, &[&fault]);
    let r = exec(&p, &bonds);
    assert_eq!(r.code, 0, "{}", r.describe());
    assert!(r.stdout.contains("made in"), "{}", r.describe());
    let remote = files(&p.cache().join("objects").join(&bonds[..2]).join(&bonds));
    let local = Project::new("exec-stage-local");
    local.write("pipelines/two.yaml", TWO);
    local.ok(&["run", "pipelines/two.yaml"]);
    assert_eq!(
        files(&local.cache().join("objects").join(&bonds[..2]).join(&bonds)),
        remote
    );
    // and the controller's next run finds it
    let r = p.ok(&["run", "pipelines/two.yaml"]);
    assert_eq!(r.status("bonds"), "cached", "{}", r.describe());
}

#[test]
fn slurm_flags_are_checked_before_any_work_and_a_dry_run_prints_the_sbatch_lines() {
    let p = Project::new("slurm-flags");
    p.write("pipelines/two.yaml", TWO);
    let r = p.run(&["run", "pipelines/two.yaml", "--partition", "debug"]);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr.contains("--partition is for --executor slurm"),
        "{}",
        r.describe()
    );
    let r = p.run(&[
        "run",
        "pipelines/two.yaml",
        "--executor",
        "slurm",
        "--time",
        "1h",
    ]);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr.contains("'1h' is not a Slurm time limit"),
        "{}",
        r.describe()
    );
    // without sbatch on PATH a real run is refused, before anything is written
    let r = p
        .command(&["run", "pipelines/two.yaml", "--executor", "slurm"])
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("sbatch is not there"));
    assert!(!p.cache().exists(), "{}", p.listing());

    let r = p.ok(&[
        "run",
        "pipelines/two.yaml",
        "--executor",
        "slurm",
        "--dry-run",
        "--partition",
        "long",
        "--time",
        "2:00:00",
        "--cpus-per-stage",
        "4",
    ]);
    let lines: Vec<&str> = r
        .stdout
        .lines()
        .filter(|l| l.starts_with("sbatch") || l.starts_with('#'))
        .collect();
    assert_eq!(lines.len(), 5, "{}", r.describe());
    assert_eq!(
        lines[0],
        "# --executor slurm would send, in 2 waves (each when the objects it needs exist):"
    );
    assert_eq!(lines[1], "# wave 1");
    assert!(
        lines[2]
            .starts_with("sbatch --parsable --job-name=edem:two:fault --cpus-per-task=4 --output=")
            && lines[2].contains("--partition=long --time=2:00:00")
            && lines[2].ends_with("# fault"),
        "{}",
        lines[2]
    );
    assert_eq!(lines[3], "# wave 2");
    assert!(lines[4].ends_with("# bonds"), "{}", lines[4]);
    assert!(
        !p.cache().join("objects").exists(),
        "a dry run makes nothing"
    );
}

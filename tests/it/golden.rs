//! The golden comparison: `edem-pipe golden check` passes on the paper pipeline as committed,
//! fails with a readable table when a parameter moves a pinned figure (and only there), and
//! the deterministic stages' hashes are the same on one thread as on all of them.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::support::{PAPER, Project, Run, from_paper, paper, paper_cache, stage_dir};
use edem_pipe::pipeline::golden::check::golden_files;
use edem_pipe::pipeline::golden::file::Value;

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("golden")
}

/// `golden check` of the shared paper run against the committed golden files, with `extra`.
fn golden_check(p: &Project, extra: &[&str]) -> Run {
    let (dir, cache) = (golden_dir(), paper_cache());
    let mut args = vec![
        "golden",
        "check",
        "pipelines/paper.yaml",
        "--golden",
        dir.to_str().unwrap(),
        "--cache",
        cache.to_str().unwrap(),
    ];
    args.extend(extra);
    p.run(&args)
}

/// The paper pipeline (run once for all tests) checked once against the committed golden files.
fn checked() -> &'static (&'static Project, Run) {
    static RUN: OnceLock<(&'static Project, Run)> = OnceLock::new();
    RUN.get_or_init(|| {
        let p = paper();
        (p, golden_check(p, &[]))
    })
}

fn failing(r: &Run) -> Vec<String> {
    r.stdout
        .lines()
        .filter(|l| l.ends_with("FAIL") && !l.contains("figures in"))
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect()
}

#[test]
fn the_paper_pipeline_matches_its_golden_files() {
    let (_, r) = checked();
    assert_eq!(r.code, 0, "{}", r.describe());
    assert!(failing(r).is_empty(), "{}", r.describe());
    assert!(r.stdout.contains(" 0 FAIL"), "{}", r.describe());
}

#[test]
fn a_moved_random_barrier_fails_exactly_the_figure_it_moves() {
    let p = from_paper("golden-perturbed");
    let edited = PAPER.replacen(
        "barrier: {start: 750.0, random: [1.0, 1.5]}",
        "barrier: {start: 750.0, random: [1.0, 1.8]}",
        1,
    );
    assert_ne!(edited, PAPER);
    p.write("pipelines/paper.yaml", &edited);
    let dir = golden_dir();
    let r = p.run(&[
        "golden",
        "check",
        "pipelines/paper.yaml",
        "--golden",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 1, "{}", r.describe());
    assert_eq!(
        failing(&r),
        ["barrier-random[scale=strain].vr_over_vp"],
        "{}",
        r.describe()
    );
    // the table says by how much: golden, now, difference, tolerance
    let line = r
        .stdout
        .lines()
        .find(|l| l.starts_with("barrier-random[scale=strain].vr_over_vp"))
        .unwrap();
    assert!(line.contains('%') && line.ends_with("FAIL"), "{line}");
}

#[test]
fn deterministic_stage_hashes_are_the_same_on_one_thread() {
    let p = Project::new("golden-threads");
    p.write("pipelines/paper.yaml", PAPER);
    let stages = ["fault-bonds", "printed-bonds", "crust"];
    let mut args = vec!["run", "pipelines/paper.yaml", "--threads", "1", "--quiet"];
    for s in &stages {
        args.extend(["--only", s]);
    }
    p.ok(&args);
    let mut checked = 0;
    for (_, file) in golden_files(&golden_dir(), "paper").unwrap() {
        for f in file.figures.iter().filter(|f| f.figure == "outputs_sha256") {
            let manifest = p.dir.join(format!(
                "results/paper/{}/manifest.json",
                stage_dir(&f.stage)
            ));
            let m: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(manifest).unwrap()).unwrap();
            assert_eq!(
                Value::Text(m["outputs_sha256"].as_str().unwrap().into()),
                f.value,
                "{}",
                f.stage
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 5);
}

/// The stages of pipelines/paper.yaml, matrices expanded.
fn paper_stages() -> Vec<String> {
    let p = edem_pipe::pipeline::spec::parse("paper.yaml", PAPER).unwrap();
    p.stages.into_iter().map(|s| s.name).collect()
}

#[test]
fn every_golden_figure_names_a_stage_of_the_pipeline_and_gives_a_reason() {
    let files = golden_files(&golden_dir(), "paper").unwrap();
    assert_eq!(files.len(), 2);
    for (path, file) in files {
        for f in &file.figures {
            // a matrix's expansion is named `base[...]` by its values (the dag lists them)
            assert!(
                paper_stages().contains(&f.stage),
                "{}: no stage {}",
                path.display(),
                f.stage
            );
            assert!(
                !f.reason.trim().is_empty(),
                "{}: {}",
                path.display(),
                f.stage
            );
        }
    }
}

#[test]
fn golden_check_prints_its_comparison_as_json_and_the_run_its_figures_table() {
    let (p, text) = checked();
    let r = golden_check(p, &["--json"]);
    assert_eq!(r.code, 0, "{}", r.describe());
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["format"], "edem-pipe.golden/1");
    assert_eq!(j["fail"], 0);
    let figures = j["figures"].as_array().unwrap();
    let rows = text.stdout.lines().filter(|l| l.ends_with(" pass")).count();
    assert_eq!(
        figures.len(),
        rows,
        "the JSON and the table list the same figures"
    );
    let vr = figures
        .iter()
        .find(|f| f["stage"] == "standard" && f["figure"] == "rupture_velocity_m_per_s")
        .unwrap();
    assert!(vr["now"].as_f64().unwrap() > 1000.0 && vr["pass"] == true);
    // The run wrote every figure into one long table beside its stages.
    let figures =
        edem_pipe::tables::read_parquet(&p.dir.join("results/paper/figures.parquet")).unwrap();
    assert!(figures.num_rows() > 1000, "{}", figures.num_rows());
    let c = edem_pipe::tables::Columns(&figures);
    let (stages, names) = (c.strings("stage").unwrap(), c.strings("figure").unwrap());
    let paper = c.opt_f64s("paper").unwrap();
    let standard = (0..figures.num_rows())
        .find(|&k| stages[k] == "standard" && names[k] == "rupture_velocity_m_per_s")
        .unwrap();
    assert_eq!(
        paper[standard],
        Some(2760.0),
        "the paper's 2.76 km/s from the report"
    );
}

//! Calibration (`kind: calibrate`): on a problem whose answer the tool made itself, the search
//! finds the settings again within the tolerance it states; a killed calibration resumes
//! without repeating a finished evaluation and ends where an uninterrupted one does.

use std::time::{Duration, Instant};

use edem_pipe::tables::summary::{number, text};
use edem_pipe::tables::{Columns, Table, read_parquet};

use crate::support::Project;

/// The chain every pipeline here shares: a small lattice, bonded as a medium, and its waves.
const CHAIN: &str = concat!(
    "  chain: {kind: lattice, material: rock, rows: 5, columns: 60, radius: 2.5}\n",
    "  chain-bonds: {kind: bond, needs: chain, between_supports: true}\n",
    "  waves: {kind: wave-speed, needs: chain-bonds, supports: free, source: 30.0, ",
    "stations: [20.0, 40.0, 60.0, 80.0]}\n",
);

/// The true settings: density 300 kg/m^2 and the pore springs at half Table 6.1's stiffness.
fn truth() -> String {
    format!(
        "pipeline: truth\nseed: 7\nmaterials:\n  rock: {{preset: paper-table-6-1, c_en: 2.0e6, density: 300.0, k_pn: 4.5e8}}\nstages:\n{CHAIN}"
    )
}

/// A calibration of density and pore stiffness against the P speeds `vp` (compression,
/// tension), each read to `tolerance` m/s.
fn calibration(vp: (f64, f64), tolerance: f64, evaluations: usize) -> String {
    format!(
        "pipeline: synthetic\nseed: 7\nmaterials:\n  rock: {{preset: paper-table-6-1, c_en: 2.0e6}}\nstages:\n{CHAIN}  fit:
    kind: calibrate
    cases: [waves]
    free:
      density: {{range: [150.0, 450.0], set: [\"chain:material.density\"]}}
      pore_stiffness: {{choices: {{table: 9.0e8, half: 4.5e8}}, set: [\"chain:material.k_pn\"]}}
    targets:
      - {{case: waves, figure: p_compression_m_per_s, value: {}, tolerance: {tolerance}}}
      - {{case: waves, figure: p_tension_m_per_s, value: {}, tolerance: {tolerance}}}
    design: 6
    starts: 1
    evaluations: {evaluations}
",
        vp.0, vp.1
    )
}

fn table(p: &Project, pipeline: &str, stage: &str, name: &str) -> Table {
    let path = p
        .dir
        .join(format!("results/{pipeline}/{stage}/{name}.parquet"));
    Table::new(
        name,
        read_parquet(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
}

/// The P speeds of the true settings, as the tool measures them.
fn true_speeds(p: &Project) -> (f64, f64) {
    p.write("pipelines/truth.yaml", &truth());
    p.ok(&["run", "pipelines/truth.yaml"]);
    let s = table(p, "truth", "waves", "summary");
    (
        number(&s, "p_compression_m_per_s"),
        number(&s, "p_tension_m_per_s"),
    )
}

#[test]
fn a_calibration_finds_the_settings_that_made_its_targets_within_its_tolerance() {
    let p = Project::new("calibrate-truth");
    let vp = true_speeds(&p);
    let tolerance = 10.0;
    p.write("pipelines/synthetic.yaml", &calibration(vp, tolerance, 30));
    p.ok(&["run", "pipelines/synthetic.yaml", "--jobs", "2"]);
    let summary = table(&p, "synthetic", "fit", "summary");
    let params = table(&p, "synthetic", "fit", "calibration_parameters");
    let c = Columns(&params.batch);
    let names = c.strings("parameter").unwrap();
    let best = c.opt_strings("best").unwrap();
    let at = |n: &str| names.iter().position(|x| x == n).unwrap();
    assert_eq!(
        best[at("pore_stiffness")].as_deref(),
        Some("half"),
        "the choice"
    );
    let density: f64 = best[at("density")].as_deref().unwrap().parse().unwrap();
    // one tolerance in P speed is 2 tolerances / Vp in density (Vp ~ density^-1/2)
    let allowed = 300.0 * 2.0 * tolerance / vp.0;
    assert!(
        (density - 300.0).abs() <= allowed,
        "density {density}, truth 300 +- {allowed:.1}"
    );
    assert_eq!(number(&summary, "targets_reproduced_by_best"), 2.0);
    // the truth lies inside the span of the settings that reproduce both targets
    let (lo, hi) = (
        c.opt_f64s("reproducing_low").unwrap(),
        c.opt_f64s("reproducing_high").unwrap(),
    );
    let (lo, hi) = (lo[at("density")].unwrap(), hi[at("density")].unwrap());
    assert!(
        lo - allowed <= 300.0 && 300.0 <= hi + allowed,
        "reproducing density {lo} to {hi}"
    );
    let targets = table(&p, "synthetic", "fit", "calibration_targets");
    for v in Columns(&targets.batch).strings("verdict").unwrap() {
        assert!(
            v.starts_with("reproduced under one setting: density="),
            "{v}"
        );
    }
    // every point is a row, with the figures it was scored on
    let points = table(&p, "synthetic", "fit", "calibration_points");
    let n = points.batch.num_rows();
    assert_eq!(n as f64, number(&summary, "evaluations"));
    assert!(
        n <= 30 && n > 12,
        "{n} evaluations: the design (12) and a refinement"
    );
    let pc = Columns(&points.batch)
        .opt_f64s("waves.p_compression_m_per_s")
        .unwrap();
    assert!(pc.iter().all(Option::is_some));
    let verdicts =
        std::fs::read_to_string(p.dir.join("results/synthetic/fit/verdicts.md")).unwrap();
    assert!(
        verdicts.contains("pore_stiffness: half (determined)"),
        "{verdicts}"
    );
    assert_eq!(text(&summary, "stage"), "fit");
}

/// Rows of the run table whose status is `status`.
fn rows_with(stdout: &str, status: &str) -> usize {
    stdout
        .lines()
        .skip_while(|l| !l.starts_with("stage "))
        .skip(1)
        .filter(|l| l.split_whitespace().nth(1) == Some(status))
        .count()
}

#[test]
fn a_killed_calibration_resumes_without_repeating_a_finished_evaluation() {
    let p = Project::new("calibrate-kill");
    let vp = true_speeds(&p);
    let text = calibration(vp, 10.0, 24);
    p.write("pipelines/synthetic.yaml", &text);
    let before = p.objects().len();
    let mut child = p
        .command(&["run", "pipelines/synthetic.yaml", "--quiet"])
        .spawn()
        .unwrap();
    let started = Instant::now();
    // kill once several evaluations (three objects each) are in the cache
    while p.objects().len() < before + 3 * 5 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no evaluations were made"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the calibration ended before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let finished = p.objects();
    let resumed = p.ok(&["run", "pipelines/synthetic.yaml"]);
    let made = p.objects().len() - finished.len();
    // a stage the resumed run ran is one whose object was missing: nothing finished ran again
    assert_eq!(
        rows_with(&resumed.stdout, "ran"),
        made,
        "{}",
        resumed.describe()
    );
    assert!(rows_with(&resumed.stdout, "cached") >= finished.len() - before);
    // and it ends where an uninterrupted calibration ends
    let q = Project::new("calibrate-whole");
    true_speeds(&q);
    q.write("pipelines/synthetic.yaml", &text);
    q.ok(&["run", "pipelines/synthetic.yaml"]);
    let read = |p: &Project| {
        std::fs::read_to_string(p.dir.join("results/synthetic/fit/verdicts.md")).unwrap()
    };
    assert_eq!(read(&p), read(&q));
    assert_eq!(p.objects(), q.objects(), "the same objects, key for key");
    // a rerun replays the search from the cache and runs nothing
    let again = p.ok(&["run", "pipelines/synthetic.yaml"]);
    assert_eq!(rows_with(&again.stdout, "ran"), 0, "{}", again.describe());
}

#[test]
fn a_dry_run_replays_what_is_cached_and_gc_keeps_every_evaluation() {
    let p = Project::new("calibrate-dry");
    let vp = true_speeds(&p);
    p.write("pipelines/synthetic.yaml", &calibration(vp, 10.0, 14));
    let dry = p.ok(&["run", "pipelines/synthetic.yaml", "--dry-run"]);
    assert_eq!(dry.status("fit"), "would run", "{}", dry.describe());
    assert_eq!(
        dry.status("fit-evaluations[point=11,stage=waves]"),
        "would run"
    );
    assert!(
        !dry.stdout.contains("point=12,"),
        "the design only: what follows depends on it"
    );
    assert_eq!(
        p.objects().len(),
        3,
        "a dry run made nothing (the truth's three objects)"
    );
    p.ok(&["run", "pipelines/synthetic.yaml"]);
    let all = p.objects();
    let dry = p.ok(&["run", "pipelines/synthetic.yaml", "--dry-run"]);
    assert_eq!(dry.status("fit"), "cached", "{}", dry.describe());
    let gc = p.ok(&["gc", "pipelines/synthetic.yaml", "pipelines/truth.yaml"]);
    assert!(gc.stdout.contains("removed 0 objects"), "{}", gc.describe());
    assert_eq!(p.objects(), all);
}

#[test]
fn the_papers_barrier_calibration_runs_reduced_from_the_shared_paper_cache() {
    // pipelines/calibrate-paper.yaml as shipped, cut to two points (one per reading); its
    // preparation stages are paper.yaml's, so they come from the shared paper run's cache
    let text = include_str!("../../pipelines/calibrate-paper.yaml")
        .replacen("design: 10", "design: 1", 1)
        .replacen("evaluations: 60", "evaluations: 2", 1);
    let p = crate::support::from_paper("calibrate-paper");
    p.write("pipelines/calibrate-paper.yaml", &text);
    let r = p.ok(&[
        "run",
        "pipelines/calibrate-paper.yaml",
        "--only",
        "calibrate-barriers",
        "--jobs",
        "2",
    ]);
    assert_eq!(r.status("fault-preshear"), "cached", "{}", r.describe());
    let points = table(
        &p,
        "calibrate-paper",
        "calibrate-barriers",
        "calibration_points",
    );
    let c = Columns(&points.batch);
    assert_eq!(c.strings("reading").unwrap(), ["beta", "strain"]);
    assert!(c.opt_f64s("misfit").unwrap().iter().all(Option::is_some));
    let targets = table(
        &p,
        "calibrate-paper",
        "calibrate-barriers",
        "calibration_targets",
    );
    assert_eq!(targets.batch.num_rows(), 6);
    let verdicts = std::fs::read_to_string(
        p.dir
            .join("results/calibrate-paper/calibrate-barriers/verdicts.md"),
    )
    .unwrap();
    assert!(
        verdicts.contains("2 evaluations (0 failed) of at most 2"),
        "{verdicts}"
    );
}

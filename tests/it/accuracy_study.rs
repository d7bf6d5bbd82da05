//! What accuracy costs (issue 14), on a 300 m fault that runs in seconds: the standard
//! rupture's Vr against the time step with the verlet integrator; the accuracy study of a
//! two-point sweep (its table, Markdown and plot); the P speed kept by the resolution rule.

use arrow_array::Array;
use arrow_array::cast::AsArray;

use crate::support::{Project, short_fault, stage_dir};
use edem_pipe::tables::summary::number;
use edem_pipe::tables::{Columns, Table, read_parquet};

const SHORT_STAGES: &str = "  rupture:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.5, quiet_time: 0.05}
    matrix:
      dt_fraction: [0.025, 0.05, 0.1, 0.2, 0.4]
  pair:
    kind: rupture
    needs: critical
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.5, quiet_time: 0.05}
    matrix:
      dt_fraction: [0.1, 0.2]
  study: {kind: collect, needs: pair}
  drafted:
    kind: rupture
    needs: critical
    fidelity: draft
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.5, quiet_time: 0.05}
";

fn short() -> &'static Project {
    static RUN: std::sync::OnceLock<Project> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let p = Project::new("accuracy-short");
        p.write("pipelines/short.yaml", &short_fault("short", SHORT_STAGES));
        p.ok(&["run", "pipelines/short.yaml"]);
        p
    })
}

fn summary(stage: &str) -> Table {
    let path = short()
        .dir
        .join("results/short")
        .join(stage_dir(stage))
        .join("summary.parquet");
    Table::new("summary", read_parquet(&path).unwrap())
}

#[test]
fn the_time_step_is_the_fraction_asked_of_the_bound_of_the_loaded_model() {
    for f in [0.025, 0.4] {
        let s = summary(&format!("rupture[dt_fraction={f}]"));
        let (dt, bound) = (number(&s, "dt_s"), number(&s, "dt_bound_s"));
        assert_eq!(dt, f * bound, "dt_fraction {f}");
        assert_eq!(number(&s, "dt_fraction"), dt / bound);
    }
}

#[test]
fn a_fidelity_preset_sets_the_fraction_and_the_integrator() {
    use edem_pipe::stages::params::fidelity::Fidelity;
    let s = summary("drafted");
    let preset = Fidelity::Draft.preset();
    assert_eq!(
        number(&s, "dt_s"),
        preset.dt_fraction * number(&s, "dt_bound_s")
    );
    assert_eq!(
        edem_pipe::tables::summary::text(&s, "integrator"),
        preset.integrator.as_str()
    );
}

#[test]
fn the_error_of_the_standard_ruptures_vr_shrinks_from_the_papers_dt_to_the_crack_pattern_floor() {
    let vr = |f: f64| number(&summary(&format!("rupture[dt_fraction={f}]")), "vr_over_vp");
    let reference = vr(0.025);
    let error = |f: f64| ((vr(f) - reference) / reference).abs();
    // at 0.4 of the bound (the paper's dt = 1e-4 s on this fault) three more cracks make Vr
    // 1.2% slow; from 0.2 down it stays within 0.2% of the finest run (measured: 0.05%, 0.10%,
    // 0.04% at 0.2, 0.1, 0.05), where the order in which nearly simultaneous cracks fall
    // decides the last digits
    assert!(error(0.4) > 0.005, "{}", error(0.4));
    for f in [0.2, 0.1, 0.05] {
        assert!(
            error(f) < error(0.4) / 5.0,
            "{f}: {} vs {}",
            error(f),
            error(0.4)
        );
        assert!(error(f) < 2e-3, "{f}: {}", error(f));
    }
    // the energy the cracks release converges monotonically, at first order
    let energy = |f: f64| {
        number(
            &summary(&format!("rupture[dt_fraction={f}]")),
            "energy_released_by_cracks_j",
        )
    };
    let e: Vec<f64> = [0.025, 0.05, 0.1, 0.2].iter().map(|&f| energy(f)).collect();
    assert!(e[0] < e[1] && e[1] < e[2] && e[2] < e[3], "{e:?}");
    let order = ((e[2] - e[1]) / (e[1] - e[0])).log2();
    assert!((0.7..1.3).contains(&order), "order {order}: {e:?}");
}

#[test]
fn a_two_point_study_writes_its_table_markdown_and_plot() {
    let p = short();
    let r = p.ok(&[
        "accuracy",
        "pipelines/short.yaml",
        "--figures",
        "vr_over_vp,cracks",
    ]);
    let dir = p.dir.join("results/short");
    let t = read_parquet(&dir.join("accuracy.parquet")).unwrap();
    let c = Columns(&t);
    // two runs, two figures
    assert_eq!(t.num_rows(), 4, "{}", r.describe());
    assert_eq!(c.strings("case").unwrap(), ["study"; 4]);
    assert_eq!(
        c.strings("stage").unwrap(),
        [
            "pair[dt_fraction=0.1]",
            "pair[dt_fraction=0.1]",
            "pair[dt_fraction=0.2]",
            "pair[dt_fraction=0.2]"
        ]
    );
    // two points are no sequence: the finest run is the reference, its error is zero
    assert_eq!(c.strings("reference_method").unwrap(), ["finest"; 4]);
    let error = c.opt_f64s("error").unwrap();
    assert_eq!((error[0], error[1]), (Some(0.0), Some(0.0)));
    let vr = |f: f64| number(&summary(&format!("rupture[dt_fraction={f}]")), "vr_over_vp");
    let expected = ((vr(0.2) - vr(0.1)) / vr(0.1)).abs();
    let figure = c.strings("figure").unwrap();
    assert_eq!(figure, ["vr_over_vp", "cracks", "vr_over_vp", "cracks"]);
    assert_eq!(error[2], Some(expected));
    // cost from the manifests
    let wall = c.opt_f64s("wall_s").unwrap();
    assert!(wall.iter().all(|w| w.is_some_and(|w| w > 0.0)));
    assert_eq!(c.opt_u64s("elements").unwrap()[0], Some(300));
    let steps = c.opt_u64s("steps").unwrap();
    assert!(steps[0].unwrap() > steps[2].unwrap(), "{steps:?}");
    assert!(c.bools("headline").unwrap()[0]);
    // the finest run is on the front whatever it cost (nothing errs less)
    assert!(c.bools("pareto").unwrap()[0]);
    let md = std::fs::read_to_string(dir.join("accuracy.md")).unwrap();
    assert!(md.contains("## study"), "{md}");
    assert!(md.contains("- `vr_over_vp`: "), "{md}");
    assert!(md.contains("not regular: the finest run"), "{md}");
    assert!(
        md.contains("| setting | family | wall s | CPU s | peak MiB | elements | steps | error vr_over_vp | error cracks | Pareto |"),
        "{md}"
    );
    assert!(md.contains("| dt_fraction=0.2 | pair, over dt |"), "{md}");
    // whether a run's costs are its own, in the table and in the Markdown alike
    let alone = t.column_by_name("ran_alone").expect("a ran_alone column");
    assert_eq!(alone.null_count(), 0);
    let alone = alone.as_boolean();
    let beside = (0..t.num_rows())
        .step_by(2)
        .filter(|&k| !alone.value(k))
        .count();
    assert_eq!(
        md.contains(&format!("**{beside} of 2 runs ran beside other stages**")),
        beside > 0,
        "{md}"
    );
    assert_eq!(md.matches(" * |").count(), beside, "{md}");
    let png = std::fs::read(dir.join("accuracy.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(r.stdout.contains("wrote "), "{}", r.describe());
    // a figure no run reports is refused by name, with the nearest
    let r = p.run(&[
        "accuracy",
        "pipelines/short.yaml",
        "--figures",
        "vr_over_vpp",
    ]);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr
            .contains("--figures vr_over_vpp: no case of the study has a reference for it")
            && r.stderr.contains("did you mean 'vr_over_vp'?"),
        "{}",
        r.describe()
    );
}

#[test]
fn the_accuracy_study_of_a_pipeline_not_run_or_without_a_collect_stage_is_refused() {
    let p = Project::new("accuracy-refused");
    p.write("pipelines/short.yaml", &short_fault("short", SHORT_STAGES));
    let r = p.run(&["accuracy", "pipelines/short.yaml"]);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(r.stderr.contains("not in the cache"), "{}", r.describe());
    p.write(
        "pipelines/short.yaml",
        "pipeline: short\nseed: 3\nmaterials:\n  rock: {preset: paper-table-6-1}\nstages:\n  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 2.5}\n",
    );
    p.ok(&["run", "pipelines/short.yaml"]);
    let r = p.run(&["accuracy", "pipelines/short.yaml"]);
    assert_eq!(r.code, 2, "{}", r.describe());
    assert!(
        r.stderr.contains("has no collect stage"),
        "{}",
        r.describe()
    );
}

const WAVES: &str = "\
pipeline: waves
seed: 3
defaults: {dt_fraction: 0.4}
materials:
  rock: {preset: paper-table-6-1, c_en: 2.0e6}
  rock-r125: {preset: paper-table-6-1, c_en: 1.0e6, c_es: 6.0e5, C: 2.5e12}
stages:
  coarse: {kind: lattice, material: rock, rows: 5, columns: 60, radius: 2.5}
  fine: {kind: lattice, material: rock-r125, rows: 10, columns: 120, radius: 1.25}
  coarse-bonds: {kind: bond, needs: coarse, between_supports: true}
  fine-bonds: {kind: bond, needs: fine, between_supports: true}
  coarse-waves:
    kind: wave-speed
    needs: coarse-bonds
    supports: free
    source: 50.0
    stations: &stations [25.0, 50.0, 75.0, 100.0]
  fine-waves: {kind: wave-speed, needs: fine-bonds, supports: free, source: 50.0, stations: *stations}
";

#[test]
fn the_resolution_rule_keeps_the_measured_p_speed_within_two_percent() {
    let p = Project::new("accuracy-waves");
    p.write("pipelines/waves.yaml", WAVES);
    p.ok(&["run", "pipelines/waves.yaml"]);
    let s = |stage: &str| {
        let path = p
            .dir
            .join("results/waves")
            .join(stage)
            .join("summary.parquet");
        Table::new("summary", read_parquet(&path).unwrap())
    };
    let (coarse, fine) = (s("coarse-waves"), s("fine-waves"));
    for figure in ["p_compression_m_per_s", "p_tension_m_per_s"] {
        let (a, b) = (number(&coarse, figure), number(&fine, figure));
        assert!(
            ((b - a) / a).abs() < 0.02,
            "{figure}: {a} at 2.5 m, {b} at 1.25 m"
        );
    }
    // the bound goes as r: half the radius, half the time step at one fraction
    let ratio = number(&fine, "dt_s") / number(&coarse, "dt_s");
    assert!((ratio - 0.5).abs() < 0.01, "{ratio}");
}

/// Two presses of one bonded fault, ready together.
const TWO_PRESSES: &str = "pipeline: beside
seed: 3
defaults: {dt: 1.0e-4}
materials:
  rock: {preset: paper-table-6-1, c_en: 2.0e6}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 60, radius: 2.5}
  bonds: {kind: bond, needs: fault}
  down: {kind: press, needs: bonds, displacement: -0.4, rate: 0.5, end_columns: follow}
  up: {kind: press, needs: bonds, displacement: 0.4, rate: 0.5, end_columns: follow}
";

#[test]
fn a_stage_records_whether_its_costs_are_its_own() {
    let alone = |jobs: &str| {
        let p = Project::new(&format!("accuracy-beside-{jobs}"));
        p.write("pipelines/beside.yaml", TWO_PRESSES);
        p.ok(&[
            "run",
            "pipelines/beside.yaml",
            "--jobs",
            jobs,
            "--threads",
            "1",
        ]);
        ["bonds", "down", "up"].map(|stage| {
            let path = p
                .dir
                .join("results/beside")
                .join(stage)
                .join("manifest.json");
            let m: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            m["ran_alone"].as_bool()
        })
    };
    // two at a time: the presses start together and share the process; one at a time, each
    // has its own
    assert_eq!(alone("2"), [Some(true), Some(false), Some(false)]);
    assert_eq!(alone("1"), [Some(true); 3]);
}

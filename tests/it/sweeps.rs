//! Sweeps (issue 14): a stage's `matrix:` expands into one cached stage per combination, named
//! by its values; shared upstream stages run once; an edited value reruns only its
//! expansions; `needs` names a whole matrix or one expansion; `collect` makes their summaries
//! one table.

use crate::support::Project;
use edem_pipe::tables::{Columns, Table, read_parquet, unit_of};

const SWEEP: &str = "\
pipeline: sweep
seed: 5
defaults: {dt: 1.0e-4}
materials:
  rock: {preset: paper-table-6-1, c_en: 2.0e6}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 2.5}
  bonds: {kind: bond, needs: fault}
  press:
    kind: press
    needs: bonds
    rate: 0.5
    end_columns: follow
    matrix:
      displacement: [-0.01, -0.02]
      beta: [1.2, 1.3]
  all:
    kind: collect
    needs: press
    figures: [cracks, steps, dt_s]
  one:
    kind: collect
    needs: [\"press[displacement=-0.01,beta=1.3]\"]
";

const EXPANSIONS: [&str; 4] = [
    "press[displacement=-0.01,beta=1.2]",
    "press[displacement=-0.01,beta=1.3]",
    "press[displacement=-0.02,beta=1.2]",
    "press[displacement=-0.02,beta=1.3]",
];

fn ran(r: &crate::support::Run) -> Vec<String> {
    r.stdout
        .lines()
        .filter(|l| l.split_whitespace().nth(1) == Some("ran"))
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect()
}

#[test]
fn a_matrix_expands_in_order_and_dag_and_show_list_its_stages() {
    let p = Project::new("sweep-dag");
    p.write("pipelines/sweep.yaml", SWEEP);
    let dag = p.ok(&["dag", "pipelines/sweep.yaml"]);
    let names: Vec<&str> = dag
        .stdout
        .lines()
        .filter(|l| l.starts_with("press["))
        .filter_map(|l| l.split(' ').next())
        .collect();
    assert_eq!(names, EXPANSIONS, "{}", dag.describe());
    assert!(
        dag.stdout
            .contains(&format!("all (collect) <- {}", EXPANSIONS.join(", "))),
        "{}",
        dag.describe()
    );
    assert!(
        dag.stdout
            .contains(&format!("one (collect) <- {}", EXPANSIONS[1]))
    );
    let show = p.ok(&["show", "pipelines/sweep.yaml", "press"]);
    assert!(
        show.stdout.starts_with("matrix press: 4 stages\n"),
        "{}",
        show.describe()
    );
    for name in EXPANSIONS {
        assert!(
            show.stdout.contains(&format!("  {name}  would run: new")),
            "{}",
            show.describe()
        );
    }
}

#[test]
fn each_expansion_is_its_own_object_and_the_shared_prefix_runs_once() {
    let p = Project::new("sweep-run");
    p.write("pipelines/sweep.yaml", SWEEP);
    let r = p.ok(&["run", "pipelines/sweep.yaml"]);
    let mut expected = vec!["fault".to_string(), "bonds".to_string()];
    expected.extend(EXPANSIONS.iter().map(|s| s.to_string()));
    expected.extend(["all".to_string(), "one".to_string()]);
    let mut got = ran(&r);
    got.sort();
    expected.sort();
    assert_eq!(got, expected, "{}", r.describe());
    // fault, bonds, four presses and two collects: eight objects, eight keys
    assert_eq!(p.objects().len(), 8);
    // each expansion's folder, Hive-style, with no glob characters in its path
    for (d, b) in [("-0.01", "1.2"), ("-0.02", "1.3")] {
        let dir = p
            .dir
            .join(format!("results/sweep/press/displacement={d}/beta={b}"));
        assert!(dir.join("manifest.json").is_file(), "{}", dir.display());
    }
    // the collected table: a row per expansion in needs order, its values as typed columns
    let dir = p.dir.join("results/sweep/all");
    let t = Table::new(
        "collected",
        read_parquet(&dir.join("collected.parquet")).unwrap(),
    );
    let c = Columns(&t.batch);
    assert_eq!(c.strings("stage").unwrap(), ["all"; 4]);
    assert_eq!(c.strings("collected_stage").unwrap(), EXPANSIONS);
    assert_eq!(
        c.f64s("displacement").unwrap(),
        [-0.01, -0.01, -0.02, -0.02]
    );
    assert_eq!(c.f64s("beta").unwrap(), [1.2, 1.3, 1.2, 1.3]);
    assert_eq!(c.f64s("dt_s").unwrap(), [1e-4; 4]);
    assert_eq!(unit_of(&t.batch, "dt_s").as_deref(), Some("s"));
    let steps = c.i64s("steps").unwrap();
    assert!(steps.iter().all(|&s| s > 0), "{steps:?}");
    assert!(
        steps[2] > steps[0],
        "a longer press takes more steps: {steps:?}"
    );
    let names: Vec<String> = t
        .batch
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    assert_eq!(
        names,
        [
            "stage",
            "collected_stage",
            "displacement",
            "beta",
            "cracks",
            "steps",
            "dt_s"
        ]
    );
    // one expansion by name
    let one = read_parquet(&p.dir.join("results/sweep/one/collected.parquet")).unwrap();
    assert_eq!(
        Columns(&one).strings("collected_stage").unwrap(),
        [EXPANSIONS[1]]
    );
    // everything cached the second time; `--only press` names the whole matrix
    let again = p.ok(&["run", "pipelines/sweep.yaml", "--only", "press"]);
    for name in EXPANSIONS {
        assert_eq!(again.status(name), "cached", "{}", again.describe());
    }
    assert!(!again.stdout.contains("\nall "), "{}", again.describe());
}

#[test]
fn an_edited_value_reruns_only_its_expansions_and_says_from_which() {
    let p = Project::new("sweep-edit");
    p.write("pipelines/sweep.yaml", SWEEP);
    p.ok(&["run", "pipelines/sweep.yaml"]);
    p.write(
        "pipelines/sweep.yaml",
        &SWEEP.replace(
            "displacement: [-0.01, -0.02]",
            "displacement: [-0.01, -0.03]",
        ),
    );
    let r = p.ok(&["run", "pipelines/sweep.yaml"]);
    assert_eq!(
        ran(&r),
        [
            "press[displacement=-0.03,beta=1.2]",
            "press[displacement=-0.03,beta=1.3]",
            "all"
        ],
        "{}",
        r.describe()
    );
    for stage in ["fault", "bonds", EXPANSIONS[0], EXPANSIONS[1], "one"] {
        assert_eq!(r.status(stage), "cached", "{stage}: {}", r.describe());
    }
    // results/ shows the matrix as it is now, a folder per value
    let press = p.dir.join("results/sweep/press");
    assert!(
        press
            .join("displacement=-0.03/beta=1.3/summary.parquet")
            .is_file()
    );
    assert!(
        press
            .join("displacement=-0.01/beta=1.2/summary.parquet")
            .is_file()
    );
    assert!(
        !press.join("displacement=-0.02").exists(),
        "the old value's links are gone"
    );
    let line = r
        .stdout
        .lines()
        .find(|l| l.starts_with("press[displacement=-0.03,beta=1.2]"))
        .unwrap();
    assert!(
        line.contains(
            "new in the matrix: displacement -0.02 -> -0.03 in the matrix at pipelines/sweep.yaml:15:7 (from press[displacement=-0.02,beta=1.2])"
        ),
        "{line}"
    );
}

#[test]
fn a_bad_matrix_is_refused_at_its_key_before_anything_runs() {
    let p = Project::new("sweep-bad");
    for (text, said) in [
        (
            SWEEP.replace("beta: [1.2, 1.3]", "beta: []"),
            "pipelines/sweep.yaml:16:7: stage 'press': field 'matrix.beta': 'beta' lists no values",
        ),
        (
            SWEEP.replace("beta: [1.2, 1.3]", "bta: [1.2, 1.3]"),
            "pipelines/sweep.yaml:16:7: stage 'press[displacement=-0.01,bta=1.2]': field 'bta': unknown field 'bta'; did you mean 'beta'?",
        ),
        (
            format!(
                "{SWEEP}  again: {{kind: press, needs: press, displacement: -0.01, rate: 0.5}}\n"
            ),
            "stage 'again': field 'needs': needs 4 stages that write the 'elements' table (press[displacement=-0.01,beta=1.2], press[displacement=-0.01,beta=1.3], press[displacement=-0.02,beta=1.2], press[displacement=-0.02,beta=1.3]): a press stage reads one; name one of them",
        ),
        (
            SWEEP.replace("beta: [1.2, 1.3]", "beta: [1.2, -1.0]"),
            "pipelines/sweep.yaml:16:7: stage 'press[displacement=-0.01,beta=-1.0]': field 'beta': -1 must be > 1",
        ),
    ] {
        p.write("pipelines/sweep.yaml", &text);
        let r = p.run(&["run", "pipelines/sweep.yaml"]);
        assert_eq!(r.code, 2, "{}", r.describe());
        assert!(r.stderr.contains(said), "{said}: {}", r.describe());
        assert!(p.objects().is_empty(), "nothing is written");
    }
}

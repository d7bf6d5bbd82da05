//! What scripts drive: `--json` shapes, `status --exit-code`, the run history with `runs` and
//! `diff`, `timestep PIPELINE STAGE`, and a status table printed once with its columns aligned.

use serde_json::Value;

use crate::support::{DEMO, Project};

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("{e}: not JSON:\n{stdout}"))
}

/// A short press on the demo's fault, for a dynamic stage.
const PRESSED: &str = "\
pipeline: pressed
seed: 1
defaults: {dt: 1.0e-4}
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 40, radius: 2.5}
  bonds: {kind: bond, needs: fault}
  press-with-a-long-name: {kind: press, needs: bonds, displacement: -0.01, rate: 0.5, end_columns: follow}
";

#[test]
fn status_prints_its_list_once_and_exits_1_under_exit_code_while_stale() {
    let p = Project::new("status-exit");
    p.write("pipelines/demo.yaml", DEMO);
    let stale = p.run(&["status", "pipelines/demo.yaml", "--exit-code"]);
    assert_eq!(stale.code, 1, "{}", stale.describe());
    assert!(
        stale.stderr.contains("3 stages would run"),
        "{}",
        stale.describe()
    );
    assert_eq!(
        stale.stdout.lines().count(),
        4,
        "a header and one line per stage"
    );
    assert!(
        !stale.stderr.contains("fault "),
        "no second list on stderr: {}",
        stale.describe()
    );
    // Without the flag a stale pipeline is not an error.
    assert_eq!(p.run(&["status", "pipelines/demo.yaml"]).code, 0);
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.ok(&["status", "pipelines/demo.yaml", "--exit-code"]);
}

#[test]
fn the_run_table_widens_for_long_stage_names() {
    let p = Project::new("wide");
    p.write("pipelines/pressed.yaml", PRESSED);
    let r = p.run(&["status", "pipelines/pressed.yaml"]);
    let columns: Vec<usize> = r
        .stdout
        .lines()
        .map(|l| l.find(|c: char| c.is_whitespace()).unwrap_or(0))
        .collect();
    let status_at: Vec<usize> = r
        .stdout
        .lines()
        .map(|l| {
            let name_end = l.find(' ').unwrap();
            name_end + l[name_end..].find(|c: char| !c.is_whitespace()).unwrap()
        })
        .collect();
    assert!(columns.iter().any(|&c| c == "press-with-a-long-name".len()));
    assert!(
        status_at.windows(2).all(|w| w[0] == w[1]),
        "the status column starts at one place:\n{}",
        r.stdout
    );
}

#[test]
fn run_status_dag_and_show_print_their_documented_json() {
    let p = Project::new("json");
    p.write("pipelines/demo.yaml", DEMO);
    let run = json(&p.ok(&["run", "pipelines/demo.yaml", "--json"]).stdout);
    assert_eq!(run["format"], "edem-pipe.run/1");
    assert_eq!(run["pipeline"], "demo");
    assert_eq!(run["counts"]["ran"], 3);
    let stages = run["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 3);
    assert_eq!(stages[0]["status"], "ran");
    assert_eq!(stages[0]["reason"], "new");
    assert_eq!(stages[0]["key"].as_str().map(str::len), Some(64));
    let status = json(&p.ok(&["status", "pipelines/demo.yaml", "--json"]).stdout);
    assert_eq!(status["dry_run"], true);
    assert_eq!(status["counts"]["cached"], 3);
    let dag = json(&p.ok(&["dag", "pipelines/demo.yaml", "--json"]).stdout);
    assert_eq!(dag["format"], "edem-pipe.dag/1");
    let bonds = dag["stages"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["stage"] == "bonds");
    assert_eq!(bonds.unwrap()["needs"], serde_json::json!(["fault"]));
    let show = json(
        &p.ok(&["show", "pipelines/demo.yaml", "fault", "--json"])
            .stdout,
    );
    assert_eq!(show["format"], "edem-pipe.show/1");
    let elements = show["tables"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == "elements");
    let columns = elements.unwrap()["columns"].as_array().unwrap();
    let x = columns.iter().find(|c| c["name"] == "x").unwrap();
    assert_eq!(
        (x["unit"].as_str(), x["nullable"].as_bool()),
        (Some("m"), Some(false))
    );
    let drive = columns.iter().find(|c| c["name"] == "anchor_x").unwrap();
    assert_eq!(
        drive["nullable"], true,
        "a free element has no anchor: null"
    );
    let figures = show["figures"].as_array().unwrap();
    let count = figures.iter().find(|f| f["figure"] == "elements").unwrap();
    assert_eq!(
        (count["value"].as_f64(), count["unit"].as_str()),
        (Some(200.0), Some("1"))
    );
}

#[test]
fn every_run_is_recorded_and_diff_lists_what_changed_old_to_new() {
    let p = Project::new("history");
    p.write("pipelines/demo.yaml", DEMO);
    let none = p.run(&["diff", "pipelines/demo.yaml"]);
    assert_eq!(none.code, 2, "{}", none.describe());
    assert!(
        none.stderr.contains("0 recorded runs"),
        "{}",
        none.describe()
    );
    p.ok(&["run", "pipelines/demo.yaml"]);
    p.write(
        "pipelines/demo.yaml",
        &DEMO.replace("alpha: 1.1", "alpha: 1.5"),
    );
    p.ok(&["run", "pipelines/demo.yaml"]);
    let runs = json(&p.ok(&["runs", "pipelines/demo.yaml", "--json"]).stdout);
    let list = runs["runs"].as_array().unwrap();
    assert_eq!(list.len(), 2);
    assert_eq!(
        (list[0]["ran"].as_u64(), list[1]["ran"].as_u64()),
        (Some(3), Some(1))
    );
    let d = json(&p.ok(&["diff", "pipelines/demo.yaml", "--json"]).stdout);
    assert_eq!(d["format"], "edem-pipe.diff/1");
    let params = d["diff"]["params"].as_array().unwrap();
    assert_eq!(params.len(), 1, "{params:?}");
    assert_eq!(params[0]["stage"], "bonds");
    assert_eq!(params[0]["field"], "alpha");
    assert_eq!(
        (params[0]["old"].as_f64(), params[0]["new"].as_f64()),
        (Some(1.1), Some(1.5))
    );
    let figures = d["diff"]["figures"].as_array().unwrap();
    let springs = figures
        .iter()
        .find(|f| f["figure"] == "pore_springs")
        .unwrap();
    assert_eq!(springs["stage"], "bonds");
    assert!(
        springs["relative_change"].as_f64().unwrap() > 0.0,
        "diagonals bond at 1.5"
    );
    assert!(
        figures.iter().all(|f| f["stage"] == "bonds"),
        "the other stages did not move"
    );
    let text = p.ok(&["diff", "pipelines/demo.yaml"]).stdout;
    assert!(text.contains("bonds.alpha: 1.1 -> 1.5"), "{text}");
    // The same two runs by id and by position.
    let (a, b) = (
        list[0]["id"].as_str().unwrap(),
        list[1]["id"].as_str().unwrap(),
    );
    assert_eq!(p.ok(&["diff", "pipelines/demo.yaml", a, b]).stdout, text);
    assert_eq!(
        p.ok(&["diff", "pipelines/demo.yaml", "-2", "-1"]).stdout,
        text
    );
    assert_eq!(p.run(&["diff", "pipelines/demo.yaml", "-3"]).code, 2);
}

#[test]
fn timestep_gives_the_bound_of_a_pipeline_stage_on_its_model() {
    let p = Project::new("timestep-stage");
    p.write("pipelines/pressed.yaml", PRESSED);
    let stage = "press-with-a-long-name";
    let early = p.run(&["timestep", "pipelines/pressed.yaml", stage]);
    assert_eq!(early.code, 1, "{}", early.describe());
    assert!(
        early.stderr.contains("'bonds' is not in the cache"),
        "{}",
        early.describe()
    );
    p.ok(&["run", "pipelines/pressed.yaml", "--only", "bonds"]);
    let r = p.ok(&["timestep", "pipelines/pressed.yaml", stage]);
    assert!(
        r.stdout.contains("stability bound (verlet)"),
        "{}",
        r.describe()
    );
    assert!(
        r.stdout.contains("dt = 1.0000e-4 s: accepted"),
        "{}",
        r.describe()
    );
    // The same bound as the built-in Table 6.1 lattice of that size.
    let table = p.ok(&["timestep", "--rows", "5", "--columns", "40"]).stdout;
    let bound = |t: &str| {
        t.lines()
            .find(|l| l.contains("stability bound"))
            .and_then(|l| l.split(" = ").nth(1))
            .and_then(|v| v.split(' ').next())
            .map(str::to_string)
    };
    assert_eq!(bound(&r.stdout), bound(&table));
    let lattice = p.run(&["timestep", "pipelines/pressed.yaml", "fault"]);
    assert_eq!(lattice.code, 2);
    assert!(
        lattice.stderr.contains("steps no model"),
        "{}",
        lattice.describe()
    );
}

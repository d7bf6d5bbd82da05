//! What a person reads: the run table, `status`, `dag` and the messages of bad input, as
//! snapshots (times redacted), and a closed stdout that ends a command quietly.

use std::io::Read;
use std::process::Stdio;

use crate::support::{DEMO, Project};

/// The run table with its seconds column (characters 29 to 37) redacted.
fn redact_seconds(table: &str) -> String {
    // the seconds column, then the steps/s column (blank for a stage that steps nothing)
    table
        .lines()
        .map(|l| {
            let chars: Vec<char> = l.chars().collect();
            let cell = |a: usize, b: usize| chars[a..b].iter().collect::<String>();
            if chars.len() > 48 && cell(28, 38).trim().parse::<f64>().is_ok() {
                let rate = match cell(38, 48).trim() {
                    "" => "          ".to_string(),
                    r if r.parse::<f64>().is_ok() => " [steps/s]".to_string(),
                    r => panic!("steps/s is '{r}' in: {l}"),
                };
                format!(
                    "{}    [secs]{rate}{}",
                    cell(0, 28),
                    chars[48..].iter().collect::<String>()
                )
            } else {
                l.to_string()
            }
        })
        .map(|l| l + "\n")
        .collect()
}

fn with_beta() -> String {
    DEMO.replace(
        "    preset: paper-table-6-1\n",
        "    preset: paper-table-6-1\n    beta: 1.1\n",
    )
}

#[test]
fn the_run_table_of_a_first_run_and_of_a_rerun() {
    let p = Project::new("snap-run");
    p.write("pipelines/demo.yaml", &with_beta());
    let first = p.ok(&["run", "pipelines/demo.yaml", "--quiet"]);
    insta::assert_snapshot!("first_run", redact_seconds(&first.stdout));
    p.write(
        "pipelines/demo.yaml",
        &with_beta().replace("beta: 1.1", "beta: 1.05"),
    );
    let status = p.ok(&["status", "pipelines/demo.yaml"]);
    insta::assert_snapshot!(
        "status_after_an_edit_of_beta",
        redact_seconds(&status.stdout)
    );
    // The list is printed once, as the table: nothing on stderr.
    assert_eq!(status.stderr, "", "{}", status.describe());
}

#[test]
fn the_graph_as_text_and_as_dot() {
    let p = Project::new("snap-dag");
    p.write("pipelines/demo.yaml", DEMO);
    let text = p.ok(&["dag", "pipelines/demo.yaml"]);
    let dot = p.ok(&["dag", "pipelines/demo.yaml", "--dot"]);
    insta::assert_snapshot!("dag", format!("{}---\n{}", text.stdout, dot.stdout));
}

#[test]
fn messages_of_bad_input_name_the_field_as_written_at_its_position() {
    let p = Project::new("snap-bad");
    let cases = [
        ("bad beta", with_beta().replace("beta: 1.1", "beta: 1.0")),
        ("bad inline C", DEMO.replace("    material: rock\n    rows: 5", "    material: {preset: paper-table-6-1, C: -1}\n    rows: 5")),
        ("misspelt field", DEMO.replace("alpha: 1.1", "alpah: 1.1")),
        ("misspelt nested field", DEMO.replace("    alpha: 1.1\n", "    alpha: 1.1\n  cut:\n    kind: rupture\n    needs: bonds\n    dt: 1.0e-4\n    incite: {x: 0, z: 0, countt: 3}\n    limits: {duration: 0.1, quiet_time: 0.05}\n")),
        ("dt and dt_fraction", DEMO.replace("    alpha: 1.1\n", "    alpha: 1.1\n  press:\n    kind: press\n    needs: bonds\n    dt: 1.0e-4\n    dt_fraction: 0.2\n    displacement: -0.1\n    rate: 0.5\n")),
        ("unknown fidelity", DEMO.replace("seed: 7\n", "seed: 7\ndefaults:\n  fidelity: standrd\n")),
        ("unknown integrator", DEMO.replace("seed: 7\n", "seed: 7\ndefaults:\n  dt: 1.0e-4\n  integrator: verlett\n")),
        ("bad guard limit", DEMO.replace("seed: 7\n", "seed: 7\ndefaults:\n  dt: 1.0e-4\n  guards: {every: 0}\n")),
    ];
    let mut out = String::new();
    for (what, text) in cases {
        p.write("pipelines/bad.yaml", &text);
        let r = p.run(&["run", "pipelines/bad.yaml"]);
        assert_eq!(r.code, 2, "{what}: {}", r.describe());
        assert!(r.stdout.is_empty(), "{what}: {}", r.describe());
        out.push_str(&format!("{what}:\n{}\n", r.stderr));
    }
    for args in [["--jobs", "0"], ["--threads", "10000"]] {
        let r = p.run(&["run", "pipelines/demo.yaml", args[0], args[1]]);
        assert_eq!(r.code, 2, "{}", r.describe());
        let first = r.stderr.lines().next().unwrap_or("");
        out.push_str(&format!("{} {}:\n{first}\n\n", args[0], args[1]));
    }
    insta::assert_snapshot!("bad_input", out);
}

#[test]
fn a_closed_stdout_ends_the_command_quietly() {
    let p = Project::new("snap-pipe");
    p.write("pipelines/demo.yaml", DEMO);
    let mut child = p
        .command(&["dag", "pipelines/demo.yaml", "--dot"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the reader goes away before the command writes
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert_eq!(status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    assert_eq!(stderr, "");
}

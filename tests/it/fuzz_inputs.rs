//! Fuzzing of every input, driven by proptest (cargo fuzz needs a nightly toolchain, which this
//! project does not assume): mutated pipeline files through the parser and the graph check, and
//! mutated Parquet files and hostile values through every table reader and into a simulation.
//! Nothing may panic, every refusal is a message, and each case ends within a bounded time.
//! Failing cases that proptest finds are kept in `tests/fuzz_inputs.proptest-regressions` and
//! replayed first on every run: the seeds corpus.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, UInt32Array};
use edem_pipe::kernel::*;
use edem_pipe::pipeline::{budget, dag, spec};
use edem_pipe::tables::{Table, read_parquet, write_parquet};
use edem_pipe::tables::{events as event_tables, state as state_tables};
use proptest::prelude::*;

/// Texts to start from: the paper pipeline and every bad pipeline of the corpus.
fn seeds() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = vec![std::fs::read_to_string(root.join("pipelines/paper.yaml")).unwrap()];
    let mut bad: Vec<PathBuf> = std::fs::read_dir(root.join("tests/bad_pipelines"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    bad.sort();
    out.extend(bad.iter().map(|p| std::fs::read_to_string(p).unwrap()));
    out
}

/// Tokens that break YAML or the schema in known ways.
const HOSTILE: &[&str] = &[
    "&a [*a, *a, *a, *a]",
    "*a",
    "*undefined",
    ".nan",
    "-.inf",
    ".inf",
    "1e999",
    "-1e-999",
    "18446744073709551616",
    "-9223372036854775809",
    "0x7fffffff",
    "\t",
    "{",
    "}",
    "[",
    "]",
    ": ",
    "- ",
    "? ",
    "!!binary aGVsbG8=",
    "!!python/object:os.system",
    "<<: *a",
    "~",
    "|",
    ">-",
    "'",
    "\"",
    "#",
    "\n",
    "\r\n",
    "%YAML 1.1\n",
    "---\n",
    "...\n",
    "\u{feff}",
    "\u{0}",
    "\u{202e}",
    "kind: lattice",
    "needs: [",
    "needs: [a, a]",
    "seed: -1",
    "rows: 1e30",
    "dt: 0",
    "stages: {}",
    "fault: {kind: bond, needs: fault}",
    // the work budget and the plans: tiny steps, huge times, sizes, groups, counts
    "1.0e-12",
    "1.0e9",
    "1e300",
    "-1.0e6",
    "dt: 1.0e-300",
    "rate: 1.0e-9",
    "max_steps: 0",
    "max_memory: 1 B",
    "driven: botom",
    "ends: [left, rigth]",
    "count: 100000",
    "columns: 100000000",
    "bin: 1e-300",
    "cases: [{stage: nowhere, label: x, paper: y}]",
];

#[derive(Clone, Debug)]
enum Edit {
    Delete(f64, usize),
    Insert(f64, usize),
    DuplicateLine(f64),
    Byte(f64, u8),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (0.0..1.0f64, 1..40usize).prop_map(|(a, n)| Edit::Delete(a, n)),
        (0.0..1.0f64, 0..HOSTILE.len()).prop_map(|(a, t)| Edit::Insert(a, t)),
        (0.0..1.0f64).prop_map(Edit::DuplicateLine),
        (0.0..1.0f64, any::<u8>()).prop_map(|(a, b)| Edit::Byte(a, b)),
    ];
    prop::collection::vec(edit, 1..6)
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for e in edits {
        let at = |a: f64, len: usize| ((a * len as f64) as usize).min(len);
        match *e {
            Edit::Delete(a, n) => {
                let i = at(a, bytes.len());
                let j = (i + n).min(bytes.len());
                bytes.drain(i..j);
            }
            Edit::Insert(a, t) => {
                let i = at(a, bytes.len());
                bytes.splice(i..i, HOSTILE[t].bytes());
            }
            Edit::DuplicateLine(a) => {
                let i = at(a, bytes.len());
                let start = bytes[..i]
                    .iter()
                    .rposition(|&b| b == b'\n')
                    .map_or(0, |p| p + 1);
                let end = bytes[i..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(bytes.len(), |p| i + p + 1);
                let line = bytes[start..end].to_vec();
                bytes.splice(end..end, line);
            }
            Edit::Byte(a, b) => {
                let i = at(a, bytes.len());
                if i < bytes.len() {
                    bytes[i] = b;
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Parses and checks like `edem-pipe run` does before it runs anything; panics are failures.
fn check_pipeline(text: &str) -> Result<(), String> {
    let started = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        spec::parse("fuzz.yaml", text).and_then(|p| {
            let graph = dag::build(&p)?;
            budget::check(&p, &graph).map(|plans| (p.budget, plans))
        })
    }))
    .map_err(|_| format!("the parser panicked on:\n{text}"))?;
    if started.elapsed() > Duration::from_secs(2) {
        return Err(format!("took {:?} on:\n{text}", started.elapsed()));
    }
    match outcome {
        Err(e) => {
            let message = e.to_string();
            if !message.starts_with("fuzz.yaml") || message.len() < 12 {
                return Err(format!("an unclear message '{message}' for:\n{text}"));
            }
        }
        // what is accepted has bounded work: every plan within the budget
        Ok((budget, plans)) => {
            for plan in plans {
                if plan.work.steps > budget.max_steps || plan.work.memory > budget.max_memory {
                    return Err(format!(
                        "accepted over its budget ({:?}):\n{text}",
                        plan.work
                    ));
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

    #[test]
    fn mutated_pipeline_files_are_parsed_or_refused_with_a_message(
        seed in 0..64usize,
        edits in edits(),
    ) {
        let seeds = seeds();
        let text = apply(&seeds[seed % seeds.len()], &edits);
        if let Err(e) = check_pipeline(&text) {
            prop_assert!(false, "{}", e);
        }
    }
}

#[test]
fn hostile_pipeline_files_are_refused_quickly() {
    let base =
        "pipeline: p\nseed: 1\nstages:\n  a: {kind: lattice, rows: 2, columns: 2, radius: 1.0}\n";
    let laughs = {
        let mut t = String::from(
            "pipeline: p\nseed: 1\nx0: &x0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n",
        );
        for k in 1..12 {
            let prev = format!("*x{}", k - 1);
            t.push_str(&format!(
                "x{k}: &x{k} [{}]\n",
                [prev.as_str(); 9].join(", ")
            ));
        }
        t + "stages: {}\n"
    };
    let cases = [
        format!("{base}{}\n", "[".repeat(100_000)),
        format!(
            "{base}deep: {}{}\n",
            "{a: ".repeat(50_000),
            "}".repeat(50_000)
        ),
        laughs,
        format!(
            "{base}  b: {{kind: lattice, rows: {}, columns: 2, radius: 1.0}}\n",
            "9".repeat(10_000)
        ),
        format!("{base}  c: {{kind: lattice, rows: 2, columns: 2, radius: .nan}}\n"),
        format!("{base}  d: {{kind: lattice, rows: 2, columns: 2, radius: -.inf}}\n"),
        format!("{base}  a: {{kind: lattice, rows: 3, columns: 2, radius: 1.0}}\n"),
        base.replace("  a:", "\ta:"),
        format!("{base}{}", "  # comment\n".repeat(200_000)),
        // one anchor of 1,000 items aliased 100,000 times: 1e8 nodes (12.6 s and 7.2 GB
        // before the node budget)
        {
            let items: Vec<String> = (0..1000).map(|k| format!("k{k}: {k}")).collect();
            format!(
                "{base}x: &a {{{}}}\ny: [{}]\n",
                items.join(", "),
                ["*a"; 100_000].join(", ")
            )
        },
        // 600,000 nodes in a flat list, under the size limit
        format!("{base}y: [{}]\n", ["1"; 600_000].join(",")),
    ];
    for (n, text) in cases.iter().enumerate() {
        let started = Instant::now();
        let r = catch_unwind(AssertUnwindSafe(|| spec::parse("hostile.yaml", text)));
        let elapsed = started.elapsed();
        let r = r.unwrap_or_else(|_| panic!("case {n}: panicked"));
        assert!(elapsed < Duration::from_secs(2), "case {n}: {elapsed:?}");
        let e = r.expect_err("refused");
        assert!(e.to_string().starts_with("hostile.yaml"), "case {n}: {e}");
    }
}

/// A small model's state tables and a cracks table, as a stage writes them.
fn tables() -> Vec<Table> {
    let m = Material::paper_table_6_1();
    let supports = LatticeSupports {
        bottom_row: true,
        top_row: true,
        end_columns: false,
    };
    let lattice = square_lattice(3, 4, 2.5, 5.0, supports, 0, &m);
    let p = PoreSpringSet::bond(&lattice.elements, &[m]);
    let mut sim =
        Simulation::new(lattice.elements, p, vec![m], SceneConfig::new(5e-5, 0.25)).unwrap();
    sim.pore_springs.crack(0, BreakCause::Tension, 0);
    sim.run(20);
    let groups = vec!["inner"; sim.elements.len()];
    let mut t = state_tables::snapshot_tables(&sim.snapshot(), &groups);
    let event = BreakEvent {
        time: 1e-3,
        step: 20,
        pore_spring: 0,
        i: 0,
        j: 1,
        x: 2.5,
        z: 0.0,
        cause: BreakCause::Shear,
        normal_force: 1e6,
        shear_force: 2e6,
    };
    t.push(event_tables::cracks_table(&[event, event]));
    t
}

/// Reads a table file and hands it to its reader (and a model on to a simulation).
fn read_as(name: &str, path: &Path, all: &[Table]) -> Result<(), String> {
    let batch = read_parquet(path).map_err(|e| e.to_string())?;
    consume(name, batch, all)
}

fn consume(name: &str, batch: RecordBatch, all: &[Table]) -> Result<(), String> {
    match name {
        "cracks" => event_tables::cracks_from(&batch)
            .map(|_| ())
            .map_err(|e| e.to_string()),
        _ => {
            let mut tables = all.to_vec();
            let slot = tables
                .iter_mut()
                .find(|t| t.name == name)
                .expect("known table");
            slot.batch = batch;
            let (snapshot, _) = state_tables::snapshot_from(&tables).map_err(|e| e.to_string())?;
            let config = SceneConfig::new(5e-5, 0.25);
            let mut sim = Simulation::resume(snapshot, config).map_err(|e| e.to_string())?;
            let mut guard = Guard::new(GuardLimits::default());
            guard.check(&sim).map_err(|e| e.to_string())?;
            sim.run(3);
            Ok(())
        }
    }
}

fn temp(name: &str) -> PathBuf {
    let dir = crate::support::temp_dir("fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 384, ..ProptestConfig::default() })]

    #[test]
    fn corrupted_parquet_files_are_refused_without_a_panic(
        which in 0..7usize,
        flips in prop::collection::vec((0.0..1.0f64, any::<u8>()), 0..8),
        cut in prop::option::of(0.0..1.0f64),
    ) {
        let all = tables();
        let table = &all[which % all.len()];
        let path = temp(&format!("{}-{which}.parquet", table.name));
        write_parquet(&path, table, &[]).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        for (a, b) in &flips {
            let i = ((a * bytes.len() as f64) as usize).min(bytes.len() - 1);
            bytes[i] ^= b;
        }
        if let Some(c) = cut {
            bytes.truncate((c * bytes.len() as f64) as usize);
        }
        std::fs::write(&path, &bytes).unwrap();
        let started = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| read_as(&table.name, &path, &all)));
        prop_assert!(outcome.is_ok(), "a reader panicked on a corrupted {}", table.name);
        prop_assert!(started.elapsed() < Duration::from_secs(2));
        if let Ok(Err(message)) = outcome {
            prop_assert!(!message.is_empty());
        }
    }

    #[test]
    fn hostile_values_in_valid_tables_are_refused_or_run_without_a_panic(
        which in 0..7usize,
        column in 0..32usize,
        row in 0..64usize,
        value in prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(-1.0), Just(0.0), Just(1e300), Just(-1e300)
        ],
        index in prop_oneof![Just(u32::MAX), Just(0u32), Just(12u32), Just(13u32)],
    ) {
        let all = tables();
        let table = &all[which % all.len()];
        let batch = &table.batch;
        prop_assume!(batch.num_columns() > 0 && batch.num_rows() > 0);
        let c = column % batch.num_columns();
        let r = row % batch.num_rows();
        let mut columns: Vec<ArrayRef> = batch.columns().to_vec();
        let old = &columns[c];
        let replaced: Option<ArrayRef> = if let Some(a) = old.as_any().downcast_ref::<Float64Array>() {
            let mut v: Vec<f64> = a.values().to_vec();
            v[r] = value;
            Some(std::sync::Arc::new(Float64Array::from(v)))
        } else if let Some(a) = old.as_any().downcast_ref::<UInt32Array>() {
            let mut v: Vec<u32> = a.values().to_vec();
            v[r] = index;
            Some(std::sync::Arc::new(UInt32Array::from(v)))
        } else {
            None
        };
        prop_assume!(replaced.is_some());
        columns[c] = replaced.unwrap();
        let hostile = RecordBatch::try_new(batch.schema(), columns).unwrap();
        prop_assert_eq!(hostile.num_rows(), batch.num_rows());
        let outcome = catch_unwind(AssertUnwindSafe(|| consume(&table.name, hostile, &all)));
        prop_assert!(outcome.is_ok(), "panicked: {} column {} row {} = {}/{}", table.name, batch.schema().field(c).name(), r, value, index);
    }
}

/// Parsing, the graph and the plans are linear in the number of stages: 10,000 stages took
/// 64 s when every field lookup scanned the file and the scheduler rescanned its queue.
#[test]
fn ten_thousand_stages_parse_plan_and_order_in_linear_time() {
    let mut text = String::from(
        "pipeline: many\nseed: 1\nmaterials:\n  rock: {preset: paper-table-6-1}\nstages:\n  s0: {kind: lattice, material: rock, rows: 5, columns: 10, radius: 2.5}\n",
    );
    for k in 1..10_000 {
        text.push_str(&format!("  s{k}:\n    kind: bond\n    needs: s{}\n", k - 1));
    }
    let started = Instant::now();
    let p = spec::parse("many.yaml", &text).expect("a valid pipeline");
    let graph = dag::build(&p).expect("no cycle");
    let plans = budget::check(&p, &graph).expect("within the budget");
    let elapsed = started.elapsed();
    assert_eq!(graph.order.len(), 10_000);
    assert_eq!(graph.order[9_999], 9_999);
    assert_eq!(plans.len(), 10_000);
    // the last bond stage is given the lattice through 9,999 bond stages
    let model = plans[9_999].model.as_ref().expect("a bonded model");
    assert_eq!(model.elements, 50);
    assert!(elapsed < Duration::from_secs(5), "{elapsed:?}");
}

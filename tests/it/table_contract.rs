//! The contract every table of a paper run keeps for scripts: no NaN in any float column, no
//! sentinel integers, no yes/no words where a bool belongs, a unit on every numeric column,
//! the provenance on the Arrow schema, and a `stage` column on every event table.

use std::path::{Path, PathBuf};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use edem_pipe::tables::provenance::STATE_TABLES;
use edem_pipe::tables::{UNIT_KEY, read_parquet};

use crate::support::{paper, stage_dir};

const PROVENANCE: [&str; 10] = [
    "edem_pipe.format",
    "edem_pipe.pipeline",
    "edem_pipe.stage",
    "edem_pipe.kind",
    "edem_pipe.key",
    "edem_pipe.seed",
    "edem_pipe.code_fingerprint",
    "edem_pipe.params",
    "edem_pipe.table",
    "edem_pipe.units",
];

fn tables() -> Vec<(PathBuf, String, RecordBatch)> {
    // every stage's folder, a matrix's expansions under `<matrix>/<key>=<value>/...`
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let path = e.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|x| x == "parquet")
                && dir.join("manifest.json").is_file()
            {
                out.push(path);
            }
        }
    }
    let root = paper().dir.join("results/paper");
    let mut files = Vec::new();
    walk(&root, &mut files);
    files
        .into_iter()
        .map(|path| {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            let batch = read_parquet(&path).unwrap();
            (path, name, batch)
        })
        .collect()
}

/// What a column breaks of the contract, if anything.
fn broken(name: &str, column: &dyn Array, unit: Option<&String>) -> Option<String> {
    let numeric = !matches!(column.data_type(), DataType::Utf8 | DataType::Boolean);
    if numeric && unit.is_none() {
        return Some(format!(
            "{name}: a {} column without a unit",
            column.data_type()
        ));
    }
    let sentinel = |v: u64| v >= i64::MAX as u64;
    match column.data_type() {
        DataType::Float64 => {
            let c = column.as_primitive::<Float64Type>();
            let bad = c.iter().flatten().filter(|v| !v.is_finite()).count();
            (bad > 0).then(|| format!("{name}: {bad} values that are NaN or infinite"))
        }
        DataType::UInt64 => {
            let c = column.as_primitive::<UInt64Type>();
            let bad = c.iter().flatten().filter(|&v| sentinel(v)).count();
            (bad > 0).then(|| format!("{name}: {bad} sentinel values"))
        }
        DataType::Int64 => {
            let c = column.as_primitive::<Int64Type>();
            let bad = c.iter().flatten().filter(|v| v.abs() == i64::MAX).count();
            (bad > 0).then(|| format!("{name}: {bad} sentinel values"))
        }
        DataType::UInt32 => {
            let c = column.as_primitive::<UInt32Type>();
            let bad = c.iter().flatten().filter(|&v| v == u32::MAX).count();
            (bad > 0).then(|| format!("{name}: {bad} sentinel values"))
        }
        DataType::Utf8 => {
            let words: std::collections::BTreeSet<&str> =
                column.as_string::<i32>().iter().flatten().collect();
            let yes_no = !words.is_empty() && words.iter().all(|w| *w == "yes" || *w == "no");
            let empty = words.contains("");
            if yes_no {
                Some(format!("{name}: yes/no words where a bool belongs"))
            } else if empty {
                Some(format!("{name}: an empty word where null belongs"))
            } else {
                None
            }
        }
        _ => None,
    }
}

#[test]
fn every_table_of_a_paper_run_keeps_the_contract_scripts_rely_on() {
    let tables = tables();
    assert!(tables.len() > 250, "{} tables", tables.len());
    let mut problems = Vec::new();
    for (path, name, batch) in &tables {
        let shown = path.display();
        let schema = batch.schema();
        for key in PROVENANCE {
            if !schema.metadata().contains_key(key) {
                problems.push(format!("{shown}: no '{key}' on the schema"));
            }
        }
        let root = paper().dir.join("results/paper");
        let folder = path.parent().unwrap().strip_prefix(&root).unwrap();
        let named = schema
            .metadata()
            .get("edem_pipe.stage")
            .map(|s| stage_dir(s));
        if named.as_deref() != Some(&*folder.to_string_lossy()) {
            problems.push(format!("{shown}: the schema names another stage"));
        }
        let event = !STATE_TABLES.contains(&name.as_str());
        if event != schema.field_with_name("stage").is_ok() {
            problems.push(format!("{shown}: 'stage' column present: {}", !event));
        }
        for (field, column) in schema.fields().iter().zip(batch.columns()) {
            // a `collect` table's matrix parameter holds the values as the stages' names spell
            // them; its unit is the parameter's own (README), not restated
            let swept = field.metadata().get("matrix_parameter").is_some();
            let unit = field.metadata().get(UNIT_KEY);
            let unit = if swept { Some(&String::new()) } else { unit };
            if let Some(p) = broken(field.name(), column, unit) {
                problems.push(format!("{shown}: {p}"));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn missing_values_are_null_and_answers_are_bools() {
    let tables = tables();
    let find = |stage: &str, table: &str| {
        tables
            .iter()
            .find(|(p, n, _)| n == table && p.parent().unwrap().ends_with(stage_dir(stage)))
            .map(|(_, _, b)| b.clone())
            .unwrap_or_else(|| panic!("no {stage}/{table}"))
    };
    // An arrested rupture has no rupture velocity: null, not NaN.
    let arrested = find("barrier[scale=beta,factor=1.2]", "summary");
    let vr = arrested.column_by_name("rupture_velocity_m_per_s").unwrap();
    assert!(vr.is_null(0));
    let answer = arrested.column_by_name("arrested").unwrap();
    assert_eq!(answer.data_type(), &DataType::Boolean);
    assert!(answer.as_boolean().value(0));
    // An intact pore spring has no break step, cause or break forces.
    let springs = find("standard", "pore_springs");
    let state = springs.column_by_name("state").unwrap().as_string::<i32>();
    let step = springs.column_by_name("broken_at_step").unwrap();
    let cause = springs.column_by_name("cause").unwrap();
    let intact = (0..springs.num_rows())
        .filter(|&k| state.value(k) == "intact")
        .collect::<Vec<_>>();
    assert!(!intact.is_empty());
    assert!(intact.iter().all(|&k| step.is_null(k) && cause.is_null(k)));
    assert!((0..springs.num_rows()).any(|k| !step.is_null(k)));
    // Counts are integers.
    let counts = find("shear-box", "crack_counts");
    let cracks = counts.column_by_name("cracks").unwrap();
    assert_eq!(cracks.data_type(), &DataType::Int64);
}

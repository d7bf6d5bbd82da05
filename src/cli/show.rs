//! `edem-pipe show PIPELINE STAGE`: the stage's manifest, its tables with schemas and row
//! counts, and its summary row.

use std::path::Path;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type};
use arrow_schema::DataType;

use super::{Exit, check_stage_names, load};
use crate::pipeline::executor::{self, Status, load_tables, read_manifest};

/// Prints what the cache holds for a stage.
pub fn show(pipeline: &Path, stage: &str, cache: Option<&Path>) -> Exit {
    let loaded = match load(pipeline, cache) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::BadInput;
        }
    };
    if let Err(e) = check_stage_names(&loaded, &[stage.to_string()], "show") {
        eprintln!("error: {e}");
        return Exit::BadInput;
    }
    let reports = match executor::plan(
        &loaded.pipeline,
        &loaded.dag,
        &loaded.store,
        &[stage.to_string()],
    ) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::StageFailed;
        }
    };
    let Some(report) = reports.iter().find(|r| r.stage == stage) else {
        return Exit::StageFailed;
    };
    if report.status != Status::Cached {
        eprintln!(
            "stage '{stage}' is not in the cache ({}): run it first",
            report.reason
        );
        return Exit::StageFailed;
    }
    let dir = loaded.store.object_dir(&report.key);
    let (manifest, tables) = match (read_manifest(&dir), load_tables(&dir)) {
        (Ok(m), Ok(t)) => (m, t),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {}: {e}", dir.display());
            return Exit::StageFailed;
        }
    };
    println!(
        "stage {stage} ({}), key {}",
        manifest["kind"].as_str().unwrap_or(""),
        report.key
    );
    println!("object {}", dir.display());
    println!(
        "manifest:\n{}",
        serde_json::to_string_pretty(&manifest).unwrap_or_default()
    );
    for t in &tables {
        println!("table {} ({} rows)", t.name, t.batch.num_rows());
        for f in t.batch.schema().fields() {
            println!("  {:<20} {}", f.name(), f.data_type());
        }
    }
    if let Some(summary) = tables.iter().find(|t| t.name == "summary") {
        println!("summary:");
        for (k, f) in summary.batch.schema().fields().iter().enumerate() {
            let c = summary.batch.column(k);
            let value = match f.data_type() {
                DataType::Float64 => format!("{}", c.as_primitive::<Float64Type>().value(0)),
                DataType::Int64 => format!("{}", c.as_primitive::<Int64Type>().value(0)),
                DataType::Utf8 => c.as_string::<i32>().value(0).to_string(),
                other => format!("({other})"),
            };
            println!("  {:<20} {value}", f.name());
        }
    }
    Exit::Ok
}

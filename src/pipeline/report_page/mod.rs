//! `results/<pipeline>/report.html` and `report.md`: every stage of the pipeline, in run
//! order, with its figures, its summary (each figure with its unit and meaning, and the
//! paper's value where the paper gives one), its tables and their columns with units, and its
//! provenance (key, code fingerprint, parameters, times); at the top the pipeline file's hash,
//! the seed, and the rupture and crust experiments beside the paper. The page is one file with
//! its style inline and the figures linked by relative paths into the stages' folders beside
//! it, so it opens from disk with no server and no network; a few lines of script mark a
//! figure that did not load.

mod html;
mod markdown;
mod paper;

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use serde_json::Value;
use sha2::{Digest, Sha256};

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::executor::{StageReport, Status, pictures, read_manifest, table_files};
use super::spec::Pipeline;
use crate::tables::summary::{Value as Figure, value};
use crate::tables::{Table, UNIT_KEY, hex, read_parquet, unit_of};

/// One stage as the page shows it.
pub struct StagePage {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: String,
    /// The stages it needs.
    pub needs: Vec<String>,
    /// What the run did with it (`ran`, `cached`, `failed: ...`).
    pub status: String,
    /// Its key figure.
    pub key_figure: String,
    /// Its folder under `results/<pipeline>/`, `/`-separated.
    pub folder: String,
    /// Its manifest, when its object exists.
    pub manifest: Option<Value>,
    /// Its summary rows: (figure, value shown, unit, meaning, the paper's).
    pub summary: Vec<[String; 5]>,
    /// Its tables: (name, rows, columns as `name [unit]`).
    pub tables: Vec<(String, usize, Vec<String>)>,
    /// Its figures: (title, about, png path from the page, svg path).
    pub figures: Vec<[String; 4]>,
    /// Figures that had nothing to show or failed, with why.
    pub missing: Vec<String>,
}

/// The page's content.
pub struct Page {
    /// The pipeline's name.
    pub pipeline: String,
    /// Its file, as given.
    pub file: String,
    /// The sha256 of the file's bytes.
    pub file_sha256: String,
    /// Its seed.
    pub seed: u64,
    /// The binary's code fingerprint.
    pub code: String,
    /// The stages, in run order.
    pub stages: Vec<StagePage>,
    /// The rupture cases beside the paper (the report stage's `cases` table), as rows of
    /// (case, stage, Vr km/s, Vr/Vp, outcome, paper).
    pub cases: Vec<[String; 6]>,
    /// The crust experiments beside the paper: (stage, figure, ours, the paper's).
    pub crust: Vec<[String; 4]>,
}

fn status(s: &Status) -> String {
    match s {
        Status::Cached => "cached".into(),
        Status::CachedByAnotherRun => "cached (made by another run)".into(),
        Status::Ran(why) => format!("ran ({why})"),
        Status::WouldRun(why) => format!("not run ({why})"),
        Status::Failed(_, e) => format!("FAILED: {e}"),
        Status::Skipped => "skipped: a stage it needs failed".into(),
    }
}

/// A summary figure for people.
fn shown(v: &Figure) -> String {
    match v {
        Figure::Number(x) => crate::report::chart::tick(*x),
        Figure::Count(n) => n.to_string(),
        Figure::Text(t) => t.clone(),
        Figure::Bool(b) => crate::tables::summary::yes_no(*b).into(),
        Figure::Missing => "not measured".into(),
    }
}

fn summary_rows(
    (kind, stage): (&str, &str),
    tables: &[Table],
    manifest: Option<&Value>,
) -> Vec<[String; 5]> {
    let Some(summary) = Table::find(tables, "summary") else {
        return Vec::new();
    };
    let declared: Vec<&Value> = manifest
        .and_then(|m| m["figures"].as_array())
        .map(|a| a.iter().collect())
        .unwrap_or_default();
    let schema = summary.batch.schema();
    schema
        .fields()
        .iter()
        .filter(|f| f.name() != "stage")
        .filter_map(|f| {
            let name = f.name();
            let v = value(&summary.batch, name)?;
            let meaning = declared
                .iter()
                .find(|d| d["name"] == name.as_str())
                .and_then(|d| d["meaning"].as_str())
                .unwrap_or("")
                .to_string();
            let unit = unit_of(&summary.batch, name).unwrap_or_default();
            let paper = paper::statement(kind, stage, name)
                .unwrap_or("")
                .to_string();
            Some([name.clone(), shown(&v), unit, meaning, paper])
        })
        .collect()
}

/// An object's tables from their Parquet footers alone (names, rows, columns with units): a
/// `frames` table of millions of rows costs no more than a summary.
fn table_list(dir: &Path) -> io::Result<Vec<(String, usize, Vec<String>)>> {
    let mut out = Vec::new();
    for name in table_files(dir)? {
        let file = fs::File::open(dir.join(&name))?;
        let reader = ParquetRecordBatchReaderBuilder::try_new(file).map_err(io::Error::other)?;
        let rows = reader.metadata().file_metadata().num_rows().max(0) as usize;
        let columns = reader
            .schema()
            .fields()
            .iter()
            .map(|f| match f.metadata().get(UNIT_KEY) {
                Some(u) if !u.is_empty() => format!("{} [{u}]", f.name()),
                _ => f.name().clone(),
            })
            .collect();
        out.push((name.trim_end_matches(".parquet").to_string(), rows, columns));
    }
    Ok(out)
}

/// The tables the page reads whole: the summary, and a report's cases.
fn small_tables(dir: &Path) -> io::Result<Vec<Table>> {
    let mut out = Vec::new();
    for name in ["summary", "cases"] {
        let path = dir.join(format!("{name}.parquet"));
        if path.is_file() {
            out.push(Table::new(name, read_parquet(&path)?));
        }
    }
    Ok(out)
}

fn figure_list(dir: &Path, folder: &str) -> (Vec<[String; 4]>, Vec<String>) {
    let Some(index) = pictures::index(dir) else {
        return (Vec::new(), Vec::new());
    };
    let path = |f: &Value, ext: &str| {
        format!(
            "{folder}/{}/{}",
            pictures::FOLDER,
            f[ext].as_str().unwrap_or("")
        )
    };
    let figures = index["figures"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|f| {
                    [
                        f["title"].as_str().unwrap_or("").to_string(),
                        f["about"].as_str().unwrap_or("").to_string(),
                        path(f, "png"),
                        path(f, "svg"),
                    ]
                })
                .collect()
        })
        .unwrap_or_default();
    let mut missing: Vec<String> = index["nothing_to_show"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|n| n.as_str())
                .map(|n| format!("{n}: its tables hold nothing to show"))
                .collect()
        })
        .unwrap_or_default();
    if let Some(failed) = index["failed"].as_array() {
        missing.extend(failed.iter().map(|f| {
            format!(
                "{}: could not be drawn ({})",
                f["name"].as_str().unwrap_or(""),
                f["error"].as_str().unwrap_or("")
            )
        }));
    }
    (figures, missing)
}

/// Gathers the page from the run's reports and the objects in the store.
pub fn gather(
    p: &Pipeline,
    file: &Path,
    objects: &[(String, PathBuf)],
    reports: &[StageReport],
) -> io::Result<Page> {
    let bytes = fs::read(file)?;
    let mut stages = Vec::new();
    let mut cases = Vec::new();
    let mut crust = Vec::new();
    for r in reports {
        let Some(stage) = p.stages.iter().find(|s| s.name == r.stage) else {
            continue;
        };
        let folder = stage.results_path().to_string_lossy().replace('\\', "/");
        let dir = objects.iter().find(|(n, _)| n == &r.stage).map(|(_, d)| d);
        let (manifest, tables, listed) = match dir {
            Some(d) => (read_manifest(d).ok(), small_tables(d)?, table_list(d)?),
            None => (None, Vec::new(), Vec::new()),
        };
        let summary = summary_rows((stage.kind.name, &stage.name), &tables, manifest.as_ref());
        for row in summary.iter().filter(|row| !row[4].is_empty()) {
            crust.push([
                stage.name.clone(),
                row[0].clone(),
                format!("{} {}", row[1], unit_word(&row[2])),
                row[4].clone(),
            ]);
        }
        if let Some(t) = Table::find(&tables, "cases") {
            cases.extend(paper::cases(t));
        }
        let (figures, missing) = dir.map(|d| figure_list(d, &folder)).unwrap_or_default();
        stages.push(StagePage {
            name: stage.name.clone(),
            kind: stage.kind.name.to_string(),
            needs: stage.needs.clone(),
            status: status(&r.status),
            key_figure: r.key_figure.clone(),
            folder,
            manifest,
            summary,
            tables: listed,
            figures,
            missing,
        });
    }
    Ok(Page {
        pipeline: p.name.clone(),
        file: file.display().to_string(),
        file_sha256: hex(&Sha256::digest(&bytes)),
        seed: p.seed,
        code: crate::pipeline::fingerprint::CODE_FINGERPRINT.to_string(),
        stages,
        cases,
        crust,
    })
}

/// A unit after a number: none for `1`.
fn unit_word(unit: &str) -> &str {
    if unit == "1" { "" } else { unit }
}

/// Writes `report.html` and `report.md` into `dir` (`results/<pipeline>/`); returns their paths.
pub fn write(dir: &Path, page: &Page) -> io::Result<[PathBuf; 2]> {
    let html_path = dir.join("report.html");
    let md_path = dir.join("report.md");
    for (path, text) in [
        (&html_path, html::page(page)),
        (&md_path, markdown::page(page)),
    ] {
        let temp = path.with_extension(format!("tmp{}", std::process::id()));
        fs::write(&temp, text)?;
        fs::rename(&temp, path)?;
    }
    Ok([html_path, md_path])
}

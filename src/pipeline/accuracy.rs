//! The accuracy study of a pipeline (`edem-pipe accuracy PIPELINE`): each `collect` stage is a
//! case (`standard-study`: the standard rupture's runs), each stage it collects a run. For
//! every figure asked for, the reference is the dt -> 0 limit of the runs that sweep
//! `dt_fraction` with the verlet integrator (Richardson where the sequence is regular, else the
//! finest run; `report/convergence.rs`); every run's error is against it. A run's cost is what
//! its manifest records: wall and CPU seconds, peak memory, elements, steps. The Pareto front
//! is over (wall s, error of the case's headline figure). Nothing here runs a stage: it reads
//! the cache of a pipeline that ran.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::executor::{StageReport, Status, load_tables, read_manifest};
use super::spec::Pipeline;
use super::store::Store;
use crate::report::convergence::{self, Reference};
use crate::report::plot::{self, Panel, Series};
use crate::tables::{Columns, Table, TableBuilder};

/// The figures a study reports by default, in headline order.
pub const FIGURES: [&str; 4] = [
    "vr_over_vp",
    "arrest_x_m",
    "cracks",
    "energy_released_by_cracks_j",
];

/// One run of a case.
#[derive(Clone, Debug)]
pub struct Run {
    /// Its stage.
    pub stage: String,
    /// Its family of settings (`dt, integrator=verlet`, `effects`, `resolution`).
    pub family: String,
    /// Its matrix values.
    pub values: Vec<(String, String)>,
    /// Each figure asked for (None: not reported or not measured).
    pub figures: BTreeMap<String, Option<f64>>,
    /// Its time step, s.
    pub dt: Option<f64>,
    /// Its integrator.
    pub integrator: Option<String>,
    /// Wall seconds (NaN where the manifest records none: written as null, shown as `-`,
    /// off the Pareto front and the plot).
    pub wall: f64,
    /// CPU seconds.
    pub cpu: Option<f64>,
    /// Peak resident memory of the process while it ran, bytes.
    pub peak_memory: Option<u64>,
    /// Whether no other stage ran in its process while it did, so that its wall and CPU
    /// seconds and peak memory are its own (None: its manifest predates the record).
    pub alone: Option<bool>,
    /// Elements of its model.
    pub elements: Option<u64>,
    /// Time steps.
    pub steps: Option<u64>,
}

impl Run {
    fn value(&self, key: &str) -> Option<&str> {
        self.values
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// Whether it is one of the dt series of the verlet integrator (a matrix over
    /// `dt_fraction` alone).
    fn in_dt_series(&self) -> bool {
        self.value("dt_fraction").is_some()
            && self.integrator.as_deref() == Some("verlet")
            && self.values.len() == 1
    }

    /// Its setting for people: its matrix values, or its stage.
    pub fn setting(&self) -> String {
        if self.values.is_empty() {
            self.stage.clone()
        } else {
            let v: Vec<String> = self
                .values
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect();
            v.join(", ")
        }
    }
}

/// One case: its runs, and each figure's reference.
#[derive(Clone, Debug)]
pub struct Case {
    /// The `collect` stage.
    pub name: String,
    /// Its runs, in the collect stage's order.
    pub runs: Vec<Run>,
    /// The figures that some run reports, in the order asked.
    pub figures: Vec<String>,
    /// The reference (dt -> 0) of each of them.
    pub references: BTreeMap<String, Reference>,
    /// The figure its Pareto front is over.
    pub headline: Option<String>,
    /// Whether each run is on that front.
    pub pareto: Vec<bool>,
}

/// The study: its cases and the wall seconds of every stage of the pipeline.
pub struct Study {
    /// The cases.
    pub cases: Vec<Case>,
    /// Wall seconds of every stage that made the cached objects, summed.
    pub total_wall: f64,
    /// Stages summed.
    pub stages: usize,
}

fn manifest_of(store: &Store, reports: &[StageReport], stage: &str) -> io::Result<Value> {
    let r = reports
        .iter()
        .find(|r| r.stage == stage)
        .ok_or_else(|| io::Error::other(format!("no stage '{stage}'")))?;
    read_manifest(&store.object_dir(&r.key))
}

/// Reads the study from the cache; `reports` is the plan of a pipeline that ran (every stage
/// cached), `figures` the figures to report.
pub fn gather(
    pipeline: &Pipeline,
    store: &Store,
    reports: &[StageReport],
    figures: &[String],
) -> io::Result<Study> {
    let mut total_wall = 0.0;
    let mut stages = 0;
    for r in reports {
        if matches!(r.status, Status::Cached | Status::CachedByAnotherRun) {
            let m = read_manifest(&store.object_dir(&r.key))?;
            total_wall += m["wall_seconds"].as_f64().unwrap_or(0.0);
            stages += 1;
        }
    }
    let mut cases = Vec::new();
    for stage in pipeline.stages.iter().filter(|s| s.kind.name == "collect") {
        let Some(report) = reports.iter().find(|r| r.stage == stage.name) else {
            continue;
        };
        let tables = load_tables(&store.object_dir(&report.key))?;
        let collected = Table::find(&tables, "collected")
            .ok_or_else(|| io::Error::other(format!("{} has no collected table", stage.name)))?;
        let runs = runs_of(store, reports, collected, figures)?;
        cases.push(case(&stage.name, runs, figures));
    }
    Ok(Study {
        cases,
        total_wall,
        stages,
    })
}

fn runs_of(
    store: &Store,
    reports: &[StageReport],
    collected: &Table,
    figures: &[String],
) -> io::Result<Vec<Run>> {
    let c = Columns(&collected.batch);
    let bad = |e: crate::tables::TableError| io::Error::other(e.to_string());
    let stages = c.strings("collected_stage").map_err(bad)?;
    let numbers = |name: &str| -> Vec<Option<f64>> {
        match collected.batch.column_by_name(name) {
            None => vec![None; stages.len()],
            Some(_) => c
                .opt_f64s(name)
                .or_else(|_| {
                    c.i64s(name)
                        .map(|v| v.into_iter().map(|x| Some(x as f64)).collect())
                })
                .unwrap_or_else(|_| vec![None; stages.len()]),
        }
    };
    let columns: Vec<(String, Vec<Option<f64>>)> =
        figures.iter().map(|f| (f.clone(), numbers(f))).collect();
    let dts = numbers("dt_s");
    let integrators: Vec<Option<String>> = c
        .opt_strings("integrator")
        .unwrap_or_else(|_| vec![None; stages.len()]);
    let mut runs = Vec::new();
    for (k, stage) in stages.iter().enumerate() {
        let m = manifest_of(store, reports, stage)?;
        let values = crate::stages::collect::matrix_values(stage);
        let base = stage.split('[').next().unwrap_or(stage);
        let family = family_of(base, &values);
        runs.push(Run {
            stage: stage.clone(),
            family,
            values,
            figures: columns.iter().map(|(f, v)| (f.clone(), v[k])).collect(),
            dt: dts[k],
            integrator: integrators[k].clone(),
            wall: m["wall_seconds"].as_f64().unwrap_or(f64::NAN),
            cpu: m["cpu_seconds"].as_f64(),
            peak_memory: m["peak_memory_bytes"].as_u64(),
            alone: m["ran_alone"].as_bool(),
            elements: m["rows"]["elements"].as_u64(),
            steps: m["steps"].as_u64(),
        });
    }
    Ok(runs)
}

/// A run's family: its matrix (or its stage, outside one), with `over dt` for a dt sweep.
fn family_of(base: &str, values: &[(String, String)]) -> String {
    if values.iter().any(|(k, _)| k == "dt_fraction") {
        format!("{base}, over dt")
    } else {
        base.to_string()
    }
}

fn case(name: &str, runs: Vec<Run>, figures: &[String]) -> Case {
    let mut references = BTreeMap::new();
    for f in figures {
        let points: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.in_dt_series())
            .filter_map(|r| Some((r.dt?, r.figures[f]?)))
            .collect();
        if let Some(reference) = convergence::reference(&points) {
            references.insert(f.clone(), reference);
        }
    }
    let headline = figures
        .iter()
        .find(|f| references.contains_key(*f))
        .cloned();
    let costs: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| match &headline {
            Some(h) => (
                r.wall,
                r.figures[h]
                    .map(|v| convergence::error(v, references[h].value))
                    .unwrap_or(f64::NAN),
            ),
            None => (r.wall, f64::NAN),
        })
        .collect();
    Case {
        name: name.to_string(),
        figures: figures
            .iter()
            .filter(|f| references.contains_key(*f))
            .cloned()
            .collect(),
        pareto: convergence::pareto(&costs),
        runs,
        references,
        headline,
    }
}

impl Case {
    /// The error of a run's figure against the reference.
    pub fn error(&self, run: &Run, figure: &str) -> Option<f64> {
        let v = run.figures.get(figure).copied().flatten()?;
        Some(convergence::error(v, self.references.get(figure)?.value))
    }
}

/// One row of the long table: the case, the run, its index, the figure.
type Row<'a> = (&'a Case, &'a Run, usize, &'a String);

/// The long table: a row per case, run and figure.
pub fn table(study: &Study) -> Table {
    let mut rows: Vec<Row> = Vec::new();
    for case in &study.cases {
        for (k, run) in case.runs.iter().enumerate() {
            for f in &case.figures {
                rows.push((case, run, k, f));
            }
        }
    }
    let col = |f: &dyn Fn(&Row) -> Option<f64>| rows.iter().map(f).collect::<Vec<_>>();
    TableBuilder::new("accuracy")
        .strings("case", rows.iter().map(|r| r.0.name.as_str()))
        .strings("stage", rows.iter().map(|r| r.1.stage.as_str()))
        .strings("family", rows.iter().map(|r| r.1.family.as_str()))
        .strings("setting", rows.iter().map(|r| r.1.setting()))
        .strings("figure", rows.iter().map(|r| r.3.as_str()))
        .opt_f64s("value", col(&|r| r.1.figures[r.3]))
        .opt_f64s("reference", col(&|r| Some(r.0.references[r.3].value)))
        .strings(
            "reference_method",
            rows.iter().map(|r| r.0.references[r.3].method.name()),
        )
        .opt_f64s("error", col(&|r| r.0.error(r.1, r.3)))
        .meta(
            "meaning",
            "|value - reference| / |reference| (absolute where the reference is 0)",
        )
        .unit("1")
        .opt_f64s("dt_s", col(&|r| r.1.dt))
        .unit("s")
        .opt_f64s("wall_s", col(&|r| Some(r.1.wall)))
        .unit("s")
        .opt_f64s("cpu_s", col(&|r| r.1.cpu))
        .unit("s")
        .opt_u64s("peak_memory_bytes", rows.iter().map(|r| r.1.peak_memory))
        .unit("B")
        .opt_bools("ran_alone", rows.iter().map(|r| r.1.alone))
        .meta(
            "meaning",
            "no other stage ran in its process while it did: wall_s, cpu_s and \
             peak_memory_bytes are its own",
        )
        .opt_u64s("elements", rows.iter().map(|r| r.1.elements))
        .unit("1")
        .opt_u64s("steps", rows.iter().map(|r| r.1.steps))
        .unit("1")
        .bools(
            "headline",
            rows.iter().map(|r| r.0.headline.as_ref() == Some(r.3)),
        )
        .bools("pareto", rows.iter().map(|r| r.0.pareto[r.2]))
        .meta(
            "meaning",
            "on the case's Pareto front of wall time against the headline figure's error",
        )
        .build()
}

fn shown(v: Option<f64>, digits: usize) -> String {
    v.filter(|v| v.is_finite()).map_or("-".into(), |v| {
        crate::tables::summary::significant(v, digits)
    })
}

fn reference_line(f: &str, r: &Reference) -> String {
    let how = match r.method.order() {
        Some(p) => format!("Richardson, observed order {p:.2}"),
        None if r.method.name() == "exact" => "the three finest runs agree exactly".into(),
        None => "not regular: the finest run".into(),
    };
    format!(
        "- `{f}`: {} ({how}; finest run {}; spread of the {} finest {})\n",
        shown(Some(r.value), 6),
        shown(Some(r.finest), 6),
        r.runs,
        shown(Some(r.spread), 3)
    )
}

/// Where a case ran other models (outside any matrix: other resolutions), each figure on each
/// beside the base model at 0.4 of the bound: a finer lattice is another model, so these are
/// compared, not extrapolated.
fn resolution_lines(out: &mut String, case: &Case) {
    let base = case.runs.iter().find(|r| {
        r.in_dt_series() && r.value("dt_fraction").and_then(|v| v.parse::<f64>().ok()) == Some(0.4)
    });
    let others: Vec<&Run> = case
        .runs
        .iter()
        .filter(|r| r.values.is_empty() && r.elements != base.and_then(|b| b.elements))
        .collect();
    let Some(base) = base.filter(|_| !others.is_empty()) else {
        return;
    };
    out.push_str("\nOn other models (elements; every run at 0.4 of its bound):\n\n");
    for f in &case.figures {
        let cells: Vec<String> = std::iter::once(base)
            .chain(others.iter().copied())
            .map(|r| {
                format!(
                    "{} at {}",
                    shown(r.figures[f], 4),
                    r.elements.map_or("-".into(), |e| e.to_string())
                )
            })
            .collect();
        let _ = writeln!(out, "- `{f}`: {}", cells.join(", "));
    }
}

/// The study in Markdown: per case, the references and a row per run by wall time.
pub fn markdown(study: &Study, pipeline: &str) -> String {
    let mut out = format!(
        "# Accuracy against cost: {pipeline}\n\nEach case's reference is the dt -> 0 limit of its \
         verlet runs over `dt_fraction` (the time step as a fraction of the stability bound). The \
         error of a run is |value - reference| / |reference|. Costs are the run's own: the \
         preparation it continues from is shared and not counted; a run's peak memory is the \
         process's while it ran (`--jobs 1` makes it its own). The whole study's {} stages took \
         {:.0} s of wall time.\n",
        study.stages, study.total_wall
    );
    let runs: Vec<&Run> = study.cases.iter().flat_map(|c| &c.runs).collect();
    let beside = runs.iter().filter(|r| r.alone == Some(false)).count();
    if beside > 0 {
        let _ = writeln!(
            out,
            "\n**{beside} of {} runs ran beside other stages** (marked *): their wall and CPU \
             seconds and peak memory are shared with those stages. For costs of their own run the \
             study with `--jobs 1` into an empty cache (`--cache DIR`: a cached object, forced \
             or not, keeps the manifest it was made with).",
            runs.len()
        );
    }
    for case in &study.cases {
        let _ = writeln!(out, "\n## {}\n\nReference (dt -> 0):\n", case.name);
        for f in &case.figures {
            out.push_str(&reference_line(f, &case.references[f]));
        }
        if case.figures.is_empty() {
            out.push_str(
                "No run of this case sweeps `dt_fraction` alone with the verlet integrator, so it has no reference.\n",
            );
            continue;
        }
        resolution_lines(&mut out, case);
        let figures: Vec<&String> = case.figures.iter().collect();
        let _ = write!(
            out,
            "\n| setting | family | wall s | CPU s | peak MiB | elements | steps |"
        );
        for f in &figures {
            let _ = write!(out, " error {f} |");
        }
        out.push_str(" Pareto |\n|---|---|---|---|---|---|---|");
        out.push_str(&"---|".repeat(figures.len() + 1));
        out.push('\n');
        let mut order: Vec<usize> = (0..case.runs.len()).collect();
        order.sort_by(|&a, &b| case.runs[a].wall.total_cmp(&case.runs[b].wall));
        for k in order {
            let r = &case.runs[k];
            let _ = write!(
                out,
                "| {} | {} | {}{} | {} | {} | {} | {} |",
                r.setting(),
                r.family,
                shown(Some(r.wall), 3),
                if r.alone == Some(false) { " *" } else { "" },
                shown(r.cpu, 3),
                shown(r.peak_memory.map(|b| b as f64 / 1048576.0), 3),
                r.elements.map_or("-".into(), |e| e.to_string()),
                r.steps.map_or("-".into(), |e| e.to_string()),
            );
            for f in &figures {
                let _ = write!(out, " {} |", shown(case.error(r, f), 2));
            }
            let _ = writeln!(out, " {} |", if case.pareto[k] { "yes" } else { "" });
        }
        if let Some(h) = &case.headline {
            let _ = writeln!(out, "\nThe Pareto front is over the error of `{h}`.");
        }
    }
    out
}

/// Writes `accuracy.parquet`, `accuracy.md` and `accuracy.png` into `dir`; returns their
/// paths.
pub fn write(study: &Study, pipeline: &str, dir: &Path) -> io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    let table = table(study);
    let parquet = dir.join("accuracy.parquet");
    crate::tables::write_parquet(
        &parquet,
        &table,
        &[
            ("edem_pipe.pipeline", pipeline.to_string()),
            ("edem_pipe.table", "accuracy".to_string()),
        ],
    )?;
    let md = dir.join("accuracy.md");
    std::fs::write(&md, markdown(study, pipeline))?;
    let png = dir.join("accuracy.png");
    plot::accuracy_png(&png, &panels(study)).map_err(io::Error::other)?;
    Ok(vec![parquet, md, png])
}

/// Each case's panel: its runs by family, its front.
fn panels(study: &Study) -> Vec<Panel> {
    study
        .cases
        .iter()
        .filter_map(|case| {
            let h = case.headline.as_ref()?;
            let mut series: Vec<Series> = Vec::new();
            // a run whose manifest records no wall time has no place on a log axis of it
            for r in case.runs.iter().filter(|r| r.wall.is_finite()) {
                let Some(e) = case.error(r, h) else { continue };
                match series.iter_mut().find(|s| s.label == r.family) {
                    Some(s) => s.points.push((r.wall, e)),
                    None => series.push(Series {
                        label: r.family.clone(),
                        points: vec![(r.wall, e)],
                    }),
                }
            }
            let mut front: Vec<(f64, f64)> = case
                .runs
                .iter()
                .zip(&case.pareto)
                .filter(|(_, on)| **on)
                .filter_map(|(r, _)| Some((r.wall, case.error(r, h)?)))
                .collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0));
            Some(Panel {
                title: format!(
                    "{}: error of {h} against wall time (errors below {:e} drawn at it)",
                    case.name,
                    plot::ERROR_FLOOR
                ),
                y_label: format!("relative error of {h}"),
                series,
                front,
            })
        })
        .collect()
}

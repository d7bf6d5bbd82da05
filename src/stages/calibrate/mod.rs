//! `calibrate`: searches the settings a paper leaves open for the ones that reproduce its
//! figures, derivative-free: a space-filling design ([`design`]) and a bounded Nelder-Mead
//! simplex driven by ask and tell ([`simplex`], [`search`]), on coordinates normalised to
//! [0, 1] and snapped to a grid. The pipeline runs the search (`pipeline/executor/calibration.rs`): each point it
//! asks for ([`search`]) is an ordinary cached stage per case, named
//! `<calibrate>-evaluations[point=K,stage=<case>]`, and this stage, which needs all of them, scores them
//! ([`misfit`]) and says what they show ([`outcome`]):
//!
//! - `calibration_points`: a row per point: its phase, settings, each target's figure and
//!   whether it is reproduced, the misfit, whether every target is, why it failed;
//! - `calibration_targets`: a row per target with its verdict in words;
//! - `calibration_parameters`: a row per free parameter: its range, the best setting, the span
//!   of the points that reproduce every target (how identifiable it is);
//! - `verdicts.md`, and the figure `calibration_misfit` (misfit against each parameter).

pub mod design;
pub mod misfit;
pub mod outcome;
pub mod params;
pub mod search;
pub mod simplex;

/// Steps of the grid every normalised coordinate is rounded to (1/10,000 of a parameter's
/// range): a point asked twice is the same point, bit for bit, and so the same cached stage.
pub const GRID: f64 = 10_000.0;

/// `x` clamped into [0, 1] and rounded to the grid.
pub fn snap(x: f64) -> f64 {
    (x.clamp(0.0, 1.0) * GRID).round() / GRID
}

use std::collections::HashMap;

use self::outcome::{Evaluated, best, evaluate, spread, verdict};
use self::params::{CalibrateParams, Wanted};
use super::params::parse;
use super::plan::{Plan, PlanInput};
use super::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::stages::collect::matrix_values;
use crate::tables::summary::{Figures, Value, value};
use crate::tables::{Table, TableBuilder};

/// The `calibrate` kind.
pub const KIND: StageKind = StageKind {
    name: "calibrate",
    version: 1,
    uses_seed: true,
    names_upstream: true,
    // the summaries of its evaluations, which the run makes (it takes no `needs`)
    reads: &[],
    writes: &[
        "calibration_points",
        "calibration_targets",
        "calibration_parameters",
        "summary",
    ],
    figures: &["calibration_misfit"],
    fields: &[
        "cases",
        "free",
        "targets",
        "design",
        "starts",
        "evaluations",
        "x_tolerance",
    ],
    dynamic: false,
    parse: parse::<CalibrateParams>,
    plan,
    run,
};

fn plan(_input: &PlanInput) -> Result<Plan, ParamError> {
    Ok(Plan::default())
}

/// The name of point `point`'s stage made from `stage`, in calibration `calibration`: an
/// expansion of [`evaluations`], so that `needs`, `show` and the results folder
/// (`results/<pipeline>/<calibration>-evaluations/point=K/stage=S`) treat them as a matrix.
pub fn evaluation_name(calibration: &str, point: usize, stage: &str) -> String {
    format!("{}[point={point},stage={stage}]", evaluations(calibration))
}

/// The name the evaluations of calibration `calibration` share (`calibrate-waves-evaluations`).
pub fn evaluations(calibration: &str) -> String {
    format!("{calibration}-evaluations")
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: &CalibrateParams = input.params()?;
    // each evaluation's summary, by (point, case)
    let mut summaries: HashMap<(usize, String), &Table> = HashMap::new();
    for (name, tables) in &input.upstream {
        let values: HashMap<String, String> = matrix_values(name).into_iter().collect();
        let (Some(point), Some(stage)) = (
            values.get("point").and_then(|v| v.parse().ok()),
            values.get("stage"),
        ) else {
            return Err(StageError::new(format!(
                "calibrate: '{name}' is not one of its evaluations"
            )));
        };
        if let Some(s) = Table::find(tables, "summary") {
            summaries.insert((point, stage.clone()), s);
        }
    }
    let figure = |point: usize, case: &str, name: &str| {
        summaries
            .get(&(point, case.to_string()))
            .and_then(|t| value(&t.batch, name))
    };
    let points = evaluate(p, &figure);
    // a target naming a figure no evaluation reports is a typo, not a result
    for t in &p.targets {
        let known = points.iter().any(|e| {
            e.trace.failed.is_none() && figure(e.trace.point, &t.case, &t.figure).is_some()
        });
        if !known && points.iter().any(|e| e.trace.failed.is_none()) {
            let names: Vec<String> = summaries
                .iter()
                .filter(|((_, c), _)| c == &t.case)
                .flat_map(|(_, s)| {
                    s.batch
                        .schema()
                        .fields()
                        .iter()
                        .map(|f| f.name().clone())
                        .collect::<Vec<_>>()
                })
                .collect();
            let hint = crate::words::suggestion(&t.figure, names.iter().map(String::as_str));
            return Err(StageError::new(format!(
                "calibrate: case '{}' reports no figure '{}'{hint}",
                t.case, t.figure
            )));
        }
    }
    let tables = vec![
        points_table(p, &points),
        targets_table(p, &points),
        parameters_table(p, &points),
    ];
    let mut f = Figures::new();
    f.count(
        "evaluations",
        points.len(),
        "points evaluated (design and refinement)",
    );
    f.count(
        "failed_evaluations",
        points.iter().filter(|e| e.misfit.is_none()).count(),
        "points whose stages failed",
    );
    let b = best(&points);
    f.maybe(
        "best_misfit",
        b.and_then(|e| e.misfit),
        "1",
        "least misfit: weighted squared deviations in tolerances",
    )
    .key("best misfit {}");
    f.count_i64(
        "best_point",
        b.map_or(-1, |e| e.trace.point as i64),
        "the point of least misfit (-1: none)",
    );
    f.count(
        "targets_reproduced_by_best",
        b.map_or(0, |e| e.scores.iter().filter(|s| s.reproduced).count()),
        "targets the best point reproduces",
    );
    f.count("targets", p.targets.len(), "targets");
    f.count(
        "points_reproducing_all",
        points.iter().filter(|e| e.reproduces_all()).count(),
        "points that reproduce every target at once",
    );
    let mut out = StageOutput::new(tables, f);
    out.documents.push((
        "verdicts.md".into(),
        outcome::document(p, &points, points.len()),
    ));
    Ok(out)
}

fn points_table(p: &CalibrateParams, points: &[Evaluated]) -> Table {
    let ok = |e: &Evaluated| e.misfit.is_some();
    let mut b = TableBuilder::new("calibration_points")
        .i64s("point", points.iter().map(|e| e.trace.point as i64))
        .strings(
            "phase",
            points
                .iter()
                .map(|e| e.trace.phase.as_str())
                .collect::<Vec<_>>(),
        );
    for (name, _) in p.categorical() {
        let labels: Vec<Option<&str>> = points
            .iter()
            .map(|e| e.trace.choices.get(name).map(String::as_str))
            .collect();
        b = b
            .opt_strings(name, labels)
            .meta("free_parameter", "choices");
    }
    for (name, values) in outcome::values_by_parameter(p) {
        let log = p.free.get(&name).is_some_and(|f| f.log);
        b = b
            .opt_f64s(&name, values)
            .meta("free_parameter", if log { "log_range" } else { "range" });
    }
    for (k, t) in p.targets.iter().enumerate() {
        let got = |e: &Evaluated| e.got.get(k).cloned().flatten();
        let name = t.name();
        b = match &t.value {
            Some(Wanted::Bool(_)) => b.opt_bools(
                &name,
                points.iter().map(|e| match got(e) {
                    Some(Value::Bool(x)) => Some(x),
                    _ => None,
                }),
            ),
            Some(Wanted::Text(_)) => b.opt_strings(
                &name,
                points
                    .iter()
                    .map(|e| match got(e) {
                        Some(Value::Text(s)) => Some(s),
                        _ => None,
                    })
                    .collect::<Vec<_>>(),
            ),
            _ => b.opt_f64s(
                &name,
                points.iter().map(|e| match got(e) {
                    Some(Value::Number(x)) => Some(x),
                    Some(Value::Count(n)) => Some(n as f64),
                    _ => None,
                }),
            ),
        }
        .meta("target", &misfit::wanted_text(t));
        b = b.opt_bools(
            &format!("{name}_reproduced"),
            points.iter().map(|e| e.scores.get(k).map(|s| s.reproduced)),
        );
    }
    b.opt_f64s("misfit", points.iter().map(|e| e.misfit))
        .unit("1")
        .meta(
            "meaning",
            "sum over targets of weight x (deviation / tolerance)^2",
        )
        .opt_bools(
            "reproduces_all",
            points.iter().map(|e| ok(e).then(|| e.reproduces_all())),
        )
        .opt_strings(
            "failed",
            points
                .iter()
                .map(|e| e.trace.failed.as_deref())
                .collect::<Vec<_>>(),
        )
        .build()
}

fn targets_table(p: &CalibrateParams, points: &[Evaluated]) -> Table {
    let b_point = best(points);
    let n = p.targets.len();
    let reproducing: Vec<i64> = (0..n)
        .map(|k| {
            points
                .iter()
                .filter(|e| e.scores.get(k).is_some_and(|s| s.reproduced))
                .count() as i64
        })
        .collect();
    let names: Vec<String> = p.targets.iter().map(|t| t.name()).collect();
    let verdicts: Vec<String> = (0..n).map(|k| verdict(p, points, k)).collect();
    TableBuilder::new("calibration_targets")
        .strings("target", &names)
        .strings(
            "case",
            p.targets
                .iter()
                .map(|t| t.case.as_str())
                .collect::<Vec<_>>(),
        )
        .strings(
            "figure",
            p.targets
                .iter()
                .map(|t| t.figure.as_str())
                .collect::<Vec<_>>(),
        )
        .strings(
            "wanted",
            p.targets
                .iter()
                .map(misfit::wanted_text)
                .collect::<Vec<_>>(),
        )
        .f64s("weight", p.targets.iter().map(|t| t.weight))
        .i64s("points_reproducing", reproducing)
        .opt_strings(
            "best_point_value",
            (0..n)
                .map(|k| b_point.map(|e| misfit::got_text(e.got[k].as_ref())))
                .collect::<Vec<_>>(),
        )
        .opt_bools(
            "best_point_reproduces",
            (0..n).map(|k| b_point.map(|e| e.scores[k].reproduced)),
        )
        .strings("verdict", &verdicts)
        .build()
}

fn parameters_table(p: &CalibrateParams, points: &[Evaluated]) -> Table {
    let all: Vec<&Evaluated> = points.iter().filter(|e| e.reproduces_all()).collect();
    let spans = spread(p, &all);
    let b_point = best(points);
    let names: Vec<&str> = p.free.keys().map(String::as_str).collect();
    let best_setting: Vec<Option<String>> = names
        .iter()
        .map(|n| {
            b_point.and_then(|e| {
                e.trace
                    .values
                    .get(*n)
                    .map(|v| crate::tables::summary::significant(*v, 6))
                    .or_else(|| e.trace.choices.get(*n).cloned())
            })
        })
        .collect();
    let low: Vec<Option<f64>> = p.free.values().map(|f| f.range.map(|r| r[0])).collect();
    let high: Vec<Option<f64>> = p.free.values().map(|f| f.range.map(|r| r[1])).collect();
    let words: Vec<String> = spans
        .iter()
        .map(|sp| {
            let w = &sp.words;
            if all.is_empty() {
                "no setting tried reproduces every target at once".to_string()
            } else if sp.pinned {
                format!("determined: {w}")
            } else {
                format!("not determined by the targets: {w}")
            }
        })
        .collect();
    TableBuilder::new("calibration_parameters")
        .strings("parameter", &names)
        .strings(
            "search",
            p.free
                .values()
                .map(|f| {
                    if f.range.is_some() {
                        "range"
                    } else {
                        "choices"
                    }
                })
                .collect::<Vec<_>>(),
        )
        .opt_f64s("low", low)
        .opt_f64s("high", high)
        .opt_strings("best", best_setting)
        .opt_f64s(
            "reproducing_low",
            spans.iter().map(|sp| sp.span.map(|s| s.0)),
        )
        .opt_f64s(
            "reproducing_high",
            spans.iter().map(|sp| sp.span.map(|s| s.1)),
        )
        .strings("identifiability", &words)
        .build()
}

//! Running a pipeline with `calibrate` stages (`stages/calibrate`). Each calibration's search
//! goes in rounds: the points it asks for become stages (`spec/derive.rs`), the round runs
//! them as an ordinary run of those stages on the chosen backend (cached by key, so a repeated
//! point or a rerun after a kill costs nothing, and a killed calibration resumes where it
//! stopped), their figures are scored and told to the search, and the next round follows. When
//! the search is over, the calibrate stage needs every evaluation that finished and the whole
//! pipeline runs once more: the evaluations come from the cache, the calibrate stage scores
//! them. A dry run (and `show`, `gc`) replays the rounds from the cache as far as they are
//! cached.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::Arc;

use serde_yaml::Value as Yaml;

use super::{RunError, RunOptions, StageReport, Status, execute};
use crate::pipeline::dag::{self, Dag};
use crate::pipeline::fingerprint::derive_seed;
use crate::pipeline::spec::derive::{Deriver, evaluation, point_stages};
use crate::pipeline::spec::{Pipeline, Stage};
use crate::pipeline::store::Store;
use crate::stages::Params;
use crate::stages::calibrate::evaluation_name;
use crate::stages::calibrate::misfit::score;
use crate::stages::calibrate::params::{CalibrateParams, TracePoint};
use crate::stages::calibrate::search::{Proposal, Search};
use crate::tables::Table;
use crate::tables::summary::value;

/// The calibrate stages a run selects (all of them, or those `only` names), in file order.
fn selected(p: &Pipeline, only: &[String]) -> Vec<usize> {
    (0..p.stages.len())
        .filter(|&s| {
            let stage = &p.stages[s];
            stage.kind.name == "calibrate" && (only.is_empty() || only.contains(&stage.name))
        })
        .collect()
}

/// Whether the run has a calibration to drive.
pub(super) fn any(p: &Pipeline, only: &[String]) -> bool {
    !selected(p, only).is_empty()
}

/// A calibrate stage's parameters.
fn params_of(stage: &Stage) -> Result<&CalibrateParams, RunError> {
    stage
        .params
        .as_any()
        .downcast_ref::<CalibrateParams>()
        .ok_or_else(|| {
            RunError::Io(std::io::Error::other(format!(
                "stage '{}' is not a calibration",
                stage.name
            )))
        })
}

/// Runs the pipeline, its calibrations first (see the module comment).
pub(super) fn run(
    pipeline: &Pipeline,
    _dag: &Dag,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    progress: super::ProgressFn,
) -> Result<Vec<StageReport>, RunError> {
    let mut augmented = pipeline.clone();
    let mut from_rounds: HashMap<String, StageReport> = HashMap::new();
    for c in selected(pipeline, &options.only) {
        let (needs, trace) = calibrate(
            pipeline,
            &mut augmented,
            c,
            store,
            options,
            log,
            progress,
            &mut from_rounds,
        )?;
        let stage = &mut augmented.stages[c];
        let mut params = params_of(stage)?.clone();
        params.trace = trace;
        stage.canonical = params.canonical();
        stage.params = Arc::new(params);
        stage.set_needs(needs);
    }
    let final_dag =
        dag::build(&augmented).map_err(|e| RunError::Io(std::io::Error::other(e.to_string())))?;
    // the evaluations made in the rounds are reported as made there, not as cached now
    let quiet = quiet_log(log, from_rounds.keys().cloned().collect());
    let mut reports = execute(
        &augmented, &final_dag, store, options, &quiet, progress, false,
    )?;
    for r in &mut reports {
        if let Some(round) = from_rounds.get(&r.stage)
            && matches!(r.status, Status::Cached)
            && !matches!(round.status, Status::Cached)
        {
            *r = round.clone();
        }
    }
    Ok(reports)
}

/// A log that leaves out the "cached" lines of `settled` stages (said once already).
fn quiet_log<'a>(
    log: &'a (dyn Fn(&str) + Sync),
    settled: HashSet<String>,
) -> impl Fn(&str) + Sync + 'a {
    move |line: &str| {
        let stage = line.split_whitespace().next().unwrap_or("");
        if line.trim_end().ends_with(" cached") && settled.contains(stage) {
            return;
        }
        log(line)
    }
}

/// Drives calibration `c`: its rounds, each stage of each point added to `augmented`. Returns
/// the calibrate stage's needs (the cases of every point that finished) and its trace.
#[allow(clippy::too_many_arguments)]
fn calibrate(
    pipeline: &Pipeline,
    augmented: &mut Pipeline,
    c: usize,
    store: &Store,
    options: &RunOptions,
    log: &(dyn Fn(&str) + Sync),
    progress: super::ProgressFn,
    from_rounds: &mut HashMap<String, StageReport>,
) -> Result<(Vec<String>, Vec<TracePoint>), RunError> {
    let stage: &Stage = &pipeline.stages[c];
    let name = stage.name.clone();
    let shared = crate::stages::calibrate::evaluations(&name);
    let params = params_of(stage)?;
    let input = |e: crate::pipeline::input_error::InputError| {
        RunError::Io(std::io::Error::other(e.to_string()))
    };
    let plan = evaluation(pipeline, stage, params).map_err(input)?;
    let deriver = Deriver::new(pipeline).map_err(input)?;
    let mut search = Search::new(params, derive_seed(pipeline.seed, &name));
    let combinations = params.combinations();
    let continuous: Vec<&str> = params.continuous().iter().map(|(n, _)| *n).collect();
    let categorical: Vec<&str> = params.categorical().iter().map(|(n, _)| *n).collect();
    let mut trace: Vec<TracePoint> = Vec::new();
    let mut needs: Vec<String> = Vec::new();
    let mut round = 0;
    loop {
        let batch = search.ask();
        if batch.is_empty() {
            break;
        }
        round += 1;
        let first = trace.len();
        let mut wanted = Vec::new();
        let mut added: Vec<Stage> = Vec::new();
        for (i, q) in batch.iter().enumerate() {
            let point = first + i;
            let (choices, values, yaml) = settings(
                params,
                &combinations[q.combination],
                q,
                &continuous,
                &categorical,
            );
            let stages =
                point_stages(pipeline, &deriver, &name, &plan, point, &yaml).map_err(input)?;
            wanted.extend(
                params
                    .cases
                    .iter()
                    .map(|case| evaluation_name(&name, point, case)),
            );
            added.extend(stages);
            trace.push(TracePoint {
                point,
                phase: q.phase.to_string(),
                choices,
                values,
                failed: None,
            });
        }
        augmented.stages.extend(added);
        let round_dag = dag::build(augmented)
            .map_err(|e| RunError::Io(std::io::Error::other(e.to_string())))?;
        let nested = RunOptions {
            only: wanted,
            results: None,
            ..options.clone()
        };
        log(&format!(
            "{name:<16} round {round}: {} points ({}), {} evaluated before",
            batch.len(),
            batch[0].phase,
            first
        ));
        let reports = execute(augmented, &round_dag, store, &nested, log, progress, true)?;
        let (misfits, unknown) = score_round(params, &name, store, &reports, &mut trace[first..])?;
        for r in reports {
            if r.stage.starts_with(&format!("{shared}[")) {
                from_rounds.insert(r.stage.clone(), r);
            }
        }
        // the cases of the points that finished (in a dry run, of every point asked)
        for t in &trace[first..] {
            if t.failed.is_none() || unknown {
                needs.extend(
                    params
                        .cases
                        .iter()
                        .map(|case| evaluation_name(&name, t.point, case)),
                );
            }
        }
        if unknown {
            // a dry run: what follows depends on figures nobody has yet
            log(&format!(
                "{name:<16} would go on after round {round}: its next points depend on these figures"
            ));
            break;
        }
        search.tell(&misfits);
    }
    // the final run has no use for the stages of points that failed
    let failed: HashSet<usize> = trace
        .iter()
        .filter(|t| t.failed.is_some())
        .map(|t| t.point)
        .collect();
    augmented.stages.retain(|s| {
        let Some(m) = &s.matrix else { return true };
        if m.base != shared {
            return true;
        }
        let point: Option<usize> = m
            .values
            .iter()
            .find(|(k, _)| k == "point")
            .and_then(|(_, v)| v.parse().ok());
        !point.is_some_and(|p| failed.contains(&p))
    });
    Ok((needs, trace))
}

/// The misfit of each point of a round (infinite: it failed, and `trace` says why), and
/// whether some point is unknown (a dry run that would have to make it).
fn score_round(
    params: &CalibrateParams,
    name: &str,
    store: &Store,
    reports: &[StageReport],
    trace: &mut [TracePoint],
) -> Result<(Vec<f64>, bool), RunError> {
    let by_stage: HashMap<&str, &StageReport> =
        reports.iter().map(|r| (r.stage.as_str(), r)).collect();
    let mut misfits = Vec::with_capacity(trace.len());
    let mut unknown = false;
    for point in trace.iter_mut() {
        let mut total = 0.0;
        for t in &params.targets {
            let stage_name = evaluation_name(name, point.point, &t.case);
            let Some(r) = by_stage.get(stage_name.as_str()) else {
                point.failed = Some("not run".to_string());
                break;
            };
            match &r.status {
                Status::Cached | Status::CachedByAnotherRun | Status::Ran(_) => {
                    let summary = summary_of(store, &r.key)?;
                    let got = summary.as_ref().and_then(|s| value(&s.batch, &t.figure));
                    total += score(t, got.as_ref()).misfit;
                }
                Status::WouldRun(_) => unknown = true,
                Status::Failed(_, m) => {
                    point.failed = Some(m.lines().next().unwrap_or("").to_string())
                }
                Status::Skipped => point.failed = Some("a stage it needs failed".into()),
            }
        }
        misfits.push(if point.failed.is_some() {
            f64::INFINITY
        } else {
            total
        });
    }
    Ok((misfits, unknown))
}

/// A point's choices and values by name, and the YAML value of every free parameter in name
/// order.
fn settings(
    params: &CalibrateParams,
    combination: &[usize],
    q: &Proposal,
    continuous: &[&str],
    categorical: &[&str],
) -> (BTreeMap<String, String>, BTreeMap<String, f64>, Vec<Yaml>) {
    let mut choices = BTreeMap::new();
    let mut values = BTreeMap::new();
    let mut yaml = Vec::new();
    for (name, free) in &params.free {
        if let Some(k) = continuous.iter().position(|n| n == name) {
            let v = free.at(q.x[k]);
            values.insert(name.clone(), v);
            yaml.push(Yaml::from(v));
        } else if let Some(k) = categorical.iter().position(|n| n == name) {
            let all = free
                .choices
                .as_ref()
                .expect("a categorical parameter has choices");
            let (label, v) = all.iter().nth(combination[k]).expect("a choice in range");
            choices.insert(name.clone(), label.clone());
            yaml.push(v.clone());
        }
    }
    (choices, values, yaml)
}

/// The summary table of object `key`.
fn summary_of(store: &Store, key: &str) -> Result<Option<Table>, RunError> {
    let path = store.object_dir(key).join("summary.parquet");
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some(Table::new(
        "summary",
        crate::tables::read_parquet(&path)?,
    )))
}

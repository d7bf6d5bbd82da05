//! The work budget: before the first stage starts, every stage is planned from its
//! parameters and the plans of the stages it needs (`stages::plan`), and a plan that asks for
//! more time steps or memory than the pipeline allows is refused with its numbers and the
//! field that causes it (exit 2). The budget is `defaults.max_steps` and
//! `defaults.max_memory`; it enters no cache key (it changes no result it lets through).

use serde::Deserialize;

use super::dag::Dag;
use super::input_error::InputError;
use super::spec::{Pipeline, Stage};
use crate::stages::ParamError;
use crate::stages::plan::{ModelShape, Plan, PlanInput};
use crate::stages::shared::frames;

/// The most time steps one stage may plan, by default: at 10,000 elements and 40 ns per
/// element-step about an hour; the paper pipeline's largest stage plans at most 819,000
/// (crack-swarm: four pairs, each damped for up to 20 s at 1e-4 s).
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

/// The most memory one stage's model may need, by default, bytes (4 GiB).
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

/// What a pipeline may spend per stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Time steps, at most.
    pub max_steps: u64,
    /// Memory of a model, bytes, at most.
    pub max_memory: u64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_steps: DEFAULT_MAX_STEPS,
            max_memory: DEFAULT_MAX_MEMORY,
        }
    }
}

/// `max_memory` as written: bytes, or a number with a unit (`8 GiB`, `512 MB`).
#[derive(Deserialize)]
#[serde(untagged)]
enum Bytes {
    Number(u64),
    Text(String),
}

/// The budget fields of `defaults:`, checked; `Err` is (field, message).
pub fn parse_budget(
    max_steps: Option<serde_yaml::Value>,
    max_memory: Option<serde_yaml::Value>,
) -> Result<Budget, (&'static str, String)> {
    let mut b = Budget::default();
    if let Some(v) = max_steps {
        b.max_steps = match v.as_u64() {
            Some(n) if n > 0 => n,
            _ => return Err(("max_steps", "must be a whole number of steps > 0".into())),
        };
    }
    if let Some(v) = max_memory {
        let bytes = serde_yaml::from_value::<Bytes>(v)
            .ok()
            .and_then(|b| match b {
                Bytes::Number(n) => Some(n),
                Bytes::Text(t) => bytes_of(&t),
            });
        b.max_memory = match bytes {
            Some(n) if n > 0 => n,
            _ => {
                return Err((
                    "max_memory",
                    "must be bytes > 0, as a number or with a unit (512 MiB, 8 GB)".into(),
                ));
            }
        };
    }
    Ok(b)
}

/// `8 GiB`, `512MB`, `1e9` as bytes.
fn bytes_of(text: &str) -> Option<u64> {
    let t = text.trim();
    let split = t.trim_end_matches(|c: char| c.is_ascii_alphabetic()).len();
    let (number, unit) = t.split_at(split);
    let number: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim() {
        "" | "B" => 1.0,
        "kB" | "KB" => 1e3,
        "MB" => 1e6,
        "GB" => 1e9,
        "TB" => 1e12,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        "TiB" => 1024.0f64.powi(4),
        _ => return None,
    };
    let bytes = number * scale;
    (bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// Plans every stage in run order and checks each plan against the budget.
pub fn check(p: &Pipeline, dag: &Dag) -> Result<Vec<Plan>, InputError> {
    Ok(planned(p, dag)?.into_iter().map(|(plan, _)| plan).collect())
}

/// Every stage's plan, checked against the budget, with the model it works on (its own, else
/// the one it was given).
fn planned(p: &Pipeline, dag: &Dag) -> Result<Vec<(Plan, Option<ModelShape>)>, InputError> {
    let n = p.stages.len();
    let mut plans: Vec<Option<Plan>> = (0..n).map(|_| None).collect();
    // the model each stage hands on: its own, else the one it was given
    let mut models: Vec<Option<ModelShape>> = vec![None; n];
    for &s in &dag.order {
        let stage = &p.stages[s];
        let given = dag.upstream[s].iter().find_map(|&u| models[u].as_ref());
        let input = PlanInput {
            params: stage.params.as_ref(),
            model: given,
            needs: &stage.needs,
        };
        let plan = (stage.kind.plan)(&input).map_err(|e| refusal(p, stage, e))?;
        within_budget(p, stage, &plan, plan.model.as_ref().or(given))?;
        models[s] = plan.model.clone().or_else(|| given.cloned());
        plans[s] = Some(plan);
    }
    Ok(plans
        .into_iter()
        .zip(models)
        .map(|(plan, model)| (plan.unwrap_or_default(), model))
        .collect())
}

/// Each stage's planned work in element-steps (its planned time steps, an upper bound, times
/// its model's elements), 0 for a stage that plans no steps or a pipeline that does not plan.
pub fn element_steps(p: &Pipeline, dag: &Dag) -> Vec<f64> {
    match planned(p, dag) {
        Ok(plans) => plans
            .iter()
            .map(|(plan, model)| {
                plan.work.steps as f64 * model.as_ref().map_or(0, |m| m.elements) as f64
            })
            .collect(),
        Err(_) => vec![0.0; p.stages.len()],
    }
}

const GIB: f64 = (1u64 << 30) as f64;

/// The frames a stage asks for: refused for a kind whose experiment is not one scene, and
/// their memory (elements x frames) added to what its plan needs.
fn frames_memory(
    stage: &Stage,
    plan: &Plan,
    model: Option<&ModelShape>,
) -> Result<u64, ParamError> {
    let Some(every) = stage.canonical["frames"]["every"].as_f64() else {
        return Ok(0);
    };
    if !frames::KINDS.contains(&stage.kind.name) {
        return Err(ParamError::new(
            "frames",
            format!(
                "a {} stage runs more than one scene (or none), so it records no frames;                  the kinds that do: {}",
                stage.kind.name,
                frames::KINDS.join(", ")
            ),
        ));
    }
    let dt = stage.canonical["dt"].as_f64().unwrap_or(plan.work.dt);
    let elements = model.map_or(0, |m| m.elements) as f64;
    let count = 1.0 + plan.work.steps as f64 * dt / every;
    Ok((count * elements * frames::BYTES_PER_ELEMENT_FRAME).min(u64::MAX as f64) as u64)
}

fn within_budget(
    p: &Pipeline,
    stage: &Stage,
    plan: &Plan,
    model: Option<&ModelShape>,
) -> Result<(), InputError> {
    let extra = frames_memory(stage, plan, model).map_err(|e| refusal(p, stage, e))?;
    let mut plan = plan.clone();
    plan.work.memory = plan.work.memory.saturating_add(extra);
    if extra > 0 {
        plan.work.memory_field = "frames.every".into();
    }
    let plan = &plan;
    let w = &plan.work;
    let budget = &p.budget;
    if w.steps > budget.max_steps {
        let steps = if w.steps == u64::MAX {
            "more than 1.8e19".to_string()
        } else {
            format!("{:.3e}", w.steps as f64)
        };
        let message = format!(
            "the stage plans {steps} time steps ({}), more than the budget of {} \
             (defaults.max_steps); change {{field}} or dt, or raise defaults.max_steps if the run is \
             meant to be this long",
            w.steps_why, budget.max_steps
        );
        return Err(refusal(p, stage, ParamError::new(&w.steps_field, message)));
    }
    if w.memory > budget.max_memory {
        let message = format!(
            "its model needs about {:.1} GiB, more than the budget of {:.1} GiB \
             (defaults.max_memory); make it smaller, or raise defaults.max_memory if this \
             machine has the memory",
            w.memory as f64 / GIB,
            budget.max_memory as f64 / GIB
        );
        return Err(refusal(p, stage, ParamError::new(&w.memory_field, message)));
    }
    Ok(())
}

/// A plan's error at the field as the user wrote it.
fn refusal(p: &Pipeline, stage: &Stage, e: ParamError) -> InputError {
    let written = stage.spelling.of(&e.path);
    InputError::at(&p.file, written.position, e.rendered(&written.key))
        .in_stage(&stage.name)
        .on_field(&written.key)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_is_read_with_its_unit() {
        assert_eq!(bytes_of("8 GiB"), Some(8 << 30));
        assert_eq!(bytes_of("512MB"), Some(512_000_000));
        assert_eq!(bytes_of("1e9"), Some(1_000_000_000));
        assert_eq!(bytes_of("8 parsecs"), None);
        assert_eq!(bytes_of("-1 GB"), None);
    }
}

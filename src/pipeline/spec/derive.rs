//! Stages made from stages: a calibration's evaluations (`executor/calibration.rs`). One
//! evaluation of a `calibrate` stage is, for each stage it must remake (its cases, the stages a
//! free parameter sets, and those between), that stage's body as written with the point's
//! values set at their paths, parsed as an ordinary stage named
//! `<calibrate>-evaluations[point=K,stage=<stage>]` that needs the point's remade stages in place of the
//! originals. Its seed derives from the original's name, so every evaluation draws the same
//! random numbers (one random barrier for all), and a point whose values equal the original's
//! has the original's key: the cache already holds it.
//!
//! Parsing checks a calibration before anything runs: its cases exist and are plain stages,
//! every field a free parameter sets takes each value of its range and choices.

use std::collections::HashSet;

use serde_yaml::{Mapping, Value};

use super::matrix::{MatrixPoint, set_path};
use super::{Pipeline, Stage, parse_defaults, parse_stage};
use crate::pipeline::input_error::InputError;
use crate::pipeline::locate::{KeyIndex, key_position};
use crate::stages::Resolver;
use crate::stages::calibrate::evaluation_name;
use crate::stages::calibrate::params::CalibrateParams;

/// What one evaluation of a calibration remakes.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The stages it remakes, in file order.
    pub stages: Vec<String>,
    /// For each free parameter (in name order), the (stage, path) fields it sets.
    pub sets: Vec<(String, Vec<(String, String)>)>,
}

/// What parsing a stage again needs: the file's index, its raw stages and materials.
pub struct Deriver<'a> {
    file: &'a str,
    index: KeyIndex<'a>,
    stages: Mapping,
    materials: Option<Mapping>,
    resolver: Resolver,
}

impl<'a> Deriver<'a> {
    /// The deriver of a parsed pipeline (its text parses again).
    pub fn new(p: &'a Pipeline) -> Result<Deriver<'a>, InputError> {
        let index = KeyIndex::new(&p.text);
        let root: Value = serde_yaml::from_str(&p.text)
            .map_err(|e| InputError::at(&p.file, (0, 0), format!("not valid YAML: {e}")))?;
        let (defaults, _) = parse_defaults(&p.file, &index, root.get("defaults"))?;
        let resolver = Resolver {
            defaults,
            materials: super::parse_materials(&p.file, &index, root.get("materials"))?,
        };
        let stages = match root.get("stages") {
            Some(Value::Mapping(m)) => m.clone(),
            _ => Mapping::new(),
        };
        let materials = match root.get("materials") {
            Some(Value::Mapping(m)) => Some(m.clone()),
            _ => None,
        };
        Ok(Deriver {
            file: &p.file,
            index,
            stages,
            materials,
            resolver,
        })
    }

    /// Stage `template` remade as point `point` of calibration `calibration`, with `set`
    /// (path, value) applied, needing `needs`.
    pub fn remake(
        &self,
        template: &Stage,
        calibration: &str,
        point: usize,
        set: &[(String, Value)],
        needs: Vec<String>,
    ) -> Result<Stage, InputError> {
        let mut body = match self.stages.get(template.name.as_str()) {
            Some(Value::Mapping(m)) => m.clone(),
            _ => {
                return Err(InputError::at(
                    self.file,
                    template.position,
                    "only a plain stage can be remade",
                )
                .in_stage(&template.name));
            }
        };
        for (path, value) in set {
            let at = |m: String| {
                InputError::at(self.file, template.position, m)
                    .in_stage(&template.name)
                    .on_field(path)
            };
            set_path(&mut body, path, value.clone(), self.materials.as_ref(), &at)?;
        }
        let name = evaluation_name(calibration, point, &template.name);
        let mut stage = parse_stage(
            self.file,
            &self.index,
            &name,
            &template.name,
            &Value::Mapping(body),
            self.materials.as_ref(),
            &self.resolver,
            &[],
        )?;
        stage.set_needs(needs);
        stage.matrix = Some(MatrixPoint {
            base: crate::stages::calibrate::evaluations(calibration),
            values: vec![
                ("point".into(), point.to_string()),
                ("stage".into(), template.name.clone()),
            ],
            seed_name: template.seed_name().to_string(),
        });
        Ok(stage)
    }
}

/// What an evaluation of calibrate stage `c` remakes; errors name `c`'s fields.
pub fn evaluation(
    p: &Pipeline,
    c: &Stage,
    params: &CalibrateParams,
) -> Result<Evaluation, InputError> {
    let index = KeyIndex::new(&p.text);
    let err = |path: &[&str], message: String, field: &str| {
        let mut full = vec!["stages", c.name.as_str()];
        full.extend_from_slice(path);
        InputError::at(
            &p.file,
            key_position(&index, &full).unwrap_or(c.position),
            message,
        )
        .in_stage(&c.name)
        .on_field(field)
    };
    let find = |name: &str| p.stages.iter().find(|s| s.name == name);
    let shared = crate::stages::calibrate::evaluations(&c.name);
    if p.named(&shared)
        .iter()
        .any(|s| s.matrix.as_ref().is_none_or(|m| m.base == shared))
    {
        return Err(err(
            &[],
            format!("its evaluations are called '{shared}': rename the stage of that name"),
            "",
        ));
    }
    for case in &params.cases {
        match find(case) {
            None => {
                let hint = crate::words::suggestion(case, p.stages.iter().map(|s| s.name.as_str()));
                return Err(err(
                    &["cases"],
                    format!("'{case}' is not a stage of this pipeline{hint}"),
                    "cases",
                ));
            }
            Some(s) if s.matrix.is_some() => {
                return Err(err(
                    &["cases"],
                    format!("'{case}' is an expansion of a matrix: a case is a plain stage"),
                    "cases",
                ));
            }
            Some(s) if s.kind.name == "calibrate" => {
                return Err(err(
                    &["cases"],
                    format!("'{case}' is a calibration itself"),
                    "cases",
                ));
            }
            Some(_) => {}
        }
    }
    // every stage some case needs, transitively
    let mut upstream_of_cases: HashSet<String> = HashSet::new();
    let mut stack: Vec<String> = params.cases.clone();
    while let Some(n) = stack.pop() {
        if upstream_of_cases.insert(n.clone())
            && let Some(s) = find(&n)
        {
            stack.extend(s.needs.iter().cloned());
        }
    }
    let mut sets = Vec::new();
    let mut set_stages: HashSet<String> = HashSet::new();
    for (name, free) in &params.free {
        let mut fields = Vec::new();
        for entry in &free.set {
            let field = format!("free.{name}.set");
            match entry.split_once(':') {
                Some((stage, path)) => {
                    if !upstream_of_cases.contains(stage) {
                        return Err(err(
                            &["free", name, "set"],
                            format!("'{stage}' is not a case nor a stage a case needs"),
                            &field,
                        ));
                    }
                    if find(stage).is_some_and(|s| s.matrix.is_some()) {
                        return Err(err(
                            &["free", name, "set"],
                            format!("'{stage}' is an expansion of a matrix"),
                            &field,
                        ));
                    }
                    fields.push((stage.to_string(), path.to_string()));
                    set_stages.insert(stage.to_string());
                }
                None => {
                    for case in &params.cases {
                        fields.push((case.clone(), entry.clone()));
                        set_stages.insert(case.clone());
                    }
                }
            }
        }
        sets.push((name.clone(), fields));
    }
    // remade: the cases, and every stage a case needs that needs a stage set (or is one)
    let remade: HashSet<&str> = p
        .stages
        .iter()
        .map(|s| s.name.as_str())
        .filter(|n| {
            params.cases.iter().any(|c| c == n)
                || (upstream_of_cases.contains(*n)
                    && set_stages.iter().any(|t| depends_on(p, n, t)))
        })
        .collect();
    let stages: Vec<String> = p
        .stages
        .iter()
        .filter(|s| remade.contains(s.name.as_str()))
        .map(|s| s.name.clone())
        .collect();
    Ok(Evaluation { stages, sets })
}

/// Whether stage `a` needs stage `b`, transitively (or is it).
fn depends_on(p: &Pipeline, a: &str, b: &str) -> bool {
    let mut stack = vec![a.to_string()];
    let mut seen = HashSet::new();
    while let Some(n) = stack.pop() {
        if n == b {
            return true;
        }
        if seen.insert(n.clone())
            && let Some(s) = p.stages.iter().find(|s| s.name == n)
        {
            stack.extend(s.needs.iter().cloned());
        }
    }
    false
}

/// The stages of point `point` of calibration `c`: each remade stage with the point's values
/// (`values`: for each free parameter in name order, its YAML value).
pub fn point_stages(
    p: &Pipeline,
    d: &Deriver,
    c: &str,
    e: &Evaluation,
    point: usize,
    values: &[Value],
) -> Result<Vec<Stage>, InputError> {
    let mut out = Vec::with_capacity(e.stages.len());
    for name in &e.stages {
        let template = p
            .stages
            .iter()
            .find(|s| &s.name == name)
            .expect("a stage of the pipeline");
        let set: Vec<(String, Value)> = e
            .sets
            .iter()
            .zip(values)
            .flat_map(|((_, fields), v)| {
                fields
                    .iter()
                    .filter(|(s, _)| s == name)
                    .map(|(_, path)| (path.clone(), v.clone()))
            })
            .collect();
        let needs = template
            .needs
            .iter()
            .map(|n| {
                if e.stages.contains(n) {
                    evaluation_name(c, point, n)
                } else {
                    n.clone()
                }
            })
            .collect();
        out.push(d.remake(template, c, point, &set, needs)?);
    }
    Ok(out)
}

/// Checks calibration `c` before anything runs: each free parameter alone, at both ends of its
/// range and at each choice, must make valid stages. An error names the free parameter.
pub fn check_calibration(
    p: &Pipeline,
    c: &Stage,
    params: &CalibrateParams,
) -> Result<Evaluation, InputError> {
    let e = evaluation(p, c, params)?;
    let d = Deriver::new(p)?;
    let index = KeyIndex::new(&p.text);
    for (k, (name, free)) in params.free.iter().enumerate() {
        let trials: Vec<Value> = match (&free.range, &free.choices) {
            (Some(_), _) => vec![Value::from(free.at(0.0)), Value::from(free.at(1.0))],
            (_, Some(choices)) => choices.values().cloned().collect(),
            _ => vec![],
        };
        for v in trials {
            // this parameter alone set; the others keep the values the file gives
            let sets: Vec<(String, Vec<(String, String)>)> = e
                .sets
                .iter()
                .enumerate()
                .map(|(j, s)| {
                    if j == k {
                        s.clone()
                    } else {
                        (s.0.clone(), vec![])
                    }
                })
                .collect();
            let only = Evaluation {
                stages: e.stages.clone(),
                sets,
            };
            let values = vec![v.clone(); params.free.len()];
            if let Err(inner) = point_stages(p, &d, &c.name, &only, 0, &values) {
                let shown = serde_yaml::to_string(&v).unwrap_or_default();
                let at =
                    key_position(&index, &["stages", &c.name, "free", name]).unwrap_or(c.position);
                return Err(InputError::at(
                    &p.file,
                    at,
                    format!(
                        "free parameter '{name}' = {} makes stage '{}' invalid: {}{}",
                        shown.trim(),
                        inner
                            .stage
                            .as_deref()
                            .map(crate::stages::collect::matrix_values)
                            .and_then(|v| v.into_iter().find(|(k, _)| k == "stage"))
                            .map(|(_, s)| s)
                            .unwrap_or_default(),
                        inner
                            .field
                            .as_deref()
                            .map(|f| format!("field '{f}': "))
                            .unwrap_or_default(),
                        inner.message
                    ),
                )
                .in_stage(&c.name)
                .on_field(&format!("free.{name}")));
            }
        }
    }
    Ok(e)
}

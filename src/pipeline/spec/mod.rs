//! Pipeline files: YAML, written by hand. The schema:
//!
//! ```yaml
//! pipeline: lattice-demo        # name: letters, digits, '-' and '_'
//! seed: 2026                    # every stage's seed derives from it and the stage's name
//! defaults:                     # shared by the stages that use them
//!   dt: 1.0e-4                  # s
//!   integrator: verlet          # or paper
//!   energy_ledger: true         # false: no energy audit, faster steps
//!   guards: {every: 256}        # guard limits (kernel/guards.rs), each optional
//!   max_steps: 10000000         # the work budget of one stage (pipeline/budget.rs) ...
//!   max_memory: 4 GiB           # ... and of its model; neither enters a cache key
//! materials:                    # named, referenced by stages, never copied
//!   fault-rock:
//!     preset: paper-table-6-1   # or paper-table-4-2-2; any field below overrides it
//!     beta: 1.10                # the paper's symbols are accepted as aliases
//! stages:
//!   fault:
//!     kind: lattice             # see `edem-pipe dag` and README.md for the kinds
//!     material: fault-rock
//!     rows: 5
//!   bonds:
//!     kind: bond
//!     needs: [fault]            # a name or a list
//! ```
//!
//! Parsing types every stage's parameters once and resolves them completely (materials
//! replaced by their values, defaults filled in): the typed value is what the stage runs
//! with, and its canonical JSON, not the text, enters the cache key, so formatting, comments
//! and key order change nothing. Errors and rerun reasons name each field as the user wrote
//! it, at its line and column (`spelling.rs`).

pub mod derive;
mod materials;
pub mod matrix;
mod text;

use std::sync::Arc;

use serde_yaml::Value;

use self::materials::parse_materials;
use self::matrix::{Expansion, MatrixPoint};
use self::text::{
    check_node_budget, check_size_and_nesting, is_identifier, key_text, unknown_field,
    with_suggestion,
};
use super::budget::{Budget, parse_budget};
use super::input_error::InputError;
use super::locate::{KeyIndex, key_position};
use super::spelling::Spelling;
use crate::stages::calibrate::params::CalibrateParams;
use crate::stages::params::{Integration, ParamError, Params, Resolver};
use crate::stages::{self, StageKind};
use crate::words::suggestion;

pub use self::text::MAX_FILE_BYTES;

/// A parsed, resolved pipeline.
#[derive(Clone, Debug)]
pub struct Pipeline {
    /// Its name.
    pub name: String,
    /// Where its `pipeline:` key stands in the file (line, column).
    pub name_position: (usize, usize),
    /// The file as named by the user (for messages).
    pub file: String,
    /// The pipeline seed.
    pub seed: u64,
    /// Stages in file order.
    pub stages: Vec<Stage>,
    /// What each stage may spend (`defaults.max_steps`, `defaults.max_memory`).
    pub budget: Budget,
    /// The file's text as parsed (a cluster job parses it again: `executor/task.rs`).
    pub text: Arc<str>,
}

/// A stage of a pipeline, resolved.
#[derive(Clone, Debug)]
pub struct Stage {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: &'static StageKind,
    /// The stages it needs, in the order given.
    pub needs: Vec<String>,
    /// Its parameters, typed and resolved (materials as values, defaults filled in).
    pub params: Arc<dyn Params>,
    /// Their canonical JSON: what the cache key hashes.
    pub canonical: serde_json::Value,
    /// How the user wrote each field, and where.
    pub spelling: Spelling,
    /// Where its name stands in the file (line, column).
    pub position: (usize, usize),
    /// Its place in a matrix, when it is an expansion of one (`spec/matrix.rs`).
    pub matrix: Option<MatrixPoint>,
}

impl Pipeline {
    /// The stages a name given on the command line stands for: the stage of that name, else
    /// every expansion of the matrix of that name, in file order (empty: neither).
    pub fn named(&self, name: &str) -> Vec<&Stage> {
        match self.stages.iter().find(|s| s.name == name) {
            Some(s) => vec![s],
            None => self
                .stages
                .iter()
                .filter(|s| s.matrix.as_ref().is_some_and(|m| m.base == name))
                .collect(),
        }
    }
}

impl Stage {
    /// Its folder under `results/<pipeline>/`: its name, or for an expansion of a matrix the
    /// matrix's name and a folder per value, `barrier/scale=beta/factor=1.1` (Hive-style: no
    /// glob characters, which DuckDB and polars would read as a pattern, and the values come
    /// back as columns with `hive_partitioning`).
    pub fn results_path(&self) -> std::path::PathBuf {
        match &self.matrix {
            None => std::path::PathBuf::from(&self.name),
            Some(m) => {
                let mut p = std::path::PathBuf::from(&m.base);
                for (k, v) in &m.values {
                    p.push(format!("{k}={v}"));
                }
                p
            }
        }
    }

    /// Sets the stages it needs; a kind whose results name them (`collect`, `calibrate`) has
    /// them in its canonical parameters too, so that a renamed upstream reruns it.
    pub fn set_needs(&mut self, needs: Vec<String>) {
        self.needs = needs;
        if self.kind.names_upstream
            && let serde_json::Value::Object(m) = &mut self.canonical
        {
            m.insert("needs".into(), serde_json::json!(self.needs));
        }
    }

    /// The name its seed derives from: its own, or its matrix's (`spec/matrix.rs`).
    pub fn seed_name(&self) -> &str {
        self.matrix.as_ref().map_or(&self.name, |m| &m.seed_name)
    }
}

const TOP_LEVEL: [&str; 5] = ["pipeline", "seed", "defaults", "materials", "stages"];

/// Parses pipeline text. `file` is how messages name the file.
pub fn parse(file: &str, text: &str) -> Result<Pipeline, InputError> {
    check_size_and_nesting(file, text)?;
    check_node_budget(file, text)?;
    let index = KeyIndex::new(text);
    let at = |path: &[&str]| key_position(&index, path).unwrap_or((0, 0));
    let root: Value = serde_yaml::from_str(text).map_err(|e| {
        let position = e
            .location()
            .map(|l| (l.line(), l.column()))
            .unwrap_or((0, 0));
        InputError::at(file, position, format!("not valid YAML: {e}"))
    })?;
    let Value::Mapping(root) = root else {
        return Err(InputError::at(
            file,
            (1, 1),
            "a pipeline file is a mapping with 'pipeline', 'seed' and 'stages'",
        ));
    };
    for key in root.keys() {
        let name = key_text(key);
        if !TOP_LEVEL.contains(&name.as_str()) {
            let hint = suggestion(&name, TOP_LEVEL);
            return Err(
                InputError::at(file, at(&[&name]), format!("unknown key '{name}'{hint}"))
                    .on_field(&name),
            );
        }
    }
    let (name, seed) = name_and_seed(file, &index, &root)?;
    let (defaults, budget) = parse_defaults(file, &index, root.get("defaults"))?;
    let resolver = Resolver {
        defaults,
        materials: parse_materials(file, &index, root.get("materials"))?,
    };
    let Some(Value::Mapping(stage_map)) = root.get("stages") else {
        return Err(InputError::at(
            file,
            at(&["stages"]),
            "missing 'stages:', a mapping of stage names to stages",
        )
        .on_field("stages"));
    };
    if stage_map.is_empty() {
        return Err(
            InputError::at(file, at(&["stages"]), "a pipeline needs at least one stage")
                .on_field("stages"),
        );
    }
    let materials = match root.get("materials") {
        Some(Value::Mapping(m)) => Some(m),
        _ => None,
    };
    let mut stages = Vec::new();
    for (key, body) in stage_map {
        let name = key_text(key);
        let matrix = match body {
            Value::Mapping(m) => m.get("matrix"),
            _ => None,
        };
        let Some(matrix) = matrix else {
            stages.push(parse_stage(
                file,
                &index,
                &name,
                &name,
                body,
                materials,
                &resolver,
                &[],
            )?);
            continue;
        };
        let Value::Mapping(m) = body else {
            unreachable!("a matrix is found in a mapping")
        };
        let err = |path: &[&str], message: String| {
            let full: Vec<&str> = ["stages", name.as_str()]
                .iter()
                .chain(path)
                .copied()
                .collect();
            let field = path.get(1).copied().unwrap_or("matrix");
            InputError::at(file, key_position(&index, &full).unwrap_or((0, 0)), message)
                .in_stage(&name)
                .on_field(&format!("matrix.{field}"))
        };
        if !is_identifier(&name) {
            return Err(err(
                &[],
                "a stage name must be letters, digits, '-' or '_'".into(),
            ));
        }
        for e in matrix::expand(&name, m, matrix, materials, &err)? {
            stages.push(parse_expansion(
                file, &index, &name, e, materials, &resolver,
            )?);
        }
    }
    expand_needs(&mut stages);
    let pipeline = Pipeline {
        name,
        name_position: at(&["pipeline"]),
        file: file.to_string(),
        seed,
        stages,
        budget,
        text: Arc::from(text),
    };
    check_calibrations(&pipeline, &index)?;
    Ok(pipeline)
}

/// Checks every `calibrate` stage before anything runs (`derive.rs`): it needs nothing by
/// hand (its evaluations are its needs) and its free parameters make valid stages.
fn check_calibrations(p: &Pipeline, index: &KeyIndex) -> Result<(), InputError> {
    for c in p.stages.iter().filter(|s| s.kind.name == "calibrate") {
        if !c.needs.is_empty() {
            let at = key_position(index, &["stages", &c.name, "needs"]).unwrap_or(c.position);
            return Err(InputError::at(
                &p.file,
                at,
                "a calibrate stage needs the evaluations it makes of its cases; it takes no 'needs'",
            )
            .in_stage(&c.name)
            .on_field("needs"));
        }
        if let Some(params) = c.params.as_any().downcast_ref::<CalibrateParams>() {
            derive::check_calibration(p, c, params)?;
        }
    }
    Ok(())
}

/// The pipeline's `pipeline:` name and `seed:`.
fn name_and_seed(
    file: &str,
    text: &KeyIndex,
    root: &serde_yaml::Mapping,
) -> Result<(String, u64), InputError> {
    let at = |path: &[&str]| key_position(text, path).unwrap_or((0, 0));
    let name = match root.get("pipeline") {
        Some(Value::String(s)) if is_identifier(s) => s.clone(),
        Some(_) => {
            return Err(InputError::at(
                file,
                at(&["pipeline"]),
                "the pipeline name must be letters, digits, '-' or '_'",
            )
            .on_field("pipeline"));
        }
        None => {
            return Err(
                InputError::at(file, (1, 1), "missing 'pipeline: NAME'").on_field("pipeline")
            );
        }
    };
    let seed = match root.get("seed") {
        Some(v) => v.as_u64().ok_or_else(|| {
            InputError::at(
                file,
                at(&["seed"]),
                "the seed must be a whole number from 0 to 2^64-1",
            )
            .on_field("seed")
        })?,
        None => return Err(InputError::at(file, (1, 1), "missing 'seed: N'").on_field("seed")),
    };
    Ok((name, seed))
}

/// The pipeline's `defaults:`: the integration group and the budget, checked.
fn parse_defaults(
    file: &str,
    text: &KeyIndex,
    value: Option<&Value>,
) -> Result<(Integration, Budget), InputError> {
    let Some(value) = value else {
        return Ok((Integration::default(), Budget::default()));
    };
    let mut fields: Vec<&str> = stages::params::integration::FIELDS.to_vec();
    fields.extend(BUDGET_FIELDS);
    let err = |e: ParamError| {
        let field = match unknown_field(&e.message) {
            Some(u) if e.path.is_empty() => u,
            Some(u) if !e.path.ends_with(u.as_str()) => format!("{}.{u}", e.path),
            _ => e.path.clone(),
        };
        let top_level = !field.contains('.');
        let message = with_suggestion(&e.message, top_level.then_some(&fields[..]));
        let mut path = vec!["defaults"];
        path.extend(field.split(['.', '[']).filter(|s| !s.is_empty()));
        InputError::at(file, key_position(text, &path).unwrap_or((0, 0)), message)
            .on_field(&format!("defaults.{field}"))
    };
    let mut group = value.clone();
    let (mut max_steps, mut max_memory) = (None, None);
    if let Value::Mapping(m) = &mut group {
        max_steps = m.remove("max_steps");
        max_memory = m.remove("max_memory");
    }
    let budget = parse_budget(max_steps, max_memory)
        .map_err(|(field, message)| err(ParamError::new(field, message)))?;
    let defaults: Integration = serde_path_to_error::deserialize(group).map_err(|e| {
        let path = e.path().to_string();
        err(ParamError::new(
            if path == "." { "" } else { &path },
            e.inner().to_string(),
        ))
    })?;
    defaults.check().map_err(err)?;
    Ok((defaults, budget))
}

/// The budget's fields under `defaults:`.
const BUDGET_FIELDS: [&str; 2] = ["max_steps", "max_memory"];

/// A stage's `kind` and `needs`; `err` makes an error about a field of the stage.
fn kind_and_needs(
    body: &serde_yaml::Mapping,
    err: &dyn Fn(&[&str], String, &str) -> InputError,
) -> Result<(&'static StageKind, Vec<String>), InputError> {
    let kind_name = match body.get("kind") {
        Some(Value::String(k)) => k.clone(),
        Some(_) => return Err(err(&["kind"], "'kind' must be a name".into(), "kind")),
        None => return Err(err(&[], "missing 'kind'".into(), "kind")),
    };
    let kind = stages::kind(&kind_name).ok_or_else(|| {
        let hint = suggestion(&kind_name, stages::REGISTRY.iter().map(|k| k.name));
        let known: Vec<&str> = stages::REGISTRY.iter().map(|k| k.name).collect();
        err(
            &["kind"],
            format!(
                "unknown kind '{kind_name}' (known: {}){hint}",
                known.join(", ")
            ),
            "kind",
        )
    })?;
    let needs = match body.get("needs") {
        None => Vec::new(),
        Some(Value::String(s)) => vec![s.clone()],
        Some(Value::Sequence(list)) => list
            .iter()
            .map(|v| v.as_str().map(str::to_string))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| err(&["needs"], "'needs' lists stage names".into(), "needs"))?,
        Some(_) => {
            return Err(err(
                &["needs"],
                "'needs' is a stage name or a list of them".into(),
                "needs",
            ));
        }
    };
    Ok((kind, needs))
}

/// One expansion of a matrix, parsed as a stage of its own.
fn parse_expansion(
    file: &str,
    text: &KeyIndex,
    base: &str,
    e: Expansion,
    materials: Option<&serde_yaml::Mapping>,
    resolver: &Resolver,
) -> Result<Stage, InputError> {
    let swept: Vec<(String, (usize, usize))> = e
        .set
        .iter()
        .map(|(path, at)| {
            let full: Vec<&str> = ["stages", base]
                .into_iter()
                .chain(at.iter().map(String::as_str))
                .collect();
            (path.clone(), key_position(text, &full).unwrap_or((0, 0)))
        })
        .collect();
    let body = Value::Mapping(e.body);
    let mut stage = parse_stage(
        file, text, &e.name, base, &body, materials, resolver, &swept,
    )?;
    stage.matrix = Some(e.point);
    Ok(stage)
}

/// A `needs` entry that names a matrix names all its expansions, in order.
fn expand_needs(stages: &mut [Stage]) {
    let names: std::collections::HashSet<String> = stages.iter().map(|s| s.name.clone()).collect();
    let mut by_base: std::collections::HashMap<String, Vec<String>> = Default::default();
    for s in stages.iter() {
        if let Some(m) = &s.matrix {
            by_base
                .entry(m.base.clone())
                .or_default()
                .push(s.name.clone());
        }
    }
    for s in stages.iter_mut() {
        let needs = std::mem::take(&mut s.needs)
            .into_iter()
            .flat_map(|n| match by_base.get(&n) {
                Some(all) if !names.contains(&n) => all.clone(),
                _ => vec![n],
            })
            .collect();
        s.set_needs(needs);
    }
}

/// Parses stage `stage_name`, written in the file as `base` (an expansion of matrix `base`,
/// whose `swept` fields stand at the matrix's keys), or as itself.
#[allow(clippy::too_many_arguments)]
fn parse_stage(
    file: &str,
    text: &KeyIndex,
    stage_name: &str,
    base: &str,
    body: &Value,
    materials: Option<&serde_yaml::Mapping>,
    resolver: &Resolver,
    swept: &[(String, (usize, usize))],
) -> Result<Stage, InputError> {
    let position = key_position(text, &["stages", base]).unwrap_or((0, 0));
    let err = |path: &[&str], message: String, field: &str| {
        let mut full = vec!["stages", base];
        full.extend_from_slice(path);
        InputError::at(file, key_position(text, &full).unwrap_or((0, 0)), message)
            .in_stage(stage_name)
            .on_field(field)
    };
    if !is_identifier(base) {
        return Err(err(
            &[],
            "a stage name must be letters, digits, '-' or '_'".into(),
            "",
        ));
    }
    let Value::Mapping(body) = body else {
        return Err(err(
            &[],
            "a stage is a mapping with 'kind' and its parameters".into(),
            "",
        ));
    };
    let (kind, needs) = kind_and_needs(body, &err)?;
    let mut params = body.clone();
    params.remove("kind");
    params.remove("needs");
    let mut spelling = Spelling::of_stage(text, base, &params, materials, kind.dynamic);
    for (path, at) in swept {
        spelling.swept(path, *at);
    }
    let typed = (kind.parse)(Value::Mapping(params), resolver).map_err(|e| {
        let mut fields = kind.all_fields();
        fields.extend(["kind", "needs"]);
        let path = match unknown_field(&e.message) {
            Some(u) if e.path.is_empty() => u,
            Some(u) if !e.path.ends_with(u.as_str()) => format!("{}.{u}", e.path),
            _ => e.path.clone(),
        };
        let written = spelling.of(&path);
        let top_level = !path.contains(['.', '[']);
        let candidates = top_level.then_some(fields.as_slice());
        let last = written.key.rsplit('.').next().unwrap_or(&written.key);
        let message = with_suggestion(&e.rendered(last), candidates);
        InputError::at(file, written.position, message)
            .in_stage(stage_name)
            .on_field(&written.key)
    })?;
    Ok(Stage {
        name: stage_name.to_string(),
        kind,
        needs,
        canonical: typed.canonical(),
        params: Arc::from(typed),
        spelling,
        position,
        matrix: None,
    })
}

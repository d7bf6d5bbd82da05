//! Pipeline files: YAML, written by hand. The schema:
//!
//! ```yaml
//! pipeline: lattice-demo        # name: letters, digits, '-' and '_'
//! seed: 2026                    # every stage's seed derives from it and the stage's name
//! defaults:                     # shared by the stages that use them
//!   dt: 1.0e-4                  # s
//!   integrator: verlet          # or paper
//!   energy_ledger: true         # false: no energy audit, faster steps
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
//! Parsing resolves every stage's parameters completely (materials replaced by their values,
//! defaults filled in): that resolved form, not the text, enters the cache key, so formatting,
//! comments and key order change nothing.

use std::collections::BTreeMap;

use serde::Deserialize;
use serde_yaml::Value;

use super::input_error::{InputError, suggestion};
use super::locate::key_position;
use super::materials::{MaterialSpec, material_json};
use crate::stages::{self, MaterialField, StageKind};

/// Largest pipeline file read, bytes.
pub const MAX_FILE_BYTES: usize = 4 << 20;

/// A parsed, resolved pipeline.
#[derive(Clone, Debug)]
pub struct Pipeline {
    /// Its name.
    pub name: String,
    /// The file as named by the user (for messages).
    pub file: String,
    /// The pipeline seed.
    pub seed: u64,
    /// Stages in file order.
    pub stages: Vec<Stage>,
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
    /// Its fully resolved parameters (canonical JSON).
    pub params: serde_json::Value,
    /// Where its name stands in the file (line, column).
    pub position: (usize, usize),
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Defaults {
    dt: Option<f64>,
    integrator: Option<String>,
    energy_ledger: Option<bool>,
}

const TOP_LEVEL: [&str; 5] = ["pipeline", "seed", "defaults", "materials", "stages"];
const INTEGRATORS: [&str; 2] = ["verlet", "paper"];

/// Parses pipeline text. `file` is how messages name the file.
pub fn parse(file: &str, text: &str) -> Result<Pipeline, InputError> {
    let at = |path: &[&str]| key_position(text, path).unwrap_or((0, 0));
    if text.len() > MAX_FILE_BYTES {
        return Err(InputError::at(
            file,
            (0, 0),
            format!(
                "the file is {} bytes, more than the {MAX_FILE_BYTES} a pipeline may have",
                text.len()
            ),
        ));
    }
    nesting_depth(file, text)?;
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
    let defaults: Defaults = match root.get("defaults") {
        Some(v) => serde_path_to_error::deserialize(v.clone()).map_err(|e| {
            let field = e.path().to_string();
            let message = with_suggestion(
                &e.inner().to_string(),
                &["dt", "integrator", "energy_ledger"],
            );
            InputError::at(file, at(&["defaults", first_segment(&field)]), message)
                .on_field(&format!("defaults.{field}"))
        })?,
        None => Defaults::default(),
    };
    if let Some(dt) = defaults.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(InputError::at(
            file,
            at(&["defaults", "dt"]),
            format!("dt = {dt} must be finite and > 0"),
        )
        .on_field("defaults.dt"));
    }
    if let Some(i) = &defaults.integrator
        && !INTEGRATORS.contains(&i.as_str())
    {
        let hint = suggestion(i, INTEGRATORS);
        return Err(InputError::at(
            file,
            at(&["defaults", "integrator"]),
            format!("unknown integrator '{i}' (verlet or paper){hint}"),
        )
        .on_field("defaults.integrator"));
    }
    let materials = parse_materials(file, text, root.get("materials"))?;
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
    let mut stages = Vec::new();
    for (key, body) in stage_map {
        let stage_name = key_text(key);
        let position = at(&["stages", &stage_name]);
        let err = |path: &[&str], message: String, field: &str| {
            let mut full = vec!["stages", stage_name.as_str()];
            full.extend_from_slice(path);
            InputError::at(file, at(&full), message)
                .in_stage(&stage_name)
                .on_field(field)
        };
        if !is_identifier(&stage_name) {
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
        let mut params = body.clone();
        params.remove("kind");
        params.remove("needs");
        let mut resolved = (kind.parse)(Value::Mapping(params)).map_err(|e| {
            let first = first_segment(&e.path);
            let mut fields = kind.fields.to_vec();
            fields.extend(["kind", "needs"]);
            let message = with_suggestion(&e.message, &fields);
            let unknown = unknown_field(&e.message);
            let key = unknown.clone().unwrap_or(first.to_string());
            let field = if e.path.is_empty() {
                unknown.unwrap_or_default()
            } else {
                e.path.clone()
            };
            err(&[key.as_str()], message, &field)
        })?;
        resolve_defaults(&mut resolved, &defaults);
        if let Some(field) = resolved.get_mut("material") {
            let material: MaterialField = serde_json::from_value(field.clone())
                .map_err(|e| err(&["material"], e.to_string(), "material"))?;
            *field = match material {
                MaterialField::Name(n) => materials.get(&n).cloned().ok_or_else(|| {
                    let hint = suggestion(&n, materials.keys().map(String::as_str));
                    err(
                        &["material"],
                        format!("no material '{n}' under 'materials:'{hint}"),
                        "material",
                    )
                })?,
                MaterialField::Inline(values) => MaterialField::resolve_inline(&values)
                    .map_err(|(f, m)| err(&["material"], m, &format!("material.{f}")))?,
            };
        }
        stages.push(Stage {
            name: stage_name.clone(),
            kind,
            needs,
            params: resolved,
            position,
        });
    }
    Ok(Pipeline {
        name,
        file: file.to_string(),
        seed,
        stages,
    })
}

fn parse_materials(
    file: &str,
    text: &str,
    value: Option<&Value>,
) -> Result<BTreeMap<String, serde_json::Value>, InputError> {
    let mut out = BTreeMap::new();
    let Some(value) = value else {
        return Ok(out);
    };
    let Value::Mapping(map) = value else {
        return Err(InputError::at(
            file,
            key_position(text, &["materials"]).unwrap_or((0, 0)),
            "'materials' is a mapping of names to materials",
        )
        .on_field("materials"));
    };
    for (key, body) in map {
        let name = key_text(key);
        let spec: MaterialSpec = serde_path_to_error::deserialize(body.clone()).map_err(|e| {
            let field = e.path().to_string();
            let position =
                key_position(text, &["materials", &name, first_segment(&field)]).unwrap_or((0, 0));
            InputError::at(file, position, e.inner().to_string())
                .on_field(&format!("materials.{name}.{field}"))
        })?;
        let material = spec.resolve().map_err(|(field, message)| {
            let position = key_position(text, &["materials", &name, &field]).unwrap_or((0, 0));
            InputError::at(file, position, message).on_field(&format!("materials.{name}.{field}"))
        })?;
        out.insert(name, material_json(&material));
    }
    Ok(out)
}

/// Fills `dt`, `integrator` and `energy_ledger` from the defaults where a stage has them and
/// left them out.
fn resolve_defaults(params: &mut serde_json::Value, defaults: &Defaults) {
    let Some(map) = params.as_object_mut() else {
        return;
    };
    if let Some(v) = map.get_mut("dt")
        && v.is_null()
        && let Some(dt) = defaults.dt
    {
        *v = serde_json::json!(dt);
    }
    if let Some(v) = map.get_mut("integrator")
        && v.is_null()
    {
        *v = serde_json::json!(defaults.integrator.as_deref().unwrap_or("verlet"));
    }
    if let Some(v) = map.get_mut("energy_ledger")
        && v.is_null()
    {
        *v = serde_json::json!(defaults.energy_ledger.unwrap_or(true));
    }
}

/// Deepest flow nesting (`[`, `{`) a pipeline may have. The YAML parser refuses nesting past
/// 128 levels itself, but its scanner is quadratic in the flow depth before it gets there
/// (`{a: ` 50,000 times took 11 s); this cheap scan refuses such files at once.
const MAX_FLOW_DEPTH: usize = 1000;

fn nesting_depth(file: &str, text: &str) -> Result<(), InputError> {
    let (mut depth, mut quote) = (0usize, None::<char>);
    for (line_index, line) in text.lines().enumerate() {
        let mut comment = false;
        for (column, c) in line.chars().enumerate() {
            match (quote, c) {
                _ if comment => {}
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '\'' | '"') => quote = Some(c),
                (None, '#') => comment = true,
                (None, '[' | '{') => {
                    depth += 1;
                    if depth > MAX_FLOW_DEPTH {
                        return Err(InputError::at(
                            file,
                            (line_index + 1, column + 1),
                            format!("nesting deeper than {MAX_FLOW_DEPTH} levels"),
                        ));
                    }
                }
                (None, ']' | '}') => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
    Ok(())
}

fn key_text(key: &Value) -> String {
    match key {
        Value::String(s) => s.clone(),
        other => serde_yaml::to_string(other)
            .unwrap_or_default()
            .trim()
            .to_string(),
    }
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 100
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

fn first_segment(path: &str) -> &str {
    path.split(['.', '[']).next().unwrap_or("")
}

/// The field named by serde's "unknown field `x`" message.
fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest.split('`').next()?.to_string())
}

/// Serde's message with a "did you mean" for unknown fields.
fn with_suggestion(message: &str, fields: &[&str]) -> String {
    match unknown_field(message) {
        Some(field) => {
            let hint = suggestion(&field, fields.iter().copied());
            format!(
                "unknown field '{field}'{hint} (fields: {})",
                fields.join(", ")
            )
        }
        None => message.to_string(),
    }
}

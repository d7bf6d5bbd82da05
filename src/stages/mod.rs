//! Stage kinds: one file each. A stage reads its resolved parameters and its upstream tables,
//! drives the kernel, and hands back tables and a summary. It never sees cache paths.
//!
//! [`REGISTRY`] is the one list of kinds; a kind declares its parameter struct (with
//! `deny_unknown_fields`), the tables it reads from the stages it needs and the tables it writes.

pub mod barrier;
pub mod bond;
pub mod compress;
pub mod crack_swarm;
pub mod critical;
pub mod demand;
pub mod drive;
pub mod fracture_by_beta;
pub mod incite;
pub mod lattice;
pub mod packing;
pub mod report;
pub mod rupture;
pub mod scene;
pub mod second_crack;
pub mod shear_box;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::kernel::Material;
use crate::pipeline::materials::{MaterialSpec, material_from_json, material_json};
use crate::pipeline::tables::Table;

/// A stage kind.
pub struct StageKind {
    /// The name pipeline files use (`kind: lattice`).
    pub name: &'static str,
    /// Bumped when the kind's meaning changes; part of the cache key.
    pub version: u32,
    /// Whether the stage draws random numbers (then its derived seed is part of its key).
    pub uses_seed: bool,
    /// Tables it reads from the stages it needs.
    pub reads: &'static [&'static str],
    /// Tables it writes.
    pub writes: &'static [&'static str],
    /// The parameter fields, for suggestions.
    pub fields: &'static [&'static str],
    /// Parses and checks its parameters (kind and needs removed) into canonical JSON.
    pub parse: fn(serde_yaml::Value) -> Result<serde_json::Value, ParamError>,
    /// Runs it.
    pub run: fn(&StageInput) -> Result<StageOutput, StageError>,
}

impl std::fmt::Debug for StageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "StageKind({} v{})", self.name, self.version)
    }
}

/// Every stage kind.
pub static REGISTRY: &[StageKind] = &[
    lattice::KIND,
    packing::KIND,
    bond::KIND,
    drive::PRESS,
    drive::PRESHEAR,
    critical::KIND,
    rupture::KIND,
    second_crack::KIND,
    crack_swarm::KIND,
    report::KIND,
    compress::KIND,
    shear_box::KIND,
    fracture_by_beta::KIND,
];

/// The kind called `name`.
pub fn kind(name: &str) -> Option<&'static StageKind> {
    REGISTRY.iter().find(|k| k.name == name)
}

/// A parameter that does not parse or is out of range.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParamError {
    /// Dotted path of the field inside the stage ("" for the stage as a whole).
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl ParamError {
    /// An error about `path`.
    pub fn new(path: &str, message: impl Into<String>) -> ParamError {
        ParamError {
            path: path.to_string(),
            message: message.into(),
        }
    }
}

/// A stage that failed while running (exit code 1).
#[derive(Clone, Debug, PartialEq)]
pub struct StageError {
    /// What went wrong.
    pub message: String,
    /// The last good state, when a guard stopped the stage: the runner writes it to the
    /// diagnostic folder (never to the cache).
    pub diagnostic: Option<Vec<Table>>,
}

impl StageError {
    /// A failure with this message.
    pub fn new(message: impl Into<String>) -> StageError {
        StageError {
            message: message.into(),
            diagnostic: None,
        }
    }
}

impl std::fmt::Display for StageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// What a stage is given.
pub struct StageInput<'a> {
    /// Resolved parameters (materials as values, defaults filled in).
    pub params: &'a serde_json::Value,
    /// The seed derived for this stage.
    pub seed: u64,
    /// The upstream stages' tables, by stage name, in `needs` order.
    pub upstream: Vec<(&'a str, &'a [Table])>,
    /// Reports progress of a long stage: (done, total) in the stage's own unit.
    pub progress: &'a (dyn Fn(u64, u64) + Sync),
}

/// What a stage hands back.
pub struct StageOutput {
    /// Its tables (`summary` among them).
    pub tables: Vec<Table>,
    /// Its key figure for the run table ("1500 elements").
    pub key_figure: String,
    /// Text documents (name, contents) written beside its tables, such as a report's
    /// `summary.md`; `results/<pipeline>/<name>` links to each.
    pub documents: Vec<(String, String)>,
}

/// Parameters a stage checks after parsing.
pub trait CheckParams {
    /// `Err` names the field and says what is wrong.
    fn check(&self) -> Result<(), ParamError>;
}

/// Parses a stage's parameters into `P` (reporting the field path on error), checks them and
/// returns their canonical JSON.
pub fn parse_params<P>(value: serde_yaml::Value) -> Result<serde_json::Value, ParamError>
where
    P: DeserializeOwned + Serialize + CheckParams,
{
    let params: P = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        ParamError::new(&path, e.inner().to_string())
    })?;
    params.check()?;
    serde_json::to_value(&params).map_err(|e| ParamError::new("", e.to_string()))
}

/// Reads resolved parameters back into `P` inside a stage's `run`.
pub fn resolved<P: DeserializeOwned>(input: &StageInput) -> Result<P, StageError> {
    serde_json::from_value(input.params.clone())
        .map_err(|e| StageError::new(format!("resolved parameters do not fit: {e}")))
}

/// The first table called `name` among the upstream stages' tables.
pub fn upstream_table<'a>(input: &'a StageInput, name: &str) -> Result<&'a Table, StageError> {
    input
        .upstream
        .iter()
        .find_map(|(_, tables)| tables.iter().find(|t| t.name == name))
        .ok_or_else(|| StageError::new(format!("no stage it needs wrote a '{name}' table")))
}

/// A stage's `material` field: the name of a pipeline material, or a material written inline
/// (a preset and overrides). Resolved to its values before hashing.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, Serialize)]
#[serde(untagged)]
pub enum MaterialField {
    /// `material: fault-rock`.
    Name(String),
    /// `material: {preset: paper-table-6-1, beta: 1.05}`, or resolved values.
    Inline(serde_json::Map<String, serde_json::Value>),
}

impl MaterialField {
    /// The resolved material (after [`crate::pipeline::spec`] replaced names by values).
    pub fn material(&self) -> Result<Material, StageError> {
        match self {
            MaterialField::Inline(values) => {
                material_from_json(&serde_json::Value::Object(values.clone()))
                    .ok_or_else(|| StageError::new("material values are incomplete"))
            }
            MaterialField::Name(n) => {
                Err(StageError::new(format!("material '{n}' was not resolved")))
            }
        }
    }

    /// Resolves an inline material spec into values.
    pub fn resolve_inline(
        values: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<serde_json::Value, (String, String)> {
        let spec: MaterialSpec = serde_json::from_value(serde_json::Value::Object(values.clone()))
            .map_err(|e| (String::new(), e.to_string()))?;
        Ok(material_json(&spec.resolve()?))
    }
}

/// Checks that `value` is finite and positive.
pub fn positive(path: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            path,
            format!("{value} must be finite and > 0"),
        ))
    }
}

/// Checks that a count is at least one and at most `max`.
pub fn count(path: &str, value: usize, max: usize) -> Result<(), ParamError> {
    if value == 0 {
        Err(ParamError::new(path, "must be at least 1"))
    } else if value > max {
        Err(ParamError::new(
            path,
            format!("{value} is more than the limit {max}"),
        ))
    } else {
        Ok(())
    }
}

//! Stage parameters, typed from the YAML once: each kind's struct (with
//! `deny_unknown_fields`), the shared groups ([`Integration`] for dynamic stages, a
//! [`MaterialParam`]), resolution against the pipeline's defaults and materials, and checks.
//! The typed value is what a stage's `run` receives; its canonical JSON is what the cache key
//! hashes and the tables' metadata record.
//!
//! Errors name the field by its path inside the stage as the struct names it
//! (`incite.count`, `material.critical_strain`); the pipeline turns that into the user's
//! spelling and position (`beta` at its line and column).

pub mod fidelity;
pub mod integration;
pub mod material;

use std::any::Any;
use std::collections::BTreeMap;
use std::fmt::Debug;

use serde::Serialize;
use serde::de::DeserializeOwned;

pub use integration::{GuardParams, Integration, IntegratorName};
pub use material::{MaterialParam, MaterialSpec, PoreShearName};

use crate::kernel::Material;

/// A parameter that does not parse or is out of range.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.rendered(self.path.rsplit('.').next().unwrap_or("")))]
pub struct ParamError {
    /// Dotted path of the field inside the stage ("" for the stage as a whole).
    pub path: String,
    /// What is wrong. [`ParamError::FIELD`] in it stands for the field as the user wrote it.
    pub message: String,
}

impl ParamError {
    /// Stands for the field's name, as the user spelt it, in a message.
    pub const FIELD: &'static str = "{field}";

    /// An error about `path`.
    pub fn new(path: &str, message: impl Into<String>) -> ParamError {
        ParamError {
            path: path.to_string(),
            message: message.into(),
        }
    }

    /// The same error, about a field inside `outer` (`material` + `critical_strain`).
    pub fn within(mut self, outer: &str) -> ParamError {
        self.path = if self.path.is_empty() {
            outer.to_string()
        } else {
            format!("{outer}.{}", self.path)
        };
        self
    }

    /// The message with the field written as `written`.
    pub fn rendered(&self, written: &str) -> String {
        self.message.replace(ParamError::FIELD, written)
    }
}

/// What a stage's parameters are resolved against: the pipeline's `defaults` and its named
/// materials.
#[derive(Clone, Debug, Default)]
pub struct Resolver {
    /// The pipeline's `defaults:` (checked).
    pub defaults: Integration,
    /// The pipeline's `materials:`, resolved.
    pub materials: BTreeMap<String, Material>,
}

/// A kind's parameter struct.
pub trait StageParams: DeserializeOwned + Serialize + Debug + Send + Sync + 'static {
    /// Checks the values; `Err` names the field and says what is wrong.
    fn check(&self) -> Result<(), ParamError>;

    /// Its material, if it has one (resolved before [`StageParams::check`]).
    fn material(&mut self) -> Option<&mut MaterialParam> {
        None
    }
}

/// Parameters after parsing, of any kind: what a stage is given and what is hashed.
pub trait Params: Any + Debug + Send + Sync {
    /// The canonical JSON (keys sorted later by the canonical encoding).
    fn canonical(&self) -> serde_json::Value;
    /// For the stage's `run` to get its own type back.
    fn as_any(&self) -> &dyn Any;
}

impl<T: Serialize + Any + Debug + Send + Sync> Params for T {
    fn canonical(&self) -> serde_json::Value {
        // Serialising plain structs of numbers, words and lists into a JSON value cannot fail
        // (no maps with non-string keys); NaN would become null, and checks refuse NaN first.
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// The parameters of a dynamic stage: its own and the integration group, written side by
/// side in the stage (`dt: 1e-4` next to `rate: 0.1`), one flat mapping in the canonical form.
#[derive(Clone, Debug, Serialize)]
pub struct Dynamic<P> {
    /// The time step, integrator, energy ledger and guard limits, resolved.
    #[serde(flatten)]
    pub integration: Integration,
    /// The kind's own parameters.
    #[serde(flatten)]
    pub params: P,
}

fn deserialize<T: DeserializeOwned>(value: serde_yaml::Value) -> Result<T, ParamError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        ParamError::new(&path, e.inner().to_string())
    })
}

fn resolve<P: StageParams>(p: &mut P, resolver: &Resolver) -> Result<(), ParamError> {
    if let Some(m) = p.material() {
        m.resolve(&resolver.materials)?;
    }
    p.check()
}

/// Parses a stage's parameters (kind and needs removed) into `P`, resolves its material and
/// checks it.
pub fn parse<P: StageParams>(
    value: serde_yaml::Value,
    resolver: &Resolver,
) -> Result<Box<dyn Params>, ParamError> {
    let mut p: P = deserialize(value)?;
    resolve(&mut p, resolver)?;
    Ok(Box::new(p))
}

/// Parses a dynamic stage's parameters: the [`Integration`] fields taken out first (then
/// resolved against the pipeline's defaults), the rest into `P`.
pub fn parse_dynamic<P: StageParams>(
    value: serde_yaml::Value,
    resolver: &Resolver,
) -> Result<Box<dyn Params>, ParamError> {
    let mut own = value;
    let mut group = serde_yaml::Mapping::new();
    if let serde_yaml::Value::Mapping(map) = &mut own {
        for field in integration::FIELDS {
            if let Some(v) = map.remove(field) {
                group.insert(field.into(), v);
            }
        }
    }
    // types first, then the kind's own checks, then what the defaults must fill in
    let mut integration: Integration = deserialize(serde_yaml::Value::Mapping(group))?;
    let mut params: P = deserialize(own)?;
    resolve(&mut params, resolver)?;
    integration.resolve(&resolver.defaults)?;
    Ok(Box::new(Dynamic {
        integration,
        params,
    }))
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

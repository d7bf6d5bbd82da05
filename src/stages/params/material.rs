//! A material as pipeline files write it: a preset from the paper's tables with any field
//! overridden, by its name or by the paper's symbol (`beta`, `k_en`, `C`, ...). Pipelines
//! name materials under `materials:`; a stage's `material` is such a name or a material
//! written inline. Either is resolved to its values before hashing, so renaming a material
//! reruns nothing.

use std::fmt;

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::ParamError;
use crate::kernel::{Material, PoreShear};
use crate::words::suggestion;

/// The presets a material can start from.
pub const PRESETS: [&str; 2] = ["paper-table-6-1", "paper-table-4-2-2"];

/// A material as written in a pipeline file. Fields may use the paper's symbols as aliases.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// `paper-table-6-1` (the fault model, density from Vp = 3.05 km/s) or
    /// `paper-table-4-2-2` (the crust model). Without a preset every field must be given.
    pub preset: Option<String>,
    /// rho, kg/m^2.
    #[serde(alias = "rho")]
    pub density: Option<f64>,
    /// k_en, N/m.
    #[serde(alias = "k_en")]
    pub element_normal_stiffness: Option<f64>,
    /// k_es, N/m.
    #[serde(alias = "k_es")]
    pub element_shear_stiffness: Option<f64>,
    /// c_en, N s/m.
    #[serde(alias = "c_en")]
    pub element_normal_damping: Option<f64>,
    /// c_es, N s/m.
    #[serde(alias = "c_es")]
    pub element_shear_damping: Option<f64>,
    /// k_pn, N/m.
    #[serde(alias = "k_pn")]
    pub pore_normal_stiffness: Option<f64>,
    /// k_ps, N/m.
    #[serde(alias = "k_ps")]
    pub pore_shear_stiffness: Option<f64>,
    /// c_pn, N s/m.
    #[serde(alias = "c_pn")]
    pub pore_normal_damping: Option<f64>,
    /// c_ps, N s/m.
    #[serde(alias = "c_ps")]
    pub pore_shear_damping: Option<f64>,
    /// alpha.
    #[serde(alias = "alpha")]
    pub bond_reach: Option<f64>,
    /// beta.
    #[serde(alias = "beta")]
    pub critical_strain: Option<f64>,
    /// C, N.
    #[serde(alias = "C")]
    pub cohesion: Option<f64>,
    /// mu.
    #[serde(alias = "mu")]
    pub friction: Option<f64>,
    /// The intact pore spring's shear law: `conservative` (default) or `paper-literal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pore_shear: Option<PoreShearName>,
}

/// A pore-shear law by the name pipeline files use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PoreShearName {
    /// The exact gradient of the shear energy (see [`PoreShear::Conservative`]).
    Conservative,
    /// The paper's (2.5.3) as first read (see [`PoreShear::PaperLiteral`]).
    PaperLiteral,
}

impl PoreShearName {
    /// The kernel's law.
    pub fn law(self) -> PoreShear {
        match self {
            PoreShearName::Conservative => PoreShear::Conservative,
            PoreShearName::PaperLiteral => PoreShear::PaperLiteral,
        }
    }
}

impl MaterialSpec {
    /// The fields given, in the order of [`Material::FIELDS`].
    fn given(&self) -> [Option<f64>; 13] {
        [
            self.density,
            self.element_normal_stiffness,
            self.element_shear_stiffness,
            self.element_normal_damping,
            self.element_shear_damping,
            self.pore_normal_stiffness,
            self.pore_shear_stiffness,
            self.pore_normal_damping,
            self.pore_shear_damping,
            self.bond_reach,
            self.critical_strain,
            self.cohesion,
            self.friction,
        ]
    }

    /// The kernel material: the preset with the given fields replaced, checked. `Err` names
    /// the field by its full name ([`Material::FIELDS`], or `preset`); the pipeline turns it
    /// into the user's spelling.
    pub fn resolve(&self) -> Result<Material, ParamError> {
        let base = match self.preset.as_deref() {
            Some("paper-table-6-1") => Some(Material::paper_table_6_1()),
            Some("paper-table-4-2-2") => Some(Material::paper_table_4_2_2()),
            Some(other) => {
                let hint = suggestion(other, PRESETS);
                let message = format!(
                    "unknown preset '{other}' (known: {}){hint}",
                    PRESETS.join(", ")
                );
                return Err(ParamError::new("preset", message));
            }
            None => None,
        };
        let given = self.given();
        let mut values = [0.0; 13];
        for (k, name) in Material::FIELDS.iter().enumerate() {
            values[k] = given[k]
                .or(base.map(|b| b.values()[k]))
                .ok_or_else(|| ParamError::new(name, "missing: give it or start from a preset"))?;
        }
        let mut m = Material::from_values(values);
        m.pore_shear = match (self.pore_shear, base) {
            (Some(name), _) => name.law(),
            (None, Some(b)) => b.pore_shear,
            (None, None) => PoreShear::default(),
        };
        m.validate().map_err(|e| {
            let message = format!(
                "{} = {}: must be {}",
                ParamError::FIELD,
                e.value,
                e.requirement
            );
            ParamError::new(e.field, message)
        })?;
        Ok(m)
    }
}

/// A stage's `material`: the name of a pipeline material, or one written inline; resolved to
/// its values when the pipeline is read.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialParam {
    /// `material: fault-rock`.
    Named(String),
    /// `material: {preset: paper-table-6-1, beta: 1.05}`.
    Inline(Box<MaterialSpec>),
    /// The values (after [`MaterialParam::resolve`]).
    Resolved(Material),
}

impl MaterialParam {
    /// Replaces a name or an inline spec by its values; `materials` are the pipeline's.
    /// `Err` names the field inside the stage (`material`, `material.critical_strain`).
    pub fn resolve(
        &mut self,
        materials: &std::collections::BTreeMap<String, Material>,
    ) -> Result<(), ParamError> {
        let m = match self {
            MaterialParam::Named(n) => *materials.get(n.as_str()).ok_or_else(|| {
                let hint = suggestion(n, materials.keys().map(String::as_str));
                ParamError::new(
                    "material",
                    format!("no material '{n}' under 'materials:'{hint}"),
                )
            })?,
            MaterialParam::Inline(spec) => spec.resolve().map_err(|e| e.within("material"))?,
            MaterialParam::Resolved(m) => *m,
        };
        *self = MaterialParam::Resolved(m);
        Ok(())
    }

    /// The values for a stage's plan (the pipeline resolved them while parsing).
    pub fn resolved(&self) -> Result<Material, ParamError> {
        self.get()
            .copied()
            .ok_or_else(|| ParamError::new("material", "not resolved"))
    }

    /// The values (a stage reads them in `run`, after the pipeline resolved them).
    pub fn get(&self) -> Option<&Material> {
        match self {
            MaterialParam::Resolved(m) => Some(m),
            _ => None,
        }
    }
}

impl Serialize for MaterialParam {
    /// Resolved: every field by its full name (the canonical form hashed into cache keys).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            MaterialParam::Named(n) => s.serialize_str(n),
            MaterialParam::Inline(spec) => spec.serialize(s),
            MaterialParam::Resolved(m) => {
                let mut map = s.serialize_map(Some(Material::FIELDS.len() + 1))?;
                for (name, value) in Material::FIELDS.iter().zip(m.values()) {
                    map.serialize_entry(name, &value)?;
                }
                map.serialize_entry("pore_shear", m.pore_shear.as_str())?;
                map.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for MaterialParam {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> Visitor<'de> for Either {
            type Value = MaterialParam;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "the name of a material under 'materials:', or a material written inline",
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MaterialParam, E> {
                Ok(MaterialParam::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialParam, A::Error> {
                let spec = MaterialSpec::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(MaterialParam::Inline(Box::new(spec)))
            }
        }
        d.deserialize_any(Either)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_with_an_override() {
        let spec = MaterialSpec {
            preset: Some("paper-table-6-1".into()),
            critical_strain: Some(1.05),
            ..MaterialSpec::default()
        };
        let m = spec.resolve().unwrap();
        assert_eq!(m.critical_strain, 1.05);
        assert_eq!(m.element_normal_stiffness, 9.0e8);
    }

    #[test]
    fn unknown_preset_missing_fields_and_bad_values_are_named() {
        let spec = MaterialSpec {
            preset: Some("paper-table-61".into()),
            ..MaterialSpec::default()
        };
        let e = spec.resolve().unwrap_err();
        assert_eq!(e.path, "preset");
        assert!(
            e.message.contains("did you mean 'paper-table-6-1'"),
            "{e:?}"
        );
        assert_eq!(
            MaterialSpec::default().resolve().unwrap_err().path,
            "density"
        );
        let spec = MaterialSpec {
            preset: Some("paper-table-6-1".into()),
            critical_strain: Some(1.0),
            ..MaterialSpec::default()
        };
        let e = spec.resolve().unwrap_err();
        assert_eq!(e.path, "critical_strain");
        assert!(e.message.starts_with("{field} = 1: must be"), "{e:?}");
        assert!(
            e.to_string().starts_with("critical_strain = 1: must be"),
            "{e}"
        );
    }

    #[test]
    fn a_name_or_an_inline_material_resolves_to_its_values() {
        let mut materials = std::collections::BTreeMap::new();
        materials.insert("rock".to_string(), Material::paper_table_6_1());
        let mut named: MaterialParam = serde_yaml::from_str("rock").unwrap();
        named.resolve(&materials).unwrap();
        assert_eq!(named.get(), Some(&Material::paper_table_6_1()));
        let mut inline: MaterialParam =
            serde_yaml::from_str("{preset: paper-table-6-1, beta: 1.05}").unwrap();
        inline.resolve(&materials).unwrap();
        assert_eq!(inline.get().unwrap().critical_strain, 1.05);
        let json = serde_json::to_value(&inline).unwrap();
        assert_eq!(json["critical_strain"], 1.05);
        let mut unknown = MaterialParam::Named("granit".into());
        assert!(
            unknown
                .resolve(&materials)
                .unwrap_err()
                .message
                .contains("granit")
        );
    }
}

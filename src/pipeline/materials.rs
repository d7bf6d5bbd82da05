//! Named materials of a pipeline file: a preset from the paper's tables, with any field
//! overridden by name. Stages refer to a material by its name; its resolved values (not its
//! name) enter the stage's cache key, so renaming a material reruns nothing.

use serde::{Deserialize, Serialize};

use crate::kernel::Material;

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
}

/// The presets a material can start from.
pub const PRESETS: [&str; 2] = ["paper-table-6-1", "paper-table-4-2-2"];

/// Table 4.2.2 of the paper (the crust model of section 4). Its density is not printed; we use
/// the one Table 6.1's constants imply (246.4 kg/m^2) so the two models share a mass scale.
pub fn paper_table_4_2_2() -> Material {
    Material {
        density: Material::paper_table_6_1().density,
        element_normal_stiffness: 9.0e8,
        element_shear_stiffness: 3.0e8,
        element_normal_damping: 2.0e6,
        element_shear_damping: 1.2e6,
        pore_normal_stiffness: 9.0e7,
        pore_shear_stiffness: 3.0e7,
        pore_normal_damping: 0.0,
        pore_shear_damping: 0.0,
        bond_reach: 1.1,
        critical_strain: 1.1,
        cohesion: 5.0e12,
        friction: 2.0,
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

    /// The kernel material: the preset with the given fields replaced. `Err` names the field.
    pub fn resolve(&self) -> Result<Material, (String, String)> {
        let base = match self.preset.as_deref() {
            Some("paper-table-6-1") => Some(Material::paper_table_6_1()),
            Some("paper-table-4-2-2") => Some(paper_table_4_2_2()),
            Some(other) => {
                let hint = super::input_error::suggestion(other, PRESETS);
                let message = format!(
                    "unknown preset '{other}' (known: {}){hint}",
                    PRESETS.join(", ")
                );
                return Err(("preset".into(), message));
            }
            None => None,
        };
        let given = self.given();
        let mut values = [0.0; 13];
        for (k, name) in Material::FIELDS.iter().enumerate() {
            values[k] = given[k].or(base.map(|b| b.values()[k])).ok_or_else(|| {
                (
                    name.to_string(),
                    "missing: give it or start from a preset".to_string(),
                )
            })?;
        }
        let m = Material::from_values(values);
        m.validate().map_err(|message| {
            let field = message.split(' ').next().unwrap_or("").to_string();
            (field, message)
        })?;
        Ok(m)
    }
}

/// The canonical JSON of a material: every field, by its full name.
pub fn material_json(m: &Material) -> serde_json::Value {
    let map = Material::FIELDS
        .iter()
        .zip(m.values())
        .map(|(name, value)| (name.to_string(), serde_json::json!(value)))
        .collect();
    serde_json::Value::Object(map)
}

/// The material back from its canonical JSON (as stages receive it).
pub fn material_from_json(v: &serde_json::Value) -> Option<Material> {
    let mut values = [0.0; 13];
    for (k, name) in Material::FIELDS.iter().enumerate() {
        values[k] = v.get(*name)?.as_f64()?;
    }
    Some(Material::from_values(values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_with_an_override_and_back_through_json() {
        let spec = MaterialSpec {
            preset: Some("paper-table-6-1".into()),
            critical_strain: Some(1.05),
            ..MaterialSpec::default()
        };
        let m = spec.resolve().unwrap();
        assert_eq!(m.critical_strain, 1.05);
        assert_eq!(m.element_normal_stiffness, 9.0e8);
        assert_eq!(material_from_json(&material_json(&m)), Some(m));
    }

    #[test]
    fn unknown_preset_and_missing_fields_are_named() {
        let spec = MaterialSpec {
            preset: Some("paper-table-61".into()),
            ..MaterialSpec::default()
        };
        let (field, message) = spec.resolve().unwrap_err();
        assert_eq!(field, "preset");
        assert!(
            message.contains("did you mean 'paper-table-6-1'"),
            "{message}"
        );
        let (field, _) = MaterialSpec::default().resolve().unwrap_err();
        assert_eq!(field, "density");
    }
}

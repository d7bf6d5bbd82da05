//! The `materials:` of a pipeline file: each a preset with fields overridden, resolved to its
//! values; an error names the field as the user wrote it (`beta`, not `critical_strain`).

use std::collections::BTreeMap;

use serde_yaml::Value;

use super::text::{first_segment, key_text, with_suggestion};
use crate::kernel::Material;
use crate::pipeline::input_error::InputError;
use crate::pipeline::locate::{KeyIndex, key_position};
use crate::pipeline::spelling::material_key;
use crate::stages::params::MaterialSpec;

/// The named materials, resolved.
pub fn parse_materials(
    file: &str,
    text: &KeyIndex,
    value: Option<&Value>,
) -> Result<BTreeMap<String, Material>, InputError> {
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
    let mut names: Vec<&str> = Material::FIELDS.to_vec();
    names.extend(Material::SYMBOLS);
    names.extend(["preset", "pore_shear"]);
    for (key, body) in map {
        let name = key_text(key);
        let at = |field: &str| key_position(text, &["materials", &name, field]).unwrap_or((0, 0));
        let spec: MaterialSpec = serde_path_to_error::deserialize(body.clone()).map_err(|e| {
            let field = e.path().to_string();
            let message = with_suggestion(&e.inner().to_string(), Some(&names));
            InputError::at(file, at(first_segment(&field)), message)
                .on_field(&format!("materials.{name}.{field}"))
        })?;
        let material = spec.resolve().map_err(|e| {
            let written = match body {
                Value::Mapping(m) => material_key(m, &e.path),
                _ => None,
            };
            let written = written.unwrap_or_else(|| {
                Material::FIELDS
                    .iter()
                    .position(|f| *f == e.path)
                    .map_or(e.path.clone(), |k| Material::SYMBOLS[k].to_string())
            });
            InputError::at(file, at(&written), e.rendered(&written))
                .on_field(&format!("materials.{name}.{written}"))
        })?;
        out.insert(name, material);
    }
    Ok(out)
}

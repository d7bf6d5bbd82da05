//! The user's words: how each field of a stage's parameters is written in the pipeline file,
//! and where. Parameters are typed and hashed under the names their structs give them
//! (`material.critical_strain`); every message and rerun reason speaks of the key the user
//! wrote (`beta`, in `materials.rock`, at line 14, column 5).

use std::collections::BTreeMap;

use serde_yaml::{Mapping, Value};

use super::locate::{KeyIndex, key_position};
use crate::kernel::Material;
use crate::stages::params::integration;

/// A field as the user wrote it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Written {
    /// The key path as written (`beta`, `incite.count`, `defaults.dt`).
    pub key: String,
    /// Where the field lives when not in the stage itself (`material 'rock'`, `defaults`).
    pub place: Option<String>,
    /// 1-based line and column of the key in the file ((0, 0) when unknown).
    pub position: (usize, usize),
}

impl Written {
    /// Where it is written: " in material 'rock' at pipelines/paper.yaml:14:5".
    pub fn context(&self, file: &str) -> String {
        let mut out = String::new();
        if let Some(place) = &self.place {
            out.push_str(&format!(" in {place}"));
        }
        if self.position.0 > 0 {
            out.push_str(&format!(
                " at {file}:{}:{}",
                self.position.0, self.position.1
            ));
        }
        out
    }

    /// "beta in material 'rock' at pipelines/paper.yaml:14:5": the key, its place and position.
    pub fn described(&self, file: &str) -> String {
        format!("{}{}", self.key, self.context(file))
    }
}

/// How the fields of one stage are written: a canonical dotted path to its [`Written`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Spelling {
    fields: BTreeMap<String, Written>,
    /// Where the stage's name stands.
    stage_position: (usize, usize),
    /// The stage's material, by name, when it names one.
    material: Option<String>,
}

impl Spelling {
    /// The spelling of the fields of stage `stage`, whose parameters (kind and needs removed)
    /// are `body`, in the file `text`; `materials` are the pipeline's `materials:` and
    /// `dynamic` whether the integration group's fields may come from `defaults:`.
    pub fn of_stage(
        text: &KeyIndex,
        stage: &str,
        body: &Mapping,
        materials: Option<&Mapping>,
        dynamic: bool,
    ) -> Spelling {
        let base = ["stages", stage];
        let mut s = Spelling {
            stage_position: key_position(text, &base).unwrap_or((0, 0)),
            ..Spelling::default()
        };
        for (key, value) in body {
            let Some(key) = key.as_str() else { continue };
            if key == "material" {
                match value {
                    Value::String(name) => {
                        s.material = Some(name.clone());
                        let written = materials.and_then(|m| m.get(name.as_str()));
                        if let Some(Value::Mapping(m)) = written {
                            s.add_material(text, &["materials", name], m, Some(name));
                        }
                    }
                    Value::Mapping(m) => {
                        s.add_material(text, &[&base[..], &["material"]].concat(), m, None)
                    }
                    _ => {}
                }
                s.add(text, &base, &[key], None);
                continue;
            }
            s.add_tree(text, &base, &[key], value);
        }
        if dynamic {
            for field in integration::FIELDS {
                if !s.fields.contains_key(field) {
                    let position = key_position(text, &["defaults", field]);
                    if let Some(position) = position.filter(|p| p.0 > 0) {
                        s.fields.insert(
                            field.to_string(),
                            Written {
                                key: format!("defaults.{field}"),
                                place: None,
                                position,
                            },
                        );
                    }
                }
            }
        }
        s
    }

    /// The fields a stage's `matrix` sets (its key `path`, as written) are written at that
    /// key, which stands at `position`.
    pub fn swept(&mut self, path: &str, position: (usize, usize)) {
        let under = |k: &str| {
            k.strip_prefix(path)
                .is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
        };
        for w in self.fields.values_mut().filter(|w| under(&w.key)) {
            w.position = position;
            w.place = Some("the matrix".into());
        }
    }

    fn add(&mut self, text: &KeyIndex, base: &[&str], path: &[&str], place: Option<String>) {
        let full: Vec<&str> = base.iter().chain(path).copied().collect();
        self.fields.insert(
            path.join("."),
            Written {
                key: path.join("."),
                place,
                position: key_position(text, &full).unwrap_or(self.stage_position),
            },
        );
    }

    fn add_tree(&mut self, text: &KeyIndex, base: &[&str], path: &[&str], value: &Value) {
        self.add(text, base, path, None);
        if let Value::Mapping(m) = value {
            for (k, v) in m {
                if let Some(k) = k.as_str() {
                    let deeper: Vec<&str> = path.iter().copied().chain([k]).collect();
                    self.add_tree(text, base, &deeper, v);
                }
            }
        }
    }

    /// The fields of a material written at `at` (`materials.rock` or the stage's inline
    /// `material`), by their canonical path `material.<field>`.
    fn add_material(&mut self, text: &KeyIndex, at: &[&str], m: &Mapping, name: Option<&str>) {
        for key in m.keys().filter_map(Value::as_str) {
            let canonical = Material::field_index(key).map_or(key, |k| Material::FIELDS[k]);
            let full: Vec<&str> = at.iter().copied().chain([key]).collect();
            self.fields.insert(
                format!("material.{canonical}"),
                Written {
                    key: match name {
                        Some(_) => key.to_string(),
                        None => format!("material.{key}"),
                    },
                    place: name.map(|n| format!("material '{n}'")),
                    position: key_position(text, &full).unwrap_or(self.stage_position),
                },
            );
        }
    }

    /// How the field at the canonical `path` is written: exactly, else under its deepest
    /// written parent (`cases[2].label` under `cases`), else by the paper's symbol for a
    /// material field the user left to its preset, else as the path itself at the stage.
    pub fn of(&self, path: &str) -> Written {
        if let Some(w) = self.fields.get(path) {
            return w.clone();
        }
        if let Some(field) = path.strip_prefix("material.")
            && let Some(k) = Material::FIELDS.iter().position(|f| *f == field)
        {
            let parent = self.fields.get("material");
            return Written {
                key: Material::SYMBOLS[k].to_string(),
                place: Some(match &self.material {
                    Some(n) => format!("material '{n}' (from its preset)"),
                    None => "its material (from its preset)".to_string(),
                }),
                position: parent.map_or(self.stage_position, |p| p.position),
            };
        }
        let mut cut = path.len();
        while let Some(at) = path[..cut].rfind(['.', '[']) {
            cut = at;
            if let Some(parent) = self.fields.get(&path[..cut]) {
                return Written {
                    key: format!("{}{}", parent.key, &path[cut..]),
                    place: parent.place.clone(),
                    position: parent.position,
                };
            }
        }
        Written {
            key: path.to_string(),
            place: None,
            position: self.stage_position,
        }
    }
}

/// The user's key for the canonical field `field` of a material written as `m`, if written.
pub fn material_key(m: &Mapping, field: &str) -> Option<String> {
    m.keys().filter_map(Value::as_str).find_map(|k| {
        let index = Material::field_index(k)?;
        (Material::FIELDS[index] == field).then(|| k.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "pipeline: p\nseed: 1\ndefaults:\n  dt: 1.0e-4\nmaterials:\n  rock:\n    preset: paper-table-6-1\n    beta: 1.1\nstages:\n  fault:\n    kind: lattice\n    material: rock\n    rows: 5\n  cut:\n    kind: rupture\n    incite: {x: 0, z: 0, count: 3}\n";

    fn stage(name: &str, dynamic: bool) -> Spelling {
        let root: Value = serde_yaml::from_str(TEXT).unwrap();
        let Value::Mapping(body) = root["stages"][name].clone() else {
            panic!()
        };
        let Value::Mapping(materials) = root["materials"].clone() else {
            panic!()
        };
        Spelling::of_stage(&KeyIndex::new(TEXT), name, &body, Some(&materials), dynamic)
    }

    #[test]
    fn a_material_field_is_spelt_as_written_in_its_material() {
        let s = stage("fault", false);
        let beta = s.of("material.critical_strain");
        assert_eq!(beta.key, "beta");
        assert_eq!(beta.place.as_deref(), Some("material 'rock'"));
        assert_eq!(beta.position, (8, 5));
        assert_eq!(
            beta.described("p.yaml"),
            "beta in material 'rock' at p.yaml:8:5"
        );
        let k_en = s.of("material.element_normal_stiffness");
        assert_eq!(k_en.key, "k_en");
        assert_eq!(k_en.position, (12, 5), "at the stage's material line");
        assert_eq!(s.of("rows").position, (13, 5));
    }

    #[test]
    fn nested_and_default_fields() {
        let s = stage("cut", true);
        assert_eq!(s.of("incite.count").position, (16, 26));
        let dt = s.of("dt");
        assert_eq!((dt.key.as_str(), dt.position), ("defaults.dt", (4, 3)));
        assert_eq!(s.of("incite.count[0]").key, "incite.count[0]");
        assert_eq!(s.of("limits.duration").position, (14, 3));
    }
}

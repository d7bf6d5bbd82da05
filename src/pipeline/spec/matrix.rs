//! Sweeps: a stage's `matrix:` lists values for any of its parameters, and the stage expands
//! into one ordinary stage per combination, named by its values:
//!
//! ```yaml
//! barrier:
//!   kind: rupture
//!   barrier: {start: 750.0}
//!   matrix:
//!     barrier.scale: {beta: [cohesion, beta], strain: [cohesion, strain]}  # labelled values
//!     barrier.factor: [1.1, 1.2, 1.3]                                      # plain values
//! ```
//!
//! expands into `barrier[scale=beta,factor=1.1]`, ... `barrier[scale=strain,factor=1.3]`
//! (the first key varies slowest). A key is a dotted path into the stage's parameters
//! (`dt`, `incite.count`, `material.beta`: a named material is copied into the stage before its
//! field is set); its label in the name is the path's last segment (the whole path where two
//! keys would share one). The key `seed` sweeps replicates: all the expansions of a matrix
//! draw the same random numbers (their seed derives from the stage's name) unless `seed` is
//! swept, so that two settings are compared on the same random barrier. Each expansion is
//! hashed, cached, reported and rerun on its own; `needs: barrier` names them all.

use serde_yaml::{Mapping, Value};

use super::text::{is_identifier, key_text};
use crate::pipeline::input_error::InputError;

/// The most expansions one matrix may make (a typo in a list must not plan a million runs).
pub const MAX_EXPANSIONS: usize = 1000;

/// Where an expansion stands in its matrix.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MatrixPoint {
    /// The stage that carries the matrix (`barrier`).
    pub base: String,
    /// Each swept key's label and this expansion's value label, in matrix order
    /// (`[("scale", "beta"), ("factor", "1.1")]`).
    pub values: Vec<(String, String)>,
    /// The name its seed derives from: the base name, with the `seed` value if one is swept.
    pub seed_name: String,
}

/// One expansion: its name, its parameters, its point.
pub struct Expansion {
    /// `barrier[scale=beta,factor=1.1]`.
    pub name: String,
    /// The stage's body with `matrix` removed and this point's values set.
    pub body: Mapping,
    /// Its point.
    pub point: MatrixPoint,
    /// The dotted paths the matrix set, each with the matrix key's path in the file.
    pub set: Vec<(String, Vec<String>)>,
}

/// One swept key: its path, its label, its values (label, value).
struct Axis {
    path: String,
    label: String,
    values: Vec<(String, Value)>,
}

/// The expansions of stage `base` whose body carries `matrix`; `err(path, message)` makes an
/// error at a key under the stage.
pub fn expand(
    base: &str,
    body: &Mapping,
    matrix: &Value,
    materials: Option<&Mapping>,
    err: &dyn Fn(&[&str], String) -> InputError,
) -> Result<Vec<Expansion>, InputError> {
    let axes = axes(matrix, err)?;
    let total = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|&n| n <= MAX_EXPANSIONS)
        .ok_or_else(|| {
            let sizes: Vec<String> = axes.iter().map(|a| a.values.len().to_string()).collect();
            err(
                &["matrix"],
                format!(
                    "the matrix makes {} stages, more than the {MAX_EXPANSIONS} one matrix may make",
                    sizes.join(" x ")
                ),
            )
        })?;
    let mut template = body.clone();
    template.remove("matrix");
    let mut out = Vec::with_capacity(total);
    for k in 0..total {
        // the first axis varies slowest
        let mut rest = k;
        let mut picks = vec![0; axes.len()];
        for (a, axis) in axes.iter().enumerate().rev() {
            picks[a] = rest % axis.values.len();
            rest /= axis.values.len();
        }
        let mut body = template.clone();
        let mut values = Vec::new();
        let mut set = Vec::new();
        let mut seed = None;
        for (axis, &p) in axes.iter().zip(&picks) {
            let (label, value) = &axis.values[p];
            values.push((axis.label.clone(), label.clone()));
            if axis.path == "seed" {
                seed = Some(label.clone());
                continue;
            }
            let at = |m: String| err(&["matrix", &axis.path], m);
            set_path(&mut body, &axis.path, value.clone(), materials, &at)?;
            set.push((axis.path.clone(), vec!["matrix".into(), axis.path.clone()]));
        }
        let parts: Vec<String> = values.iter().map(|(k, v)| format!("{k}={v}")).collect();
        out.push(Expansion {
            name: format!("{base}[{}]", parts.join(",")),
            body,
            point: MatrixPoint {
                base: base.to_string(),
                values,
                seed_name: match seed {
                    Some(s) => format!("{base}[seed={s}]"),
                    None => base.to_string(),
                },
            },
            set,
        });
    }
    Ok(out)
}

/// The matrix's axes, checked.
fn axes(
    matrix: &Value,
    err: &dyn Fn(&[&str], String) -> InputError,
) -> Result<Vec<Axis>, InputError> {
    let Value::Mapping(m) = matrix else {
        return Err(err(
            &["matrix"],
            "'matrix' maps parameters to lists of values (barrier.factor: [1.1, 1.2])".into(),
        ));
    };
    if m.is_empty() {
        return Err(err(&["matrix"], "the matrix sweeps nothing".into()));
    }
    let mut axes = Vec::new();
    for (key, list) in m {
        let path = key_text(key);
        let at = |message: String| err(&["matrix", &path], message);
        if path.split('.').any(|s| !is_identifier(s)) {
            return Err(at(format!(
                "'{path}' is not a parameter path (names joined by '.')"
            )));
        }
        if ["kind", "needs", "matrix"].contains(&path.split('.').next().unwrap_or_default()) {
            return Err(at(format!("'{path}' cannot be swept")));
        }
        let values: Vec<(String, Value)> = match list {
            Value::Sequence(items) => items
                .iter()
                .map(|v| Ok((value_label(v).map_err(&at)?, v.clone())))
                .collect::<Result<_, InputError>>()?,
            Value::Mapping(labelled) => labelled
                .iter()
                .map(|(l, v)| {
                    let label = key_text(l);
                    check_label(&label).map_err(&at)?;
                    Ok((label, v.clone()))
                })
                .collect::<Result<_, InputError>>()?,
            _ => {
                return Err(at(format!(
                    "'{path}' takes a list of values, or a mapping of labels to values"
                )));
            }
        };
        if values.is_empty() {
            return Err(at(format!("'{path}' lists no values")));
        }
        for (k, (label, _)) in values.iter().enumerate() {
            if values[..k].iter().any(|(l, _)| l == label) {
                return Err(at(format!("'{path}' lists '{label}' twice")));
            }
        }
        if path == "seed" && values.iter().any(|(_, v)| v.as_u64().is_none()) {
            return Err(at("a swept seed is a whole number from 0 to 2^64-1".into()));
        }
        let last = path.rsplit('.').next().unwrap_or(&path).to_string();
        axes.push(Axis {
            path,
            label: last,
            values,
        });
    }
    // Two keys that end alike are labelled by their whole paths.
    for a in 0..axes.len() {
        let clash = (0..axes.len()).any(|b| b != a && axes[b].label == axes[a].label);
        if clash {
            axes[a].label = axes[a].path.clone();
        }
    }
    Ok(axes)
}

/// How a plain value reads in an expansion's name: a scalar as written, a list of scalars
/// joined by '+'.
fn value_label(v: &Value) -> Result<String, String> {
    let label = match v {
        Value::Number(n) => n.to_string(),
        Value::Bool(b) => b.to_string(),
        Value::String(s) => s.clone(),
        Value::Sequence(items) => items
            .iter()
            .map(|i| match i {
                Value::Sequence(_) | Value::Mapping(_) => Err(()),
                other => value_label(other).map_err(|_| ()),
            })
            .collect::<Result<Vec<_>, ()>>()
            .map_err(|_| nameless(v))?
            .join("+"),
        _ => return Err(nameless(v)),
    };
    check_label(&label)?;
    Ok(label)
}

fn nameless(v: &Value) -> String {
    let shown = serde_yaml::to_string(v).unwrap_or_default();
    format!(
        "the value {} has no short name: label the values (label: value)",
        shown.trim()
    )
}

/// A label may be letters, digits and `-_.+`, at most 40 characters, not starting with `.`
/// (it names a folder under results/).
fn check_label(label: &str) -> Result<(), String> {
    let ok = !label.is_empty()
        && !label.starts_with('.')
        && label.len() <= 40
        && label
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "'{label}' cannot name a stage: a label is at most 40 letters, digits or '-_.+', not starting with '.' (label the values: label: value)"
        ))
    }
}

/// Sets `path` (dotted) in `body` to `value`, making mappings on the way; a named material
/// met on the way is copied into the stage first.
pub(super) fn set_path(
    body: &mut Mapping,
    path: &str,
    value: Value,
    materials: Option<&Mapping>,
    err: &dyn Fn(String) -> InputError,
) -> Result<(), InputError> {
    let segments: Vec<&str> = path.split('.').collect();
    let mut here = body;
    for (k, segment) in segments.iter().enumerate() {
        let key = Value::String(segment.to_string());
        if k + 1 == segments.len() {
            here.insert(key, value);
            return Ok(());
        }
        let entry = here
            .entry(key)
            .or_insert_with(|| Value::Mapping(Mapping::new()));
        if *segment == "material"
            && let Value::String(name) = entry
        {
            let named = materials
                .and_then(|m| m.get(name.as_str()))
                .cloned()
                .ok_or_else(|| err(format!("no material '{name}' under 'materials:'")))?;
            *entry = named;
        }
        here = match entry {
            Value::Mapping(m) => m,
            _ => {
                return Err(err(format!(
                    "'{}' is not a mapping, so '{path}' cannot be set",
                    segments[..=k].join(".")
                )));
            }
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn expand_text(text: &str) -> Result<Vec<Expansion>, String> {
        let body: Mapping = serde_yaml::from_str(text).unwrap();
        let materials: Mapping = serde_yaml::from_str("rock: {preset: paper-table-6-1}").unwrap();
        let matrix = body.get("matrix").cloned().unwrap();
        expand("b", &body, &matrix, Some(&materials), &|p, m| {
            InputError::at("f", (1, 1), format!("{}: {m}", p.join(".")))
        })
        .map_err(|e| e.to_string())
    }

    #[test]
    fn the_first_key_varies_slowest_and_names_read_as_the_values() {
        let e = expand_text(
            "kind: rupture\nbarrier: {start: 750.0}\nmatrix:\n  barrier.scale: {beta: [cohesion, beta], strain: [cohesion, strain]}\n  barrier.factor: [1.1, 1.2]\n",
        )
        .unwrap();
        let names: Vec<&str> = e.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "b[scale=beta,factor=1.1]",
                "b[scale=beta,factor=1.2]",
                "b[scale=strain,factor=1.1]",
                "b[scale=strain,factor=1.2]"
            ]
        );
        let barrier = e[2].body.get("barrier").unwrap();
        assert_eq!(barrier.get("factor").unwrap().as_f64(), Some(1.1));
        assert_eq!(barrier.get("start").unwrap().as_f64(), Some(750.0));
        assert_eq!(
            serde_yaml::to_string(barrier.get("scale").unwrap()).unwrap(),
            "- cohesion\n- strain\n"
        );
        assert!(e[0].body.get("matrix").is_none());
        assert!(e.iter().all(|x| x.point.seed_name == "b"));
    }

    #[test]
    fn a_named_material_is_copied_before_its_field_is_set_and_seeds_sweep_replicates() {
        let e = expand_text("material: rock\nmatrix:\n  material.beta: [1.05]\n  seed: [1, 2]\n")
            .unwrap();
        let m = e[0].body.get("material").unwrap();
        assert_eq!(m.get("preset").unwrap().as_str(), Some("paper-table-6-1"));
        assert_eq!(m.get("beta").unwrap().as_f64(), Some(1.05));
        assert_eq!(e[1].name, "b[beta=1.05,seed=2]");
        assert_eq!(e[1].point.seed_name, "b[seed=2]");
        assert!(e[1].body.get("seed").is_none());
    }

    #[test]
    fn bad_matrices_are_refused_with_the_reason() {
        let refused = |t: &str| expand_text(t).err().unwrap();
        assert!(refused("matrix: {dt: []}\n").contains("lists no values"));
        assert!(refused("matrix: {dt: [1, 1]}\n").contains("twice"));
        assert!(refused("matrix: {kind: [a]}\n").contains("cannot be swept"));
        assert!(refused("matrix: {x: [{a: 1}]}\n").contains("label the values"));
        assert!(refused("matrix: {x: [\"a b\"]}\n").contains("cannot name a stage"));
        assert!(refused("matrix: {x: [\"..\"]}\n").contains("not starting with '.'"));
        assert!(refused("matrix: {seed: [-1]}\n").contains("whole number"));
        let many = format!(
            "matrix: {{a: [{}], b: [{}]}}\n",
            (0..40).map(|k| k.to_string()).collect::<Vec<_>>().join(","),
            (0..40).map(|k| k.to_string()).collect::<Vec<_>>().join(",")
        );
        assert!(refused(&many).contains("40 x 40"));
        assert!(refused("x: 3\nmatrix: {x.y: [1]}\n").contains("not a mapping"));
    }
}

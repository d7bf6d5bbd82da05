//! Why a stage runs: the first difference between the key record of its last run and the one
//! it has now, as a typed reason (in the manner of cargo's `DirtyReason`: each variant holds
//! what changed, old and new), shown in the user's words. Fields are compared in a fixed
//! order: the key scheme, the code, the kind and its version, the parameters (the first
//! differing field, keys in sorted order), the seed, the stages it needs and their outputs.
//!
//! A parameter is named as the user wrote it in the pipeline file, with its place and
//! position: an edit of `beta` in material `rock` is `beta 1.1 -> 1.05 in material 'rock' at
//! pipelines/paper.yaml:14:5`, never `params.material.critical_strain`.

use std::fmt;

use serde_json::Value;

use super::fingerprint::canonical;
use super::spelling::{Spelling, Written};

/// Why a stage runs (or would).
#[derive(Clone, Debug, PartialEq)]
pub enum DirtyReason {
    /// It never ran on this cache under this pipeline.
    New,
    /// A new expansion of a matrix (a value added or edited in its list): how it differs from
    /// the expansion of the last run nearest to it.
    NewInMatrix {
        /// That expansion.
        nearest: String,
        /// The first difference from it.
        change: Box<DirtyReason>,
    },
    /// `--force` named it.
    Forced,
    /// The last run made it with this key, and the object is gone (removed by hand or by gc).
    ObjectMissing,
    /// The cache key scheme or hash algorithm changed.
    SchemeChanged {
        /// `scheme` or `hash`.
        field: &'static str,
        /// Before.
        old: String,
        /// Now.
        new: String,
    },
    /// The code fingerprint changed (any source or dependency change).
    CodeChanged {
        /// The old fingerprint.
        old: String,
        /// The new one.
        new: String,
    },
    /// The stage's kind changed.
    KindChanged {
        /// Before.
        old: String,
        /// Now.
        new: String,
    },
    /// The kind's version changed (its meaning changed with the code).
    KindVersionChanged {
        /// The kind.
        kind: String,
        /// Before.
        old: u64,
        /// Now.
        new: u64,
    },
    /// A parameter changed.
    ParamChanged {
        /// The field as the user wrote it.
        field: Written,
        /// The pipeline file, for the position.
        file: String,
        /// Its value before (canonical JSON, `(none)` when absent).
        old: String,
        /// Its value now.
        new: String,
    },
    /// The seed it derives changed: the pipeline's seed or the stage's name.
    SeedChanged,
    /// It needs a different number of stages.
    NeedsChanged {
        /// Before.
        old: usize,
        /// Now.
        new: usize,
    },
    /// A stage it needs produced different outputs.
    UpstreamChanged {
        /// That stage.
        stage: String,
    },
    /// The keys differ and nothing above says why (an old record this version cannot read).
    KeyChanged,
}

impl fmt::Display for DirtyReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let short = |s: &str| s.chars().take(8).collect::<String>();
        match self {
            DirtyReason::New => f.write_str("new"),
            DirtyReason::NewInMatrix { nearest, change } => {
                write!(f, "new in the matrix: {change} (from {nearest})")
            }
            DirtyReason::Forced => f.write_str("forced"),
            DirtyReason::ObjectMissing => f.write_str("cache object missing"),
            DirtyReason::SchemeChanged { field, old, new } => {
                write!(f, "cache key scheme changed ({field} {old} -> {new})")
            }
            DirtyReason::CodeChanged { old, new } => write!(
                f,
                "code changed (fingerprint {} -> {})",
                short(old),
                short(new)
            ),
            DirtyReason::KindChanged { old, new } => write!(f, "kind {old} -> {new}"),
            DirtyReason::KindVersionChanged { kind, old, new } => {
                write!(f, "kind {kind} version {old} -> {new}")
            }
            DirtyReason::ParamChanged {
                field,
                file,
                old,
                new,
            } => {
                write!(f, "{} {old} -> {new}{}", field.key, field.context(file))
            }
            DirtyReason::SeedChanged => f.write_str(
                "seed changed (it derives from the pipeline's seed and the stage's name)",
            ),
            DirtyReason::NeedsChanged { old, new } => {
                write!(f, "needs changed ({old} -> {new} stages)")
            }
            DirtyReason::UpstreamChanged { stage } => write!(f, "upstream {stage} changed"),
            DirtyReason::KeyChanged => f.write_str("key changed"),
        }
    }
}

/// The first difference between the last run's key record `old` and the one now, `new`
/// (both as manifests store them); `needs` names the stages it needs, `spelling` says how the
/// user wrote its fields in `file`.
pub fn dirty_reason(
    old: &Value,
    new: &Value,
    needs: &[String],
    spelling: &Spelling,
    file: &str,
) -> DirtyReason {
    let text = |v: Option<&Value>| v.and_then(Value::as_str).unwrap_or("").to_string();
    for field in ["scheme", "hash"] {
        if old.get(field) != new.get(field) {
            return DirtyReason::SchemeChanged {
                field,
                old: text(old.get(field)),
                new: text(new.get(field)),
            };
        }
    }
    if old.get("code") != new.get("code") {
        return DirtyReason::CodeChanged {
            old: text(old.get("code")),
            new: text(new.get("code")),
        };
    }
    if old.get("kind") != new.get("kind") {
        return DirtyReason::KindChanged {
            old: text(old.get("kind")),
            new: text(new.get("kind")),
        };
    }
    if old.get("kind_version") != new.get("kind_version") {
        let version = |v: &Value| v.get("kind_version").and_then(Value::as_u64).unwrap_or(0);
        return DirtyReason::KindVersionChanged {
            kind: text(new.get("kind")),
            old: version(old),
            new: version(new),
        };
    }
    if let Some((path, a, b)) = first_difference("", old.get("params"), new.get("params")) {
        return DirtyReason::ParamChanged {
            field: spelling.of(&path),
            file: file.to_string(),
            old: shown(a),
            new: shown(b),
        };
    }
    if old.get("seed") != new.get("seed") {
        return DirtyReason::SeedChanged;
    }
    let list = |v: &Value| {
        v.get("upstream")
            .and_then(Value::as_array)
            .cloned()
            .unwrap_or_default()
    };
    let (a, b) = (list(old), list(new));
    if a.len() != b.len() {
        return DirtyReason::NeedsChanged {
            old: a.len(),
            new: b.len(),
        };
    }
    if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
        return DirtyReason::UpstreamChanged {
            stage: needs.get(k).cloned().unwrap_or_else(|| format!("#{k}")),
        };
    }
    DirtyReason::KeyChanged
}

fn shown(v: Option<&Value>) -> String {
    match v {
        None => "(none)".into(),
        Some(v) => canonical(v),
    }
}

/// The first field (dotted path, keys sorted) whose values differ, and the two values.
fn first_difference<'a>(
    path: &str,
    a: Option<&'a Value>,
    b: Option<&'a Value>,
) -> Option<(String, Option<&'a Value>, Option<&'a Value>)> {
    match (a, b) {
        (Some(Value::Object(x)), Some(Value::Object(y))) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let deeper = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                first_difference(&deeper, x.get(k), y.get(k))
            })
        }
        (x, y) if x != y => Some((path.to_string(), x, y)),
        _ => None,
    }
}

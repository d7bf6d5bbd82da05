//! Cache keys: what is hashed and what is never hashed (why a key changed: `dirty.rs`).
//!
//! A stage's key is the sha256 of a canonical encoding (keys sorted, numbers normalised) of
//! its [`KeyRecord`]:
//! - the key scheme's version and the hash algorithm's name, so that either can change later
//!   without old objects being misread;
//! - the stage kind and the kind's version;
//! - its fully resolved parameters (materials as values, defaults filled in): formatting,
//!   comments and key order of the YAML never reach the key;
//! - the content hashes of the upstream outputs it reads, in `needs` order: an upstream stage
//!   that reruns and produces identical tables reruns nothing downstream;
//! - the seed it derives from the pipeline seed and its name (only kinds that draw random
//!   numbers), so renaming a deterministic stage reruns nothing;
//! - the code fingerprint of its kind ([`code_of`], made at build time by
//!   `src/pipeline/code_parts.rs`): the source its results can depend on, without comments,
//!   formatting, the CLI or the pipeline driver, so an edit reruns only the stages it can
//!   change.
//!
//! Never hashed: modification times, absolute paths, the pipeline's or the stage's name (but
//! through the seed), the crate version string. Moving the project keeps its cache valid.

use std::fmt::Write as _;

use serde_json::Value;
use sha2::{Digest, Sha256};

use crate::tables::hex;

/// The key scheme's version.
pub const KEY_SCHEME: &str = "edem-pipe-key-1";
/// The hash algorithm.
pub const HASH_ALGORITHM: &str = "sha256";
/// The code fingerprint of this build: a hash of every kind's (see build.rs).
pub const CODE_FINGERPRINT: &str = env!("EDEM_CODE_FINGERPRINT");

/// `kind=sha256;...`, one per stage kind (see build.rs).
const KIND_FINGERPRINTS: &str = env!("EDEM_KIND_FINGERPRINTS");

/// The code fingerprint of stage kind `kind`: what its stages' keys cover of the code (the
/// whole fingerprint for a kind the build did not list).
pub fn code_of(kind: &str) -> &'static str {
    KIND_FINGERPRINTS
        .split(';')
        .filter_map(|pair| pair.split_once('='))
        .find(|(k, _)| *k == kind)
        .map_or(CODE_FINGERPRINT, |(_, h)| h)
}

/// Everything a stage's key covers.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyRecord {
    /// Stage kind.
    pub kind: String,
    /// Kind version.
    pub kind_version: u32,
    /// Resolved parameters.
    pub params: Value,
    /// Output hashes of the upstream stages, in `needs` order.
    pub upstream: Vec<String>,
    /// The derived seed, for kinds that use one.
    pub seed: Option<u64>,
    /// The code fingerprint.
    pub code: String,
}

impl KeyRecord {
    /// The record as JSON (scheme and algorithm included), as manifests store it.
    pub fn to_json(&self) -> Value {
        serde_json::json!({
            "scheme": KEY_SCHEME,
            "hash": HASH_ALGORITHM,
            "kind": self.kind,
            "kind_version": self.kind_version,
            "params": self.params,
            "upstream": self.upstream,
            "seed": self.seed,
            "code": self.code,
        })
    }

    /// The key: sha256 of the canonical encoding, hex.
    pub fn key(&self) -> String {
        hex(&Sha256::digest(canonical(&self.to_json()).as_bytes()))
    }
}

/// The seed a stage derives: the first 8 bytes of sha256(pipeline seed, stage name).
pub fn derive_seed(pipeline_seed: u64, stage: &str) -> u64 {
    let mut h = Sha256::new();
    h.update(b"edem-pipe-seed\0");
    h.update(pipeline_seed.to_le_bytes());
    h.update(stage.as_bytes());
    let d = h.finalize();
    u64::from_le_bytes(d[..8].try_into().expect("8 bytes"))
}

/// Canonical JSON: object keys sorted by bytes, no spaces, floats in shortest round-trip form
/// with -0 written as 0, integers as integers.
pub fn canonical(v: &Value) -> String {
    let mut out = String::new();
    write_canonical(v, &mut out);
    out
}

fn write_canonical(v: &Value, out: &mut String) {
    match v {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                let _ = write!(out, "{u}");
            } else if let Some(i) = n.as_i64() {
                let _ = write!(out, "{i}");
            } else {
                let f = n.as_f64().unwrap_or(0.0);
                let f = if f == 0.0 { 0.0 } else { f };
                let _ = write!(out, "{f:?}");
            }
        }
        Value::String(s) => out.push_str(&Value::String(s.clone()).to_string()),
        Value::Array(items) => {
            out.push('[');
            for (k, item) in items.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                write_canonical(item, out);
            }
            out.push(']');
        }
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (k, key) in keys.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String((*key).clone()).to_string());
                out.push(':');
                write_canonical(&map[*key], out);
            }
            out.push('}');
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn record(params: Value) -> KeyRecord {
        KeyRecord {
            kind: "lattice".into(),
            kind_version: 1,
            params,
            upstream: vec![],
            seed: None,
            code: "c".into(),
        }
    }

    #[test]
    fn canonical_form_sorts_keys_and_normalises_numbers() {
        let a = json!({"b": 1.1, "a": {"y": -0.0, "x": 2}});
        assert_eq!(canonical(&a), r#"{"a":{"x":2,"y":0.0},"b":1.1}"#);
    }

    #[test]
    fn key_changes_with_params_and_not_with_key_order() {
        let a = record(json!({"rows": 5, "radius": 2.5}));
        let b = record(json!({"radius": 2.5, "rows": 5}));
        let c = record(json!({"radius": 2.5, "rows": 6}));
        assert_eq!(a.key(), b.key());
        assert_ne!(a.key(), c.key());
        assert_eq!(a.key().len(), 64);
    }

    #[test]
    fn derived_seeds_differ_by_stage_and_are_stable() {
        assert_eq!(derive_seed(1, "a"), derive_seed(1, "a"));
        assert_ne!(derive_seed(1, "a"), derive_seed(1, "b"));
        assert_ne!(derive_seed(1, "a"), derive_seed(2, "a"));
    }
}

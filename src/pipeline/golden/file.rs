//! A golden file: the figures of one experiment that a change must not move unnoticed, each
//! with its value, unit, tolerance and the reason for the tolerance (in the style of LAMMPS's
//! unittest/force-styles reference files).
//!
//! YAML, because people edit tolerances and reasons by hand and review them in diffs:
//!
//! ```yaml
//! pipeline: paper
//! experiment: rupture (sections 6-7)
//! figures:
//!   - stage: standard
//!     figure: vr_over_vp            # a column of the stage's summary table, or outputs_sha256
//!     value: 0.928
//!     unit: "1"
//!     relative: 0.02                # or absolute: ...; neither for text and hashes (exact)
//!     reason: "spread over seeds 1998, 7, 42 and dt 1e-4, 8e-5: 0.4%"
//! ```

use serde::{Deserialize, Serialize};

/// A golden value: a number or a word (a hash, "yes", `none` for a figure not measured; a
/// `.nan` of an older file still reads, and matches only a NaN).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Value {
    /// A number.
    Number(f64),
    /// A word, compared exactly.
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Number(v) => write!(f, "{v:.6e}"),
            Value::Text(t) if t.len() > 16 => write!(f, "{}..", &t[..12]),
            Value::Text(t) => f.write_str(t),
        }
    }
}

/// One pinned figure.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenFigure {
    /// The stage whose output holds it.
    pub stage: String,
    /// A column of its `summary` table, or `outputs_sha256` (the hash of all its tables).
    pub figure: String,
    /// The golden value.
    pub value: Value,
    /// Its unit ("1" for a ratio, "" for words).
    #[serde(default)]
    pub unit: String,
    /// Passes when |now - value| <= absolute.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absolute: Option<f64>,
    /// Passes when |now - value| <= relative*|value|.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative: Option<f64>,
    /// Why the tolerance is what it is.
    pub reason: String,
}

/// A golden file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenFile {
    /// The pipeline (its `pipeline:` name) whose results it pins.
    pub pipeline: String,
    /// What experiment it covers.
    pub experiment: String,
    /// The figures.
    pub figures: Vec<GoldenFigure>,
}

impl GoldenFigure {
    /// The tolerance in words, for the table.
    pub fn tolerance(&self) -> String {
        match (self.absolute, self.relative) {
            (Some(a), _) => format!("+-{a:.3e}"),
            (None, Some(r)) if r >= 1e-3 => format!("+-{:.2}%", 100.0 * r),
            (None, Some(r)) => format!("+-{r:.1e} rel"),
            (None, None) => "exact".into(),
        }
    }

    /// Whether `now` passes against the golden value, and the difference in words.
    pub fn compare(&self, now: &Value) -> (bool, String) {
        match (&self.value, now) {
            (Value::Number(g), Value::Number(n)) => {
                if g.is_nan() || n.is_nan() {
                    return (g.is_nan() && n.is_nan(), "-".into());
                }
                let d = n - g;
                let pass = match (self.absolute, self.relative) {
                    (Some(a), _) => d.abs() <= a,
                    (None, Some(r)) => d.abs() <= r * g.abs(),
                    (None, None) => d == 0.0,
                };
                let shown = if g.abs() > 0.0 {
                    format!("{d:+.3e} ({:+.2}%)", 100.0 * d / g.abs())
                } else {
                    format!("{d:+.3e}")
                };
                (pass, shown)
            }
            (Value::Text(g), Value::Text(n)) => {
                (g == n, if g == n { "-".into() } else { "differs".into() })
            }
            _ => (false, "a number against a word".into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure(value: f64, relative: Option<f64>, absolute: Option<f64>) -> GoldenFigure {
        GoldenFigure {
            stage: "s".into(),
            figure: "f".into(),
            value: Value::Number(value),
            unit: "m/s".into(),
            absolute,
            relative,
            reason: "r".into(),
        }
    }

    #[test]
    fn tolerances_pass_inside_and_fail_outside() {
        let f = figure(2830.0, Some(0.02), None);
        assert!(f.compare(&Value::Number(2880.0)).0);
        assert!(!f.compare(&Value::Number(2890.0)).0);
        let a = figure(747.0, None, Some(10.0));
        assert!(a.compare(&Value::Number(756.0)).0);
        assert!(!a.compare(&Value::Number(758.0)).0);
        let nan = figure(f64::NAN, Some(0.01), None);
        assert!(nan.compare(&Value::Number(f64::NAN)).0);
        assert!(!nan.compare(&Value::Number(1.0)).0);
        let exact = GoldenFigure {
            value: Value::Text("abc".into()),
            ..figure(0.0, None, None)
        };
        assert!(exact.compare(&Value::Text("abc".into())).0);
        assert!(!exact.compare(&Value::Text("abd".into())).0);
    }

    #[test]
    fn a_golden_file_round_trips_through_yaml_with_nan() {
        let g = GoldenFile {
            pipeline: "paper".into(),
            experiment: "rupture".into(),
            figures: vec![
                figure(1.5, Some(0.01), None),
                figure(f64::NAN, None, Some(1.0)),
            ],
        };
        let text = serde_yaml::to_string(&g).unwrap();
        let back: GoldenFile = serde_yaml::from_str(&text).unwrap();
        assert_eq!(back.figures[0], g.figures[0]);
        assert!(matches!(back.figures[1].value, Value::Number(v) if v.is_nan()));
    }
}

//! A `calibrate` stage's parameters: the cases one evaluation runs, the free parameters
//! (continuous ranges, categorical choices) and where each is set, the targets with their
//! tolerances and weights, and the evaluation budget.
//!
//! ```yaml
//! calibrate-barriers:
//!   kind: calibrate
//!   cases: [barrier-110, barrier-130]           # stages of this file, run once per point
//!   free:
//!     gain: {range: [1.0, 4.0], set: [barrier.gain]}            # every case that has it
//!     reading: {choices: {beta: [cohesion, beta], strain: [cohesion, strain]},
//!               set: [barrier.scale]}
//!     push: {range: [-6.0, -2.0], set: ["fault-preshear:displacement"]}  # one stage upstream
//!   targets:
//!     - {case: barrier-110, figure: rupture_velocity_m_per_s, value: 2270.0, tolerance: 92.0}
//!     - {case: barrier-130, figure: arrested, value: true}
//!     - {case: barrier-130, figure: arrest_x_m, at_most: 800.0, tolerance: 25.0}
//!   design: 8          # space-filling points per combination of choices
//!   starts: 2          # local refinements from the best design points
//!   evaluations: 40    # at most, design included
//! ```

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::stages::ParamError;
use crate::stages::params::StageParams;

/// The most evaluations one calibration may spend (a typo must not plan a million runs).
pub const MAX_EVALUATIONS: usize = 5000;

/// Parameters of a `calibrate` stage.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CalibrateParams {
    /// The stages one evaluation runs (plain stages of the file, not expansions of a matrix).
    pub cases: Vec<String>,
    /// The free parameters, by name.
    pub free: BTreeMap<String, Free>,
    /// What the cases should report.
    pub targets: Vec<Target>,
    /// Space-filling points per combination of choices.
    #[serde(default = "default_design")]
    pub design: usize,
    /// Local refinements, from the best design points.
    #[serde(default = "default_starts")]
    pub starts: usize,
    /// Evaluations at most, design included.
    pub evaluations: usize,
    /// A refinement stops when its simplex is smaller than this fraction of every range.
    #[serde(default = "default_x_tolerance")]
    pub x_tolerance: f64,
    /// Set by the run: every point it evaluated, in order (not written by hand).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trace: Vec<TracePoint>,
}

fn default_design() -> usize {
    8
}
fn default_starts() -> usize {
    2
}
fn default_x_tolerance() -> f64 {
    0.01
}
fn one() -> f64 {
    1.0
}
fn is_false(b: &bool) -> bool {
    !*b
}

/// A free parameter: a range or choices, and the fields it sets.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Free {
    /// A continuous range [low, high].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
    /// Searched on a logarithmic scale (a range of positive values spanning decades).
    #[serde(default, skip_serializing_if = "is_false")]
    pub log: bool,
    /// Or named choices, each a value for the fields it sets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<BTreeMap<String, serde_yaml::Value>>,
    /// Dotted paths into every case's parameters (`barrier.gain`), or into one stage that a
    /// case needs, as `stage:path` (`fault-preshear:displacement`).
    pub set: Vec<String>,
}

/// What a case should report.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// The case (one of `cases`).
    pub case: String,
    /// The figure of its summary (`rupture_velocity_m_per_s`).
    pub figure: String,
    /// The value wanted: a number (with `tolerance`), yes/no or a word.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<Wanted>,
    /// Or a bound: at least this ...
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_least: Option<f64>,
    /// ... or at most this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_most: Option<f64>,
    /// How far off still reads as the paper's figure (its reading precision), in the figure's
    /// unit; the misfit counts deviations in tolerances.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Its weight in the misfit.
    #[serde(default = "one")]
    pub weight: f64,
    /// Its name in tables and verdicts (default `case.figure`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// What it adds to the misfit (before its weight) when the case did not measure the figure
    /// (a rupture that arrested has no speed), in squared tolerances (default 9: as a number
    /// three tolerances off). Raise it where a missing figure is farther from the paper than
    /// any measured one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub missing: Option<f64>,
}

impl Target {
    /// Its name in tables and verdicts.
    pub fn name(&self) -> String {
        self.label
            .clone()
            .unwrap_or_else(|| format!("{}.{}", self.case, self.figure))
    }
}

/// A wanted value.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum Wanted {
    /// Yes or no.
    Bool(bool),
    /// A number.
    Number(f64),
    /// A word (`arrested`).
    Text(String),
}

/// One evaluated point, as the run records it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TracePoint {
    /// Its number (the `point=` of its stages' names).
    pub point: usize,
    /// `design` or `refine`.
    pub phase: String,
    /// Each categorical parameter's choice.
    pub choices: BTreeMap<String, String>,
    /// Each continuous parameter's value.
    pub values: BTreeMap<String, f64>,
    /// Why it has no figures, if a case failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed: Option<String>,
}

impl CalibrateParams {
    /// The continuous parameters, in name order.
    pub fn continuous(&self) -> Vec<(&str, &Free)> {
        self.free
            .iter()
            .filter(|(_, f)| f.range.is_some())
            .map(|(n, f)| (n.as_str(), f))
            .collect()
    }

    /// The categorical parameters, in name order.
    pub fn categorical(&self) -> Vec<(&str, &Free)> {
        self.free
            .iter()
            .filter(|(_, f)| f.choices.is_some())
            .map(|(n, f)| (n.as_str(), f))
            .collect()
    }

    /// Every combination of choices (indices into each categorical parameter's choices, in
    /// name order), the first parameter varying slowest.
    pub fn combinations(&self) -> Vec<Vec<usize>> {
        let sizes: Vec<usize> = self
            .categorical()
            .iter()
            .map(|(_, f)| f.choices.as_ref().map_or(1, BTreeMap::len))
            .collect();
        let total: usize = sizes.iter().product();
        (0..total)
            .map(|mut k| {
                let mut picks = vec![0; sizes.len()];
                for (i, &n) in sizes.iter().enumerate().rev() {
                    picks[i] = k % n;
                    k /= n;
                }
                picks
            })
            .collect()
    }
}

impl Free {
    /// The value at normalised coordinate `u` in [0, 1].
    pub fn at(&self, u: f64) -> f64 {
        let [lo, hi] = self.range.unwrap_or([0.0, 1.0]);
        if self.log {
            lo * (hi / lo).powf(u)
        } else {
            lo + u * (hi - lo)
        }
    }

    /// The normalised coordinate of value `v`.
    pub fn coordinate(&self, v: f64) -> f64 {
        let [lo, hi] = self.range.unwrap_or([0.0, 1.0]);
        if self.log {
            (v / lo).ln() / (hi / lo).ln()
        } else {
            (v - lo) / (hi - lo)
        }
    }
}

impl StageParams for CalibrateParams {
    fn check(&self) -> Result<(), ParamError> {
        if !self.trace.is_empty() {
            return Err(ParamError::new(
                "trace",
                "is written by the run, not by hand",
            ));
        }
        if self.cases.is_empty() {
            return Err(ParamError::new(
                "cases",
                "name at least one stage to evaluate",
            ));
        }
        if self.free.is_empty() {
            return Err(ParamError::new("free", "name at least one free parameter"));
        }
        for (name, f) in &self.free {
            check_free(name, f)?;
        }
        if self.targets.is_empty() {
            return Err(ParamError::new("targets", "name at least one target"));
        }
        for (k, t) in self.targets.iter().enumerate() {
            check_target(&format!("targets[{k}]"), t, &self.cases)?;
        }
        if self.design == 0 {
            return Err(ParamError::new("design", "must be at least 1"));
        }
        if !(self.x_tolerance > 0.0 && self.x_tolerance < 1.0) {
            return Err(ParamError::new("x_tolerance", "must be in (0, 1)"));
        }
        let combos = self.combinations().len();
        let design = combos.saturating_mul(if self.continuous().is_empty() {
            1
        } else {
            self.design
        });
        if self.evaluations > MAX_EVALUATIONS {
            return Err(ParamError::new(
                "evaluations",
                format!(
                    "{} is more than the {MAX_EVALUATIONS} one calibration may spend",
                    self.evaluations
                ),
            ));
        }
        if design > self.evaluations {
            return Err(ParamError::new(
                "evaluations",
                format!(
                    "{} cannot hold the design: {design} points ({combos} combinations of choices x {} design points each)",
                    self.evaluations, self.design
                ),
            ));
        }
        Ok(())
    }
}

fn check_free(name: &str, f: &Free) -> Result<(), ParamError> {
    let at = |field: &str| format!("free.{name}.{field}");
    if !is_name(name) {
        return Err(ParamError::new(
            &format!("free.{name}"),
            "a free parameter's name is letters, digits, '-' or '_'",
        ));
    }
    match (&f.range, &f.choices) {
        (Some([lo, hi]), None) => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ParamError::new(
                    &at("range"),
                    format!("[{lo}, {hi}] must be finite with low < high"),
                ));
            }
            if f.log && *lo <= 0.0 {
                return Err(ParamError::new(
                    &at("range"),
                    "a log range must be positive",
                ));
            }
        }
        (None, Some(c)) => {
            if c.is_empty() {
                return Err(ParamError::new(&at("choices"), "name at least one choice"));
            }
            if f.log {
                return Err(ParamError::new(
                    &at("log"),
                    "only a range is searched on a log scale",
                ));
            }
            for label in c.keys() {
                if !is_name(label) {
                    return Err(ParamError::new(
                        &at("choices"),
                        format!("'{label}': a choice's name is letters, digits, '-' or '_'"),
                    ));
                }
            }
        }
        _ => {
            return Err(ParamError::new(
                &format!("free.{name}"),
                "give exactly one of range ([low, high]) and choices ({name: value, ...})",
            ));
        }
    }
    if f.set.is_empty() {
        return Err(ParamError::new(
            &at("set"),
            "name at least one field it sets (barrier.gain)",
        ));
    }
    Ok(())
}

fn check_target(at: &str, t: &Target, cases: &[String]) -> Result<(), ParamError> {
    if !cases.contains(&t.case) {
        let hint = crate::words::suggestion(&t.case, cases.iter().map(String::as_str));
        return Err(ParamError::new(
            &format!("{at}.case"),
            format!("'{}' is not one of the cases{hint}", t.case),
        ));
    }
    let tolerance_ok = t.tolerance.is_some_and(|x| x.is_finite() && x > 0.0);
    match (&t.value, t.at_least.or(t.at_most)) {
        (Some(Wanted::Number(v)), None) => {
            if !v.is_finite() {
                return Err(ParamError::new(&format!("{at}.value"), "must be finite"));
            }
            if !tolerance_ok {
                return Err(ParamError::new(
                    &format!("{at}.tolerance"),
                    "a number wanted needs a tolerance > 0 (the paper's reading precision)",
                ));
            }
        }
        (Some(_), None) => {
            if t.tolerance.is_some() {
                return Err(ParamError::new(
                    &format!("{at}.tolerance"),
                    "only a number or a bound has a tolerance",
                ));
            }
        }
        (None, Some(b)) => {
            if !b.is_finite() || !tolerance_ok {
                return Err(ParamError::new(
                    &format!("{at}.tolerance"),
                    "a bound needs a finite value and a tolerance > 0 (the misfit's scale beyond it)",
                ));
            }
        }
        _ => {
            return Err(ParamError::new(
                at,
                "give exactly one of value, at_least and at_most",
            ));
        }
    }
    if t.at_least.is_some() && t.at_most.is_some() {
        return Err(ParamError::new(
            at,
            "give exactly one of value, at_least and at_most",
        ));
    }
    if t.missing.is_some_and(|m| !(m.is_finite() && m >= 0.0)) {
        return Err(ParamError::new(
            &format!("{at}.missing"),
            "must be finite and >= 0",
        ));
    }
    if !(t.weight.is_finite() && t.weight > 0.0) {
        return Err(ParamError::new(&format!("{at}.weight"), "must be > 0"));
    }
    Ok(())
}

/// Letters, digits, '-' and '_' (a name that goes into a stage's name).
fn is_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= 64
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

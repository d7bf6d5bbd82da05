//! The integration parameters of every dynamic stage: the time step, the integrator, the
//! energy ledger and the guard limits. One group, written in a stage or under the pipeline's
//! `defaults:`, resolved (the stage's value, else the pipeline's, else the default) and
//! checked in one place, [`Integration::resolve`].

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::ParamError;
use crate::kernel::{GuardLimits, Integrator, SceneConfig};
use crate::words::suggestion;

/// The fields of the group, as pipeline files write them.
pub const FIELDS: [&str; 4] = ["dt", "integrator", "energy_ledger", "guards"];

/// The integration parameters of a dynamic stage.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    /// Time step, s (default: the pipeline's `defaults.dt`; one of the two must be given).
    #[serde(default)]
    pub dt: Option<f64>,
    /// `verlet` or `paper` (default: the pipeline's, else `verlet`).
    #[serde(default)]
    pub integrator: Option<IntegratorName>,
    /// Keep the energy ledger and report its balance (default: the pipeline's, else true).
    #[serde(default)]
    pub energy_ledger: Option<bool>,
    /// Limits of the runtime guards (default: the pipeline's, else the kernel's
    /// [`GuardLimits::default`]); each limit may be given alone. A limit never changes a result
    /// it lets through, so the thresholds stay out of the canonical form (the cache key); only
    /// `every` enters it, since the worst energy balance is sampled at the checks.
    #[serde(
        default,
        skip_serializing_if = "keyless_guards",
        serialize_with = "keyed_guards"
    )]
    pub guards: Option<GuardParams>,
}

/// Whether the guards have nothing that enters the cache key.
fn keyless_guards(g: &Option<GuardParams>) -> bool {
    g.is_none_or(|g| g.every.is_none())
}

/// The part of the guards that enters the cache key: `every`.
fn keyed_guards<S: Serializer>(g: &Option<GuardParams>, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(1))?;
    map.serialize_entry("every", &g.and_then(|g| g.every))?;
    map.end()
}

/// The integrator, by the name pipeline files use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorName {
    /// `verlet`: leapfrog, symplectic.
    Verlet,
    /// `paper`: the scheme of 2.3.3-2.3.5.
    Paper,
}

const INTEGRATORS: [&str; 2] = ["verlet", "paper"];

impl IntegratorName {
    /// The name.
    pub fn as_str(self) -> &'static str {
        match self {
            IntegratorName::Verlet => "verlet",
            IntegratorName::Paper => "paper",
        }
    }

    /// The kernel's integrator.
    pub fn integrator(self) -> Integrator {
        match self {
            IntegratorName::Verlet => Integrator::Verlet,
            IntegratorName::Paper => Integrator::Paper,
        }
    }
}

impl Serialize for IntegratorName {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for IntegratorName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        match name.as_str() {
            "verlet" => Ok(IntegratorName::Verlet),
            "paper" => Ok(IntegratorName::Paper),
            other => Err(serde::de::Error::custom(format!(
                "unknown integrator '{other}' (verlet or paper){}",
                suggestion(other, INTEGRATORS)
            ))),
        }
    }
}

/// Guard limits a stage or the pipeline sets; each one left out keeps the default. See
/// [`GuardLimits`] for what each limit means.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GuardParams {
    /// Steps between checks (default 256).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub every: Option<u64>,
    /// Most displacement in one step over the element's radius (default 0.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_fraction: Option<f64>,
    /// Most overlap over the smaller radius before the first step (default 0.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_overlap_fraction: Option<f64>,
    /// Most overlap over the smaller radius during a run (default 0.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overlap_fraction: Option<f64>,
    /// With the ledger: most balance error over the largest energy involved (default 0.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_margin: Option<f64>,
    /// Without the ledger: growth of kinetic energy over a window that counts as growing
    /// (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runaway_factor: Option<f64>,
    /// Steps per window (default 1024).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runaway_window: Option<u64>,
    /// Growing windows in a row that stop the run (default 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runaway_windows: Option<u32>,
}

impl GuardParams {
    /// `self`, with what it leaves out taken from `base`.
    fn or(self, base: GuardParams) -> GuardParams {
        GuardParams {
            every: self.every.or(base.every),
            step_fraction: self.step_fraction.or(base.step_fraction),
            initial_overlap_fraction: self
                .initial_overlap_fraction
                .or(base.initial_overlap_fraction),
            overlap_fraction: self.overlap_fraction.or(base.overlap_fraction),
            energy_margin: self.energy_margin.or(base.energy_margin),
            runaway_factor: self.runaway_factor.or(base.runaway_factor),
            runaway_window: self.runaway_window.or(base.runaway_window),
            runaway_windows: self.runaway_windows.or(base.runaway_windows),
        }
    }

    /// The kernel's limits: the default with these set.
    pub fn limits(&self) -> GuardLimits {
        let d = GuardLimits::default();
        GuardLimits {
            every: self.every.unwrap_or(d.every),
            step_fraction: self.step_fraction.unwrap_or(d.step_fraction),
            initial_overlap_fraction: self
                .initial_overlap_fraction
                .unwrap_or(d.initial_overlap_fraction),
            overlap_fraction: self.overlap_fraction.unwrap_or(d.overlap_fraction),
            energy_margin: self.energy_margin.unwrap_or(d.energy_margin),
            runaway_factor: self.runaway_factor.unwrap_or(d.runaway_factor),
            runaway_window: self.runaway_window.unwrap_or(d.runaway_window),
            runaway_windows: self.runaway_windows.unwrap_or(d.runaway_windows),
        }
    }

    fn check(&self, prefix: &str) -> Result<(), ParamError> {
        let at = |f: &str| format!("{prefix}.{f}");
        for (name, v) in [
            ("every", self.every),
            ("runaway_window", self.runaway_window),
            ("runaway_windows", self.runaway_windows.map(u64::from)),
        ] {
            if v == Some(0) {
                return Err(ParamError::new(&at(name), "must be at least 1"));
            }
        }
        for (name, v) in [
            ("step_fraction", self.step_fraction),
            ("initial_overlap_fraction", self.initial_overlap_fraction),
            ("overlap_fraction", self.overlap_fraction),
            ("energy_margin", self.energy_margin),
        ] {
            if let Some(v) = v {
                super::positive(&at(name), v)?;
            }
        }
        if let Some(f) = self.runaway_factor
            && !(f.is_finite() && f > 1.0)
        {
            return Err(ParamError::new(
                &at("runaway_factor"),
                format!("{f} must be finite and > 1"),
            ));
        }
        Ok(())
    }
}

impl Integration {
    /// Fills what the stage left out from the pipeline's `defaults` (then the defaults of
    /// the group) and checks the result. `Err` names the field; a `dt` given nowhere is an
    /// error.
    pub fn resolve(&mut self, defaults: &Integration) -> Result<(), ParamError> {
        self.dt = self.dt.or(defaults.dt);
        self.integrator = Some(
            self.integrator
                .or(defaults.integrator)
                .unwrap_or(IntegratorName::Verlet),
        );
        self.energy_ledger = Some(
            self.energy_ledger
                .or(defaults.energy_ledger)
                .unwrap_or(true),
        );
        self.guards = match (self.guards, defaults.guards) {
            (Some(g), Some(d)) => Some(g.or(d)),
            (g, d) => g.or(d),
        };
        self.check()?;
        if self.dt.is_none() {
            return Err(ParamError::new(
                "dt",
                "no time step: give the stage a dt or the pipeline a defaults.dt",
            ));
        }
        Ok(())
    }

    /// Checks the values given (the pipeline's `defaults` are checked with this too).
    pub fn check(&self) -> Result<(), ParamError> {
        if let Some(dt) = self.dt
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(ParamError::new(
                "dt",
                format!("dt = {dt} must be finite and > 0"),
            ));
        }
        if let Some(g) = &self.guards {
            g.check("guards")?;
        }
        Ok(())
    }

    /// The time step, s (after [`Integration::resolve`]).
    pub fn dt(&self) -> f64 {
        self.dt.unwrap_or(f64::NAN)
    }

    /// The kernel's configuration (the neighbour skin is set by the scene).
    pub fn scene_config(&self) -> SceneConfig {
        let mut config = SceneConfig::new(self.dt(), 0.0);
        config.integrator = self
            .integrator
            .unwrap_or(IntegratorName::Verlet)
            .integrator();
        config.energy_ledger = self.energy_ledger.unwrap_or(true);
        config
    }

    /// The guards' limits.
    pub fn guard_limits(&self) -> GuardLimits {
        self.guards.unwrap_or_default().limits()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_keeps_what_it_sets_and_takes_the_rest_from_the_defaults() {
        let defaults = Integration {
            dt: Some(1e-4),
            integrator: Some(IntegratorName::Paper),
            energy_ledger: None,
            guards: Some(GuardParams {
                every: Some(100),
                ..GuardParams::default()
            }),
        };
        let mut stage = Integration {
            dt: Some(5e-5),
            guards: Some(GuardParams {
                energy_margin: Some(0.2),
                ..GuardParams::default()
            }),
            ..Integration::default()
        };
        stage.resolve(&defaults).unwrap();
        assert_eq!(stage.dt, Some(5e-5));
        assert_eq!(stage.integrator, Some(IntegratorName::Paper));
        assert_eq!(stage.energy_ledger, Some(true));
        let limits = stage.guard_limits();
        assert_eq!((limits.every, limits.energy_margin), (100, 0.2));
        assert_eq!(limits.step_fraction, GuardLimits::default().step_fraction);
    }

    #[test]
    fn no_dt_anywhere_and_bad_limits_are_refused_by_name() {
        let mut stage = Integration::default();
        assert_eq!(
            stage.resolve(&Integration::default()).unwrap_err().path,
            "dt"
        );
        let mut stage = Integration {
            dt: Some(1e-4),
            guards: Some(GuardParams {
                runaway_factor: Some(0.5),
                ..GuardParams::default()
            }),
            ..Integration::default()
        };
        let e = stage.resolve(&Integration::default()).unwrap_err();
        assert_eq!(e.path, "guards.runaway_factor");
    }

    #[test]
    fn without_guards_the_canonical_form_is_the_three_fields() {
        let mut stage = Integration::default();
        stage
            .resolve(&Integration {
                dt: Some(1e-4),
                ..Integration::default()
            })
            .unwrap();
        assert_eq!(
            serde_json::to_value(&stage).unwrap(),
            serde_json::json!({"dt": 1e-4, "integrator": "verlet", "energy_ledger": true})
        );
    }

    #[test]
    fn guard_thresholds_stay_out_of_the_cache_key_and_every_enters_it() {
        let base = serde_json::json!({"dt": 1e-4, "integrator": "verlet", "energy_ledger": true});
        let with = |g: GuardParams| {
            let mut stage = Integration {
                guards: Some(g),
                ..Integration::default()
            };
            stage
                .resolve(&Integration {
                    dt: Some(1e-4),
                    ..Integration::default()
                })
                .unwrap();
            serde_json::to_value(&stage).unwrap()
        };
        let relaxed = GuardParams {
            overlap_fraction: Some(0.9),
            step_fraction: Some(0.3),
            energy_margin: Some(0.5),
            ..GuardParams::default()
        };
        assert_eq!(with(relaxed), base);
        let mut sampled = base.clone();
        sampled["guards"] = serde_json::json!({"every": 64});
        assert_eq!(
            with(GuardParams {
                every: Some(64),
                ..relaxed
            }),
            sampled
        );
    }
}

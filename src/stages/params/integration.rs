//! The integration parameters of every dynamic stage: the time step, the integrator, the
//! energy ledger and the guard limits. One group, written in a stage or under the pipeline's
//! `defaults:`, resolved (the stage's value, else the pipeline's, else the default) and
//! checked in one place, [`Integration::resolve`].
//!
//! The time step is `dt` (s) or `dt_fraction`, a fraction of the stability bound of the model
//! the stage loads (known once it is loaded: [`Integration::dt`] is then that fraction of the
//! kernel's bound; plans estimate it from the model's stiffest pair, `stages/plan.rs`).
//! `effects` switches off physics a user accepts to drop (`effects: {rotation: false}`), and
//! `fidelity` names a preset of the three (`fidelity.rs`); a field given beside a preset wins.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use std::sync::OnceLock;

use super::ParamError;
use super::fidelity::Fidelity;
use crate::kernel::{Effects, GuardLimits, Integrator, SceneConfig};
use crate::words::suggestion;

/// The fields of the group, as pipeline files write them.
pub const FIELDS: [&str; 8] = [
    "frames",
    "dt",
    "dt_fraction",
    "integrator",
    "energy_ledger",
    "effects",
    "fidelity",
    "guards",
];

/// The integration parameters of a dynamic stage.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    /// Time step, s (default: the pipeline's `defaults.dt`; one of the two must be given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// The time step as a fraction of the stability bound of the stage's model (instead of
    /// `dt`; at one level, one of the two).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_fraction: Option<f64>,
    /// `verlet` or `paper` (default: the pipeline's, else `verlet`).
    #[serde(default)]
    pub integrator: Option<IntegratorName>,
    /// Keep the energy ledger and report its balance (default: the pipeline's, else true).
    #[serde(default)]
    pub energy_ledger: Option<bool>,
    /// Physics switched off (`effects: {rotation: false}`); each switch left out keeps the
    /// effect (the scene still leaves out what its constants make zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effects: Option<EffectSwitches>,
    /// A preset of dt fraction, integrator and effects (`draft`, `standard`, `reference`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fidelity: Option<Fidelity>,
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
    /// Record every element's state at intervals of simulated time (`frames: {every: 0.01}`):
    /// the `frames` table, for ParaView (`edem-pipe export vtk`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<Frames>,
    /// The time step `dt_fraction` gives on the loaded model, s (set by the scene).
    #[serde(skip)]
    pub resolved_dt: OnceLock<f64>,
    /// The time step a plan estimates for `dt_fraction` (set by the plan).
    #[serde(skip)]
    pub planned_dt: OnceLock<f64>,
}

/// `frames: {every: S}`: a frame each S simulated seconds.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Frames {
    /// Simulated seconds between frames.
    pub every: f64,
}

/// Effects a stage may switch off: `false` drops it, `true` (or left out) keeps it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EffectSwitches {
    /// The elements' rotation (2.3.1c).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<bool>,
    /// Tangential element springs with the Coulomb cap (2.2.9-2.2.11).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<bool>,
    /// Element dashpots c_en, c_es.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_dashpots: Option<bool>,
    /// Pore dashpots c_pn, c_ps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pore_dashpots: Option<bool>,
}

impl EffectSwitches {
    /// `self`, with what it leaves out taken from `base`.
    pub fn or(self, base: EffectSwitches) -> EffectSwitches {
        EffectSwitches {
            rotation: self.rotation.or(base.rotation),
            friction: self.friction.or(base.friction),
            contact_dashpots: self.contact_dashpots.or(base.contact_dashpots),
            pore_dashpots: self.pore_dashpots.or(base.pore_dashpots),
        }
    }

    /// `effects` with the switched-off ones off.
    pub fn apply(self, mut effects: Effects) -> Effects {
        let keep = |s: Option<bool>| s != Some(false);
        effects.rotation &= keep(self.rotation);
        effects.friction &= keep(self.friction);
        effects.contact_dashpots &= keep(self.contact_dashpots);
        effects.pore_dashpots &= keep(self.pore_dashpots);
        effects
    }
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
        self.check()?;
        let mut defaults = defaults.clone();
        if [&*self, &defaults]
            .iter()
            .all(|l| l.dt.is_none() && l.dt_fraction.is_none() && l.fidelity.is_none())
        {
            // a time step given nowhere: the standard preset's
            self.fidelity = Some(Fidelity::Standard);
        }
        self.take_preset();
        defaults.take_preset();
        if self.dt.is_none() && self.dt_fraction.is_none() {
            self.dt = defaults.dt;
            self.dt_fraction = defaults.dt_fraction;
        }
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
        self.effects = match (self.effects, defaults.effects) {
            (Some(e), Some(d)) => Some(e.or(d)),
            (e, d) => e.or(d),
        };
        self.fidelity = self.fidelity.or(defaults.fidelity);
        self.frames = self.frames.or(defaults.frames);
        self.guards = match (self.guards, defaults.guards) {
            (Some(g), Some(d)) => Some(g.or(d)),
            (g, d) => g.or(d),
        };
        Ok(())
    }

    /// Fills what this level leaves out from its `fidelity` preset.
    fn take_preset(&mut self) {
        let Some(f) = self.fidelity else { return };
        let preset = f.preset();
        if self.dt.is_none() && self.dt_fraction.is_none() {
            self.dt_fraction = Some(preset.dt_fraction);
        }
        self.integrator = self.integrator.or(Some(preset.integrator));
        self.effects = Some(self.effects.unwrap_or_default().or(preset.effects));
    }

    /// Checks the values given (the pipeline's `defaults` are checked with this too).
    pub fn check(&self) -> Result<(), ParamError> {
        if let Some(f) = self.frames
            && !(f.every.is_finite() && f.every > 0.0)
        {
            return Err(ParamError::new(
                "frames.every",
                format!("frames.every = {} s must be finite and > 0", f.every),
            ));
        }
        if let Some(dt) = self.dt
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(ParamError::new(
                "dt",
                format!("dt = {dt} must be finite and > 0"),
            ));
        }
        if let Some(f) = self.dt_fraction
            && !(f.is_finite() && f > 0.0 && f <= 1.0)
        {
            return Err(ParamError::new(
                "dt_fraction",
                format!("dt_fraction = {f} must be above 0 and at most 1 (of the stability bound)"),
            ));
        }
        if self.dt.is_some() && self.dt_fraction.is_some() {
            return Err(ParamError::new(
                "dt_fraction",
                "give dt or dt_fraction, not both",
            ));
        }
        if let Some(g) = &self.guards {
            g.check("guards")?;
        }
        Ok(())
    }

    /// The time step, s: `dt`, or `dt_fraction` of the bound of the loaded model once the
    /// scene has set it ([`Integration::set_bound`]), or of the plan's estimate before
    /// ([`Integration::plan_bound`]); NaN before either.
    pub fn dt(&self) -> f64 {
        self.dt
            .or_else(|| self.resolved_dt.get().copied())
            .or_else(|| self.planned_dt.get().copied())
            .unwrap_or(f64::NAN)
    }

    /// The time step for planning, s: `dt`, else `dt_fraction` of `estimate`, an estimate of
    /// the model's bound (kept: [`Integration::dt`] gives it until the scene sets the real one).
    pub fn plan_bound(&self, estimate: f64) -> f64 {
        match (self.dt, self.dt_fraction) {
            (Some(dt), _) => dt,
            (None, Some(f)) => *self.planned_dt.get_or_init(|| f * estimate),
            (None, None) => f64::NAN,
        }
    }

    /// Sets the time step of a `dt_fraction` stage from the bound of its model, `bound` (s);
    /// returns the time step. A stage given `dt` keeps it.
    pub fn set_bound(&self, bound: f64) -> f64 {
        match (self.dt, self.dt_fraction) {
            (Some(dt), _) => dt,
            (None, Some(f)) => *self.resolved_dt.get_or_init(|| f * bound),
            (None, None) => f64::NAN,
        }
    }

    /// Refuses a `dt_fraction` time step that the model's bound made smaller than the plan
    /// assumed: the stage would take more steps than its budget was checked for (the plan's
    /// estimate of the bound, `stages/plan.rs`, was too high for this model).
    pub fn within_plan(&self) -> Result<(), String> {
        let (Some(&planned), Some(&resolved), Some(fraction)) = (
            self.planned_dt.get(),
            self.resolved_dt.get(),
            self.dt_fraction,
        ) else {
            return Ok(());
        };
        if resolved >= planned {
            return Ok(());
        }
        Err(format!(
            "dt_fraction {fraction} of this model's bound is dt = {resolved:.4e} s, below the {planned:.4e} s its work was planned and budgeted for ({:.2}x the steps): give the stage a dt instead",
            planned / resolved
        ))
    }

    /// The effects the stage allows: every one the kernel's default computes, but those its
    /// `effects` switch off.
    pub fn effects(&self) -> Effects {
        self.effects.unwrap_or_default().apply(Effects::default())
    }

    /// The kernel's configuration (the neighbour skin is set by the scene).
    pub fn scene_config(&self) -> SceneConfig {
        let mut config = SceneConfig::new(self.dt(), 0.0);
        config.effects = self.effects();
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
            ..Integration::default()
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
    fn no_dt_anywhere_is_the_standard_preset_and_bad_values_are_refused_by_name() {
        let mut stage = Integration::default();
        stage.resolve(&Integration::default()).unwrap();
        let standard = Fidelity::Standard.preset();
        assert_eq!(stage.fidelity, Some(Fidelity::Standard));
        assert_eq!(stage.dt_fraction, Some(standard.dt_fraction));
        assert_eq!(stage.integrator, Some(standard.integrator));
        // a preset fills what its level leaves out; a field beside it wins
        let mut stage = Integration {
            fidelity: Some(Fidelity::Reference),
            integrator: Some(IntegratorName::Paper),
            ..Integration::default()
        };
        let defaults = Integration {
            dt: Some(1e-4),
            ..Integration::default()
        };
        stage.resolve(&defaults).unwrap();
        assert_eq!(stage.dt, None, "the stage's preset wins over defaults.dt");
        assert_eq!(
            stage.dt_fraction,
            Some(Fidelity::Reference.preset().dt_fraction)
        );
        assert_eq!(stage.integrator, Some(IntegratorName::Paper));
        let mut both = Integration {
            dt: Some(1e-4),
            dt_fraction: Some(0.2),
            ..Integration::default()
        };
        assert_eq!(both.resolve(&defaults).unwrap_err().path, "dt_fraction");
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
    fn a_fraction_of_a_bound_below_the_planned_one_is_refused() {
        let stage = Integration {
            dt_fraction: Some(0.5),
            ..Integration::default()
        };
        assert_eq!(stage.plan_bound(1e-4), 5e-5);
        assert_eq!(stage.dt(), 5e-5, "the plan's step until the scene sets one");
        assert_eq!(stage.set_bound(2e-4), 1e-4);
        assert_eq!(stage.dt(), 1e-4);
        assert!(stage.within_plan().is_ok(), "fewer steps than planned");
        let tight = Integration {
            dt_fraction: Some(0.5),
            ..Integration::default()
        };
        tight.plan_bound(1e-4);
        tight.set_bound(5e-5);
        let e = tight.within_plan().unwrap_err();
        assert!(e.contains("2.00x the steps"), "{e}");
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

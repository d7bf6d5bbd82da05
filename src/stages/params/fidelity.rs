//! Fidelity presets: a named choice of time step (as a fraction of the stability bound),
//! integrator and effects, taken from the accuracy study's Pareto front
//! (`pipelines/accuracy.yaml`, `edem-pipe accuracy`; README.md, "Fidelity presets", gives each
//! one's measured error and time). A stage or the pipeline's `defaults` names one
//! (`fidelity: draft`); any of the three fields written beside it wins over the preset. A
//! pipeline that gives no time step anywhere runs at `standard`. All three keep the paper's
//! resolution and every effect: on the study's fronts, dropping an effect bought time only with
//! an error of 4% to 200% in some figure, and a finer lattice is a different model (README).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::integration::{EffectSwitches, IntegratorName};
use crate::words::suggestion;

/// A preset by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fidelity {
    /// Fast, for trying a setup.
    Draft,
    /// The default trade-off.
    Standard,
    /// The reference the others are measured against.
    Reference,
}

/// What a preset sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preset {
    /// dt over the stability bound of the stage's model.
    pub dt_fraction: f64,
    /// The integrator.
    pub integrator: IntegratorName,
    /// The effects it drops.
    pub effects: EffectSwitches,
}

const NAMES: [&str; 3] = ["draft", "standard", "reference"];

impl Fidelity {
    /// The name pipeline files use.
    pub fn as_str(self) -> &'static str {
        NAMES[self as usize]
    }

    /// What it sets.
    pub fn preset(self) -> Preset {
        let all = EffectSwitches::default();
        match self {
            Fidelity::Draft => Preset {
                dt_fraction: 0.8,
                integrator: IntegratorName::Verlet,
                effects: all,
            },
            Fidelity::Standard => Preset {
                dt_fraction: 0.2,
                integrator: IntegratorName::Verlet,
                effects: all,
            },
            Fidelity::Reference => Preset {
                dt_fraction: 0.05,
                integrator: IntegratorName::Verlet,
                effects: all,
            },
        }
    }
}

impl Serialize for Fidelity {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for Fidelity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        match name.as_str() {
            "draft" => Ok(Fidelity::Draft),
            "standard" => Ok(Fidelity::Standard),
            "reference" => Ok(Fidelity::Reference),
            other => Err(serde::de::Error::custom(format!(
                "unknown fidelity '{other}' (draft, standard or reference){}",
                suggestion(other, NAMES)
            ))),
        }
    }
}

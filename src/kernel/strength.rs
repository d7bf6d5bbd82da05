//! Per-pore-spring strength: the factors by which one pore spring's fracture criteria differ
//! from its division's material. The paper's strength barriers (6.3.2) scale "C_EDEM and
//! beta_cr" or "cohesion and friction angle" of part of the model, by a fixed ratio or by a
//! ratio drawn per pore spring; its initiation experiments (7.3) lower mu and C at one place.
//!
//! A model whose pore springs all have their division's strength stores no factors at all, and
//! the pair pass then does not read them (see `pair_pass.rs`).

use super::error::KernelError;
use super::pore_law::PoreConstants;

/// How one pore spring's strength differs from its division's (each factor 1 = the same).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrengthScale {
    /// Factor on the cohesion C (2.4.5), >= 0.
    pub cohesion: f64,
    /// Factor on the friction coefficient mu (2.4.5), >= 0.
    pub friction: f64,
    /// Factor on the strain to failure beta - 1 (2.4.4): the spring cracks in tension when
    /// R >= (1 + strain*(beta - 1))*L. Scaling beta itself is a stage's choice: it turns a
    /// factor s on beta into the strain factor (s*beta - 1)/(beta - 1) for the beta it runs with.
    pub strain: f64,
}

impl StrengthScale {
    /// The division's own strength.
    pub const SAME: StrengthScale = StrengthScale {
        cohesion: 1.0,
        friction: 1.0,
        strain: 1.0,
    };

    /// Whether this is the division's own strength.
    pub fn is_same(&self) -> bool {
        *self == StrengthScale::SAME
    }

    /// Checks that every factor is finite and >= 0; the message names the factor.
    pub fn validate(&self) -> Result<(), KernelError> {
        for (name, v) in [
            ("cohesion", self.cohesion),
            ("friction", self.friction),
            ("strain", self.strain),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(KernelError::Invalid(format!(
                    "strength factor {name} = {v} must be finite and >= 0"
                )));
            }
        }
        Ok(())
    }

    /// The constants of a pore spring of this strength in a division with `base`.
    #[inline(always)]
    pub fn apply(&self, base: &PoreConstants) -> PoreConstants {
        PoreConstants {
            cohesion: base.cohesion * self.cohesion,
            friction: base.friction * self.friction,
            critical_strain: 1.0 + self.strain * (base.critical_strain - 1.0),
            ..*base
        }
    }
}

impl Default for StrengthScale {
    fn default() -> Self {
        StrengthScale::SAME
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_scale_cohesion_friction_and_the_strain_to_failure() {
        let base = PoreConstants {
            critical_strain: 1.05,
            cohesion: 5e9,
            friction: 2.0,
            ..PoreConstants::default()
        };
        let s = StrengthScale {
            cohesion: 1.2,
            friction: 0.5,
            strain: 2.0,
        };
        let c = s.apply(&base);
        assert_eq!((c.cohesion, c.friction), (6e9, 1.0));
        assert!((c.critical_strain - 1.10).abs() < 1e-15);
        assert_eq!(StrengthScale::SAME.apply(&base), base);
        assert!(
            StrengthScale {
                strain: -1.0,
                ..StrengthScale::SAME
            }
            .validate()
            .is_err()
        );
    }
}

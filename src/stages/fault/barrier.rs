//! Strength barriers (paper 6.3.2): from a position along the fault on, the pore springs are
//! stronger by a fixed factor (6.3.2.1: 110%, 120%, 130%) or by a factor drawn uniformly per
//! pore spring (6.3.2.2: 100-150%).
//!
//! The paper names the scaled parameters twice, differently: "C_EDEM and beta_cr" (6.3.2) and
//! "cohesion and friction angle" (6.3.2.1, 6.3.2.2). A barrier scales any subset of cohesion,
//! friction and beta, and beta either as itself (beta' = s*beta) or as the strain to failure
//! (beta' - 1 = s*(beta - 1)). A friction angle phi scaled by s is not a friction coefficient
//! scaled by s; `friction` scales mu = tan(phi) through the angle: mu' = tan(s*atan(mu)).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::kernel::{PoreSpringSet, StrengthScale};
use crate::stages::ParamError;
use crate::stages::shared::random::uniform;

/// A strength parameter a barrier scales.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scaled {
    /// Cohesion C.
    Cohesion,
    /// Friction, through the friction angle: mu' = tan(s*atan(mu)).
    FrictionAngle,
    /// beta itself: beta' = s*beta.
    Beta,
    /// The strain to failure: beta' - 1 = s*(beta - 1).
    Strain,
}

/// A barrier: where it starts and how much stronger it is.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BarrierParams {
    /// Where it starts along the fault, m: pore springs whose midpoint has x >= start.
    pub start: f64,
    /// A fixed strength ratio (1.1 for 110%).
    #[serde(default)]
    pub factor: Option<f64>,
    /// Or a ratio drawn uniformly in [low, high] per pore spring from the stage's seed.
    #[serde(default)]
    pub random: Option<[f64; 2]>,
    /// What it scales (the default reading of the pipeline; see the module comment).
    pub scale: Vec<Scaled>,
    /// How a ratio maps to the model's strength: the ratio applied is `1 + gain*(s - 1)`
    /// (1: the ratio as written; a calibration searches it, README "Calibration").
    #[serde(default = "unit_gain", skip_serializing_if = "is_unit_gain")]
    pub gain: f64,
}

fn unit_gain() -> f64 {
    1.0
}

fn is_unit_gain(g: &f64) -> bool {
    *g == 1.0
}

impl BarrierParams {
    /// Checks the fields (named `prefix.field`).
    pub fn check(&self, prefix: &str) -> Result<(), ParamError> {
        let at = |f: &str| format!("{prefix}.{f}");
        if !self.start.is_finite() {
            return Err(ParamError::new(&at("start"), "must be finite"));
        }
        match (self.factor, self.random) {
            (Some(f), None) if f.is_finite() && f > 0.0 => {}
            (Some(f), None) => {
                return Err(ParamError::new(&at("factor"), format!("{f} must be > 0")));
            }
            (None, Some([lo, hi])) if lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi => {}
            (None, Some([lo, hi])) => {
                return Err(ParamError::new(
                    &at("random"),
                    format!("[{lo}, {hi}] must satisfy 0 < low <= high"),
                ));
            }
            _ => {
                return Err(ParamError::new(
                    prefix,
                    "give exactly one of factor (fixed ratio) and random ([low, high])",
                ));
            }
        }
        if !(self.gain.is_finite() && self.gain > 0.0) {
            return Err(ParamError::new(
                &at("gain"),
                format!("{} must be > 0", self.gain),
            ));
        }
        if self.scale.is_empty() {
            return Err(ParamError::new(&at("scale"), "name at least one parameter"));
        }
        if self.scale.contains(&Scaled::Beta) && self.scale.contains(&Scaled::Strain) {
            return Err(ParamError::new(
                &at("scale"),
                "beta and strain are two readings of one parameter: choose one",
            ));
        }
        Ok(())
    }

    /// The strength factors of one pore spring with ratio `s` in a division with `beta`, `mu`.
    pub fn scale_for(&self, s: f64, beta: f64, mu: f64) -> StrengthScale {
        let mut out = StrengthScale::SAME;
        for what in &self.scale {
            match what {
                Scaled::Cohesion => out.cohesion = s,
                Scaled::FrictionAngle => {
                    out.friction = if mu > 0.0 {
                        (s * mu.atan()).min(0.5 * std::f64::consts::PI - 1e-9).tan() / mu
                    } else {
                        1.0
                    }
                }
                Scaled::Beta => out.strain = (s * beta - 1.0) / (beta - 1.0),
                Scaled::Strain => out.strain = s,
            }
        }
        out
    }

    /// Sets the barrier into `pores` (midpoints from `x`), for a division with `beta` and `mu`;
    /// returns the number of pore springs inside it. Random ratios are drawn in pore-spring
    /// order from `seed`, so they do not depend on thread count.
    pub fn apply(
        &self,
        pores: &mut PoreSpringSet,
        x: &[f64],
        beta: f64,
        mu: f64,
        seed: u64,
    ) -> usize {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut inside = 0;
        for k in 0..pores.len() {
            let mid = 0.5 * (x[pores.i[k] as usize] + x[pores.j[k] as usize]);
            if mid < self.start {
                continue;
            }
            let s = match (self.factor, self.random) {
                (Some(f), _) => f,
                (None, Some([lo, hi])) => lo + (hi - lo) * uniform(&mut rng),
                (None, None) => 1.0,
            };
            let s = 1.0 + self.gain * (s - 1.0);
            pores.set_strength(k, self.scale_for(s, beta, mu));
            inside += 1;
        }
        inside
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn barrier(scale: Vec<Scaled>) -> BarrierParams {
        BarrierParams {
            start: 10.0,
            factor: Some(1.2),
            random: None,
            scale,
            gain: 1.0,
        }
    }

    #[test]
    fn the_two_readings_of_beta_differ_as_the_paper_allows() {
        let beta = 1.05;
        let as_beta = barrier(vec![Scaled::Beta]).scale_for(1.2, beta, 2.0);
        let as_strain = barrier(vec![Scaled::Strain]).scale_for(1.2, beta, 2.0);
        // beta' = 1.26 against beta' = 1.06
        assert!((1.0 + as_beta.strain * (beta - 1.0) - 1.26).abs() < 1e-12);
        assert!((1.0 + as_strain.strain * (beta - 1.0) - 1.06).abs() < 1e-12);
        let angle =
            barrier(vec![Scaled::FrictionAngle, Scaled::Cohesion]).scale_for(1.2, beta, 1.0);
        // phi = 45 deg -> 54 deg
        assert!((angle.friction - 54f64.to_radians().tan()).abs() < 1e-12);
        assert_eq!(angle.cohesion, 1.2);
    }

    #[test]
    fn a_gain_maps_the_written_ratio_to_the_applied_one() {
        use crate::kernel::{ElementSet, Material, Motion};
        let m = Material::paper_table_6_1();
        let mut e = ElementSet::default();
        for k in 0..10 {
            e.push(5.0 * k as f64, 0.0, 2.5, 0, &m, Motion::Free);
        }
        // 110% with gain 2.5 is 125% as written
        let gained = BarrierParams {
            factor: Some(1.1),
            gain: 2.5,
            ..barrier(vec![Scaled::Strain])
        };
        let written = BarrierParams {
            factor: Some(1.25),
            ..barrier(vec![Scaled::Strain])
        };
        let (mut p, mut q) = (PoreSpringSet::bond(&e, &[m]), PoreSpringSet::bond(&e, &[m]));
        gained.apply(&mut p, &e.x, 1.05, 2.0, 7);
        written.apply(&mut q, &e.x, 1.05, 2.0, 7);
        assert!((p.strength_of(5).strain - 1.25).abs() < 1e-12);
        // the same to rounding (1 + 2.5 * 0.1 is 1.2500000000000002)
        assert!((p.strength_of(5).strain - q.strength_of(5).strain).abs() < 1e-15);
        let bad = BarrierParams {
            gain: 0.0,
            ..written
        };
        assert!(
            bad.check("barrier")
                .unwrap_err()
                .message
                .contains("must be > 0")
        );
    }

    #[test]
    fn only_springs_past_the_start_are_scaled_and_random_ratios_repeat() {
        use crate::kernel::{ElementSet, Material, Motion};
        let m = Material::paper_table_6_1();
        let mut e = ElementSet::default();
        for k in 0..10 {
            e.push(5.0 * k as f64, 0.0, 2.5, 0, &m, Motion::Free);
        }
        let mut p = PoreSpringSet::bond(&e, &[m]);
        let b = BarrierParams {
            random: Some([1.0, 1.5]),
            factor: None,
            ..barrier(vec![Scaled::Cohesion])
        };
        assert!(b.check("barrier").is_ok());
        let inside = b.apply(&mut p, &e.x, 1.05, 2.0, 7);
        assert_eq!(inside, 7); // midpoints 12.5 .. 42.5
        assert!(p.strength_of(0).is_same() && p.strength_of(1).is_same());
        let drawn: Vec<f64> = (2..9).map(|k| p.strength_of(k).cohesion).collect();
        assert!(drawn.iter().all(|&s| (1.0..1.5).contains(&s)));
        let mut q = PoreSpringSet::bond(&e, &[m]);
        b.apply(&mut q, &e.x, 1.05, 2.0, 7);
        assert_eq!(p, q);
        assert!(
            BarrierParams {
                scale: vec![Scaled::Beta, Scaled::Strain],
                ..barrier(vec![])
            }
            .check("b")
            .is_err()
        );
    }
}

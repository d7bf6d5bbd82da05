//! The pore spring's force law and fracture criteria (paper 2.4.2, 2.5).
//!
//! Intact (state 1): normal force from the change of length, k_pn*(L - R), in tension and in
//! compression (2.5.1, 2.5.4); shear force k_ps*s from the shear displacement s of the two
//! elements since the spring was set, rotation included (2.5.2, 2.5.3, 2.5.5), in total form so
//! it does not drift; dashpots c_pn, c_ps on the relative velocity (3.1.6c, d). The shear law
//! ([`PoreShear`], a material property) says what s is and how its force acts: by default the
//! exact gradient of the energy 1/2 k_ps s^2 ([`shear_strain`]).
//!
//! It cracks (to state 2) in tension when R >= beta*L (2.4.4), or in shear when |f_ps| exceeds
//! C + mu*f_pn under compression (2.4.5, 2.5.6) or C under tension (2.5.7); then the shear force
//! becomes tau_c for that step (2.4.2.2).
//!
//! Cracked (state 2): only compression, k_pn*(L - R) while R < L; shear only under compression,
//! as friction: incremental, capped at mu*f_pn with the dashpot dropped while sliding, like an
//! element contact (2.4.2). Never tension.

use super::contact_law::PairGeometry;
use super::energy::{PairEnergy, half_compliance, sliding_loss, spring_energy};
use super::material::{Material, PoreShear};

/// The state of a pore spring (paper 2.4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum PoreState {
    /// State 1: resists compression, tension and shear.
    Intact = 1,
    /// State 2: cracked; carries compression, and shear only under compression, never tension.
    Cracked = 2,
}

/// Why a pore spring cracked (memorised, paper 2.4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum BreakCause {
    /// R >= beta*L (2.4.4).
    Tension = 1,
    /// |f_ps| > C + mu*f_pn under compression, > C under tension (2.4.5, 2.5.6, 2.5.7).
    Shear = 2,
    /// Cracked by a stage, not by a criterion: how a rupture is incited (6.3.1) or a crack is
    /// created (7.3).
    Incited = 3,
}

impl BreakCause {
    /// The cause as a lower-case word, as tables write it.
    pub fn as_str(&self) -> &'static str {
        match self {
            BreakCause::Tension => "tension",
            BreakCause::Shear => "shear",
            BreakCause::Incited => "incited",
        }
    }
}

/// Constants of the pore springs of one division.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PoreConstants {
    /// k_pn, N/m.
    pub normal_stiffness: f64,
    /// k_ps, N/m.
    pub shear_stiffness: f64,
    /// c_pn, N s/m.
    pub normal_damping: f64,
    /// c_ps, N s/m.
    pub shear_damping: f64,
    /// beta.
    pub critical_strain: f64,
    /// C, N.
    pub cohesion: f64,
    /// mu.
    pub friction: f64,
    /// The shear law.
    pub shear_law: PoreShear,
}

impl PoreConstants {
    /// The pore-spring constants of a division.
    pub fn of(m: &Material) -> PoreConstants {
        PoreConstants {
            normal_stiffness: m.pore_normal_stiffness,
            shear_stiffness: m.pore_shear_stiffness,
            normal_damping: m.pore_normal_damping,
            shear_damping: m.pore_shear_damping,
            critical_strain: m.critical_strain,
            cohesion: m.cohesion,
            friction: m.friction,
            shear_law: m.pore_shear,
        }
    }
}

/// The shear displacement of an intact pore spring and how its force acts (see [`PoreShear`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShearStrain {
    /// s, m: the elastic shear force is k_ps*s (2.5.5).
    pub s: f64,
    /// The force k_ps*s times this acts on the centres along the tangent (L/R, or 1).
    pub on_centres: f64,
    /// The force k_ps*s times this acts at the radii for the moments (L/(r_i + r_j), or 1).
    pub on_moments: f64,
}

/// The shear displacement of an intact pore spring whose pair is at `geometry`, set with the
/// vector `(rest_dx, rest_dz)` from i to j and rest length `rest_length`, with `rotation` the
/// change of r_i*phi_i + r_j*phi_j since it was set and `radii` = r_i + r_j.
///
/// Conservative: theta = atan2(d x n, d . n) is the bond's turn since it was set (in (-pi, pi];
/// a pore spring cracks long before it turns half a circle); s = -L*theta + rotation*L/radii,
/// so that s is unchanged by a rigid rotation of the pair, and its gradient with respect to the
/// centres is -L/R along the tangent. Paper-literal: s = d . t + rotation = -L*sin(theta) +
/// rotation (2.5.2, 2.5.3 with the shear displacement measured across the current direction).
#[inline(always)]
pub fn shear_strain(
    geometry: &PairGeometry,
    rest_dx: f64,
    rest_dz: f64,
    rest_length: f64,
    rotation: f64,
    radii: f64,
    law: PoreShear,
) -> ShearStrain {
    match law {
        PoreShear::Conservative => {
            let cross = rest_dx * geometry.nz - rest_dz * geometry.nx; // d x n = L sin(theta)
            let dot = rest_dx * geometry.nx + rest_dz * geometry.nz; // d . n = L cos(theta)
            let theta = bond_turn(cross, dot);
            let lever = if radii > 0.0 {
                rest_length / radii
            } else {
                1.0
            };
            ShearStrain {
                s: -rest_length * theta + lever * rotation,
                on_centres: if geometry.distance > 0.0 {
                    rest_length * geometry.inverse_distance
                } else {
                    1.0
                },
                on_moments: lever,
            }
        }
        PoreShear::PaperLiteral => ShearStrain {
            s: shear_offset(geometry, rest_dx, rest_dz, rotation),
            on_centres: 1.0,
            on_moments: 1.0,
        },
    }
}

/// The coefficients of atan(u)/u as a series in u^2 ([`bond_turn`]).
pub const SERIES: [f64; 8] = [
    1.0,
    -1.0 / 3.0,
    1.0 / 5.0,
    -1.0 / 7.0,
    1.0 / 9.0,
    -1.0 / 11.0,
    1.0 / 13.0,
    -1.0 / 15.0,
];

/// atan(k/8), k = 0..8, correctly rounded: the nearest eighths of [`bond_turn`].
pub const EIGHTHS: [f64; 9] = [
    0.0,
    0.124_354_994_546_761_44,
    0.244_978_663_126_864_14,
    0.358_770_670_270_572_25,
    0.463_647_609_000_806_1,
    0.558_599_315_343_562_4,
    0.643_501_108_793_284_4,
    0.718_829_999_621_624_5,
    std::f64::consts::FRAC_PI_4,
];

/// atan2(cross, dot), the turn of a bond, to within about two ulps of the library's and cheap
/// for the turns of intact pore springs up to an eighth of a circle (prepared section-6 models
/// turn bonds by 0.25-0.33 rad). With t = cross/dot: up to |t| = 1/16, atan(t) =
/// t (1 - t^2/3 + t^4/5 - ... - t^14/15), the first term left out, t^17/17, below 2^-64 of t;
/// up to |t| = 1, atan(|t|) = atan(c) + atan(u) with c the nearest eighth and
/// u = (|t| - c)/(1 + |t| c), |u| <= 1/16, by the same series. A bond turned further goes to the
/// library's atan2.
#[inline(always)]
pub fn bond_turn(cross: f64, dot: f64) -> f64 {
    const C: [f64; 8] = SERIES;
    let series = |u: f64| {
        let w = u * u;
        let mut q = C[7];
        for &coefficient in C[..7].iter().rev() {
            q = coefficient + w * q;
        }
        u * q
    };
    if dot > 0.0 && cross.abs() <= 0.0625 * dot {
        series(cross / dot)
    } else if dot > 0.0 && cross.abs() <= dot {
        let t = cross / dot;
        let a = t.abs();
        let k = (a * 8.0 + 0.5) as usize; // the nearest eighth, 1..8 (a cast, not a libm call)
        let c = k as f64 * 0.125;
        // a - c is exact (Sterbenz: a lies within c/2 and 2c); u is rounded twice
        let u = (a - c) / (1.0 + a * c);
        (EIGHTHS[k.min(8)] + series(u)).copysign(t)
    } else {
        cross.atan2(dot)
    }
}

/// What a pore spring did in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoreResponse {
    /// Normal force, compression positive, N (dashpot included).
    pub normal: f64,
    /// Shear force on the centres, along the tangent, N (dashpot included).
    pub shear: f64,
    /// The shear force whose lever arms r_i, r_j give the moments, N (dashpot included).
    pub moment_shear: f64,
    /// Set when the spring cracked in this step: the cause and the intact spring's elastic
    /// normal and shear forces at the break.
    pub broke: Option<(BreakCause, f64, f64)>,
}

/// One step of a pore spring. `rest_length` is L, `strain` its shear displacement (used while
/// intact, [`shear_strain`]), `state` and `cracked_shear` its state and frictional history,
/// `rate` 1/dt. `ENERGY` true adds its strain and what it dissipated or released in this step
/// to `energy` (see `energy.rs`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn pore_spring<const DASHPOT: bool, const ENERGY: bool>(
    geometry: &PairGeometry,
    rest_length: f64,
    strain: &ShearStrain,
    constants: &PoreConstants,
    rate: f64,
    state: &mut PoreState,
    cracked_shear: &mut f64,
    energy: &mut PairEnergy,
    previous: (f64, f64),
) -> PoreResponse {
    let r = geometry.distance;
    let stretch = rest_length - r;
    let elastic_normal = constants.normal_stiffness * stretch; // (2.5.1, 2.5.4)
    let normal_strain = 0.5 * elastic_normal * stretch;
    let mut broke = None;
    if *state == PoreState::Intact {
        let elastic_shear = constants.shear_stiffness * strain.s; // (2.5.5)
        let intact_strain = normal_strain + 0.5 * elastic_shear * strain.s;
        let (previous_strain, previous_s) = previous;
        let known = !previous_strain.is_nan();
        // the intact strain over the step, and its normal part at the step before (wanted only
        // when it cracks)
        let over_the_step = || {
            if known {
                let shear_before = 0.5 * constants.shear_stiffness * previous_s * previous_s;
                (
                    0.5 * (previous_strain + intact_strain),
                    previous_strain - shear_before,
                )
            } else {
                (intact_strain, normal_strain)
            }
        };
        let limit = if elastic_normal > 0.0 {
            constants.cohesion + constants.friction * elastic_normal // (2.4.5, 2.5.6)
        } else {
            constants.cohesion // (2.5.7)
        };
        if r >= constants.critical_strain * rest_length {
            broke = Some((BreakCause::Tension, elastic_normal, elastic_shear)); // (2.4.4)
            *state = PoreState::Cracked;
            *cracked_shear = 0.0;
            if ENERGY {
                energy.released += over_the_step().0;
            }
            // (cracked in tension: it holds nothing and its force at step n is none)
        } else if elastic_shear.abs() > limit {
            broke = Some((BreakCause::Shear, elastic_normal, elastic_shear));
            *state = PoreState::Cracked;
            // "the force acting tangentially on the pore-spring becomes tau_c" (2.4.2.2)
            let tau_c = limit.copysign(elastic_shear);
            *cracked_shear = tau_c;
            if ENERGY {
                let (over_the_step, normal_before) = over_the_step();
                let compressed = elastic_normal > 0.0;
                let after = if compressed { normal_strain } else { 0.0 }
                    + spring_energy(tau_c, half_compliance(constants.shear_stiffness));
                // the cracked spring's forces at step n, over the half step before it: its
                // normal spring (when compressed) and tau_c against the shear displacement
                let ds = if known { strain.s - previous_s } else { 0.0 };
                let normal_work = if compressed {
                    0.5 * (normal_before - normal_strain)
                } else {
                    0.0
                };
                let shear_work = -0.5 * tau_c * ds;
                energy.pore_strain += after;
                energy.released += over_the_step - after - normal_work - shear_work;
            }
            return PoreResponse {
                normal: elastic_normal.max(0.0),
                shear: tau_c,
                moment_shear: tau_c,
                broke,
            };
        } else {
            if ENERGY {
                energy.pore_strain += intact_strain;
                energy.pore_shear_strain = strain.s;
            }
            let (fn_, fs) = if DASHPOT {
                let fn_ = constants.normal_damping * geometry.approach * rate;
                let fs = constants.shear_damping * geometry.slip * rate;
                if ENERGY {
                    energy.dashpot(fn_, fs, geometry.approach, geometry.slip);
                }
                (fn_, fs)
            } else {
                (0.0, 0.0)
            };
            return PoreResponse {
                normal: elastic_normal + fn_,
                shear: elastic_shear * strain.on_centres + fs,
                moment_shear: elastic_shear * strain.on_moments + fs,
                broke,
            };
        }
    }
    // State 2: compression only, friction under compression (2.4.2).
    if elastic_normal <= 0.0 {
        if ENERGY && *cracked_shear != 0.0 && constants.shear_stiffness > 0.0 {
            // as an element contact that opens: its held strain and its last force's work over
            // the half step after it are lost
            let h = half_compliance(constants.shear_stiffness);
            energy.friction +=
                spring_energy(*cracked_shear, h) + 0.5 * *cracked_shear * geometry.slip;
        }
        *cracked_shear = 0.0;
        return PoreResponse {
            normal: 0.0,
            shear: 0.0,
            moment_shear: 0.0,
            broke,
        };
    }
    let mut elastic_shear = *cracked_shear + constants.shear_stiffness * geometry.slip;
    let limit = constants.friction * elastic_normal;
    let sliding = elastic_shear.abs() > limit;
    if sliding {
        if ENERGY {
            let h = half_compliance(constants.shear_stiffness);
            energy.friction += sliding_loss(*cracked_shear, elastic_shear, limit, h);
        }
        elastic_shear = limit.copysign(elastic_shear);
    }
    *cracked_shear = elastic_shear;
    if ENERGY {
        let h = half_compliance(constants.shear_stiffness);
        energy.pore_strain += normal_strain + spring_energy(elastic_shear, h);
    }
    let (normal, shear) = if DASHPOT {
        let shear_dashpot = if sliding {
            0.0
        } else {
            constants.shear_damping * geometry.slip * rate
        };
        let fn_ = constants.normal_damping * geometry.approach * rate;
        if ENERGY {
            energy.dashpot(fn_, shear_dashpot, geometry.approach, geometry.slip);
        }
        (elastic_normal + fn_, elastic_shear + shear_dashpot)
    } else {
        (elastic_normal, elastic_shear)
    };
    PoreResponse {
        normal,
        shear,
        moment_shear: shear,
        broke,
    }
}

/// The signed tangential offset c'_s of an intact pore spring (2.5.2, 2.5.3): the motion of i
/// relative to j across the current direction since the spring was set, plus
/// r_i*phi_i + r_j*phi_j measured from its value then. With `rest` the vector from i to j when
/// the spring was set and t the current tangent, the translational part is rest.t.
#[inline(always)]
pub fn shear_offset(geometry: &PairGeometry, rest_dx: f64, rest_dz: f64, rotation: f64) -> f64 {
    -rest_dx * geometry.nz + rest_dz * geometry.nx + rotation
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: PoreConstants = PoreConstants {
        normal_stiffness: 1e8,
        shear_stiffness: 1e8,
        normal_damping: 0.0,
        shear_damping: 0.0,
        critical_strain: 1.1,
        cohesion: 1e5,
        friction: 0.5,
        shear_law: PoreShear::Conservative,
    };

    fn at(distance: f64) -> PairGeometry {
        PairGeometry::new(distance, 0.0, 0.0, 0.0, 0.0)
    }

    /// One step of a spring of rest length 2 m under `P` at dt = 1e-4 s.
    fn step(g: &PairGeometry, offset: f64, s: &mut PoreState, h: &mut f64) -> PoreResponse {
        let strain = ShearStrain {
            s: offset,
            on_centres: 2.0 / g.distance,
            on_moments: 1.0,
        };
        let mut e = PairEnergy::default();
        pore_spring::<false, false>(g, 2.0, &strain, &P, 1e4, s, h, &mut e, (f64::NAN, f64::NAN))
    }

    #[test]
    fn intact_spring_pulls_in_tension_and_cracks_at_beta_l() {
        let (mut s, mut h) = (PoreState::Intact, 0.0);
        let r = step(&at(2.1), 0.0, &mut s, &mut h);
        assert!((r.normal + 1e7).abs() < 1e-3);
        assert!(r.broke.is_none());
        let r = step(&at(2.2), 0.0, &mut s, &mut h);
        assert_eq!(r.broke.map(|b| b.0), Some(BreakCause::Tension));
        assert_eq!((r.normal, s), (0.0, PoreState::Cracked));
    }

    #[test]
    fn shear_cracks_above_cohesion_plus_friction_and_becomes_tau_c() {
        let (mut s, mut h) = (PoreState::Intact, 0.0);
        // compression 1e8*0.01 = 1e6 N: limit 1e5 + 0.5e6 = 6e5 N; offset 7e-3 m gives 7e5 N.
        let r = step(&at(1.99), 7e-3, &mut s, &mut h);
        let (cause, fpn, fps) = r.broke.unwrap();
        assert_eq!(cause, BreakCause::Shear);
        assert!((fpn - 1e6).abs() < 1e-6 && (fps - 7e5).abs() < 1e-6);
        assert!((r.shear - 6e5).abs() < 1e-6);
        assert_eq!(
            r.moment_shear, r.shear,
            "cracked: friction acts alike on both"
        );
    }

    #[test]
    fn an_intact_spring_pushes_the_centres_by_l_over_r_and_turns_by_its_lever() {
        let (mut s, mut h) = (PoreState::Intact, 0.0);
        let r = step(&at(2.05), 1e-3, &mut s, &mut h);
        assert!((r.shear - 1e5 * 2.0 / 2.05).abs() < 1e-6);
        assert!((r.moment_shear - 1e5).abs() < 1e-6);
    }

    #[test]
    fn the_conservative_strain_is_minus_l_theta_and_ignores_a_rigid_rotation() {
        // a bond of L = 2 set along +x between discs of radii 0.5 and 0.7, turned by 0.5 rad
        let theta: f64 = 0.5;
        let g = PairGeometry::new(2.0 * theta.cos(), 2.0 * theta.sin(), 0.0, 0.0, 0.0);
        let turned = shear_strain(&g, 2.0, 0.0, 2.0, 0.0, 1.2, PoreShear::Conservative);
        assert!((turned.s + 2.0 * theta).abs() < 1e-15);
        // both discs turned with the bond: a rigid rotation, no strain
        let rigid = shear_strain(&g, 2.0, 0.0, 2.0, 1.2 * theta, 1.2, PoreShear::Conservative);
        assert!(rigid.s.abs() < 1e-15, "{}", rigid.s);
        let literal = shear_strain(&g, 2.0, 0.0, 2.0, 0.0, 1.2, PoreShear::PaperLiteral);
        assert!((literal.s + 2.0 * theta.sin()).abs() < 1e-15);
    }

    #[test]
    fn the_bond_turn_is_atan2_to_within_two_ulps() {
        let mut worst = 0.0f64;
        for k in 0..=20_000 {
            // turns from -0.9 to 0.9 rad (both sides of the reduction's reach, pi/4) at lengths
            // 1e-3..1e3
            let theta = -0.9 + 1.8 * k as f64 / 20_000.0;
            let length = 10f64.powf(-3.0 + 6.0 * (k % 7) as f64 / 6.0);
            let (y, x) = (length * theta.sin(), length * theta.cos());
            let exact = y.atan2(x);
            let ulp = (exact.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
            worst = worst.max((bond_turn(y, x) - exact).abs() / ulp);
        }
        assert!(worst <= 2.0, "worst difference {worst} ulp");
        assert_eq!(bond_turn(0.0, 1.0), 0.0);
        assert_eq!(bond_turn(1.0, -1.0), 1.0f64.atan2(-1.0));
        assert!(bond_turn(f64::NAN, 1.0).is_nan());
    }

    #[test]
    fn cracked_spring_carries_compression_but_never_tension() {
        let (mut s, mut h) = (PoreState::Cracked, 0.0);
        let r = step(&at(1.9), 0.0, &mut s, &mut h);
        assert!((r.normal - 1e7).abs() < 1e-6);
        let r = step(&at(2.05), 0.0, &mut s, &mut h);
        assert_eq!((r.normal, r.shear), (0.0, 0.0));
    }
}

//! Four pore-spring pairs at once, in [`F4`] lanes: the step that nearly every pair of a
//! bonded model takes (its pore spring intact and holding, its element contact open, sticking or
//! sliding), written as the scalar laws (`contact_law::element_contact`,
//! `pore_law::shear_strain`, `pore_law::pore_spring`) write it, expression by expression, so
//! that each lane gets the scalar code's bits. A group in which any pair would do something
//! else (crack, sit on another pair's centre, ...) gets
//! `None` and the caller runs the scalar code on it; nothing is written here.
//!
//! `tests/determinism.rs` compares a cracking model run with these lanes against the scalar
//! code alone, every bit of the state and the ledger.

use super::contact_lanes::{Energy4, Side, by_pair, element_contact, geometry};
use super::lanes::{Avx, F4, M4};
use super::ledger_lanes::BondCarries;
use super::material::PoreShear;
use super::packing::{BondRest, PairInputs};
use super::pore_law::{EIGHTHS, PoreConstants, PoreState, SERIES, bond_turn};
use super::strength::StrengthScale;

/// What four pairs' step computed, `[l]` for pair l: to be written by the caller.
pub struct Four {
    /// [FX_i, FZ_i, M_i, M_j] (see `PairGeometry::resultants_split`).
    pub resultants: [[f64; 4]; 4],
    /// The element contacts' shear histories f_es after the step.
    pub contact_shear: [f64; 4],
    /// The pairs' shares of the ledger (`ENERGY` only).
    pub(super) energy: Energy4,
    /// The carries the next step reads (`ENERGY` only): dashpot forces (x, z, shear), strain,
    /// shear strain (see [`BondCarries`]).
    pub(super) carry: [F4; 5],
    /// The carried dashpots' work over the half step after the last (read when carried).
    pub(super) dashpot_after_last: F4,
}

/// The common step of pairs `bonds` (four), whose pore springs are in `state`, contacts' shear
/// histories in `contact_shear`, carries in `carry` and strengths in `strength` (none: their
/// division's), or `None` when the scalar code must take it (see the module's doc). `close` as
/// in `pair_pass::bond_pass`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn four_bonds<
    const FRICTION: bool,
    const CONTACT_DASHPOT: bool,
    const PORE_DASHPOT: bool,
    const ROT: bool,
    const ENERGY: bool,
>(
    avx: Avx,
    input: &PairInputs,
    bonds: &[BondRest],
    state: &[PoreState],
    contact_shear: &[f64],
    carry: &BondCarries,
    strength: &[StrengthScale],
    close: bool,
) -> Option<Four> {
    let kin = input.kinematics;
    let division = kin[bonds[0].i as usize].division;
    let same = bonds[1..4]
        .iter()
        .all(|b| kin[b.i as usize].division == division);
    let intact = state[..4].iter().all(|s| *s == PoreState::Intact);
    let d = division as usize;
    let pore = &input.pore_table[d];
    if !(same && intact && pore.shear_law == PoreShear::Conservative) {
        return None;
    }
    let contact = &input.contact_table[d * input.divisions + d];
    let zero = avx.splat(0.0);
    let a = Side::gather(avx, kin, std::array::from_fn(|l| bonds[l].i));
    let b = Side::gather(avx, kin, std::array::from_fn(|l| bonds[l].j));
    let [length, rest_dx, rest_dz, rest_rotation] =
        avx.bond_rest(std::array::from_fn(|l| &bonds[l]));
    let (g, mut ok) = geometry::<ROT>(avx, &a, &b);
    let radii = a.radius + b.radius;
    ok = ok & radii.gt(zero);
    let rate = avx.splat(input.rate);
    let mut e = Energy4::zero(avx);
    let (contact_normal, contact_shear, history) =
        element_contact::<FRICTION, CONTACT_DASHPOT, ENERGY>(
            avx,
            contact,
            [
                radii - g.distance,
                g.approach,
                g.slip,
                rate,
                avx.lanes(|l| contact_shear[l]),
            ],
            &mut e,
        );
    // pore_law::shear_strain, conservative
    let rotation = if ROT {
        a.r_phi + b.r_phi - rest_rotation
    } else {
        zero
    };
    let cross = rest_dx * g.nz - rest_dz * g.nx;
    let dot = rest_dx * g.nx + rest_dz * g.nz;
    let theta = turn(avx, cross, dot);
    let lever = length / radii;
    let s = -length * theta + lever * rotation;
    let on_centres = length * g.inverse_distance;
    // pore_law::pore_spring, intact and holding
    let (normal, shear, moment_shear) = intact_pore::<PORE_DASHPOT, ENERGY>(
        avx,
        &strength_of(avx, pore, strength),
        [
            length, g.distance, s, on_centres, lever, g.approach, g.slip, rate,
        ],
        &mut e,
        &mut ok,
    );
    if !ok.all() {
        return None;
    }
    let normal = contact_normal + normal;
    let moment_shear = contact_shear + moment_shear;
    let shear = contact_shear + shear;
    let dashpot_after_last = if ENERGY && close {
        let d = &carry.dashpot;
        g.half_work(avx, [avx.load(&d.x), avx.load(&d.z), avx.load(&d.shear)])
    } else {
        zero
    };
    let [x, z, f_s] = g.dashpot_carry(&e);
    Some(Four {
        resultants: by_pair(g.resultants(normal, shear, moment_shear, &a, &b)),
        contact_shear: history.to_array(),
        energy: e,
        carry: [x, z, f_s, e.pore_strain, e.pore_shear_strain],
        dashpot_after_last,
    })
}

/// A division's pore constants in lanes, scaled by each spring's strength where the springs
/// have their own (`StrengthScale::apply`, the same operations).
#[inline(always)]
fn strength_of(avx: Avx, base: &PoreConstants, strength: &[StrengthScale]) -> Pore4 {
    let splat = Pore4 {
        normal_stiffness: avx.splat(base.normal_stiffness),
        shear_stiffness: avx.splat(base.shear_stiffness),
        normal_damping: avx.splat(base.normal_damping),
        shear_damping: avx.splat(base.shear_damping),
        critical_strain: avx.splat(base.critical_strain),
        cohesion: avx.splat(base.cohesion),
        friction: avx.splat(base.friction),
    };
    if strength.is_empty() {
        return splat;
    }
    let scale = |f: fn(&StrengthScale) -> f64| avx.lanes(|l| f(&strength[l]));
    let one = avx.splat(1.0);
    Pore4 {
        cohesion: splat.cohesion * scale(|s| s.cohesion),
        friction: splat.friction * scale(|s| s.friction),
        critical_strain: one + scale(|s| s.strain) * (splat.critical_strain - one),
        ..splat
    }
}

/// [`PoreConstants`] of four springs.
struct Pore4 {
    normal_stiffness: F4,
    shear_stiffness: F4,
    normal_damping: F4,
    shear_damping: F4,
    critical_strain: F4,
    cohesion: F4,
    friction: F4,
}

/// The intact pore spring's step in lanes when it holds, from [L, R, s, on_centres,
/// on_moments, approach, slip, rate]: (normal, shear on the centres, shear for the moments). A
/// spring that would crack clears `ok`.
#[inline(always)]
fn intact_pore<const DASHPOT: bool, const ENERGY: bool>(
    avx: Avx,
    p: &Pore4,
    [
        length,
        distance,
        s,
        on_centres,
        on_moments,
        approach,
        slip,
        rate,
    ]: [F4; 8],
    e: &mut Energy4,
    ok: &mut M4,
) -> (F4, F4, F4) {
    let (zero, half) = (avx.splat(0.0), avx.splat(0.5));
    let stretch = length - distance;
    let elastic_normal = p.normal_stiffness * stretch;
    let normal_strain = half * elastic_normal * stretch;
    let elastic_shear = p.shear_stiffness * s;
    let intact_strain = normal_strain + half * elastic_shear * s;
    let cohesion = p.cohesion;
    let limit = elastic_normal
        .gt(zero)
        .select(cohesion + p.friction * elastic_normal, cohesion);
    let tension = distance.ge(p.critical_strain * length);
    *ok = *ok & !tension & !elastic_shear.abs().gt(limit);
    if ENERGY {
        e.pore_strain = e.pore_strain + intact_strain;
        e.pore_shear_strain = s;
    }
    let (f_n, f_s) = if DASHPOT {
        let f_n = p.normal_damping * approach * rate;
        let f_s = p.shear_damping * slip * rate;
        if ENERGY {
            e.dashpot(avx, avx.mask(true), f_n, f_s, approach, slip);
        }
        (f_n, f_s)
    } else {
        (zero, zero)
    };
    (
        elastic_normal + f_n,
        elastic_shear * on_centres + f_s,
        elastic_shear * on_moments + f_s,
    )
}

/// `pore_law::bond_turn` in lanes, each lane with the scalar function's bits: its series where
/// every lane is within the series' reach (|cross| <= dot/16, bonds of a model at rest); its
/// nearest eighth and the series where every lane is within an eighth of a circle (bonds of a
/// model sheared as section 6 prepares it, turned by 0.25-0.33 rad), the lanes within reach
/// still by the series alone; otherwise each lane's scalar `bond_turn`.
#[inline(always)]
fn turn(avx: Avx, cross: F4, dot: F4) -> F4 {
    let ahead = dot.gt(avx.splat(0.0));
    let within = ahead & cross.abs().le(avx.splat(0.0625) * dot);
    if within.all() {
        return series(avx, cross / dot);
    }
    if !(ahead & cross.abs().le(dot)).all() {
        let (cross, dot) = (cross.to_array(), dot.to_array());
        return avx.lanes(|l| bond_turn(cross[l], dot[l]));
    }
    let t = cross / dot;
    let a = t.abs();
    let k = (a * avx.splat(8.0) + avx.splat(0.5)).trunc(); // the `as usize` of the scalar code
    let c = k * avx.splat(0.125);
    let u = (a - c) / (avx.splat(1.0) + a * c);
    let k = k.to_array();
    let nearest = avx.lanes(|l| EIGHTHS[(k[l] as usize).min(8)]);
    let s = series(avx, within.select(t, u));
    within.select(s, (nearest + s).copysign(t))
}

/// `pore_law::bond_turn`'s series in lanes.
#[inline(always)]
fn series(avx: Avx, u: F4) -> F4 {
    let w = u * u;
    let mut q = avx.splat(SERIES[7]);
    for &coefficient in SERIES[..7].iter().rev() {
        q = avx.splat(coefficient) + w * q;
    }
    u * q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of `turn` against the scalar `bond_turn`, bit for bit, over groups all within
    /// the series' reach, groups mixing such lanes with turns up to pi/4 either way (and the
    /// eighths' rounding boundaries), and groups with a lane past pi/4 or behind.
    #[test]
    fn the_turn_in_lanes_has_the_scalar_turns_bits_in_every_lane() {
        let Some(avx) = Avx::detect() else {
            return; // nothing to check on a processor without AVX2
        };
        let mut angles: Vec<f64> = (0..=400).map(|k| -0.8 + 0.004 * k as f64).collect();
        // where the nearest eighth changes, and the series' reach, a hair either side
        for k in 1..8 {
            let edge = ((k as f64 - 0.5) / 8.0).atan();
            angles.extend([edge, edge * (1.0 + 1e-15), edge * (1.0 - 1e-15), -edge]);
        }
        angles.extend([0.0625f64.atan(), -(0.0625f64.atan()), 0.0, -0.0]);
        angles.extend([1.0, -2.0, 3.0]); // past pi/4, behind
        let mut lanes_taken = [0usize; 3];
        for (g, group) in angles.windows(4).enumerate() {
            // lengths that vary by lane, so that cross and dot are not the unit circle's
            let (cross, dot): (Vec<f64>, Vec<f64>) = group
                .iter()
                .enumerate()
                .map(|(l, &a)| {
                    let r = 2.5 + 0.37 * ((g + l) % 5) as f64;
                    (r * a.sin(), r * a.cos())
                })
                .unzip();
            let got = turn(avx, avx.lanes(|l| cross[l]), avx.lanes(|l| dot[l])).to_array();
            for l in 0..4 {
                let want = bond_turn(cross[l], dot[l]);
                assert_eq!(
                    got[l].to_bits(),
                    want.to_bits(),
                    "lane {l} of {group:?}: {} against {want}",
                    got[l]
                );
            }
            let reach = |l: usize| dot[l] > 0.0 && cross[l].abs() <= 0.0625 * dot[l];
            let eighth = |l: usize| dot[l] > 0.0 && cross[l].abs() <= dot[l];
            lanes_taken[if (0..4).all(reach) {
                0
            } else if (0..4).all(eighth) {
                1
            } else {
                2
            }] += 1;
        }
        // every way through was taken
        assert!(lanes_taken.iter().all(|&n| n > 0), "{lanes_taken:?}");
    }
}

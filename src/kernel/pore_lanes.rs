//! The pore spring's law (`pore_law::shear_strain`, conservative, and `pore_law::pore_spring`)
//! for four pairs in [`F4`] lanes, written as the scalar law writes it, expression by
//! expression, so that each lane gets the scalar code's bits: the intact spring that holds
//! (state 1) and the cracked spring (state 2), open, sticking or sliding. A group with cracked
//! springs computes both laws and takes each lane's own; a group of intact springs only the
//! intact law, one of cracked springs only the cracked law. A spring that would crack in this
//! step sends its group to the scalar code (`bond_lanes.rs`).

use super::contact_lanes::{Energy4, Geometry4};
use super::energy::half_compliance;
use super::lanes::{Avx, F4, M4};
use super::pore_law::{EIGHTHS, PoreConstants, PoreState, SERIES, bond_turn};
use super::strength::StrengthScale;

/// Four pore springs' fixed data and state, in lanes.
pub(super) struct Bonds4<'a> {
    /// [L, rest dx, rest dz, rest rotation] (`packing::BondRest`).
    pub(super) rest: [F4; 4],
    /// Their states.
    pub(super) state: &'a [PoreState],
    /// Their cracked shear histories, N.
    pub(super) cracked_shear: &'a [f64],
    /// r_i + r_j, m.
    pub(super) radii: F4,
    /// r_i phi_i + r_j phi_j now (0 without rotation), m.
    pub(super) rotation: F4,
    /// 1/dt, 1/s.
    pub(super) rate: F4,
}

/// The pore springs of four pairs at `g`: (normal, shear on the centres, shear for the
/// moments) to add to their element contacts', and the cracked shear histories after the step
/// (`None` when all four are intact: nothing to write). Clears `ok` where an intact spring
/// would crack (the scalar code then takes the group, and nothing returned here is used), and
/// books the ledger in `e`.
#[inline(always)]
pub(super) fn pore_four<const ROT: bool, const DASHPOT: bool, const ENERGY: bool>(
    avx: Avx,
    p: &Pore4,
    bonds: Bonds4,
    g: &Geometry4,
    e: &mut Energy4,
    ok: &mut M4,
) -> (F4, F4, F4, Option<[f64; 4]>) {
    let zero = avx.splat(0.0);
    let length = bonds.rest[0];
    let stretch = length - g.distance;
    let elastic_normal = p.normal_stiffness * stretch;
    let normal_strain = avx.splat(0.5) * elastic_normal * stretch;
    let elastic = [elastic_normal, normal_strain];
    // a state is 1 (intact) or 2 (cracked): all four are intact where their bits' or is 1
    let states = bonds.state[..4].iter().fold(0, |or, s| or | *s as u8);
    if states == PoreState::Intact as u8 {
        // nearly every group: the intact law with its lanes' mask known, so that its selects
        // fold away
        let (normal, shear, moment_shear) =
            intact_law::<ROT, DASHPOT, ENERGY>(avx, p, avx.mask(true), &bonds, g, elastic, e, ok);
        return (normal, shear, moment_shear, None);
    }
    let cracked = avx.mask_of(|l| bonds.state[l] == PoreState::Cracked);
    // a group of cracked springs takes only the cracked law (the intact law's lanes would all
    // be left out)
    let (normal, shear, moment_shear) = if cracked.all() {
        (zero, zero, zero)
    } else {
        intact_law::<ROT, DASHPOT, ENERGY>(avx, p, !cracked, &bonds, g, elastic, e, ok)
    };
    let history = avx.lanes(|l| bonds.cracked_shear[l]);
    let (n, f_s, after) = cracked_pore::<DASHPOT, ENERGY>(
        avx,
        p,
        cracked,
        [
            elastic_normal,
            normal_strain,
            g.approach,
            g.slip,
            bonds.rate,
            history,
        ],
        e,
    );
    (
        cracked.select(n, normal),
        cracked.select(f_s, shear),
        cracked.select(f_s, moment_shear),
        Some(cracked.select(after, history).to_array()),
    )
}

/// `pore_law::shear_strain` (conservative) and [`intact_pore`] in the lanes of `intact`, from
/// the springs' elastic normal force k_pn (L - R) and its strain.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn intact_law<const ROT: bool, const DASHPOT: bool, const ENERGY: bool>(
    avx: Avx,
    p: &Pore4,
    intact: M4,
    bonds: &Bonds4,
    g: &Geometry4,
    [elastic_normal, normal_strain]: [F4; 2],
    e: &mut Energy4,
    ok: &mut M4,
) -> (F4, F4, F4) {
    let zero = avx.splat(0.0);
    let [length, rest_dx, rest_dz, rest_rotation] = bonds.rest;
    let rotation = if ROT {
        bonds.rotation - rest_rotation
    } else {
        zero
    };
    let cross = rest_dx * g.nz - rest_dz * g.nx;
    let dot = rest_dx * g.nx + rest_dz * g.nz;
    // a cracked lane's turn is not wanted: a turn of none keeps the group on the series
    let theta = turn(
        avx,
        intact.select(cross, zero),
        intact.select(dot, avx.splat(1.0)),
    );
    let lever = length / bonds.radii;
    let s = -length * theta + lever * rotation;
    let on_centres = length * g.inverse_distance;
    intact_pore::<DASHPOT, ENERGY>(
        avx,
        p,
        intact,
        [
            length,
            g.distance,
            elastic_normal,
            normal_strain,
            s,
            on_centres,
            lever,
            g.approach,
            g.slip,
            bonds.rate,
        ],
        e,
        ok,
    )
}

/// A division's pore constants in lanes, scaled by each spring's strength where the springs
/// have their own (`StrengthScale::apply`, the same operations).
#[inline(always)]
pub(super) fn strength_of(avx: Avx, base: &PoreConstants, strength: &[StrengthScale]) -> Pore4 {
    let splat = Pore4 {
        shear_stiffness_scalar: base.shear_stiffness,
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
pub(super) struct Pore4 {
    /// k_ps of the division (the springs' strengths leave it as it is).
    shear_stiffness_scalar: f64,
    normal_stiffness: F4,
    shear_stiffness: F4,
    normal_damping: F4,
    shear_damping: F4,
    critical_strain: F4,
    cohesion: F4,
    friction: F4,
}

/// The intact pore spring's step in the lanes of `intact` when it holds, from [L, R, its
/// elastic normal force k_pn (L - R) and strain, s, on_centres, on_moments, approach, slip,
/// rate]: (normal, shear on the centres, shear for the moments), to be taken in those lanes. A
/// spring that would crack clears `ok`; the ledger is booked in those lanes only.
#[inline(always)]
fn intact_pore<const DASHPOT: bool, const ENERGY: bool>(
    avx: Avx,
    p: &Pore4,
    intact: M4,
    [
        length,
        distance,
        elastic_normal,
        normal_strain,
        s,
        on_centres,
        on_moments,
        approach,
        slip,
        rate,
    ]: [F4; 10],
    e: &mut Energy4,
    ok: &mut M4,
) -> (F4, F4, F4) {
    let (zero, half) = (avx.splat(0.0), avx.splat(0.5));
    let elastic_shear = p.shear_stiffness * s;
    let intact_strain = normal_strain + half * elastic_shear * s;
    let cohesion = p.cohesion;
    let limit = elastic_normal
        .gt(zero)
        .select(cohesion + p.friction * elastic_normal, cohesion);
    let tension = distance.ge(p.critical_strain * length);
    *ok = *ok & !(intact & (tension | elastic_shear.abs().gt(limit)));
    if ENERGY {
        e.pore_strain = intact.select(e.pore_strain + intact_strain, e.pore_strain);
        e.pore_shear_strain = intact.select(s, e.pore_shear_strain);
    }
    let (f_n, f_s) = if DASHPOT {
        let f_n = p.normal_damping * approach * rate;
        let f_s = p.shear_damping * slip * rate;
        if ENERGY {
            e.dashpot(avx, intact, f_n, f_s, approach, slip);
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

/// The cracked pore spring's step (state 2, 2.4.2) in the lanes of `cracked`, from [its
/// elastic normal force k_pn (L - R) and strain, approach, slip, rate, shear history]:
/// (normal, shear, shear history after the step), to be taken in those lanes. Open (no
/// compression) it carries nothing and loses its held shear; compressed, its shear is
/// incremental and capped at mu*f_pn, the shear dashpot dropped while it slides, as
/// `pore_law::pore_spring` writes it. The ledger is booked in those lanes only.
#[inline(always)]
fn cracked_pore<const DASHPOT: bool, const ENERGY: bool>(
    avx: Avx,
    p: &Pore4,
    cracked: M4,
    [elastic_normal, normal_strain, approach, slip, rate, history]: [F4; 6],
    e: &mut Energy4,
) -> (F4, F4, F4) {
    let (zero, half) = (avx.splat(0.0), avx.splat(0.5));
    // `elastic_normal <= 0.0` of the scalar law (a NaN force takes the compressed branch)
    let open = elastic_normal.le(zero);
    let compressed = cracked & !open;
    // energy::half_compliance, once for the four (the springs' strengths leave k_ps as it is)
    let h = avx.splat(half_compliance(p.shear_stiffness_scalar));
    if ENERGY && p.shear_stiffness_scalar > 0.0 {
        // as an element contact that opens: its held strain and its last force's half-step work
        let lost = history * history * h + half * history * slip;
        let on = cracked & open & history.ne(zero);
        e.friction = on.select(e.friction + lost, e.friction);
    }
    let trial = history + p.shear_stiffness * slip;
    let limit = p.friction * elastic_normal;
    let sliding = trial.abs().gt(limit);
    let cap = limit.copysign(trial);
    if ENERGY {
        // energy::sliding_loss
        let lost = (history + cap) * (trial - cap) * h;
        e.friction = (compressed & sliding).select(e.friction + lost, e.friction);
    }
    let elastic_shear = sliding.select(cap, trial);
    if ENERGY {
        // energy::spring_energy
        let strain = normal_strain + elastic_shear * elastic_shear * h;
        e.pore_strain = compressed.select(e.pore_strain + strain, e.pore_strain);
    }
    let (normal, shear) = if DASHPOT {
        let f_s = sliding.select(zero, p.shear_damping * slip * rate);
        let f_n = p.normal_damping * approach * rate;
        if ENERGY {
            e.dashpot(avx, compressed, f_n, f_s, approach, slip);
        }
        (elastic_normal + f_n, elastic_shear + f_s)
    } else {
        (elastic_normal, elastic_shear)
    };
    (
        compressed.select(normal, zero),
        compressed.select(shear, zero),
        compressed.select(elastic_shear, zero),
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

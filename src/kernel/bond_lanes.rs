//! Four pore-spring pairs at once, in [`F4`] lanes: the step that nearly every pair of a
//! bonded model takes (its pore spring intact and holding, or cracked and open, sticking or
//! sliding; its element contact open, sticking or sliding), written as the scalar laws
//! (`contact_law::element_contact`, `pore_law::shear_strain`, `pore_law::pore_spring`) write
//! it, expression by expression, so that each lane gets the scalar code's bits; the pore
//! spring's law in lanes is `pore_lanes.rs`. A group in which any pair would do something else
//! (crack, sit on another pair's centre, ...) gets `None` and the caller runs the scalar code
//! on it; nothing is written here.
//!
//! `tests/determinism.rs` compares a cracking model run with these lanes against the scalar
//! code alone, every bit of the state and the ledger.

use super::contact_lanes::{Energy4, Side, element_contact, geometry};
use super::lanes::{Avx, F4};
use super::ledger_lanes::BondCarries;
use super::material::PoreShear;
use super::packing::{BondRest, PairInputs};
use super::pore_lanes::{Bonds4, pore_four, strength_of};
use super::pore_law::PoreState;
use super::strength::StrengthScale;

/// What four pairs' step computed, `[l]` for pair l: to be written by the caller.
pub struct Four {
    /// [FX_i, FZ_i, M_i, M_j] (see `PairGeometry::resultants_split`).
    pub resultants: [[f64; 4]; 4],
    /// The element contacts' shear histories f_es after the step.
    pub contact_shear: [f64; 4],
    /// The cracked pore springs' shear histories after the step, the intact ones' as they
    /// were; `None` when all four are intact (nothing to write).
    pub cracked_shear: Option<[f64; 4]>,
    /// The pairs' shares of the ledger (`ENERGY` only).
    pub(super) energy: Energy4,
    /// The carries the next step reads (`ENERGY` only): dashpot forces (x, z, shear), strain,
    /// shear strain (see [`BondCarries`]).
    pub(super) carry: [F4; 5],
    /// The carried dashpots' work over the half step after the last (read when carried).
    pub(super) dashpot_after_last: F4,
}

/// The common step of pairs `bonds` (four), whose pore springs are in `state` with cracked
/// shear histories in `cracked_shear`, contacts' shear histories in `contact_shear`, carries in
/// `carry` and strengths in `strength` (none: their division's), or `None` when the scalar
/// code must take it (see the module's doc). `close` as in `pair_pass::bond_pass`.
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
    cracked_shear: &[f64],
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
    let d = division as usize;
    let pore = &input.pore_table[d];
    if !(same && pore.shear_law == PoreShear::Conservative) {
        return None;
    }
    let contact = &input.contact_table[d * input.divisions + d];
    let zero = avx.splat(0.0);
    let a = Side::gather(avx, kin, std::array::from_fn(|l| bonds[l].i));
    let b = Side::gather(avx, kin, std::array::from_fn(|l| bonds[l].j));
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
    let (pore_normal, pore_shear, pore_moment_shear, cracked_shear) =
        pore_four::<ROT, PORE_DASHPOT, ENERGY>(
            avx,
            &strength_of(avx, pore, strength),
            Bonds4 {
                rest: avx.bond_rest(std::array::from_fn(|l| &bonds[l])),
                state,
                cracked_shear,
                radii,
                rotation: if ROT { a.r_phi + b.r_phi } else { zero },
                rate,
            },
            &g,
            &mut e,
            &mut ok,
        );
    if !ok.all() {
        return None;
    }
    let normal = contact_normal + pore_normal;
    let moment_shear = contact_shear + pore_moment_shear;
    let shear = contact_shear + pore_shear;
    let dashpot_after_last = if ENERGY && close {
        let d = &carry.dashpot;
        g.half_work(avx, [avx.load(&d.x), avx.load(&d.z), avx.load(&d.shear)])
    } else {
        zero
    };
    let [x, z, f_s] = g.dashpot_carry(&e);
    Some(Four {
        resultants: avx.by_pair(g.resultants(normal, shear, moment_shear, &a, &b)),
        contact_shear: history.to_array(),
        cracked_shear,
        energy: e,
        carry: [x, z, f_s, e.pore_strain, e.pore_shear_strain],
        dashpot_after_last,
    })
}

//! The pair pass: every pore-spring pair and every contact candidate evaluated once, in
//! parallel, each writing its own slot of the pair-force buffer. Nothing is summed here, so the
//! pass is deterministic for any thread count; `element_pass.rs` sums each element's slots in a
//! fixed order.
//!
//! Each pass is specialised at compile time on the per-pair effects (friction, contact
//! dashpots, pore springs, pore dashpots, rotation): a disabled effect is not in the loop that
//! runs. [`dispatch!`] picks the specialisation once per step.

use rayon::prelude::*;

use super::contact_law::{PairGeometry, element_contact};
use super::energy::{BLOCK, BondCarry, DashpotCarry, PairEnergy, PairSums};
use super::isa::Isa;
use super::material::ContactConstants;
use super::neighbours::ContactList;
use super::packing::{BondRest, Kinematics};
use super::pore_law::{PoreConstants, pore_spring, shear_strain};
use super::pore_springs::PoreSpringSet;
use super::tasks::{MIN_PAIRS_PER_TASK, chunk_len};

/// Calls `f::<b1, b2, ...>(args)` with the runtime booleans turned into const generics.
macro_rules! dispatch {
    ($f:ident [$($done:tt)*]; []; $args:tt) => { $f::<$($done)*> $args };
    ($f:ident [$($done:tt)*]; [$head:expr $(, $rest:expr)*]; $args:tt) => {
        if $head {
            dispatch!($f [$($done)* true,]; [$($rest),*]; $args)
        } else {
            dispatch!($f [$($done)* false,]; [$($rest),*]; $args)
        }
    };
}
pub(crate) use dispatch;

/// What the pair passes read.
pub struct PairInputs<'a> {
    /// Element state at time t, with the last step's increments, packed.
    pub kinematics: &'a [Kinematics],
    /// Contact constants for each (division a, division b): index a*divisions + b.
    pub contact_table: &'a [ContactConstants],
    /// Pore constants of each division.
    pub pore_table: &'a [PoreConstants],
    /// Number of divisions.
    pub divisions: usize,
    /// 1/dt, s^-1.
    pub rate: f64,
    /// The step being computed (for break records).
    pub step: u64,
    /// The ledger's carries that this step's passes read (see [`Carried`]).
    pub carried: Carried,
    /// The instruction set of the inner loops (the same bits with any).
    pub isa: Isa,
}

/// Which of the ledger's carries (`energy.rs`) hold the step before, for this step's passes
/// to read: the pore springs' dashpots and strains, the contacts' dashpots. All false on the
/// ledger's first step, and for a list that changed since (the carries of a changed list are
/// closed before it changes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Carried {
    /// The bond carries' dashpot forces.
    pub bond_dashpots: bool,
    /// The bond carries' strains.
    pub bond_strains: bool,
    /// The contact carries.
    pub contact_dashpots: bool,
}

/// Adds a finished pair's share to its block's sum, and stores the sum at the block's end
/// (`local` counts the pairs of a chunk, which starts on a block boundary; `n` is its length).
#[inline(always)]
fn add_to_block(
    block: &mut PairSums,
    e: &PairEnergy,
    sums: &mut [PairSums],
    local: usize,
    n: usize,
) {
    block.add(e);
    if (local + 1).is_multiple_of(BLOCK) || local + 1 == n {
        sums[local / BLOCK] = std::mem::take(block);
    }
}

/// Writes a pair's resultants [FX_i, FZ_i, M_i, M_j] as its two half-slots: [FX, FZ, M] on i
/// and on j (Newton's third law: the force on j is exactly the negated force on i).
#[inline(always)]
fn write_halves(out: &mut [[f64; 3]], r: [f64; 4]) {
    out[0] = [r[0], r[1], r[2]];
    out[1] = [-r[0], -r[1], r[3]];
}

#[inline(always)]
fn geometry<const ROT: bool>(a: &Kinematics, b: &Kinematics) -> PairGeometry {
    let rotation = if ROT { a.r_dphi + b.r_dphi } else { 0.0 };
    PairGeometry::new(b.x - a.x, b.z - a.z, a.dx - b.dx, a.dz - b.dz, rotation)
}

/// Pore-spring pairs: the element contact of the bonded pair and its pore spring from one
/// geometry. Writes the half-slots `out[2k]` (on i) and `out[2k + 1]` (on j) and returns the
/// number of pore springs that cracked in this step. `ENERGY` true adds the pairs' shares of
/// the ledger into `sums` (one per [`BLOCK`] of pairs) and keeps in `carry` what the next step
/// needs of each.
#[allow(clippy::too_many_arguments)]
pub fn bond_pass<
    const FRICTION: bool,
    const CONTACT_DASHPOT: bool,
    const PORE: bool,
    const PORE_DASHPOT: bool,
    const ROT: bool,
    const ENERGY: bool,
>(
    input: &PairInputs,
    rest: &[BondRest],
    pores: &mut PoreSpringSet,
    out: &mut [[f64; 3]],
    carry: &mut [BondCarry],
    sums: &mut [PairSums],
) -> u32 {
    let PoreSpringSet {
        state,
        cause,
        broken_at_step,
        break_normal_force,
        break_shear_force,
        cracked_shear_force,
        contact_shear_force,
        strength,
        ..
    } = pores;
    let strength: &[_] = strength;
    let kin = input.kinematics;
    let dashpots = CONTACT_DASHPOT || PORE_DASHPOT;
    let close = ENERGY && dashpots && input.carried.bond_dashpots;
    let known = ENERGY && input.carried.bond_strains;
    let c = chunk_len(rest.len(), MIN_PAIRS_PER_TASK);
    (
        rest.par_chunks(c),
        state.par_chunks_mut(c),
        cause.par_chunks_mut(c),
        broken_at_step.par_chunks_mut(c),
        break_normal_force.par_chunks_mut(c),
        break_shear_force.par_chunks_mut(c),
        cracked_shear_force.par_chunks_mut(c),
        contact_shear_force.par_chunks_mut(c),
        out.par_chunks_mut(2 * c),
        carry.par_chunks_mut(c),
        sums.par_chunks_mut(c / BLOCK),
    )
        .into_par_iter()
        .enumerate()
        .map(
            |(
                chunk,
                (
                    rest,
                    state,
                    cause,
                    at,
                    break_normal,
                    break_shear,
                    cracked,
                    contact_shear,
                    out,
                    carry,
                    sums,
                ),
            )| {
                input.isa.run(
                    #[inline(always)]
                    || {
                        let mut broke = 0;
                        let mut block = PairSums::default();
                        let n = rest.len();
                        let rows = rest
                            .iter()
                            .zip(state.iter_mut())
                            .zip(cracked.iter_mut())
                            .zip(contact_shear.iter_mut())
                            .zip(out.chunks_exact_mut(2))
                            .zip(carry.iter_mut())
                            .enumerate();
                        for (local, (((((bond, state), cracked), contact_shear), out), carry)) in
                            rows
                        {
                            let (a, b) = (&kin[bond.i as usize], &kin[bond.j as usize]);
                            let g = geometry::<ROT>(a, b);
                            let division = a.division as usize;
                            let contact =
                                &input.contact_table[division * input.divisions + division];
                            let mut energy = PairEnergy::default();
                            if close {
                                // the half step after the last one, over the increments just taken
                                let turn = if ROT { a.r_dphi + b.r_dphi } else { 0.0 };
                                block.dashpot_after_last +=
                                    carry.dashpot.half_work(a.dx - b.dx, a.dz - b.dz, turn);
                            }
                            // a pore spring's strain at the step before (for the energy a crack releases)
                            let previous = if known {
                                (carry.strain, carry.shear_strain)
                            } else {
                                (f64::NAN, f64::NAN)
                            };
                            let (mut normal, mut shear) =
                                element_contact::<FRICTION, CONTACT_DASHPOT, ENERGY>(
                                    &g,
                                    a.radius + b.radius - g.distance,
                                    contact,
                                    input.rate,
                                    contact_shear,
                                    &mut energy,
                                );
                            let mut moment_shear = shear;
                            if PORE {
                                let rotation = if ROT {
                                    a.r_phi + b.r_phi - bond.rotation
                                } else {
                                    0.0
                                };
                                let base = &input.pore_table[division];
                                let scaled;
                                let constants = if strength.is_empty() {
                                    base
                                } else {
                                    scaled = strength[chunk * c + local].apply(base);
                                    &scaled
                                };
                                let radii = a.radius + b.radius;
                                let strain = shear_strain(
                                    &g,
                                    bond.dx,
                                    bond.dz,
                                    bond.length,
                                    rotation,
                                    radii,
                                    constants.shear_law,
                                );
                                let response = pore_spring::<PORE_DASHPOT, ENERGY>(
                                    &g,
                                    bond.length,
                                    &strain,
                                    constants,
                                    input.rate,
                                    state,
                                    cracked,
                                    &mut energy,
                                    previous,
                                );
                                normal += response.normal;
                                shear += response.shear;
                                moment_shear += response.moment_shear;
                                if let Some((why, fpn, fps)) = response.broke {
                                    cause[local] = Some(why);
                                    at[local] = input.step;
                                    break_normal[local] = fpn;
                                    break_shear[local] = fps;
                                    broke += 1;
                                }
                            }
                            if ENERGY {
                                if dashpots {
                                    carry.dashpot = energy.dashpot_carry(g.nx, g.nz);
                                }
                                if PORE {
                                    carry.strain = energy.pore_strain;
                                    carry.shear_strain = energy.pore_shear_strain;
                                }
                                add_to_block(&mut block, &energy, sums, local, n);
                            }
                            let r =
                                g.resultants_split(normal, shear, moment_shear, a.radius, b.radius);
                            write_halves(out, r);
                        }
                        broke
                    },
                )
            },
        )
        .sum()
}

/// Contact candidates without a pore spring. Writes the half-slots `out[2c]`, `out[2c + 1]`;
/// `ENERGY` as for [`bond_pass`].
pub fn contact_pass<
    const FRICTION: bool,
    const CONTACT_DASHPOT: bool,
    const ROT: bool,
    const ENERGY: bool,
>(
    input: &PairInputs,
    contacts: &mut ContactList,
    out: &mut [[f64; 3]],
    carry: &mut [DashpotCarry],
    sums: &mut [PairSums],
) {
    let ContactList {
        i: ci,
        j: cj,
        shear_force,
    } = contacts;
    let kin = input.kinematics;
    let close = ENERGY && CONTACT_DASHPOT && input.carried.contact_dashpots;
    let c = chunk_len(ci.len(), MIN_PAIRS_PER_TASK);
    (
        ci.par_chunks(c),
        cj.par_chunks(c),
        shear_force.par_chunks_mut(c),
        out.par_chunks_mut(2 * c),
        carry.par_chunks_mut(c),
        sums.par_chunks_mut(c / BLOCK),
    )
        .into_par_iter()
        .for_each(|(ci, cj, history, out, carry, sums)| {
            input.isa.run(
                #[inline(always)]
                || {
                    let mut block = PairSums::default();
                    let n = ci.len();
                    let rows = ci
                        .iter()
                        .zip(cj)
                        .zip(history.iter_mut())
                        .zip(out.chunks_exact_mut(2))
                        .zip(carry.iter_mut())
                        .enumerate();
                    for (local, ((((&i, &j), history), out), carry)) in rows {
                        let (a, b) = (&kin[i as usize], &kin[j as usize]);
                        let g = geometry::<ROT>(a, b);
                        let table = a.division as usize * input.divisions + b.division as usize;
                        let mut energy = PairEnergy::default();
                        if close {
                            let turn = if ROT { a.r_dphi + b.r_dphi } else { 0.0 };
                            block.dashpot_after_last +=
                                carry.half_work(a.dx - b.dx, a.dz - b.dz, turn);
                        }
                        let (normal, shear) = element_contact::<FRICTION, CONTACT_DASHPOT, ENERGY>(
                            &g,
                            a.radius + b.radius - g.distance,
                            &input.contact_table[table],
                            input.rate,
                            history,
                            &mut energy,
                        );
                        if ENERGY {
                            if CONTACT_DASHPOT {
                                *carry = energy.dashpot_carry(g.nx, g.nz);
                            }
                            add_to_block(&mut block, &energy, sums, local, n);
                        }
                        write_halves(out, g.resultants(normal, shear, a.radius, b.radius));
                    }
                },
            )
        });
}

//! The bond pass: every pore-spring pair evaluated once, in parallel, its element contact and
//! its pore spring from one geometry, each pair writing its own slot of the pair-force buffer
//! (see `pair_pass.rs` for what the pair passes share). Where the processor has AVX2 the pairs
//! go four at a time through `bond_lanes.rs`, with the same bits.

use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::bond_lanes::four_bonds;
use super::contact_law::element_contact;
use super::energy::{BLOCK, PairEnergy, PairSums};
use super::gather::PairSlot;
use super::isa::Isa;
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx;
use super::ledger_lanes::{BlockSums, BondCarries, BondFlags};
use super::packing::{BondRest, PairInputs};
use super::pair_pass::geometry;
use super::pore_law::{BreakCause, PoreState, pore_spring, shear_strain};
use super::pore_springs::PoreSpringSet;
use super::strength::StrengthScale;
use super::tasks::{MIN_PAIRS_PER_TASK, chunk_len};

/// Pore-spring pairs: the element contact of the bonded pair and its pore spring from one
/// geometry. Writes the slots `out[k]` ([`PairSlot`]) and returns the number of pore springs
/// that cracked in this step and the number of pairs computed in lanes. `ENERGY` true adds the
/// pairs' shares of the ledger into `sums` (one per [`BLOCK`] of pairs) and keeps in `carry`
/// what the next step needs of each.
///
/// With [`Isa::Avx2`] the pairs go four at a time through `bond_lanes.rs` (the same bits),
/// and a group that needs more than the common step goes through the scalar code, as every
/// pair does with [`Isa::Baseline`].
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
    out: &mut [PairSlot],
    carry: &mut [BondCarries],
    sums: &mut [PairSums],
) -> (u32, u32) {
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
    let flags = BondFlags {
        dashpots: CONTACT_DASHPOT || PORE_DASHPOT,
        close: ENERGY && (CONTACT_DASHPOT || PORE_DASHPOT) && input.carried.bond_dashpots,
        known: ENERGY && input.carried.bond_strains,
    };
    // four pairs at a time where the processor has AVX2
    #[cfg(target_arch = "x86_64")]
    let lanes = (PORE && input.isa == Isa::Avx2).then(Avx::detect).flatten();
    let c = chunk_len(rest.len(), MIN_PAIRS_PER_TASK, input.threads);
    (
        rest.par_chunks(c),
        state.par_chunks_mut(c),
        cause.par_chunks_mut(c),
        broken_at_step.par_chunks_mut(c),
        break_normal_force.par_chunks_mut(c),
        break_shear_force.par_chunks_mut(c),
        cracked_shear_force.par_chunks_mut(c),
        contact_shear_force.par_chunks_mut(c),
        out.par_chunks_mut(c),
        carry.par_chunks_mut(c / 4),
        sums.par_chunks_mut(c / BLOCK),
    )
        .into_par_iter()
        .enumerate()
        .map(
            |(
                chunk,
                (rest, state, cause, at, normal, shear, cracked, contact_shear, out, carry, sums),
            )| {
                let n = rest.len();
                let strength = if strength.is_empty() {
                    &[][..]
                } else {
                    &strength[chunk * c..chunk * c + n]
                };
                let mut pairs = BondChunk {
                    rest,
                    state: &mut state[..n],
                    cause: &mut cause[..n],
                    at: &mut at[..n],
                    break_normal: &mut normal[..n],
                    break_shear: &mut shear[..n],
                    cracked: &mut cracked[..n],
                    contact_shear: &mut contact_shear[..n],
                    out: &mut out[..n],
                    carry: &mut carry[..n.div_ceil(4)],
                    sums: BlockSums::new(sums, n),
                    strength,
                };
                input.isa.run(
                    #[inline(always)]
                    || {
                        pairs.run::<FRICTION, CONTACT_DASHPOT, PORE, PORE_DASHPOT, ROT, ENERGY>(
                            input,
                            flags,
                            #[cfg(target_arch = "x86_64")]
                            lanes,
                        )
                    },
                )
            },
        )
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
}

/// One rayon task's pore-spring pairs: every slice has the chunk's length (`carry` a group
/// per four, `strength` it or none), so that indexing by a pair of the chunk
/// needs no further check.
struct BondChunk<'s> {
    rest: &'s [BondRest],
    state: &'s mut [PoreState],
    cause: &'s mut [Option<BreakCause>],
    at: &'s mut [u64],
    break_normal: &'s mut [f64],
    break_shear: &'s mut [f64],
    cracked: &'s mut [f64],
    contact_shear: &'s mut [f64],
    out: &'s mut [PairSlot],
    carry: &'s mut [BondCarries],
    sums: BlockSums<'s>,
    strength: &'s [StrengthScale],
}

impl BondChunk<'_> {
    /// Every pair of the chunk, four at a time in lanes where `lanes` and the pairs allow:
    /// (pore springs cracked, pairs computed in lanes).
    #[inline(always)]
    fn run<
        const FRICTION: bool,
        const CONTACT_DASHPOT: bool,
        const PORE: bool,
        const PORE_DASHPOT: bool,
        const ROT: bool,
        const ENERGY: bool,
    >(
        &mut self,
        input: &PairInputs,
        flags: BondFlags,
        #[cfg(target_arch = "x86_64")] lanes: Option<Avx>,
    ) -> (u32, u32) {
        let (mut broke, mut in_lanes) = (0, 0);
        let n = self.rest.len();
        // Said once here, so that the compiler drops the checks of the groups' slices below.
        assert!(
            [
                self.state.len(),
                self.cause.len(),
                self.at.len(),
                self.break_normal.len()
            ]
            .into_iter()
            .chain([
                self.break_shear.len(),
                self.cracked.len(),
                self.contact_shear.len()
            ])
            .all(|len| len == n)
                && self.out.len() == n
                && self.carry.len() == n.div_ceil(4)
                && (self.strength.is_empty() || self.strength.len() == n),
            "a chunk's slices have its length"
        );
        let mut k = 0;
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = lanes {
            while k + 4 <= n {
                if self.four::<FRICTION, CONTACT_DASHPOT, PORE_DASHPOT, ROT, ENERGY>(
                    avx, input, k, flags,
                ) {
                    in_lanes += 4;
                } else {
                    for k in k..k + 4 {
                        broke += self
                            .one::<FRICTION, CONTACT_DASHPOT, PORE, PORE_DASHPOT, ROT, ENERGY>(
                                input, k, flags,
                            );
                    }
                }
                k += 4;
            }
        }
        for k in k..n {
            broke += self
                .one::<FRICTION, CONTACT_DASHPOT, PORE, PORE_DASHPOT, ROT, ENERGY>(input, k, flags);
        }
        (broke, in_lanes)
    }

    /// Pair `k`'s step by the scalar laws; 1 if its pore spring cracked, else 0.
    #[inline(always)]
    fn one<
        const FRICTION: bool,
        const CONTACT_DASHPOT: bool,
        const PORE: bool,
        const PORE_DASHPOT: bool,
        const ROT: bool,
        const ENERGY: bool,
    >(
        &mut self,
        input: &PairInputs,
        k: usize,
        flags: BondFlags,
    ) -> u32 {
        let kin = input.kinematics;
        let bond = &self.rest[k];
        let (carry, lane) = (&mut self.carry[k / 4], k % 4);
        let (a, b) = (&kin[bond.i as usize], &kin[bond.j as usize]);
        let g = geometry::<ROT>(a, b);
        let division = a.division as usize;
        let contact = &input.contact_table[division * input.divisions + division];
        let mut energy = PairEnergy::default();
        if flags.close {
            // the half step after the last one, over the increments just taken
            let turn = if ROT { a.r_dphi + b.r_dphi } else { 0.0 };
            let work = carry
                .dashpot
                .get(lane)
                .half_work(a.dx - b.dx, a.dz - b.dz, turn);
            self.sums.add_after_last(k, work);
        }
        // a pore spring's strain at the step before (for the energy a crack releases)
        let previous = if flags.known {
            (carry.strain[lane], carry.shear_strain[lane])
        } else {
            (f64::NAN, f64::NAN)
        };
        let (mut normal, mut shear) = element_contact::<FRICTION, CONTACT_DASHPOT, ENERGY>(
            &g,
            a.radius + b.radius - g.distance,
            contact,
            input.rate,
            &mut self.contact_shear[k],
            &mut energy,
        );
        let mut moment_shear = shear;
        let mut broke = 0;
        if PORE {
            let rotation = if ROT {
                a.r_phi + b.r_phi - bond.rotation
            } else {
                0.0
            };
            let base = &input.pore_table[division];
            let scaled;
            let constants = if self.strength.is_empty() {
                base
            } else {
                scaled = self.strength[k].apply(base);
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
                &mut self.state[k],
                &mut self.cracked[k],
                &mut energy,
                previous,
            );
            normal += response.normal;
            shear += response.shear;
            moment_shear += response.moment_shear;
            if let Some((why, fpn, fps)) = response.broke {
                self.cause[k] = Some(why);
                self.at[k] = input.step;
                self.break_normal[k] = fpn;
                self.break_shear[k] = fps;
                broke = 1;
            }
        }
        if ENERGY {
            if flags.dashpots {
                carry.dashpot.set(lane, energy.dashpot_carry(g.nx, g.nz));
            }
            if PORE {
                carry.set_strains(lane, energy.pore_strain, energy.pore_shear_strain);
            }
            self.sums.add(k, &energy);
        }
        let r = g.resultants_split(normal, shear, moment_shear, a.radius, b.radius);
        self.out[k] = r;
        broke
    }

    /// Pairs `k..k + 4` in lanes when all four take the common step (`bond_lanes.rs`): writes
    /// them and returns true; else writes nothing and returns false.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn four<
        const FRICTION: bool,
        const CONTACT_DASHPOT: bool,
        const PORE_DASHPOT: bool,
        const ROT: bool,
        const ENERGY: bool,
    >(
        &mut self,
        avx: Avx,
        input: &PairInputs,
        k: usize,
        flags: BondFlags,
    ) -> bool {
        let r = k..k + 4;
        let Some(four) = four_bonds::<FRICTION, CONTACT_DASHPOT, PORE_DASHPOT, ROT, ENERGY>(
            avx,
            input,
            &self.rest[r.clone()],
            &self.state[r.clone()],
            &self.cracked[r.clone()],
            &self.contact_shear[r.clone()],
            &self.carry[k / 4],
            if self.strength.is_empty() {
                &[]
            } else {
                &self.strength[r]
            },
            flags.close,
        ) else {
            return false;
        };
        self.contact_shear[k..k + 4].copy_from_slice(&four.contact_shear);
        self.out[k..k + 4].copy_from_slice(&four.resultants);
        if let Some(cracked) = four.cracked_shear {
            self.cracked[k..k + 4].copy_from_slice(&cracked);
        }
        if ENERGY {
            let [x, z, shear, strain, shear_strain] = four.carry;
            let carry = &mut self.carry[k / 4];
            if flags.dashpots {
                x.store(&mut carry.dashpot.x);
                z.store(&mut carry.dashpot.z);
                shear.store(&mut carry.dashpot.shear);
            }
            strain.store(&mut carry.strain);
            shear_strain.store(&mut carry.shear_strain);
            let after_last = flags.close.then_some(four.dashpot_after_last);
            four.energy.add_to(avx, &mut self.sums.lanes, after_last);
            self.sums.close(k + 4);
        }
        true
    }
}

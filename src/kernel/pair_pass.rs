//! The pair passes: every pore-spring pair (`bond_pass.rs`) and every contact candidate (here)
//! evaluated once, in parallel, each writing its own slot of the pair-force buffer
//! ([`PairSlot`]). Nothing is summed here, so the passes are deterministic for any thread
//! count; `element_pass.rs` sums each element's sides of the slots in a fixed order. This file also holds what both passes share.
//!
//! Each pass is specialised at compile time on the per-pair effects (friction, contact
//! dashpots, pore springs, pore dashpots, rotation): a disabled effect is not in the loop that
//! runs. [`dispatch!`] picks the specialisation once per step.

use rayon::prelude::*;

#[cfg(target_arch = "x86_64")]
use super::contact_lanes::four_contacts;
use super::contact_law::{PairGeometry, element_contact};
use super::energy::{BLOCK, PairEnergy, PairSums};
use super::gather::PairSlot;
use super::isa::Isa;
#[cfg(target_arch = "x86_64")]
use super::lanes::Avx;
use super::ledger_lanes::{BlockSums, DashpotCarries};
use super::neighbours::ContactList;
use super::packing::{Kinematics, PairInputs};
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

#[inline(always)]
pub(super) fn geometry<const ROT: bool>(a: &Kinematics, b: &Kinematics) -> PairGeometry {
    let rotation = if ROT { a.r_dphi + b.r_dphi } else { 0.0 };
    PairGeometry::new(b.x - a.x, b.z - a.z, a.dx - b.dx, a.dz - b.dz, rotation)
}

/// Contact candidates without a pore spring. Writes the slots `out[c]`;
/// `ENERGY` as for `bond_pass::bond_pass`. Where the processor has AVX2 the candidates go four
/// at a time through `contact_lanes.rs` (the same bits).
pub fn contact_pass<
    const FRICTION: bool,
    const CONTACT_DASHPOT: bool,
    const ROT: bool,
    const ENERGY: bool,
>(
    input: &PairInputs,
    contacts: &mut ContactList,
    out: &mut [PairSlot],
    carry: &mut [DashpotCarries],
    sums: &mut [PairSums],
) -> u32 {
    let ContactList {
        i: ci,
        j: cj,
        shear_force,
    } = contacts;
    let close = ENERGY && CONTACT_DASHPOT && input.carried.contact_dashpots;
    #[cfg(target_arch = "x86_64")]
    let lanes = (input.isa == Isa::Avx2).then(Avx::detect).flatten();
    let c = chunk_len(ci.len(), MIN_PAIRS_PER_TASK, input.threads);
    (
        ci.par_chunks(c),
        cj.par_chunks(c),
        shear_force.par_chunks_mut(c),
        out.par_chunks_mut(c),
        carry.par_chunks_mut(c / 4),
        sums.par_chunks_mut(c / BLOCK),
    )
        .into_par_iter()
        .map(|(i, j, history, out, carry, sums)| {
            let n = i.len();
            let mut pairs = ContactChunk {
                i,
                j: &j[..n],
                history: &mut history[..n],
                out: &mut out[..n],
                carry: &mut carry[..n.div_ceil(4)],
                sums: BlockSums::new(sums, n),
            };
            input.isa.run(
                #[inline(always)]
                || {
                    pairs.run::<FRICTION, CONTACT_DASHPOT, ROT, ENERGY>(
                        input,
                        close,
                        #[cfg(target_arch = "x86_64")]
                        lanes,
                    )
                },
            )
        })
        .sum()
}

/// One rayon task's contact candidates, every slice of the chunk's length (`carry` a group
/// per four).
struct ContactChunk<'s> {
    i: &'s [u32],
    j: &'s [u32],
    history: &'s mut [f64],
    out: &'s mut [PairSlot],
    carry: &'s mut [DashpotCarries],
    sums: BlockSums<'s>,
}

impl ContactChunk<'_> {
    /// Every candidate of the chunk, four at a time in lanes where `lanes` and the pairs allow;
    /// returns the number computed in lanes. `close`: the carries hold the step before.
    #[inline(always)]
    fn run<
        const FRICTION: bool,
        const CONTACT_DASHPOT: bool,
        const ROT: bool,
        const ENERGY: bool,
    >(
        &mut self,
        input: &PairInputs,
        close: bool,
        #[cfg(target_arch = "x86_64")] lanes: Option<Avx>,
    ) -> u32 {
        let (n, mut k, mut in_lanes) = (self.i.len(), 0, 0);
        #[cfg(target_arch = "x86_64")]
        if let Some(avx) = lanes {
            while k + 4 <= n {
                if self.four::<FRICTION, CONTACT_DASHPOT, ROT, ENERGY>(avx, input, k, close) {
                    in_lanes += 4;
                } else {
                    for k in k..k + 4 {
                        self.one::<FRICTION, CONTACT_DASHPOT, ROT, ENERGY>(input, k, close);
                    }
                }
                k += 4;
            }
        }
        for k in k..n {
            self.one::<FRICTION, CONTACT_DASHPOT, ROT, ENERGY>(input, k, close);
        }
        in_lanes
    }

    /// Candidate `k`'s step by the scalar law.
    #[inline(always)]
    fn one<
        const FRICTION: bool,
        const CONTACT_DASHPOT: bool,
        const ROT: bool,
        const ENERGY: bool,
    >(
        &mut self,
        input: &PairInputs,
        k: usize,
        close: bool,
    ) {
        let kin = input.kinematics;
        let (a, b) = (&kin[self.i[k] as usize], &kin[self.j[k] as usize]);
        let g = geometry::<ROT>(a, b);
        let table = a.division as usize * input.divisions + b.division as usize;
        let mut energy = PairEnergy::default();
        let (carry, lane) = (&mut self.carry[k / 4], k % 4);
        if close {
            let turn = if ROT { a.r_dphi + b.r_dphi } else { 0.0 };
            let work = carry.get(lane).half_work(a.dx - b.dx, a.dz - b.dz, turn);
            self.sums.add_after_last(k, work);
        }
        let (normal, shear) = element_contact::<FRICTION, CONTACT_DASHPOT, ENERGY>(
            &g,
            a.radius + b.radius - g.distance,
            &input.contact_table[table],
            input.rate,
            &mut self.history[k],
            &mut energy,
        );
        if ENERGY {
            if CONTACT_DASHPOT {
                carry.set(lane, energy.dashpot_carry(g.nx, g.nz));
            }
            self.sums.add(k, &energy);
        }
        let r = g.resultants(normal, shear, a.radius, b.radius);
        self.out[k] = r;
    }

    /// Candidates `k..k + 4` in lanes (`contact_lanes.rs`): writes them and returns true, or
    /// writes nothing and returns false.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn four<
        const FRICTION: bool,
        const CONTACT_DASHPOT: bool,
        const ROT: bool,
        const ENERGY: bool,
    >(
        &mut self,
        avx: Avx,
        input: &PairInputs,
        k: usize,
        close: bool,
    ) -> bool {
        let r = k..k + 4;
        let Some(four) = four_contacts::<FRICTION, CONTACT_DASHPOT, ROT, ENERGY>(
            avx,
            input,
            &self.i[r.clone()],
            &self.j[r.clone()],
            &self.history[r],
            &self.carry[k / 4],
            close,
        ) else {
            return false;
        };
        self.history[k..k + 4].copy_from_slice(&four.history);
        self.out[k..k + 4].copy_from_slice(&four.resultants);
        if ENERGY {
            if CONTACT_DASHPOT {
                let [x, z, shear] = four.carry;
                let carry = &mut self.carry[k / 4];
                x.store(&mut carry.x);
                z.store(&mut carry.z);
                shear.store(&mut carry.shear);
            }
            let after_last = close.then_some(four.dashpot_after_last);
            four.energy.add_to(avx, &mut self.sums.lanes, after_last);
            self.sums.close(k + 4);
        }
        true
    }
}

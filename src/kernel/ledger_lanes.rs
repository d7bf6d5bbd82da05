//! The ledger's pair data laid out by groups of four pairs, pair k in lane k % 4 of group k / 4:
//! the running sums of a block ([`BlockSums`]) and what a pair carries to the next step
//! ([`BondCarries`], [`DashpotCarries`]). A pass with lanes (`bond_lanes.rs`,
//! `contact_lanes.rs`) adds four pairs' shares with one vector addition per sum and loads and
//! stores four pairs' carries with one vector access per field; the scalar code adds and reads
//! the same lanes one pair at a time. Both give the same bits, for any thread count, because a
//! rayon task takes whole blocks (whole groups) and a block's lanes are added up in one fixed
//! order, (l0 + l1) + (l2 + l3).

use super::energy::{BLOCK, DashpotCarry, PairEnergy, PairSums};

/// A block's running sums, pair k's share in lane k % 4.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairLanes {
    /// Element contacts' strain, J.
    pub element_strain: [f64; 4],
    /// Pore springs' strain, J.
    pub pore_strain: [f64; 4],
    /// Dashpots over the half step before, J.
    pub dashpot_before: [f64; 4],
    /// Dashpots over the half step after the last step, J.
    pub dashpot_after_last: [f64; 4],
    /// Friction, J.
    pub friction: [f64; 4],
    /// Released by cracks, J.
    pub released: [f64; 4],
}

impl PairLanes {
    /// Adds pair `k`'s share to its lane.
    #[inline(always)]
    pub fn add(&mut self, k: usize, e: &PairEnergy) {
        let l = k % 4;
        self.element_strain[l] += e.element_strain;
        self.pore_strain[l] += e.pore_strain;
        self.dashpot_before[l] += e.dashpot_before;
        self.friction[l] += e.friction;
        self.released[l] += e.released;
    }

    /// The block's sums: each sum's lanes added (l0 + l1) + (l2 + l3).
    pub fn sums(&self) -> PairSums {
        let total = |v: &[f64; 4]| (v[0] + v[1]) + (v[2] + v[3]);
        PairSums {
            element_strain: total(&self.element_strain),
            pore_strain: total(&self.pore_strain),
            dashpot_before: total(&self.dashpot_before),
            dashpot_after_last: total(&self.dashpot_after_last),
            friction: total(&self.friction),
            released: total(&self.released),
        }
    }
}

/// A rayon task's block sums as its pairs are added: the running block's lanes, and the
/// task's slots of the ledger's sums (one per [`BLOCK`] of its `n` pairs; a task starts on a
/// block boundary).
pub struct BlockSums<'s> {
    /// The running block.
    pub lanes: PairLanes,
    sums: &'s mut [PairSums],
    n: usize,
}

impl<'s> BlockSums<'s> {
    /// The sums of a task of `n` pairs, into `sums`.
    #[inline(always)]
    pub fn new(sums: &'s mut [PairSums], n: usize) -> BlockSums<'s> {
        BlockSums {
            lanes: PairLanes::default(),
            sums,
            n,
        }
    }

    /// Adds pair `k`'s share, then closes its block if `k` ends it.
    #[inline(always)]
    pub fn add(&mut self, k: usize, e: &PairEnergy) {
        self.lanes.add(k, e);
        self.close(k + 1);
    }

    /// Adds what pair `k`'s carried dashpots did over the half step after the last step.
    #[inline(always)]
    pub fn add_after_last(&mut self, k: usize, work: f64) {
        self.lanes.dashpot_after_last[k % 4] += work;
    }

    /// With pairs `..end` added: stores the running block's sums if `end` ends a block (or
    /// the task) and starts the next.
    #[inline(always)]
    pub fn close(&mut self, end: usize) {
        if end.is_multiple_of(BLOCK) || end == self.n {
            self.sums[(end - 1) / BLOCK] = std::mem::take(&mut self.lanes).sums();
        }
    }
}

/// What a bond pass's step asks of the ledger's carries (see [`Carried`](super::packing::Carried)).
#[derive(Clone, Copy)]
pub struct BondFlags {
    /// The pairs have dashpots (contact or pore).
    pub dashpots: bool,
    /// Close the carried dashpots' half step after the last step.
    pub close: bool,
    /// The carried strains hold the step before.
    pub known: bool,
}

/// Four pairs' dashpot carries (see [`DashpotCarry`]), lane l for pair 4g + l.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DashpotCarries {
    /// f_n nx - f_s nz, N.
    pub x: [f64; 4],
    /// f_n nz + f_s nx, N.
    pub z: [f64; 4],
    /// f_s, N.
    pub shear: [f64; 4],
}

impl DashpotCarries {
    /// Lane `l`'s carry.
    #[inline(always)]
    pub fn get(&self, l: usize) -> DashpotCarry {
        DashpotCarry {
            x: self.x[l],
            z: self.z[l],
            shear: self.shear[l],
        }
    }

    /// Sets lane `l`'s carry.
    #[inline(always)]
    pub fn set(&mut self, l: usize, c: DashpotCarry) {
        self.x[l] = c.x;
        self.z[l] = c.z;
        self.shear[l] = c.shear;
    }
}

/// What four pore springs carry from one step to the next for the ledger, lane l for spring
/// 4g + l: their dashpots, and their strains for the energy a crack at the next step releases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondCarries {
    /// Their dashpots.
    pub dashpot: DashpotCarries,
    /// Their strains, J (NaN: not known, as for a spring set since; never leaves the kernel:
    /// `pore_law::pore_spring` tests it).
    pub strain: [f64; 4],
    /// Their shear displacements s while intact, m (NaN: not known).
    pub shear_strain: [f64; 4],
}

impl BondCarries {
    /// Sets lane `l`'s strains.
    #[inline(always)]
    pub fn set_strains(&mut self, l: usize, strain: f64, shear_strain: f64) {
        self.strain[l] = strain;
        self.shear_strain[l] = shear_strain;
    }
}

/// A group of four pairs' carries.
pub trait CarryGroup: Copy {
    /// Four pairs new to the list.
    const EMPTY: Self;
    /// Makes lane `l` a pair new to the list.
    fn clear(&mut self, l: usize);
}

impl CarryGroup for DashpotCarries {
    const EMPTY: Self = DashpotCarries {
        x: [0.0; 4],
        z: [0.0; 4],
        shear: [0.0; 4],
    };

    fn clear(&mut self, l: usize) {
        self.set(l, DashpotCarry::default());
    }
}

impl CarryGroup for BondCarries {
    const EMPTY: Self = BondCarries {
        dashpot: DashpotCarries::EMPTY,
        strain: [f64::NAN; 4],
        shear_strain: [f64::NAN; 4],
    };

    fn clear(&mut self, l: usize) {
        self.dashpot.clear(l);
        self.set_strains(l, f64::NAN, f64::NAN);
    }
}

/// Sizes `groups` for `n` pairs. The lanes past `n`, of a group cut short and of new groups,
/// hold a new pair's carry, so that a pair added to the list later finds one.
pub fn resize_groups<T: CarryGroup>(groups: &mut Vec<T>, n: usize) {
    groups.resize(n.div_ceil(4), T::EMPTY);
    if let Some(last) = groups.last_mut()
        && !n.is_multiple_of(4)
    {
        for l in n % 4..4 {
            last.clear(l);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_adds_its_lanes_in_one_order_and_stores_at_its_end() {
        let mut sums = [PairSums::default(); 2];
        let n = BLOCK + 3;
        let mut b = BlockSums::new(&mut sums, n);
        for k in 0..n {
            let e = PairEnergy {
                element_strain: (k + 1) as f64,
                friction: 1.0,
                ..Default::default()
            };
            b.add_after_last(k, 0.5);
            b.add(k, &e);
        }
        // 1 + 2 + ... + 256, then 257 + 258 + 259
        assert_eq!(sums[0].element_strain, (BLOCK * (BLOCK + 1) / 2) as f64);
        assert_eq!(sums[0].friction, BLOCK as f64);
        assert_eq!(sums[0].dashpot_after_last, 0.5 * BLOCK as f64);
        assert_eq!(sums[1].element_strain, (257 + 258 + 259) as f64);
        assert_eq!(sums[1].friction, 3.0);
    }

    #[test]
    fn the_lanes_add_up_pairwise() {
        // 1e16 + 1 + (-1e16) + 1: in index order 1e16 + 1 rounds to 1e16 and the sum is 1;
        // pairwise, (1e16 + 1) + (-1e16 + 1) is 0 (both halves round to their large part)
        let lanes = PairLanes {
            friction: [1e16, 1.0, -1e16, 1.0],
            ..Default::default()
        };
        assert_eq!(lanes.sums().friction, 0.0);
        let lanes = PairLanes {
            friction: [1e16, -1e16, 1.0, 1.0],
            ..Default::default()
        };
        assert_eq!(lanes.sums().friction, 2.0);
    }

    #[test]
    fn lanes_past_the_pairs_are_empty_after_a_resize() {
        let mut v: Vec<BondCarries> = Vec::new();
        resize_groups(&mut v, 6);
        assert_eq!(v.len(), 2);
        for g in &mut v {
            for l in 0..4 {
                g.set_strains(l, 1.0, 2.0);
            }
        }
        resize_groups(&mut v, 5);
        assert_eq!(v.len(), 2);
        assert_eq!(v[1].strain[0], 1.0);
        assert!(v[1].strain[1..].iter().all(|s| s.is_nan()));
        resize_groups(&mut v, 8);
        assert!(v[1].strain[1..].iter().all(|s| s.is_nan()));
        assert!(v[0].strain.iter().all(|&s| s == 1.0));
    }
}

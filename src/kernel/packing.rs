//! What the pair passes read: the step's inputs ([`PairInputs`]) and the records packed from the
//! struct-of-arrays sets, one per element (its kinematics, rebuilt at every step by
//! `kinematics_pass.rs`) and one per pore spring (its fixed rest data, rebuilt when the springs
//! change).

use super::isa::Isa;
use super::material::ContactConstants;
use super::pore_law::PoreConstants;
use super::pore_springs::PoreSpringSet;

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
    /// The threads the passes may split into (`tasks::PoolShare`; the same bits with any).
    pub threads: usize,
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

/// What the pair passes read of one element, packed into one cache line: with one record per
/// element instead of eight arrays the pair loop keeps its pointers in registers and checks one
/// index per element. Rebuilt from the element arrays at the start of every step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct Kinematics {
    /// Centre, m.
    pub x: f64,
    /// Centre, m.
    pub z: f64,
    /// Last step's increment Delta u_i, m.
    pub dx: f64,
    /// Last step's increment Delta w_i, m.
    pub dz: f64,
    /// r_i * Delta phi_i, m.
    pub r_dphi: f64,
    /// r_i, m.
    pub radius: f64,
    /// r_i * phi_i, m.
    pub r_phi: f64,
    /// Division.
    pub division: u32,
}

/// The fixed data of one pore spring, packed: the pair and its rest configuration (2.4.3).
/// In C layout: the lanes read its four f64 fields in one load (`lanes::Avx::bond_rest`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct BondRest {
    /// First element.
    pub i: u32,
    /// Second element.
    pub j: u32,
    /// L, m.
    pub length: f64,
    /// Rest vector from i to j, m.
    pub dx: f64,
    /// Rest vector from i to j, m.
    pub dz: f64,
    /// r_i*phi_i + r_j*phi_j at setting, m.
    pub rotation: f64,
}

/// Packs the pore springs' fixed data.
pub fn pack_bonds(p: &PoreSpringSet) -> Vec<BondRest> {
    (0..p.len())
        .map(|k| BondRest {
            i: p.i[k],
            j: p.j[k],
            length: p.rest_length[k],
            dx: p.rest_dx[k],
            dz: p.rest_dz[k],
            rotation: p.rest_rotation[k],
        })
        .collect()
}

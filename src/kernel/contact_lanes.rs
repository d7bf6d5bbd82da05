//! The element contact in [`F4`] lanes (`lanes.rs`): four pairs' geometry and contact law
//! written as the scalar code writes them (`contact_law::PairGeometry::new`,
//! `contact_law::element_contact`), expression by expression, so that each lane gets the scalar
//! code's bits; and the contact pass's step of four contact candidates. A group the lanes do
//! not take (pairs of different divisions, two centres at one point) gets `None` and the
//! caller runs the scalar code on it; nothing is written here. `bond_lanes.rs` builds the pore
//! springs' step on the same pieces.
//!
//! `tests/determinism.rs` compares models run with these lanes against the scalar code alone,
//! every bit of the state and the ledger.

use super::energy::half_compliance;
use super::lanes::{Avx, F4, M4};
use super::ledger_lanes::{DashpotCarries, PairLanes};
use super::material::ContactConstants;
use super::packing::{Kinematics, PairInputs};

/// [`PairEnergy`](super::energy::PairEnergy) of four pairs.
#[derive(Clone, Copy)]
pub(super) struct Energy4 {
    pub(super) element_strain: F4,
    pub(super) pore_strain: F4,
    pub(super) dashpot_before: F4,
    pub(super) dashpot_normal_force: F4,
    pub(super) dashpot_shear_force: F4,
    pub(super) friction: F4,
    pub(super) pore_shear_strain: F4,
}

impl Energy4 {
    #[inline(always)]
    pub(super) fn zero(avx: Avx) -> Energy4 {
        let zero = avx.splat(0.0);
        Energy4 {
            element_strain: zero,
            pore_strain: zero,
            dashpot_before: zero,
            dashpot_normal_force: zero,
            dashpot_shear_force: zero,
            friction: zero,
            pore_shear_strain: zero,
        }
    }

    /// `PairEnergy::dashpot` in the lanes of `on`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn dashpot(
        &mut self,
        avx: Avx,
        on: M4,
        normal_force: F4,
        shear_force: F4,
        approach: F4,
        slip: F4,
    ) {
        let before = avx.splat(0.5) * (normal_force * approach + shear_force * slip);
        self.dashpot_normal_force = on.select(
            self.dashpot_normal_force + normal_force,
            self.dashpot_normal_force,
        );
        self.dashpot_shear_force = on.select(
            self.dashpot_shear_force + shear_force,
            self.dashpot_shear_force,
        );
        self.dashpot_before = on.select(self.dashpot_before + before, self.dashpot_before);
    }

    /// Adds the four pairs' shares to their lanes of a block's running sums (`PairLanes::add`
    /// lane by lane, the same bits), with the work of their carried dashpots over the half step
    /// after the last step where it was closed.
    #[inline(always)]
    pub(super) fn add_to(&self, avx: Avx, sums: &mut PairLanes, after_last: Option<F4>) {
        let add = |lanes: &mut [f64; 4], v: F4| (avx.load(lanes) + v).store(lanes);
        add(&mut sums.element_strain, self.element_strain);
        add(&mut sums.pore_strain, self.pore_strain);
        add(&mut sums.dashpot_before, self.dashpot_before);
        add(&mut sums.friction, self.friction);
        if let Some(work) = after_last {
            add(&mut sums.dashpot_after_last, work);
        }
    }
}

/// The four elements on one side of four pairs.
pub(super) struct Side {
    pub(super) x: F4,
    pub(super) z: F4,
    pub(super) dx: F4,
    pub(super) dz: F4,
    pub(super) r_dphi: F4,
    pub(super) radius: F4,
    pub(super) r_phi: F4,
}

impl Side {
    #[inline(always)]
    pub(super) fn gather(avx: Avx, kin: &[Kinematics], index: [u32; 4]) -> Side {
        let [x, z, dx, dz, r_dphi, radius, r_phi] = avx.kinematics(index.map(|i| &kin[i as usize]));
        Side {
            x,
            z,
            dx,
            dz,
            r_dphi,
            radius,
            r_phi,
        }
    }
}

/// `PairGeometry` of four pairs, with the increments it is made of.
pub(super) struct Geometry4 {
    pub(super) distance: F4,
    pub(super) inverse_distance: F4,
    pub(super) nx: F4,
    pub(super) nz: F4,
    pub(super) approach: F4,
    pub(super) slip: F4,
    /// i's increments minus j's, and r_i dphi_i + r_j dphi_j (0 without rotation).
    pub(super) ddx: F4,
    pub(super) ddz: F4,
    pub(super) turn: F4,
}

/// `PairGeometry::new` for the pairs of `a` and `b` (`pair_pass::geometry`); lanes whose
/// centres coincide are false in the mask (the scalar code's direction +x is not taken here).
#[inline(always)]
pub(super) fn geometry<const ROT: bool>(avx: Avx, a: &Side, b: &Side) -> (Geometry4, M4) {
    let turn = if ROT {
        a.r_dphi + b.r_dphi
    } else {
        avx.splat(0.0)
    };
    let (dx, dz) = (b.x - a.x, b.z - a.z);
    let (ddx, ddz) = (a.dx - b.dx, a.dz - b.dz);
    let distance = (dx * dx + dz * dz).sqrt();
    let inverse_distance = avx.splat(1.0) / distance;
    let (nx, nz) = (dx * inverse_distance, dz * inverse_distance);
    let g = Geometry4 {
        distance,
        inverse_distance,
        nx,
        nz,
        approach: ddx * nx + ddz * nz,
        slip: -ddx * nz + ddz * nx + turn,
        ddx,
        ddz,
        turn,
    };
    (g, distance.gt(avx.splat(0.0)))
}

impl Geometry4 {
    /// `PairGeometry::resultants_split`: [FX_i, FZ_i, M_i, M_j] of each pair.
    #[inline(always)]
    pub(super) fn resultants(
        &self,
        normal: F4,
        shear: F4,
        moment_shear: F4,
        a: &Side,
        b: &Side,
    ) -> [F4; 4] {
        [
            -normal * self.nx + shear * self.nz,
            -normal * self.nz - shear * self.nx,
            -a.radius * moment_shear,
            -b.radius * moment_shear,
        ]
    }

    /// `DashpotCarry::half_work` of the carried forces over this step's increments.
    #[inline(always)]
    pub(super) fn half_work(&self, avx: Avx, carried: [F4; 3]) -> F4 {
        let [x, z, shear] = carried;
        avx.splat(0.5) * (x * self.ddx + z * self.ddz + shear * self.turn)
    }

    /// `PairEnergy::dashpot_carry`: the dashpot forces to carry, [x, z, shear].
    #[inline(always)]
    pub(super) fn dashpot_carry(&self, e: &Energy4) -> [F4; 3] {
        let (f_n, f_s) = (e.dashpot_normal_force, e.dashpot_shear_force);
        [
            f_n * self.nx - f_s * self.nz,
            f_n * self.nz + f_s * self.nx,
            f_s,
        ]
    }
}

/// What four contact candidates' step computed, `[l]` for pair l: to be written by the caller.
pub struct FourContacts {
    /// [FX_i, FZ_i, M_i, M_j] (see `PairGeometry::resultants`).
    pub resultants: [[f64; 4]; 4],
    /// The shear histories f_es after the step.
    pub history: [f64; 4],
    /// The pairs' shares of the ledger (`ENERGY` only).
    pub(super) energy: Energy4,
    /// The dashpot forces to carry, [x, z, shear] (`ENERGY` and dashpots only).
    pub(super) carry: [F4; 3],
    /// The carried dashpots' work over the half step after the last (read when carried).
    pub(super) dashpot_after_last: F4,
}

/// The step of contact candidates `i`, `j` (four) with shear histories `history` and dashpot
/// carries `carry`, or `None` when the scalar code must take it. `close`: the carries hold the
/// step before (as in `pair_pass::contact_pass`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn four_contacts<
    const FRICTION: bool,
    const DASHPOT: bool,
    const ROT: bool,
    const ENERGY: bool,
>(
    avx: Avx,
    input: &PairInputs,
    i: &[u32],
    j: &[u32],
    history: &[f64],
    carry: &DashpotCarries,
    close: bool,
) -> Option<FourContacts> {
    let kin = input.kinematics;
    let (i, j): ([u32; 4], [u32; 4]) =
        (std::array::from_fn(|l| i[l]), std::array::from_fn(|l| j[l]));
    let table = |l: usize| {
        kin[i[l] as usize].division as usize * input.divisions
            + kin[j[l] as usize].division as usize
    };
    let t = table(0);
    if !(table(1) == t && table(2) == t && table(3) == t) {
        return None;
    }
    let (a, b) = (Side::gather(avx, kin, i), Side::gather(avx, kin, j));
    let (g, ok) = geometry::<ROT>(avx, &a, &b);
    if !ok.all() {
        return None;
    }
    let mut e = Energy4::zero(avx);
    let (normal, shear, history) = element_contact::<FRICTION, DASHPOT, ENERGY>(
        avx,
        &input.contact_table[t],
        [
            a.radius + b.radius - g.distance,
            g.approach,
            g.slip,
            avx.splat(input.rate),
            avx.lanes(|l| history[l]),
        ],
        &mut e,
    );
    let zero = avx.splat(0.0);
    let dashpot_after_last = if ENERGY && close {
        g.half_work(
            avx,
            [
                avx.load(&carry.x),
                avx.load(&carry.z),
                avx.load(&carry.shear),
            ],
        )
    } else {
        zero
    };
    let carry = if ENERGY && DASHPOT {
        g.dashpot_carry(&e)
    } else {
        [zero; 3]
    };
    Some(FourContacts {
        resultants: avx.by_pair(g.resultants(normal, shear, shear, &a, &b)),
        history: history.to_array(),
        energy: e,
        carry,
        dashpot_after_last,
    })
}

/// `contact_law::element_contact` in lanes, from [overlap, approach, slip, rate, history]:
/// (normal, shear, new history).
#[inline(always)]
pub(super) fn element_contact<const FRICTION: bool, const DASHPOT: bool, const ENERGY: bool>(
    avx: Avx,
    c: &ContactConstants,
    [overlap, approach, slip, rate, history]: [F4; 5],
    e: &mut Energy4,
) -> (F4, F4, F4) {
    let (zero, half) = (avx.splat(0.0), avx.splat(0.5));
    let open = overlap.lt(zero);
    let closed = !open;
    let k_s = avx.splat(c.shear_stiffness);
    // energy::half_compliance, once for the four
    let h = avx.splat(half_compliance(c.shear_stiffness));
    if ENERGY && FRICTION && c.shear_stiffness > 0.0 {
        let lost = history * history * h + half * history * slip;
        let on = open & history.ne(zero);
        e.friction = on.select(e.friction + lost, e.friction);
    }
    let elastic_normal = avx.splat(c.normal_stiffness) * overlap;
    let dashpot = avx.splat(c.normal_damping) * approach * rate;
    let normal = if DASHPOT {
        elastic_normal + dashpot
    } else {
        elastic_normal
    };
    if ENERGY {
        let strain = half * elastic_normal * overlap;
        e.element_strain = closed.select(e.element_strain + strain, e.element_strain);
        if DASHPOT {
            e.dashpot(avx, closed, dashpot, zero, approach, zero);
        }
    }
    let normal = closed.select(normal, zero);
    if !FRICTION {
        // the scalar law leaves a closed contact's history as it was
        return (normal, zero, closed.select(history, zero));
    }
    let trial = history + k_s * slip;
    let limit = avx.splat(c.friction) * elastic_normal;
    let sliding = closed & trial.abs().gt(limit);
    let cap = limit.copysign(trial); // (2.2.11b)
    if ENERGY && c.shear_stiffness > 0.0 {
        // energy::sliding_loss
        let lost = (history + cap) * (trial - cap) * h;
        e.friction = sliding.select(e.friction + lost, e.friction);
    }
    let elastic_shear = sliding.select(cap, trial);
    let shear = if DASHPOT {
        // (2.2.11c): no dashpot while sliding
        let sticking = closed & !sliding;
        let f = avx.splat(c.shear_damping) * slip * rate;
        if ENERGY {
            e.dashpot(avx, sticking, zero, f, zero, slip);
        }
        sticking.select(elastic_shear + f, elastic_shear)
    } else {
        elastic_shear
    };
    if ENERGY {
        // energy::spring_energy
        let strain = elastic_shear * elastic_shear * h;
        e.element_strain = closed.select(e.element_strain + strain, e.element_strain);
    }
    (
        normal,
        closed.select(shear, zero),
        closed.select(elastic_shear, zero),
    )
}

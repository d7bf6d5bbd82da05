//! Four free elements at once, in [`F4`] lanes: the element pass's step (2.3) for the elements
//! that nearly every block holds (neither a support nor anchored), written with the scalar
//! step's expressions (`integrators::advance_in`, `element_pass::free_shares`, the same code
//! on lanes), so that each lane gets the bits of `element_pass::one`. The ledger's shares are
//! added one element after another, in the order the scalar loop adds them, so its sums have
//! their bits too.
//!
//! `element_pass::tests` compares the two ways element by element, and `tests/determinism.rs`
//! whole runs with and without lanes.

use super::element_block::Block;
use super::element_shares::{FreeShares, StepConstants, free_shares};
use super::energy::ElementEnergy;
use super::integrators::advance_in;
use super::lanes::{Avx, F4};

/// Elements `l..l + 4` of the block, all free: integrated, their shares added to `acc` and
/// their squared displacements since the last neighbour build to `moved`.
#[inline(always)]
pub(super) fn four<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
    const ENERGY: bool,
>(
    avx: Avx,
    input: StepConstants,
    b: &mut Block,
    l: usize,
    acc: &mut ElementEnergy,
    moved: &mut f64,
) {
    let (dt, eta) = (input.dt, if DAMPING { input.global_damping } else { 0.0 });
    let k = |c: f64| avx.splat(c);
    let get = |v: &[f64]| avx.load(four_of(v, l));
    let force = |c: usize| avx.lanes(|e| b.force[l + e][c]);
    let (fx, mut fz, moment) = (force(0), force(1), force(2));
    let (vx_old, vz_old, omega_old) = (get(b.vx), get(b.vz), get(b.omega));
    let (sdx_old, sdz_old, sdphi_old) = (get(b.sdx), get(b.sdz), get(b.sdphi));
    let m = get(b.mass);
    let inertia = if ROT { get(b.inertia) } else { k(0.0) };
    if GRAVITY {
        fz = fz - m * k(input.gravity); // (2.2.13b)
    }
    let (vx, sdx) = advance_in::<F4, PAPER, DAMPING>(vx_old, fx / m, eta, dt, k);
    let (vz, sdz) = advance_in::<F4, PAPER, DAMPING>(vz_old, fz / m, eta, dt, k);
    let (omega, sdphi) = if ROT {
        advance_in::<F4, PAPER, DAMPING>(omega_old, moment / inertia, eta, dt, k)
    } else {
        (omega_old, sdphi_old)
    };
    if ENERGY {
        let new = (vx, vz, omega, sdx, sdz, sdphi);
        let old = (vx_old, vz_old, omega_old, sdx_old, sdz_old, sdphi_old);
        let shares =
            free_shares::<F4, PAPER, ROT, GRAVITY, DAMPING>(input, k, (m, inertia, None), old, new);
        add_in_order(shares, acc);
    }
    // (2.3.5)
    let (x, z) = (get(b.x) + sdx, get(b.z) + sdz);
    let (ux, uz) = (x - get(b.x_ref), z - get(b.z_ref));
    if ROT {
        let phi = get(b.phi) + sdphi;
        phi.store(four_of_mut(b.phi, l));
        omega.store(four_of_mut(b.omega, l));
        sdphi.store(four_of_mut(b.sdphi, l));
    }
    for (v, out) in [
        (vx, &mut *b.vx),
        (vz, &mut *b.vz),
        (sdx, &mut *b.sdx),
        (sdz, &mut *b.sdz),
        (x, &mut *b.x),
        (z, &mut *b.z),
    ] {
        v.store(four_of_mut(out, l));
    }
    for d in (ux * ux + uz * uz).to_array() {
        *moved = moved.max(d);
    }
}

/// `v[l..l + 4]`.
#[inline(always)]
fn four_of(v: &[f64], l: usize) -> &[f64; 4] {
    v[l..l + 4].try_into().expect("four values")
}

/// `v[l..l + 4]`.
#[inline(always)]
fn four_of_mut(v: &mut [f64], l: usize) -> &mut [f64; 4] {
    (&mut v[l..l + 4]).try_into().expect("four values")
}

/// Adds four elements' shares to the block's sums one element after another, each element's
/// in the order of `FreeShares::add_to` (a free element has no anchor dashpot, so its
/// dashpot work, which `add_to` would add as -0.0, is left out: adding -0.0 changes no sum).
#[inline(always)]
fn add_in_order(s: FreeShares<F4>, acc: &mut ElementEnergy) {
    let gravity = s.gravity.map(|(b, a)| (b.to_array(), a.to_array()));
    let damping = s.flows.map(|(b, a, _)| (b.to_array(), a.to_array()));
    let (kinetic, rotational) = (s.kinetic.to_array(), s.rotational.map(F4::to_array));
    for e in 0..4 {
        if let Some((b, a)) = gravity {
            acc.before.gravity_work += b[e];
            acc.after.gravity_work += a[e];
        }
        if let Some((b, a)) = damping {
            acc.before.damping += b[e];
            acc.after.damping += a[e];
        }
        acc.kinetic += kinetic[e];
        if let Some(r) = rotational {
            acc.rotational += r[e];
        }
    }
}

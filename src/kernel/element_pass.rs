//! The element pass: each element sums its pair slots in a fixed order (FX, FZ, M of 2.2.13),
//! adds its body forces and is advanced by the integrator (2.3). Elements are independent, so the
//! pass runs in parallel and gives the same bits for any thread count.

use rayon::prelude::*;

use super::elements::{ElementSet, Motion};
use super::energy::{BLOCK, ElementEnergy};
use super::integrators::advance;
use super::isa::Isa;
use super::neighbours::GatherList;
use super::tasks::chunk_len;

/// The least elements per rayon task (see `tasks::chunk_len`, `MIN_PAIRS_PER_TASK`: both
/// were divided by eight together).
pub const MIN_ELEMENTS_PER_TASK: usize = 512;

/// What the element pass reads besides the elements.
pub struct ElementInputs<'a> {
    /// Half-slots from the pair pass: [FX, FZ, M] of one pair on one of its elements.
    pub pair_force: &'a [[f64; 3]],
    /// Which slots each element sums.
    pub gather: &'a GatherList,
    /// Positions at the last neighbour build.
    pub x_ref: &'a [f64],
    /// Positions at the last neighbour build.
    pub z_ref: &'a [f64],
    /// Time step, s.
    pub dt: f64,
    /// g, m/s^2 (used when GRAVITY).
    pub gravity: f64,
    /// eta, global viscous damping, 1/s (used when DAMPING).
    pub global_damping: f64,
    /// The instruction set of the inner loop (the same bits with any).
    pub isa: Isa,
}

/// Sums, integrates, and returns the largest squared displacement since the last neighbour
/// build. `force` receives each element's pair resultant [FX, FZ, M] (the reactions, without
/// body forces). `ENERGY` true adds the elements' shares of the ledger into `sums`, one per
/// [`BLOCK`] of elements (see `energy.rs`).
///
/// Each task takes its elements a block at a time: first the block's sums (2.2.13) into `force`,
/// then the block's integration, which reads them back from the cache. Two short loops keep
/// their pointers in registers where one long loop spilled them.
pub fn element_pass<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
    const ENERGY: bool,
>(
    input: &ElementInputs,
    elements: &mut ElementSet,
    force: &mut [[f64; 3]],
    sums: &mut [ElementEnergy],
) -> f64 {
    let ElementSet {
        x,
        z,
        phi,
        vx,
        vz,
        omega,
        step_dx,
        step_dz,
        step_dphi,
        radius: _,
        mass,
        inertia,
        division: _,
        motion,
    } = elements;
    let c = chunk_len(x.len(), MIN_ELEMENTS_PER_TASK);
    (
        (
            x.par_chunks_mut(c),
            z.par_chunks_mut(c),
            phi.par_chunks_mut(c),
        ),
        (
            vx.par_chunks_mut(c),
            vz.par_chunks_mut(c),
            omega.par_chunks_mut(c),
        ),
        step_dx.par_chunks_mut(c),
        step_dz.par_chunks_mut(c),
        step_dphi.par_chunks_mut(c),
        motion.par_chunks_mut(c),
        force.par_chunks_mut(c),
        sums.par_chunks_mut(c / BLOCK),
    )
        .into_par_iter()
        .enumerate()
        .map(
            |(
                chunk,
                ((xs, zs, phis), (vxs, vzs, omegas), sdx, sdz, sdphi, motion, force, sums),
            )| {
                input.isa.run(
                    #[inline(always)]
                    || {
                        let first = chunk * c;
                        let n = xs.len();
                        let mut moved = 0.0f64;
                        for (b, start) in (0..n).step_by(BLOCK).enumerate() {
                            let r = start..n.min(start + BLOCK);
                            let at = first + r.start..first + r.end;
                            gather(
                                &input.gather.offsets[at.start..at.end + 1],
                                &input.gather.entries,
                                input.pair_force,
                                &mut force[r.clone()],
                            );
                            let block = Block {
                                x: &mut xs[r.clone()],
                                z: &mut zs[r.clone()],
                                phi: &mut phis[r.clone()],
                                vx: &mut vxs[r.clone()],
                                vz: &mut vzs[r.clone()],
                                omega: &mut omegas[r.clone()],
                                sdx: &mut sdx[r.clone()],
                                sdz: &mut sdz[r.clone()],
                                sdphi: &mut sdphi[r.clone()],
                                motion: &mut motion[r.clone()],
                                force: &force[r],
                                mass: &mass[at.clone()],
                                inertia: &inertia[at.clone()],
                                x_ref: &input.x_ref[at.clone()],
                                z_ref: &input.z_ref[at],
                            };
                            let (energy, m) =
                                advance_block::<PAPER, ROT, GRAVITY, DAMPING, ENERGY>(input, block);
                            moved = moved.max(m);
                            if ENERGY {
                                sums[b] = energy;
                            }
                        }
                        moved
                    },
                )
            },
        )
        .reduce(|| 0.0, f64::max)
}

/// (2.2.13): each element's sum over its pairs' half-slots, always in the same order (`offsets`
/// has one more entry than `out`).
#[inline(always)]
fn gather(offsets: &[u32], entries: &[u32], slots: &[[f64; 3]], out: &mut [[f64; 3]]) {
    let offsets = &offsets[..out.len() + 1];
    for (l, o) in out.iter_mut().enumerate() {
        let (mut fx, mut fz, mut moment) = (0.0, 0.0, 0.0);
        for &half in &entries[offsets[l] as usize..offsets[l + 1] as usize] {
            let f = &slots[half as usize];
            fx += f[0];
            fz += f[1];
            moment += f[2];
        }
        *o = [fx, fz, moment];
    }
}

/// One block of a task's elements: every slice has the block's length.
struct Block<'a> {
    x: &'a mut [f64],
    z: &'a mut [f64],
    phi: &'a mut [f64],
    vx: &'a mut [f64],
    vz: &'a mut [f64],
    omega: &'a mut [f64],
    sdx: &'a mut [f64],
    sdz: &'a mut [f64],
    sdphi: &'a mut [f64],
    motion: &'a mut [Motion],
    force: &'a [[f64; 3]],
    mass: &'a [f64],
    inertia: &'a [f64],
    x_ref: &'a [f64],
    z_ref: &'a [f64],
}

/// Integrates a block (2.3) from its pair resultants; returns the block's share of the ledger
/// and its largest squared displacement since the last neighbour build.
#[inline(always)]
fn advance_block<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
    const ENERGY: bool,
>(
    input: &ElementInputs,
    b: Block,
) -> (ElementEnergy, f64) {
    let (dt, eta) = (input.dt, if DAMPING { input.global_damping } else { 0.0 });
    let n = b.x.len();
    // Every slice cut to one length, so that the loop's indices need no checks.
    let (x, z, phi) = (&mut b.x[..n], &mut b.z[..n], &mut b.phi[..n]);
    let (vx, vz, omega) = (&mut b.vx[..n], &mut b.vz[..n], &mut b.omega[..n]);
    let (sdx, sdz, sdphi) = (&mut b.sdx[..n], &mut b.sdz[..n], &mut b.sdphi[..n]);
    let (motion, force) = (&mut b.motion[..n], &b.force[..n]);
    let (mass, inertia) = (&b.mass[..n], &b.inertia[..n]);
    let (x_ref, z_ref) = (&b.x_ref[..n], &b.z_ref[..n]);
    let mut acc = ElementEnergy::default();
    let mut moved = 0.0f64;
    for l in 0..n {
        let [mut fx, mut fz, moment] = force[l];
        // The ledger's view of the step before it is taken.
        let (vx_old, vz_old, omega_old) = (vx[l], vz[l], omega[l]);
        let (sdx_old, sdz_old, sdphi_old) = (sdx[l], sdz[l], sdphi[l]);
        match &mut motion[l] {
            Motion::Prescribed { vx: px, vz: pz } => {
                if ENERGY {
                    // The support pushes the model with -F (the reaction F is the model's force
                    // on it), over the trapezoidal displacement.
                    acc.before.support_work += -0.5 * (fx * sdx_old + fz * sdz_old);
                    acc.after.support_work += -0.5 * (fx * *px + fz * *pz) * dt;
                }
                vx[l] = *px;
                vz[l] = *pz;
                omega[l] = 0.0;
                sdx[l] = *px * dt;
                sdz[l] = *pz * dt;
                sdphi[l] = 0.0;
            }
            m @ (Motion::Free | Motion::Anchored(_)) => {
                let mut anchor_damping = None;
                if let Motion::Anchored(a) = m {
                    let (ux, uz) = (x[l] - a.x, z[l] - a.z);
                    let (cx, cz) = (a.damping * (vx[l] - a.vx), a.damping * (vz[l] - a.vz));
                    fx -= a.stiffness * ux + cx;
                    fz -= a.stiffness * uz + cz;
                    if ENERGY {
                        acc.anchor_strain += 0.5 * a.stiffness * (ux * ux + uz * uz);
                        let w = -0.5 * a.stiffness * (ux * a.vx + uz * a.vz) * dt;
                        acc.before.anchor_work += w;
                        acc.after.anchor_work += w;
                        anchor_damping = Some((cx, cz, a.vx, a.vz));
                    }
                    a.x += a.vx * dt;
                    a.z += a.vz * dt;
                }
                let m = mass[l];
                if GRAVITY {
                    fz -= m * input.gravity; // (2.2.13b)
                }
                (vx[l], sdx[l]) = advance::<PAPER, DAMPING>(vx[l], fx / m, eta, dt);
                (vz[l], sdz[l]) = advance::<PAPER, DAMPING>(vz[l], fz / m, eta, dt);
                if ROT {
                    let alpha = moment / inertia[l];
                    (omega[l], sdphi[l]) = advance::<PAPER, DAMPING>(omega[l], alpha, eta, dt);
                }
                if ENERGY {
                    let new = (vx[l], vz[l], omega[l], sdx[l], sdz[l], sdphi[l]);
                    let old = (vx_old, vz_old, omega_old, sdx_old, sdz_old, sdphi_old);
                    let body = (m, inertia[l], anchor_damping);
                    book_free::<PAPER, ROT, GRAVITY, DAMPING>(&mut acc, input, body, old, new);
                }
            }
        }
        // (2.3.5)
        x[l] += sdx[l];
        z[l] += sdz[l];
        if ROT {
            phi[l] += sdphi[l];
        }
        let (ux, uz) = (x[l] - x_ref[l], z[l] - z_ref[l]);
        moved = moved.max(ux * ux + uz * uz);
    }
    (acc, moved)
}

/// An anchor dashpot's force (cx, cz), N, and its anchor's velocity (vx, vz), m/s.
type AnchorDashpot = (f64, f64, f64, f64);

/// The ledger's shares of a free or anchored element's step: gravity's work, the damping
/// flows over half the last displacement and half the next, the kinetic energies.
/// `body` is (m, I, the anchor dashpot's (cx, cz, anchor vx, anchor vz) if any); `old` and
/// `new` are (vx, vz, omega, step dx, step dz, step dphi) before and after the step.
#[inline(always)]
fn book_free<const PAPER: bool, const ROT: bool, const GRAVITY: bool, const DAMPING: bool>(
    acc: &mut ElementEnergy,
    input: &ElementInputs,
    (m, inertia, anchor_damping): (f64, f64, Option<AnchorDashpot>),
    (vx_old, vz_old, omega_old, sdx_old, sdz_old, sdphi_old): (f64, f64, f64, f64, f64, f64),
    (vx, vz, omega, sdx, sdz, sdphi): (f64, f64, f64, f64, f64, f64),
) {
    let (dt, eta) = (input.dt, if DAMPING { input.global_damping } else { 0.0 });
    if GRAVITY {
        let w = -0.5 * m * input.gravity;
        acc.before.gravity_work += w * sdz_old;
        acc.after.gravity_work += w * sdz;
    }
    // A damping force F_d now, over half the last displacement and half the next.
    let (mut dfx, mut dfz, mut dm) = (0.0, 0.0, 0.0);
    if DAMPING {
        // -eta*m*v_mean (leapfrog), -eta*m*v_old (paper)
        let (dx, dz, dw) = if PAPER {
            (vx_old, vz_old, omega_old)
        } else {
            (
                0.5 * (vx_old + vx),
                0.5 * (vz_old + vz),
                0.5 * (omega_old + omega),
            )
        };
        let i_rot = if ROT { inertia } else { 0.0 };
        (dfx, dfz, dm) = (eta * m * dx, eta * m * dz, eta * i_rot * dw);
    }
    if DAMPING || anchor_damping.is_some() {
        let (cx, cz, avx, avz) = anchor_damping.unwrap_or_default();
        let half = |ux: f64, uz: f64, uphi: f64| {
            0.5 * (dfx * ux + dfz * uz + dm * uphi + cx * (ux - avx * dt) + cz * (uz - avz * dt))
        };
        acc.before.damping += half(sdx_old, sdz_old, sdphi_old);
        acc.after.damping += half(sdx, sdz, sdphi);
        // the anchor dashpot's force -c (v - v_a) works on the element over its displacement:
        // over the part relative to the anchor it dissipates (above), over the anchor's own
        // motion it is work the moving anchor puts in, half a step each side
        let dashpot_work = -0.5 * (cx * avx + cz * avz) * dt;
        acc.before.anchor_work += dashpot_work;
        acc.after.anchor_work += dashpot_work;
    }
    acc.kinetic += 0.5 * m * (vx_old * vx + vz_old * vz);
    if ROT {
        acc.rotational += 0.5 * inertia * omega_old * omega;
    }
}

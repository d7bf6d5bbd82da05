//! The element pass: each element sums its pair slots in a fixed order (FX, FZ, M of 2.2.13),
//! adds its body forces and is advanced by the integrator (2.3). Elements are independent, so the
//! pass runs in parallel and gives the same bits for any thread count.

use rayon::prelude::*;

use super::elements::{ElementSet, Motion};
use super::energy::{BLOCK, ElementEnergy};
use super::integrators::Integrator;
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
    let (dt, eta) = (input.dt, if DAMPING { input.global_damping } else { 0.0 });
    // A compile-time scheme: the match inside `advance` folds away.
    let integrator = if PAPER {
        Integrator::Paper
    } else {
        Integrator::Verlet
    };
    let offsets = &input.gather.offsets;
    let entries = &input.gather.entries;
    let c = chunk_len(x.len(), MIN_ELEMENTS_PER_TASK);
    (
        x.par_chunks_mut(c),
        z.par_chunks_mut(c),
        phi.par_chunks_mut(c),
        vx.par_chunks_mut(c),
        vz.par_chunks_mut(c),
        omega.par_chunks_mut(c),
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
                (xs, zs, phis, vxs, vzs, omegas, sdxs, sdzs, sdphis, motions, forces, sums),
            )| {
                input.isa.run(
                    #[inline(always)]
                    || {
                        let mut moved = 0.0f64;
                        let n = xs.len();
                        let lengths = [zs.len(), phis.len(), vxs.len(), vzs.len(), omegas.len()];
                        let more = [
                            sdxs.len(),
                            sdzs.len(),
                            sdphis.len(),
                            motions.len(),
                            forces.len(),
                        ];
                        // Equal lengths, checked once, let the compiler drop the per-element checks.
                        assert!(lengths.iter().chain(&more).all(|&l| l == n));
                        let first = chunk * c;
                        let (x_ref, z_ref) = (
                            &input.x_ref[first..first + n],
                            &input.z_ref[first..first + n],
                        );
                        let (mass, inertia) = (&mass[first..first + n], &inertia[first..first + n]);
                        let offsets = &offsets[first..first + n + 1];
                        let mut block = ElementEnergy::default();
                        for l in 0..n {
                            let (x, z, phi) = (&mut xs[l], &mut zs[l], &mut phis[l]);
                            let (vx, vz, omega) = (&mut vxs[l], &mut vzs[l], &mut omegas[l]);
                            let (sdx, sdz, sdphi) = (&mut sdxs[l], &mut sdzs[l], &mut sdphis[l]);
                            let (motion, force) = (&mut motions[l], &mut forces[l]);
                            // (2.2.13): the sum over this element's pairs, always in the same order.
                            let (mut fx, mut fz, mut moment) = (0.0, 0.0, 0.0);
                            for &half in &entries[offsets[l] as usize..offsets[l + 1] as usize] {
                                let f = &input.pair_force[half as usize];
                                fx += f[0];
                                fz += f[1];
                                moment += f[2];
                            }
                            *force = [fx, fz, moment];
                            // The ledger's view of the step before it is taken.
                            let (vx_old, vz_old, omega_old) = (*vx, *vz, *omega);
                            let (sdx_old, sdz_old, sdphi_old) = (*sdx, *sdz, *sdphi);
                            // The ledger's shares go straight into the block's sums (`energy.rs`).
                            let acc = &mut block;
                            match motion {
                                Motion::Prescribed { vx: px, vz: pz } => {
                                    if ENERGY {
                                        // The support pushes the model with -F (the reaction F is the
                                        // model's force on it), over the trapezoidal displacement.
                                        acc.before.support_work +=
                                            -0.5 * (fx * sdx_old + fz * sdz_old);
                                        acc.after.support_work += -0.5 * (fx * *px + fz * *pz) * dt;
                                    }
                                    *vx = *px;
                                    *vz = *pz;
                                    *omega = 0.0;
                                    *sdx = *px * dt;
                                    *sdz = *pz * dt;
                                    *sdphi = 0.0;
                                }
                                Motion::Free | Motion::Anchored(_) => {
                                    let mut anchor_damping = None;
                                    if let Motion::Anchored(a) = motion {
                                        let (ux, uz) = (*x - a.x, *z - a.z);
                                        let (cx, cz) =
                                            (a.damping * (*vx - a.vx), a.damping * (*vz - a.vz));
                                        fx -= a.stiffness * ux + cx;
                                        fz -= a.stiffness * uz + cz;
                                        if ENERGY {
                                            acc.anchor_strain +=
                                                0.5 * a.stiffness * (ux * ux + uz * uz);
                                            let w =
                                                -0.5 * a.stiffness * (ux * a.vx + uz * a.vz) * dt;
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
                                    let (v, d) =
                                        integrator.advance::<DAMPING>(*vx, fx / m, eta, dt);
                                    *vx = v;
                                    *sdx = d;
                                    let (v, d) =
                                        integrator.advance::<DAMPING>(*vz, fz / m, eta, dt);
                                    *vz = v;
                                    *sdz = d;
                                    if ROT {
                                        let alpha = moment / inertia[l];
                                        let (w, d) =
                                            integrator.advance::<DAMPING>(*omega, alpha, eta, dt);
                                        *omega = w;
                                        *sdphi = d;
                                    }
                                    if ENERGY {
                                        if GRAVITY {
                                            let w = -0.5 * m * input.gravity;
                                            acc.before.gravity_work += w * sdz_old;
                                            acc.after.gravity_work += w * *sdz;
                                        }
                                        // A damping force F_d now, over half the last displacement and
                                        // half the next.
                                        let (mut dfx, mut dfz, mut dm) = (0.0, 0.0, 0.0);
                                        if DAMPING {
                                            // -eta*m*v_mean (leapfrog), -eta*m*v_old (paper)
                                            let (dx, dz, dw) = if PAPER {
                                                (vx_old, vz_old, omega_old)
                                            } else {
                                                (
                                                    0.5 * (vx_old + *vx),
                                                    0.5 * (vz_old + *vz),
                                                    0.5 * (omega_old + *omega),
                                                )
                                            };
                                            let i_rot = if ROT { inertia[l] } else { 0.0 };
                                            (dfx, dfz, dm) =
                                                (eta * m * dx, eta * m * dz, eta * i_rot * dw);
                                        }
                                        if DAMPING || anchor_damping.is_some() {
                                            let (cx, cz, avx, avz) =
                                                anchor_damping.unwrap_or_default();
                                            let half = |ux: f64, uz: f64, uphi: f64| {
                                                0.5 * (dfx * ux
                                                    + dfz * uz
                                                    + dm * uphi
                                                    + cx * (ux - avx * dt)
                                                    + cz * (uz - avz * dt))
                                            };
                                            acc.before.damping += half(sdx_old, sdz_old, sdphi_old);
                                            acc.after.damping += half(*sdx, *sdz, *sdphi);
                                            // the anchor dashpot's force -c (v - v_a) works on the
                                            // element over its displacement: over the part relative to
                                            // the anchor it dissipates (above), over the anchor's own
                                            // motion it is work the moving anchor puts in, half a step
                                            // each side
                                            let dashpot_work = -0.5 * (cx * avx + cz * avz) * dt;
                                            acc.before.anchor_work += dashpot_work;
                                            acc.after.anchor_work += dashpot_work;
                                        }
                                        acc.kinetic += 0.5 * m * (vx_old * *vx + vz_old * *vz);
                                        if ROT {
                                            acc.rotational += 0.5 * inertia[l] * omega_old * *omega;
                                        }
                                    }
                                }
                            }
                            if ENERGY && ((l + 1).is_multiple_of(BLOCK) || l + 1 == n) {
                                sums[l / BLOCK] = std::mem::take(&mut block);
                            }
                            // (2.3.5)
                            *x += *sdx;
                            *z += *sdz;
                            if ROT {
                                *phi += *sdphi;
                            }
                            let (ux, uz) = (*x - x_ref[l], *z - z_ref[l]);
                            moved = moved.max(ux * ux + uz * uz);
                        }
                        moved
                    },
                )
            },
        )
        .reduce(|| 0.0, f64::max)
}

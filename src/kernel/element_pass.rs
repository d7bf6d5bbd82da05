//! The element pass: each element sums its pair slots in a fixed order (FX, FZ, M of 2.2.13),
//! adds its body forces and is advanced by the integrator (2.3). Elements are independent, so the
//! pass runs in parallel and gives the same bits for any thread count.

use rayon::prelude::*;

use super::elements::{ElementSet, Motion};
use super::integrators::Integrator;
use super::neighbours::GatherList;
use super::pair_pass::chunk_len;

/// The least elements per rayon task (see `pair_pass::chunk_len`).
pub const MIN_ELEMENTS_PER_TASK: usize = 4096;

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
}

/// Sums, integrates, and returns the largest squared displacement since the last neighbour
/// build. `force` receives each element's pair resultant [FX, FZ, M] (the reactions, without
/// body forces).
pub fn element_pass<
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
>(
    input: &ElementInputs,
    elements: &mut ElementSet,
    force: &mut [[f64; 3]],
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
    )
        .into_par_iter()
        .enumerate()
        .map(
            |(chunk, (xs, zs, phis, vxs, vzs, omegas, sdxs, sdzs, sdphis, motions, forces))| {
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
                    match motion {
                        Motion::Prescribed { vx: px, vz: pz } => {
                            *vx = *px;
                            *vz = *pz;
                            *omega = 0.0;
                            *sdx = *px * dt;
                            *sdz = *pz * dt;
                            *sdphi = 0.0;
                        }
                        Motion::Free | Motion::Anchored(_) => {
                            if let Motion::Anchored(a) = motion {
                                fx -= a.stiffness * (*x - a.x) + a.damping * (*vx - a.vx);
                                fz -= a.stiffness * (*z - a.z) + a.damping * (*vz - a.vz);
                                a.x += a.vx * dt;
                                a.z += a.vz * dt;
                            }
                            let m = mass[l];
                            if GRAVITY {
                                fz -= m * input.gravity; // (2.2.13b)
                            }
                            let (v, d) = integrator.advance::<DAMPING>(*vx, fx / m, eta, dt);
                            *vx = v;
                            *sdx = d;
                            let (v, d) = integrator.advance::<DAMPING>(*vz, fz / m, eta, dt);
                            *vz = v;
                            *sdz = d;
                            if ROT {
                                let alpha = moment / inertia[l];
                                let (w, d) = integrator.advance::<DAMPING>(*omega, alpha, eta, dt);
                                *omega = w;
                                *sdphi = d;
                            }
                        }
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
        .reduce(|| 0.0, f64::max)
}

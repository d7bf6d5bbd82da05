//! The element pass: each element sums its pair slots in a fixed order (FX, FZ, M of 2.2.13),
//! adds its body forces and is advanced by the integrator (2.3). Elements are independent, so the
//! pass runs in parallel and gives the same bits for any thread count.

use rayon::prelude::*;

use super::elements::{ElementSet, Motion};
use super::integrators::Integrator;
use super::neighbours::GatherList;

/// Elements per rayon task.
pub const MIN_ELEMENTS_PER_TASK: usize = 1024;

/// What the element pass reads besides the elements.
pub struct ElementInputs<'a> {
    /// Pair-force slots from the pair pass: [FX_i, FZ_i, M_i, M_j].
    pub pair_force: &'a [[f64; 4]],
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
    /// The scheme.
    pub integrator: Integrator,
}

/// Sums, integrates, and returns the largest squared displacement since the last neighbour
/// build. `force` receives each element's pair resultant [FX, FZ, M] (the reactions, without
/// body forces).
pub fn element_pass<const ROT: bool, const GRAVITY: bool, const DAMPING: bool>(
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
    let offsets = &input.gather.offsets;
    let entries = &input.gather.entries;
    (
        x.par_iter_mut(),
        z.par_iter_mut(),
        phi.par_iter_mut(),
        vx.par_iter_mut(),
        vz.par_iter_mut(),
        omega.par_iter_mut(),
        step_dx.par_iter_mut(),
        step_dz.par_iter_mut(),
        step_dphi.par_iter_mut(),
        motion.par_iter_mut(),
        force.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(MIN_ELEMENTS_PER_TASK)
        .map(|(e, (x, z, phi, vx, vz, omega, sdx, sdz, sdphi, motion, force))| {
            // (2.2.13): the sum over this element's pairs, always in the same order.
            let (mut fx, mut fz, mut moment) = (0.0, 0.0, 0.0);
            for &entry in &entries[offsets[e] as usize..offsets[e + 1] as usize] {
                let f = &input.pair_force[(entry >> 1) as usize];
                if entry & 1 == 0 {
                    fx += f[0];
                    fz += f[1];
                    moment += f[2];
                } else {
                    fx -= f[0];
                    fz -= f[1];
                    moment += f[3];
                }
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
                    let m = mass[e];
                    if GRAVITY {
                        fz -= m * input.gravity; // (2.2.13b)
                    }
                    let (v, d) = input.integrator.advance::<DAMPING>(*vx, fx / m, eta, dt);
                    *vx = v;
                    *sdx = d;
                    let (v, d) = input.integrator.advance::<DAMPING>(*vz, fz / m, eta, dt);
                    *vz = v;
                    *sdz = d;
                    if ROT {
                        let alpha = moment / inertia[e];
                        let (w, d) = input.integrator.advance::<DAMPING>(*omega, alpha, eta, dt);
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
            let (ux, uz) = (*x - input.x_ref[e], *z - input.z_ref[e]);
            ux * ux + uz * uz
        })
        .reduce(|| 0.0, f64::max)
}

//! The fracture demand of a model at rest: for each criterion (2.4.4; 2.4.5, 2.5.6, 2.5.7) the
//! value of beta or C at which its first intact pore spring would crack at this instant. The
//! `critical` stage reports it beside the values its ramps find.

use crate::kernel::contact_law::PairGeometry;
use crate::kernel::pore_law::shear_strain;
use crate::kernel::{PoreState, Simulation};

/// The largest pore-spring stretch R/L and the largest shear demand |f_ps| - mu*max(f_pn, 0)
/// (N) over the intact pore springs: the beta and the C at which the first would crack at
/// this instant (2.4.4, 2.4.5, 2.5.6, 2.5.7), and which springs they are.
pub fn fracture_demand(sim: &Simulation) -> Demand {
    let p = &sim.pore_springs;
    let e = &sim.elements;
    let mut d = Demand::default();
    for k in 0..p.len() {
        if p.state[k] != PoreState::Intact {
            continue;
        }
        let (i, j) = (p.i[k] as usize, p.j[k] as usize);
        let (dx, dz) = (e.x[j] - e.x[i], e.z[j] - e.z[i]);
        let r = dx.hypot(dz);
        let m = &sim.materials()[e.division[i] as usize];
        let scale = p.strength_of(k);
        // the stretch that would crack it, as a beta of the division: R/L = 1 + s*(beta - 1)
        let stretch = r / p.rest_length[k];
        let cracking_stretch = if scale.strain > 0.0 {
            1.0 + (stretch - 1.0) / scale.strain
        } else {
            f64::INFINITY
        };
        // the shear displacement as the kernel's pore law measures it
        let g = PairGeometry::new(dx, dz, 0.0, 0.0, 0.0);
        let rotation = e.radius[i] * e.phi[i] + e.radius[j] * e.phi[j] - p.rest_rotation[k];
        let radii = e.radius[i] + e.radius[j];
        let (rest_dx, rest_dz, l) = (p.rest_dx[k], p.rest_dz[k], p.rest_length[k]);
        let strain = shear_strain(&g, rest_dx, rest_dz, l, rotation, radii, m.pore_shear);
        let shear = m.pore_shear_stiffness * strain.s;
        let normal = m.pore_normal_stiffness * (p.rest_length[k] - r);
        let excess = shear.abs() - m.friction * scale.friction * normal.max(0.0);
        let cohesion = if scale.cohesion > 0.0 {
            excess / scale.cohesion
        } else {
            f64::INFINITY
        };
        if cracking_stretch > d.largest_stretch {
            d.largest_stretch = cracking_stretch;
            d.stretch_spring = k as u32;
        }
        if cohesion > d.shear_demand {
            d.shear_demand = cohesion;
            d.shear_spring = k as u32;
        }
    }
    d
}

/// See [`fracture_demand`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Demand {
    /// The largest R/L over intact springs, in the division's beta (strength factors undone):
    /// the beta below which the first would crack in tension.
    pub largest_stretch: f64,
    /// The spring with it.
    pub stretch_spring: u32,
    /// The largest shear excess over friction, in the division's C, N: the C below which the
    /// first would crack in shear.
    pub shear_demand: f64,
    /// The spring with it.
    pub shear_spring: u32,
}

impl Default for Demand {
    fn default() -> Self {
        Demand {
            largest_stretch: f64::NEG_INFINITY,
            stretch_spring: u32::MAX,
            shear_demand: f64::NEG_INFINITY,
            shear_spring: u32::MAX,
        }
    }
}

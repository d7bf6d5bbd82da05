//! The time step: the paper's rule and the bound that stability really needs (paper 3.3).
//!
//! The paper takes dt <= D_min/V (3.3.1). That is not sufficient: for Table 6.1 it allows
//! 1.6e-3 s while the square lattice's stiffest mode (elements counter-rotating against their
//! four bonded neighbours) is stable with leapfrog only below about 1.0e-3 s, and heavy dashpots
//! lower the limit further. We bound the highest frequency of the scene by Gershgorin's theorem
//! on the mass-normalised stiffness matrix M^(-1/2) K M^(-1/2) of every pair in reach (element
//! springs, pore springs, anchors; translation and rotation): omega_max^2 <= the largest
//! absolute row sum. The bound is exact for an isolated pair or a chain and conservative (by up
//! to about 30% for the square lattice) otherwise. Each degree of freedom's damping ratio xi,
//! from the same row sums of the damping matrix, then gives the largest stable omega*dt of the
//! integrator in use:
//!
//! - `verlet` (leapfrog with the dashpot on the last step's velocity): omega*dt <
//!   2*(sqrt(1 + xi^2) - xi), from the Jury conditions of its characteristic polynomial
//!   l^2 + (h^2 + 2 xi h - 2) l + (1 - 2 xi h).
//! - `paper`: the largest h for which the spectral radius of its 3x3 step map (position, old
//!   velocity, old increment) is at most 1, found by bisection on the Jury conditions. Undamped,
//!   the paper's scheme grows by sqrt(1 + h^2/2) per step at any dt; there we use the leapfrog
//!   limit h < 2 and the growth is the scene's to accept.

use super::effects::Effects;
use super::elements::{ElementSet, Motion};
use super::integrators::Integrator;
use super::material::{ContactConstants, Material};
use super::neighbours::ContactList;
use super::pore_springs::PoreSpringSet;

/// The result of the time-step check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityBound {
    /// The largest stable dt of the integrator in use, s (infinite when nothing is connected).
    pub dt_max: f64,
    /// The paper's rule D_min/V (3.3.1), s.
    pub dt_paper_rule: f64,
    /// The element whose degree of freedom sets `dt_max`.
    pub element: usize,
    /// Its division.
    pub division: u32,
    /// Its radius, m.
    pub radius: f64,
    /// Its mass, kg.
    pub mass: f64,
    /// omega_max^2 times its mass: the effective stiffness that sets the bound, N/m.
    pub stiffness: f64,
    /// The damping ratio of that degree of freedom.
    pub damping_ratio: f64,
    /// omega_max, rad/s.
    pub omega: f64,
    /// The integrator the bound is for.
    pub integrator: Integrator,
}

impl StabilityBound {
    /// The smaller of the two bounds.
    pub fn limit(&self) -> f64 {
        self.dt_max.min(self.dt_paper_rule)
    }

    /// Why `dt` is refused, or `None` if it is within both bounds.
    pub fn refusal(&self, dt: f64) -> Option<String> {
        if dt <= self.limit() {
            return None;
        }
        Some(format!(
            "dt = {dt:.4e} s is above the stability bound {:.4e} s of the '{}' integrator: \
             element {} (division {}, radius {} m, mass {:.1} kg) has the highest frequency, \
             omega = {:.1} rad/s from an effective stiffness of {:.4e} N/m with damping ratio \
             {:.3}; the paper's rule D_min/V (3.3.1) gives {:.4e} s. Use dt <= {:.4e} s.",
            self.dt_max,
            self.integrator.name(),
            self.element,
            self.division,
            self.radius,
            self.mass,
            self.omega,
            self.stiffness,
            self.damping_ratio,
            self.dt_paper_rule,
            self.limit()
        ))
    }
}

/// Largest stable omega*dt of leapfrog with a lagged dashpot of damping ratio `xi`.
pub fn verlet_limit(xi: f64) -> f64 {
    2.0 * ((1.0 + xi * xi).sqrt() - xi)
}

/// Whether the paper's scheme is stable (spectral radius <= 1) at omega*dt = `h` with damping
/// ratio `xi`, by the Jury conditions of its 3x3 step map.
pub fn paper_is_stable(h: f64, xi: f64) -> bool {
    // Columns of the map applied to the unit states (x_n, v_(n-1), dx_n), with omega = 1.
    let apply = |x: f64, v: f64, dx: f64| {
        let a = -x - 2.0 * xi * dx / h;
        let v_new = v + a * h;
        let dx_new = 0.5 * (v + v_new) * h;
        [x + dx_new, v_new, dx_new]
    };
    let c = [
        apply(1.0, 0.0, 0.0),
        apply(0.0, 1.0, 0.0),
        apply(0.0, 0.0, 1.0),
    ];
    let m = |r: usize, k: usize| c[k][r];
    let trace = m(0, 0) + m(1, 1) + m(2, 2);
    let minors = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) + m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0)
        + m(1, 1) * m(2, 2)
        - m(1, 2) * m(2, 1);
    let det = m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1))
        - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0))
        + m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
    // p(l) = l^3 + a2 l^2 + a1 l + a0
    let (a2, a1, a0) = (-trace, minors, -det);
    let p = |l: f64| ((l + a2) * l + a1) * l + a0;
    p(1.0) > 0.0 && p(-1.0) < 0.0 && a0.abs() < 1.0 && (a0 * a0 - 1.0).abs() > (a0 * a2 - a1).abs()
}

/// Largest stable omega*dt of the paper's scheme with damping ratio `xi` > 0.
pub fn paper_limit(xi: f64) -> f64 {
    if xi <= 0.0 {
        return 2.0;
    }
    // The stable set is an interval (0, h*]: scan for its end, then bisect.
    let steps = 400;
    let mut lo = 0.0;
    let mut hi = None;
    for s in 1..=steps {
        let h = 4.0 * s as f64 / steps as f64;
        if paper_is_stable(h, xi) {
            lo = h;
        } else {
            hi = Some(h);
            break;
        }
    }
    let Some(mut hi) = hi else {
        return lo;
    };
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if paper_is_stable(mid, xi) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Everything the check needs to know about the scene.
pub struct StabilityInputs<'a> {
    /// The elements.
    pub elements: &'a ElementSet,
    /// The pore springs (intact or cracked: both can carry compression).
    pub pores: &'a PoreSpringSet,
    /// The contact candidates (pairs in reach without a pore spring).
    pub contacts: &'a ContactList,
    /// The divisions' materials.
    pub materials: &'a [Material],
    /// The effects in force.
    pub effects: Effects,
    /// The integrator.
    pub integrator: Integrator,
    /// eta, global damping in force (1/s); it is lagged only in the paper's scheme.
    pub global_damping: f64,
}

/// The stability bound of a scene (see the module documentation).
pub fn stability_bound(s: &StabilityInputs) -> StabilityBound {
    let e = s.elements;
    let n = e.len();
    let mut k_row = vec![0.0f64; 3 * n];
    let mut c_row = vec![0.0f64; 3 * n];
    let free = |i: usize| !matches!(e.motion[i], Motion::Prescribed { .. });
    let inv_sqrt_mass = |i: usize| if free(i) { 1.0 / e.mass[i].sqrt() } else { 0.0 };
    let inv_sqrt_inertia = |i: usize| {
        if free(i) && s.effects.rotation {
            1.0 / e.inertia[i].sqrt()
        } else {
            0.0
        }
    };
    let mut add_pair = |i: usize, j: usize, kn: f64, ks: f64, cn: f64, cs: f64| {
        let (dx, dz) = (e.x[j] - e.x[i], e.z[j] - e.z[i]);
        let d = (dx * dx + dz * dz).sqrt();
        let (nx, nz) = if d > 0.0 {
            (dx / d, dz / d)
        } else {
            (1.0, 0.0)
        };
        let (mi, mj) = (inv_sqrt_mass(i), inv_sqrt_mass(j));
        let (ii, ij) = (inv_sqrt_inertia(i), inv_sqrt_inertia(j));
        let normal = [
            (3 * i, nx * mi),
            (3 * i + 1, nz * mi),
            (3 * j, -nx * mj),
            (3 * j + 1, -nz * mj),
        ];
        let shear = [
            (3 * i, -nz * mi),
            (3 * i + 1, nx * mi),
            (3 * i + 2, e.radius[i] * ii),
            (3 * j, nz * mj),
            (3 * j + 1, -nx * mj),
            (3 * j + 2, e.radius[j] * ij),
        ];
        let norm1 = |a: &[(usize, f64)]| a.iter().map(|p| p.1.abs()).sum::<f64>();
        let (n1, s1) = (norm1(&normal), norm1(&shear));
        for &(p, a) in &normal {
            k_row[p] += kn * a.abs() * n1;
            c_row[p] += cn * a.abs() * n1;
        }
        for &(p, a) in &shear {
            k_row[p] += ks * a.abs() * s1;
            c_row[p] += cs * a.abs() * s1;
        }
    };
    let fx = s.effects;
    let contact = |c: &ContactConstants| {
        let ks = if fx.friction { c.shear_stiffness } else { 0.0 };
        let (cn, cs) = if fx.contact_dashpots {
            (
                c.normal_damping,
                if fx.friction { c.shear_damping } else { 0.0 },
            )
        } else {
            (0.0, 0.0)
        };
        (c.normal_stiffness, ks, cn, cs)
    };
    for k in 0..s.pores.len() {
        let (i, j) = (s.pores.i[k] as usize, s.pores.j[k] as usize);
        let m = &s.materials[e.division[i] as usize];
        let (mut kn, mut ks, mut cn, mut cs) = contact(&ContactConstants::between(m, m));
        if fx.pore_springs {
            kn += m.pore_normal_stiffness;
            ks += m.pore_shear_stiffness;
            if fx.pore_dashpots {
                cn += m.pore_normal_damping;
                cs += m.pore_shear_damping;
            }
        }
        add_pair(i, j, kn, ks, cn, cs);
    }
    for c in 0..s.contacts.len() {
        let (i, j) = (s.contacts.i[c] as usize, s.contacts.j[c] as usize);
        let a = &s.materials[e.division[i] as usize];
        let b = &s.materials[e.division[j] as usize];
        let (kn, ks, cn, cs) = contact(&ContactConstants::between(a, b));
        add_pair(i, j, kn, ks, cn, cs);
    }
    let lagged_eta = if fx.global_damping && s.integrator == Integrator::Paper {
        s.global_damping
    } else {
        0.0
    };
    let mut bound = StabilityBound {
        dt_max: f64::INFINITY,
        dt_paper_rule: paper_rule(s.elements, s.materials),
        element: 0,
        division: e.division.first().copied().unwrap_or(0),
        radius: e.radius.first().copied().unwrap_or(0.0),
        mass: e.mass.first().copied().unwrap_or(0.0),
        stiffness: 0.0,
        damping_ratio: 0.0,
        omega: 0.0,
        integrator: s.integrator,
    };
    for i in 0..n {
        for p in 0..3 {
            let mut k = k_row[3 * i + p];
            let mut c = c_row[3 * i + p];
            if p < 2 && free(i) {
                if let Motion::Anchored(a) = e.motion[i] {
                    k += a.stiffness / e.mass[i];
                    c += a.damping / e.mass[i];
                }
                c += lagged_eta;
            }
            if k <= 0.0 {
                continue;
            }
            let omega = k.sqrt();
            let xi = c / (2.0 * omega);
            let h = match s.integrator {
                Integrator::Verlet => verlet_limit(xi),
                Integrator::Paper => paper_limit(xi),
            };
            let dt = h / omega;
            if dt < bound.dt_max {
                bound.dt_max = dt;
                bound.element = i;
                bound.division = e.division[i];
                bound.radius = e.radius[i];
                bound.mass = e.mass[i];
                bound.stiffness = k * e.mass[i];
                bound.damping_ratio = xi;
                bound.omega = omega;
            }
        }
    }
    bound
}

/// The paper's rule D_min/V (3.3.1) with V the fastest P-wave speed the divisions imply.
pub fn paper_rule(elements: &ElementSet, materials: &[Material]) -> f64 {
    let d_min = 2.0
        * elements
            .radius
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
    let v = materials
        .iter()
        .map(|m| m.p_wave_speed())
        .fold(0.0, f64::max);
    if v > 0.0 { d_min / v } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verlet_limit_is_two_undamped_and_falls_with_damping() {
        assert_eq!(verlet_limit(0.0), 2.0);
        assert!((verlet_limit(0.5) - 1.2360679774997898).abs() < 1e-12);
    }

    #[test]
    fn paper_limit_matches_the_spectral_radius_computed_independently() {
        // Reference values from the eigenvalues of the 3x3 map (numpy, 4,000-point scan).
        for (xi, expected) in [(0.05, 0.196), (0.2, 0.622), (0.5, 0.828), (1.0, 0.701)] {
            let h = paper_limit(xi);
            assert!((h - expected).abs() < 2e-3, "xi {xi}: {h} vs {expected}");
        }
    }
}

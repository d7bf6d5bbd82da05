//! The element contact: springs, dashpots and Coulomb friction between two discs
//! (paper 2.2.1-2.2.12), and the pair geometry it shares with the pore spring.
//!
//! Conventions (paper 2.2): the unit vector n = (cos a_ij, sin a_ij) points from i to j (2.2.3);
//! t is n turned a quarter counterclockwise. Normal forces are positive in compression, the
//! approach du_n is positive (2.2.4a), the tangential increment du_s is the motion of i's contact
//! point relative to j's along t, rotation included (2.2.4b).
//!
//! Sign of the resultants: the force on i is -f_n*n - f_s*t and its moment -r_i*f_s (on j:
//! +f_n*n + f_s*t and -r_j*f_s). The paper's (2.2.13) writes +f_s*t with M_i = +r_i*f_s, which
//! together with its own (2.2.4b) would push the contact further along the slip (a spring that
//! does not restore); we keep (2.2.4b) and apply the restoring sign. See README.md, "Where we
//! depart from the paper".

use super::energy::{PairEnergy, half_compliance, sliding_loss, spring_energy};
use super::material::ContactConstants;

/// Distance, direction and the relative displacement increments of one pair, computed once and
/// shared by its element contact and its pore spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairGeometry {
    /// R_ij, distance between centres (2.2.2), m.
    pub distance: f64,
    /// 1/R_ij, 1/m (0 for coincident centres).
    pub inverse_distance: f64,
    /// cos a_ij (2.2.3): the x component of the unit vector from i to j.
    pub nx: f64,
    /// sin a_ij (2.2.3): the z component of the unit vector from i to j.
    pub nz: f64,
    /// Delta u_n, approach during the last step (2.2.4a), m.
    pub approach: f64,
    /// Delta u_s, tangential slip during the last step, rotation included (2.2.4b), m.
    pub slip: f64,
}

impl PairGeometry {
    /// Geometry from the two centres and the last step's increments of i minus those of j
    /// (`ddx`, `ddz`) and the rotation term `rotation_increment` = r_i*dphi_i + r_j*dphi_j.
    /// Two elements at the same centre get the direction +x: no division by zero.
    #[inline(always)]
    pub fn new(dx: f64, dz: f64, ddx: f64, ddz: f64, rotation_increment: f64) -> PairGeometry {
        let distance = (dx * dx + dz * dz).sqrt();
        // one division for the direction and the pore spring's L/R
        let inverse_distance = if distance > 0.0 { 1.0 / distance } else { 0.0 };
        let (nx, nz) = if distance > 0.0 {
            (dx * inverse_distance, dz * inverse_distance)
        } else {
            (1.0, 0.0)
        };
        PairGeometry {
            distance,
            inverse_distance,
            nx,
            nz,
            approach: ddx * nx + ddz * nz,                   // (2.2.4a)
            slip: -ddx * nz + ddz * nx + rotation_increment, // (2.2.4b)
        }
    }

    /// The force on i and the moments on i and j from a normal force `normal` (compression
    /// positive) and a shear force `shear` (2.2.13, restoring sign), as [FX_i, FZ_i, M_i, M_j].
    #[inline(always)]
    pub fn resultants(&self, normal: f64, shear: f64, ri: f64, rj: f64) -> [f64; 4] {
        self.resultants_split(normal, shear, shear, ri, rj)
    }

    /// The same with the shear force on the centres (`shear`) and the one acting at the radii
    /// for the moments (`moment_shear`) apart: they differ for an intact pore spring whose
    /// shear force is the gradient of its energy (`pore_law::shear_strain`).
    #[inline(always)]
    pub fn resultants_split(
        &self,
        normal: f64,
        shear: f64,
        moment_shear: f64,
        ri: f64,
        rj: f64,
    ) -> [f64; 4] {
        [
            -normal * self.nx + shear * self.nz, // -f_n cos a - f_s (-sin a)
            -normal * self.nz - shear * self.nx, // -f_n sin a - f_s cos a
            -ri * moment_shear,
            -rj * moment_shear,
        ]
    }
}

/// Normal and shear force of the element contact (compression positive), updating the shear
/// history `shear_history` (f_es). `overlap` is r_i + r_j - R_ij; `rate` is 1/dt.
///
/// - Separation (2.2.1): R > r_i + r_j gives no force and clears the history (2.2.7, 2.2.11a).
/// - Normal spring in total form, f_en = k_en*(r_i + r_j - R): the sum of the increments
///   (2.2.5a, 2.2.6a) along the current normal without their drift; never tensile (2.2.7).
/// - Dashpots: a dashpot's force is its constant times the *current* relative velocity,
///   f_dn = c_en*du_n/dt and f_ds = c_es*du_s/dt, with du/dt the relative velocity over the last
///   step. Eq. (2.2.6b) read literally, f_dn += c_n*du_n/dt every step, would accumulate into a
///   spring of stiffness c_n/dt; we do not do that.
/// - Shear spring incremental, f_es += k_es*du_s (2.2.9a, 2.2.10a), capped at mu*f_en with the
///   dashpot dropped while sliding (2.2.11b, c).
///
/// `FRICTION` false leaves out the whole tangential response, `DASHPOT` false both dashpots.
/// `ENERGY` true adds the contact's strain and what it dissipated in this step to `energy`
/// (see `energy.rs`); false leaves `energy` untouched at no cost.
#[inline(always)]
pub fn element_contact<const FRICTION: bool, const DASHPOT: bool, const ENERGY: bool>(
    geometry: &PairGeometry,
    overlap: f64,
    constants: &ContactConstants,
    rate: f64,
    shear_history: &mut f64,
    energy: &mut PairEnergy,
) -> (f64, f64) {
    if overlap < 0.0 {
        if ENERGY && FRICTION && *shear_history != 0.0 && constants.shear_stiffness > 0.0 {
            // it held f_es^2/(2 k_es) at the step before, and its force there worked over the
            // half step after it (-f_es * slip / 2, the leapfrog's trapezoid): both are lost
            let h = half_compliance(constants.shear_stiffness);
            energy.friction +=
                spring_energy(*shear_history, h) + 0.5 * *shear_history * geometry.slip;
        }
        *shear_history = 0.0;
        return (0.0, 0.0);
    }
    let elastic_normal = constants.normal_stiffness * overlap;
    let normal = if DASHPOT {
        elastic_normal + constants.normal_damping * geometry.approach * rate
    } else {
        elastic_normal
    };
    if ENERGY {
        energy.element_strain += 0.5 * elastic_normal * overlap;
        if DASHPOT {
            let f = constants.normal_damping * geometry.approach * rate;
            energy.dashpot(f, 0.0, geometry.approach, 0.0);
        }
    }
    if !FRICTION {
        return (normal, 0.0);
    }
    let mut elastic_shear = *shear_history + constants.shear_stiffness * geometry.slip;
    let limit = constants.friction * elastic_normal;
    let shear = if elastic_shear.abs() > limit {
        if ENERGY {
            let h = half_compliance(constants.shear_stiffness);
            energy.friction += sliding_loss(*shear_history, elastic_shear, limit, h);
        }
        elastic_shear = limit.copysign(elastic_shear); // (2.2.11b)
        elastic_shear // (2.2.11c): no dashpot while sliding
    } else if DASHPOT {
        let f = constants.shear_damping * geometry.slip * rate;
        if ENERGY {
            energy.dashpot(0.0, f, 0.0, geometry.slip);
        }
        elastic_shear + f
    } else {
        elastic_shear
    };
    if ENERGY {
        let h = half_compliance(constants.shear_stiffness);
        energy.element_strain += spring_energy(elastic_shear, h);
    }
    *shear_history = elastic_shear;
    (normal, shear)
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: ContactConstants = ContactConstants {
        normal_stiffness: 1e8,
        shear_stiffness: 5e7,
        normal_damping: 1e5,
        shear_damping: 2e4,
        friction: 0.5,
    };

    #[test]
    fn apart_gives_nothing_and_clears_history() {
        let g = PairGeometry::new(3.0, 0.0, 0.0, 0.0, 0.0);
        let mut h = 7.0;
        assert_eq!(
            element_contact::<true, true, false>(
                &g,
                -0.01,
                &C,
                1e4,
                &mut h,
                &mut PairEnergy::default()
            ),
            (0.0, 0.0)
        );
        assert_eq!(h, 0.0);
    }

    #[test]
    fn shear_is_capped_by_coulomb_and_the_dashpot_dropped() {
        let g = PairGeometry::new(2.0, 0.0, 0.0, 0.01, 0.0); // slip 0.01 m along +t
        let mut h = 0.0;
        let (n, s) = element_contact::<true, true, false>(
            &g,
            1e-3,
            &C,
            1e4,
            &mut h,
            &mut PairEnergy::default(),
        );
        assert_eq!(n, 1e8 * 1e-3);
        assert_eq!(s, 0.5 * 1e5);
        assert_eq!(h, 0.5 * 1e5);
    }

    #[test]
    fn resultants_push_apart_and_restore_slip() {
        let g = PairGeometry::new(2.0, 0.0, 0.0, 0.0, 0.0);
        let f = g.resultants(10.0, 3.0, 1.0, 1.0);
        assert_eq!(f[0], -10.0); // i pushed away from j (j lies at +x)
        assert_eq!(f[1], -3.0); // positive slip of i along t = +z is resisted
        assert_eq!(f[2], -3.0);
    }

    #[test]
    fn coincident_centres_give_a_finite_direction() {
        let g = PairGeometry::new(0.0, 0.0, 0.1, 0.0, 0.0);
        assert_eq!((g.nx, g.nz, g.distance), (1.0, 0.0, 0.0));
        assert!(g.approach.is_finite());
    }
}

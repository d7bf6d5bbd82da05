//! Constants from wave speeds (paper section 3.1): the composite springs KN and KS from the
//! P- and S-wave speeds (3.1.2), split into element and pore parts (3.1.4), dashpots from
//! damping ratios (3.1.6). The strength parameters (alpha, beta, C, mu) are not derived.

use std::f64::consts::PI;

use super::material::Material;

/// Wave speeds and splitting ratios from which paper section 3.1 derives the constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveSpeedMaterial {
    /// rho, kg/m^2.
    pub density: f64,
    /// Vp, m/s (3.1.2a).
    pub p_wave_speed: f64,
    /// Vs, m/s (3.1.2b).
    pub s_wave_speed: f64,
    /// s_n = k_pn / k_en, 0..=1 (3.1.3a, c).
    pub normal_split: f64,
    /// s_s = k_ps / k_es, 0..=1 (3.1.3b, d).
    pub shear_split: f64,
    /// xi_en, damping ratio of normal dashpots (3.1.6a, c).
    pub normal_damping_ratio: f64,
    /// xi_es, damping ratio of tangential dashpots (3.1.6b, d).
    pub shear_damping_ratio: f64,
}

/// Strength parameters that section 3.1 does not derive: alpha, beta, C and mu.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strength {
    /// alpha (2.4.1).
    pub bond_reach: f64,
    /// beta (2.4.4).
    pub critical_strain: f64,
    /// C, N (2.4.5).
    pub cohesion: f64,
    /// mu (2.2.11b, 2.4.5).
    pub friction: f64,
}

impl Material {
    /// Constants from wave speeds, section 3.1: KN and KS from (3.1.2), split into element and
    /// pore parts (3.1.4), dashpots from damping ratios (3.1.6) for elements of mass
    /// `reference_mass` (the paper's m in 3.1.5). Strength parameters are passed through.
    pub fn from_wave_speeds(
        waves: WaveSpeedMaterial,
        reference_mass: f64,
        strength: Strength,
    ) -> Material {
        let kn = 0.25 * PI * waves.density * waves.p_wave_speed.powi(2); // (3.1.2a)
        let ks = 0.25 * PI * waves.density * waves.s_wave_speed.powi(2); // (3.1.2b)
        let k_en = kn / (1.0 + waves.normal_split); // (3.1.4a)
        let k_pn = kn * waves.normal_split / (1.0 + waves.normal_split); // (3.1.4b)
        let k_es = ks / (1.0 + waves.shear_split); // (3.1.4c)
        let k_ps = ks * waves.shear_split / (1.0 + waves.shear_split); // (3.1.4d)
        let dashpot = |ratio: f64, k: f64| 2.0 * ratio * (reference_mass * k).sqrt();
        Material {
            density: waves.density,
            element_normal_stiffness: k_en,
            element_shear_stiffness: k_es,
            element_normal_damping: dashpot(waves.normal_damping_ratio, k_en), // (3.1.6a)
            element_shear_damping: dashpot(waves.shear_damping_ratio, k_es),   // (3.1.6b)
            pore_normal_stiffness: k_pn,
            pore_shear_stiffness: k_ps,
            pore_normal_damping: dashpot(waves.normal_damping_ratio, k_pn), // (3.1.6c)
            pore_shear_damping: dashpot(waves.shear_damping_ratio, k_ps),   // (3.1.6d)
            bond_reach: strength.bond_reach,
            critical_strain: strength.critical_strain,
            cohesion: strength.cohesion,
            friction: strength.friction,
            pore_shear: Default::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wave_speed_constants_reproduce_the_wave_speeds() {
        let waves = WaveSpeedMaterial {
            density: 2650.0,
            p_wave_speed: 3000.0,
            s_wave_speed: 1700.0,
            normal_split: 0.1,
            shear_split: 0.1,
            normal_damping_ratio: 0.5,
            shear_damping_ratio: 0.5,
        };
        let strength = Strength {
            bond_reach: 1.1,
            critical_strain: 1.1,
            cohesion: 1e6,
            friction: 0.6,
        };
        let m = Material::from_wave_speeds(waves, 1000.0, strength);
        assert!((m.p_wave_speed() - 3000.0).abs() < 1e-9);
        assert!((m.s_wave_speed() - 1700.0).abs() < 1e-9);
        assert!((m.pore_normal_stiffness / m.element_normal_stiffness - 0.1).abs() < 1e-12);
        let c = 2.0 * 0.5 * (1000.0 * m.element_normal_stiffness).sqrt();
        assert_eq!(m.element_normal_damping, c);
    }
}

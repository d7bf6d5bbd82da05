//! Material parameters of one division (the paper's element type `NTP`, section 2.1).
//!
//! Every element belongs to one division; pore springs are set only between elements of the
//! same division (2.4.1), so their constants come from that division. A contact between elements
//! of two divisions uses [`ContactConstants::between`].
//!
//! All quantities are SI. The model is 2D: a disc's "mass per unit area" `density` is in kg/m^2
//! (2.3.2), so stiffnesses are N/m and dashpot constants N s/m, exactly as in Tables 4.2.2 and 6.1.

use std::f64::consts::PI;

/// The material of one division. Stages may change a division's parameters between steps
/// (for example lowering `critical_strain` and `cohesion` over time, paper 5.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// rho, mass per unit area of a disc, kg/m^2: m = rho*pi*r^2, I = rho*pi*r^4/2 (2.3.2).
    pub density: f64,
    /// k_en, element spring in the normal direction, N/m (2.2.5a).
    pub element_normal_stiffness: f64,
    /// k_es, element spring in the tangential direction, N/m (2.2.9a).
    pub element_shear_stiffness: f64,
    /// c_en, element dashpot in the normal direction, N s/m (2.2.5b).
    pub element_normal_damping: f64,
    /// c_es, element dashpot in the tangential direction, N s/m (2.2.9b).
    pub element_shear_damping: f64,
    /// k_pn, pore spring in the normal direction, N/m (2.5.4).
    pub pore_normal_stiffness: f64,
    /// k_ps, pore spring in the tangential direction, N/m (2.5.5).
    pub pore_shear_stiffness: f64,
    /// c_pn, pore dashpot in the normal direction, N s/m (3.1.6c).
    pub pore_normal_damping: f64,
    /// c_ps, pore dashpot in the tangential direction, N s/m (3.1.6d).
    pub pore_shear_damping: f64,
    /// alpha, pore springs are set where R0 <= alpha*(ri + rj) (2.4.1). alpha <= 1 sets none.
    pub bond_reach: f64,
    /// beta, an intact pore spring cracks in tension when R >= beta*L (2.4.4).
    pub critical_strain: f64,
    /// C (C_EDEM), cohesive force of an intact pore spring, N (2.4.5, 3.2.5).
    pub cohesion: f64,
    /// mu = tan(phi), friction coefficient of element contacts (2.2.11b) and of pore springs
    /// (2.4.5, 2.5.6).
    pub friction: f64,
}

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

impl Material {
    /// The names of the fields, in the order of [`Material::values`].
    pub const FIELDS: [&'static str; 13] = [
        "density",
        "element_normal_stiffness",
        "element_shear_stiffness",
        "element_normal_damping",
        "element_shear_damping",
        "pore_normal_stiffness",
        "pore_shear_stiffness",
        "pore_normal_damping",
        "pore_shear_damping",
        "bond_reach",
        "critical_strain",
        "cohesion",
        "friction",
    ];

    /// Every field, in the order of [`Material::FIELDS`].
    pub fn values(&self) -> [f64; 13] {
        [
            self.density,
            self.element_normal_stiffness,
            self.element_shear_stiffness,
            self.element_normal_damping,
            self.element_shear_damping,
            self.pore_normal_stiffness,
            self.pore_shear_stiffness,
            self.pore_normal_damping,
            self.pore_shear_damping,
            self.bond_reach,
            self.critical_strain,
            self.cohesion,
            self.friction,
        ]
    }

    /// The material of `values` in the order of [`Material::FIELDS`].
    pub fn from_values(v: [f64; 13]) -> Material {
        Material {
            density: v[0],
            element_normal_stiffness: v[1],
            element_shear_stiffness: v[2],
            element_normal_damping: v[3],
            element_shear_damping: v[4],
            pore_normal_stiffness: v[5],
            pore_shear_stiffness: v[6],
            pore_normal_damping: v[7],
            pore_shear_damping: v[8],
            bond_reach: v[9],
            critical_strain: v[10],
            cohesion: v[11],
            friction: v[12],
        }
    }

    /// Composite normal constant KN = k_en + k_pn (3.1.4a + 3.1.4b).
    pub fn composite_normal_stiffness(&self) -> f64 {
        self.element_normal_stiffness + self.pore_normal_stiffness
    }

    /// Composite shear constant KS = k_es + k_ps (3.1.4c + 3.1.4d).
    pub fn composite_shear_stiffness(&self) -> f64 {
        self.element_shear_stiffness + self.pore_shear_stiffness
    }

    /// The P-wave speed that the constants imply, Vp = sqrt(4*KN/(pi*rho)), inverting (3.1.2a).
    pub fn p_wave_speed(&self) -> f64 {
        (4.0 * self.composite_normal_stiffness() / (PI * self.density)).sqrt()
    }

    /// The S-wave speed that the constants imply, Vs = sqrt(4*KS/(pi*rho)), inverting (3.1.2b).
    pub fn s_wave_speed(&self) -> f64 {
        (4.0 * self.composite_shear_stiffness() / (PI * self.density)).sqrt()
    }

    /// Mass of a disc of radius `radius`, m = rho*pi*r^2 (2.3.2a).
    pub fn disc_mass(&self, radius: f64) -> f64 {
        self.density * PI * radius * radius
    }

    /// Moment of inertia of a disc, I = rho*pi*r^4/2 (2.3.2b).
    pub fn disc_inertia(&self, radius: f64) -> f64 {
        0.5 * self.density * PI * radius.powi(4)
    }

    /// The density that makes the given constants carry the P wave at `p_wave_speed`:
    /// rho = 4*KN/(pi*Vp^2) with KN = k_en + k_pn, inverting (3.1.2a). For Table 6.1
    /// (KN = 1.8e9 N/m, Vp = 3,050 m/s) this is 246.4 kg/m^2, 4,838 kg per 2.5 m disc.
    pub fn density_for_p_wave_speed(composite_normal_stiffness: f64, p_wave_speed: f64) -> f64 {
        4.0 * composite_normal_stiffness / (PI * p_wave_speed * p_wave_speed)
    }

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
        }
    }

    /// Table 6.1 of the paper (the section-6 fault model) as printed, with the density derived
    /// from Vp = 3.05 km/s (see [`Material::density_for_p_wave_speed`]). Note: c_en = 2.0e7 N s/m
    /// as printed; it damps every contact about five times over-critically and is probably a
    /// misprint of Table 4.2.2's 2.0e6.
    pub fn paper_table_6_1() -> Material {
        let k_en = 9.0e8;
        let k_pn = 9.0e8;
        Material {
            density: Material::density_for_p_wave_speed(k_en + k_pn, 3050.0),
            element_normal_stiffness: k_en,
            element_shear_stiffness: 3.0e8,
            element_normal_damping: 2.0e7,
            element_shear_damping: 1.2e6,
            pore_normal_stiffness: k_pn,
            pore_shear_stiffness: 9.0e8,
            pore_normal_damping: 0.0,
            pore_shear_damping: 0.0,
            bond_reach: 1.1,
            critical_strain: 1.10,
            cohesion: 5.0e12,
            friction: 2.0,
        }
    }

    /// Checks that every parameter is finite and in range; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        // Everything but beta must be finite and >= 0, the density > 0.
        let fields = Material::FIELDS
            .iter()
            .zip(self.values())
            .filter(|(name, _)| **name != "critical_strain")
            .map(|(name, value)| (*name, value, *name != "density"));
        for (name, value, zero_ok) in fields {
            if !value.is_finite() || value < 0.0 || (!zero_ok && value == 0.0) {
                let want = if zero_ok { ">= 0" } else { "> 0" };
                return Err(format!("{name} = {value}: must be finite and {want}"));
            }
        }
        if !(self.critical_strain.is_finite() && self.critical_strain > 1.0) {
            return Err(format!(
                "critical_strain = {}: beta must be finite and > 1 (R >= beta*L breaks, 2.4.4)",
                self.critical_strain
            ));
        }
        Ok(())
    }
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

/// Constants of an element contact (element springs, dashpots and friction, 2.2.5-2.2.12).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactConstants {
    /// k_en, N/m.
    pub normal_stiffness: f64,
    /// k_es, N/m.
    pub shear_stiffness: f64,
    /// c_en, N s/m.
    pub normal_damping: f64,
    /// c_es, N s/m.
    pub shear_damping: f64,
    /// mu.
    pub friction: f64,
}

impl ContactConstants {
    /// Constants of a contact between elements of divisions `a` and `b`. The paper never mixes
    /// divisions in a contact; we choose the harmonic mean 2ab/(a+b) for springs and dashpots
    /// (it is `a` when both are equal, and the softer side dominates, like springs in series) and
    /// the smaller friction coefficient.
    pub fn between(a: &Material, b: &Material) -> ContactConstants {
        let mean = |x: f64, y: f64| {
            if x + y > 0.0 {
                2.0 * x * y / (x + y)
            } else {
                0.0
            }
        };
        if a == b {
            return ContactConstants {
                normal_stiffness: a.element_normal_stiffness,
                shear_stiffness: a.element_shear_stiffness,
                normal_damping: a.element_normal_damping,
                shear_damping: a.element_shear_damping,
                friction: a.friction,
            };
        }
        ContactConstants {
            normal_stiffness: mean(a.element_normal_stiffness, b.element_normal_stiffness),
            shear_stiffness: mean(a.element_shear_stiffness, b.element_shear_stiffness),
            normal_damping: mean(a.element_normal_damping, b.element_normal_damping),
            shear_damping: mean(a.element_shear_damping, b.element_shear_damping),
            friction: a.friction.min(b.friction),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_6_1_density_gives_the_expected_element_mass() {
        let m = Material::paper_table_6_1();
        assert!((m.density - 246.4).abs() < 0.1, "rho = {}", m.density);
        assert!((m.disc_mass(2.5) - 4838.0).abs() < 1.0);
        assert!((m.p_wave_speed() - 3050.0).abs() < 1e-9);
    }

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

    #[test]
    fn mixed_contact_constants_are_harmonic_means() {
        let a = Material::paper_table_6_1();
        let mut b = a;
        b.element_normal_stiffness = 3.0e8;
        b.friction = 0.5;
        let c = ContactConstants::between(&a, &b);
        assert!((c.normal_stiffness - 2.0 * 9e8 * 3e8 / 12e8).abs() < 1e-3);
        assert_eq!(c.friction, 0.5);
        assert_eq!(ContactConstants::between(&a, &a).normal_stiffness, 9e8);
    }

    #[test]
    fn validation_names_the_bad_field() {
        let mut m = Material::paper_table_6_1();
        m.critical_strain = 1.0;
        assert!(m.validate().unwrap_err().contains("critical_strain"));
        let mut m = Material::paper_table_6_1();
        m.density = f64::NAN;
        assert!(m.validate().unwrap_err().contains("density"));
    }
}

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
    /// How an intact pore spring's shear force follows from its shear displacement
    /// (default: [`PoreShear::Conservative`]).
    pub pore_shear: PoreShear,
}

/// The shear law of an intact pore spring (2.5.3, 2.5.5). Both book the strain energy
/// 1/2 k_ps s^2 of a shear displacement s; they differ in s and in how its force acts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PoreShear {
    /// s = -L*theta + (L/(r_i + r_j))*(r_i*dphi_i + r_j*dphi_j), theta the bond's turn since it
    /// was set: the force on the centres is k_ps*s*L/R along the tangent and the moments
    /// k_ps*s*L/(r_i + r_j)*r_i, r_j, the exact gradient of the energy. Linear and angular
    /// momentum and energy are conserved by the intact spring (a rigid rotation of the pair
    /// strains nothing). For touching discs (L = r_i + r_j, the section-6 lattice) the
    /// rotation term is the paper's r_i*phi_i + r_j*phi_j.
    #[default]
    Conservative,
    /// The paper's (2.5.3) as the code first read it: s = -L*sin(theta) + (r_i*dphi_i +
    /// r_j*dphi_j), the force k_ps*s along the tangent on the centres and at the contact
    /// radii. Not the gradient of 1/2 k_ps s^2 (the factor L/R and theta against sin(theta)):
    /// the energy ledger does not close with it; kept for comparison.
    PaperLiteral,
}

impl PoreShear {
    /// The name pipeline files and tables use.
    pub fn as_str(self) -> &'static str {
        match self {
            PoreShear::Conservative => "conservative",
            PoreShear::PaperLiteral => "paper-literal",
        }
    }

    /// The law called `name`.
    pub fn from_name(name: &str) -> Option<PoreShear> {
        match name {
            "conservative" => Some(PoreShear::Conservative),
            "paper-literal" => Some(PoreShear::PaperLiteral),
            _ => None,
        }
    }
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

    /// The paper's symbol of each field, in the order of [`Material::FIELDS`]: what pipeline
    /// files may write instead of the name, and what messages call a field the user did not
    /// write.
    pub const SYMBOLS: [&'static str; 13] = [
        "rho", "k_en", "k_es", "c_en", "c_es", "k_pn", "k_ps", "c_pn", "c_ps", "alpha", "beta",
        "C", "mu",
    ];

    /// The unit of each field, in the order of [`Material::FIELDS`].
    pub const UNITS: [&'static str; 13] = [
        "kg/m^2", "N/m", "N/m", "N s/m", "N s/m", "N/m", "N/m", "N s/m", "N s/m", "1", "1", "N",
        "1",
    ];

    /// The field named `name` or written as its symbol.
    pub fn field_index(name: &str) -> Option<usize> {
        Material::FIELDS
            .iter()
            .position(|f| *f == name)
            .or_else(|| Material::SYMBOLS.iter().position(|s| *s == name))
    }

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

    /// The material of `values` in the order of [`Material::FIELDS`], with the default
    /// pore-shear law.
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
            pore_shear: PoreShear::default(),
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
            pore_shear: PoreShear::default(),
        }
    }

    /// Table 4.2.2 of the paper (the crust model of section 4). Its density is not printed; we
    /// use the one Table 6.1's constants imply (246.4 kg/m^2) so the two models share a mass
    /// scale.
    pub fn paper_table_4_2_2() -> Material {
        Material {
            density: Material::paper_table_6_1().density,
            element_normal_stiffness: 9.0e8,
            element_shear_stiffness: 3.0e8,
            element_normal_damping: 2.0e6,
            element_shear_damping: 1.2e6,
            pore_normal_stiffness: 9.0e7,
            pore_shear_stiffness: 3.0e7,
            pore_normal_damping: 0.0,
            pore_shear_damping: 0.0,
            bond_reach: 1.1,
            critical_strain: 1.1,
            cohesion: 5.0e12,
            friction: 2.0,
            pore_shear: PoreShear::default(),
        }
    }

    /// Checks that every parameter is finite and in range; the error names the field.
    pub fn validate(&self) -> Result<(), MaterialError> {
        for (k, value) in self.values().into_iter().enumerate() {
            let requirement = match Material::FIELDS[k] {
                "density" if !(value.is_finite() && value > 0.0) => "finite and > 0",
                "critical_strain" if !(value.is_finite() && value > 1.0) => {
                    "finite and > 1 (an intact pore spring cracks when R >= beta*L, 2.4.4)"
                }
                "density" | "critical_strain" => continue,
                _ if !(value.is_finite() && value >= 0.0) => "finite and >= 0",
                _ => continue,
            };
            return Err(MaterialError {
                field: Material::FIELDS[k],
                symbol: Material::SYMBOLS[k],
                value,
                requirement,
            });
        }
        Ok(())
    }
}

/// A material parameter out of range.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialError {
    /// The field (one of [`Material::FIELDS`]).
    pub field: &'static str,
    /// Its symbol in the paper (one of [`Material::SYMBOLS`]).
    pub symbol: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must be.
    pub requirement: &'static str,
}

impl std::fmt::Display for MaterialError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} = {}: must be {}",
            self.symbol, self.value, self.requirement
        )
    }
}

impl std::error::Error for MaterialError {}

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
        let e = m.validate().unwrap_err();
        assert_eq!((e.field, e.symbol), ("critical_strain", "beta"));
        assert!(
            e.to_string()
                .starts_with("beta = 1: must be finite and > 1"),
            "{e}"
        );
        let mut m = Material::paper_table_6_1();
        m.density = f64::NAN;
        assert_eq!(m.validate().unwrap_err().field, "density");
        let mut m = Material::paper_table_6_1();
        m.element_normal_damping = -1.0;
        assert_eq!(m.validate().unwrap_err().symbol, "c_en");
    }
}

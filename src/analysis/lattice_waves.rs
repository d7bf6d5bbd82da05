//! Wave speeds of the square lattice of equal touching discs (the paper's fault model, 6.1),
//! from its constants: what a rupture speed is compared with.
//!
//! Along a row of discs at spacing d and mass m, a long compressional wave travels at
//! d*sqrt(k/m) with k the normal stiffness of a bond. In compression k = k_en + k_pn (contact
//! and pore spring), which is the paper's Vp (3.1.2a) when d = 2r; in tension the contact
//! opens and k = k_pn, so Vp/sqrt(2) for Table 6.1. A long transverse wave sees the shear
//! springs through the rolling of the discs: in uniform shear each disc turns by half the
//! relative offset, each bond carries half of it, and the speed is d*sqrt(k_s/(2m)) with
//! k_s = k_es + k_ps (touching) or k_ps (open). `tests/it/wave_speed.rs` checks the chain formula
//! against a simulated pulse.

use crate::kernel::Material;

/// The lattice's wave speeds, m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeWaves {
    /// Compressional, contacts closed: d*sqrt((k_en + k_pn)/m).
    pub p_compression: f64,
    /// Compressional, contacts open (pore springs alone): d*sqrt(k_pn/m).
    pub p_tension: f64,
    /// Transverse, contacts closed: d*sqrt((k_es + k_ps)/(2m)).
    pub s_compression: f64,
    /// Transverse, contacts open: d*sqrt(k_ps/(2m)).
    pub s_tension: f64,
}

/// The wave speeds of a square lattice of discs of mass `mass` at spacing `spacing`.
pub fn lattice_waves(m: &Material, spacing: f64, mass: f64) -> LatticeWaves {
    let speed = |k: f64| spacing * (k / mass).sqrt();
    LatticeWaves {
        p_compression: speed(m.element_normal_stiffness + m.pore_normal_stiffness),
        p_tension: speed(m.pore_normal_stiffness),
        s_compression: speed(0.5 * (m.element_shear_stiffness + m.pore_shear_stiffness)),
        s_tension: speed(0.5 * m.pore_shear_stiffness),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_6_1_lattice_carries_vp_in_compression_and_vp_over_root_two_in_tension() {
        let m = Material::paper_table_6_1();
        let w = lattice_waves(&m, 5.0, m.disc_mass(2.5));
        assert!((w.p_compression - 3050.0).abs() < 1e-6);
        assert!((w.p_tension - 3050.0 / 2f64.sqrt()).abs() < 1e-6);
        assert!(w.s_tension < w.s_compression && w.s_compression < w.p_tension);
    }
}

//! Small scenes shared by the physics tests.
#![allow(dead_code)]

use edem_pipe::kernel::*;

/// A material whose discs of radius 1 m weigh exactly `mass` kg, with the given springs and
/// no dashpots; pore springs reach alpha = 1.1; strengths high.
pub fn material(mass: f64, k_en: f64, k_pn: f64) -> Material {
    Material {
        density: mass / std::f64::consts::PI,
        element_normal_stiffness: k_en,
        element_shear_stiffness: 0.5 * k_en,
        element_normal_damping: 0.0,
        element_shear_damping: 0.0,
        pore_normal_stiffness: k_pn,
        pore_shear_stiffness: k_pn,
        pore_normal_damping: 0.0,
        pore_shear_damping: 0.0,
        bond_reach: 1.1,
        critical_strain: 1.5,
        cohesion: 1e30,
        friction: 0.5,
        pore_shear: PoreShear::Conservative,
    }
}

/// A configuration with only the given effects.
pub fn config(dt: f64, integrator: Integrator, effects: Effects) -> SceneConfig {
    let mut c = SceneConfig::new(dt, 0.1);
    c.integrator = integrator;
    c.effects = effects;
    c
}

/// Two discs of radius 1 m on the x axis.
pub fn two_discs(x0: f64, x1: f64, m0: Motion, m1: Motion, material: &Material) -> ElementSet {
    let mut e = ElementSet::default();
    e.push(x0, 0.0, 1.0, 0, material, m0);
    e.push(x1, 0.0, 1.0, 0, material, m1);
    e
}

/// The paper's fault-model lattice (5 x 300, Table 6.1) with bonded neighbours, bottom row
/// fixed and the top row driven sideways at `top_speed`; the rest free.
pub fn sheared_lattice(material: Material, top_speed: f64) -> (ElementSet, PoreSpringSet) {
    sheared_lattice_sized(5, 300, material, top_speed)
}

/// The same lattice, `rows` x `columns`.
pub fn sheared_lattice_sized(
    rows: usize,
    columns: usize,
    material: Material,
    top_speed: f64,
) -> (ElementSet, PoreSpringSet) {
    let supports = LatticeSupports {
        bottom_row: true,
        top_row: true,
        end_columns: false,
    };
    let mut lattice = square_lattice(rows, columns, 2.5, 5.0, supports, 0, &material);
    for &t in &lattice.top {
        lattice.elements.set_velocity(t as usize, top_speed, 0.0);
    }
    let pores = PoreSpringSet::bond(&lattice.elements, &[material]);
    (lattice.elements, pores)
}

/// Effects with only pore springs (and normal element springs, always present).
pub fn pore_springs_only() -> Effects {
    Effects {
        pore_springs: true,
        ..Effects::NONE
    }
}

/// Uniform numbers in [0, 1) from a seeded ChaCha8 stream.
pub struct Uniform(rand_chacha::ChaCha8Rng);

impl Uniform {
    pub fn new(seed: u64) -> Uniform {
        use rand_chacha::rand_core::SeedableRng;
        Uniform(rand_chacha::ChaCha8Rng::seed_from_u64(seed))
    }

    pub fn next(&mut self) -> f64 {
        use rand_chacha::rand_core::Rng;
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` discs of radius 0.5..1.5 m placed at random (overlapping) in a `side` x `side` box.
pub fn random_discs(n: usize, side: f64, seed: u64, motion: Motion, m: &Material) -> ElementSet {
    let mut u = Uniform::new(seed);
    let mut e = ElementSet::default();
    for _ in 0..n {
        let (x, z, r) = (u.next() * side, u.next() * side, 0.5 + u.next());
        e.push(x, z, r, 0, m, motion);
    }
    e
}

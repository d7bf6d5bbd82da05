//! A disabled effect gives the same result as the same scene with that effect's coefficients
//! at zero: the specialised passes compute the same physics, minus the effect.

use crate::scenes::*;
use edem_pipe::kernel::*;

fn run(material: Material, effects: Effects, eta: f64, gravity: f64) -> Simulation {
    let (e, pores) = sheared_lattice(material, 0.5);
    let mut c = SceneConfig::new(5e-5, 0.25);
    c.effects = effects;
    c.global_damping = eta;
    c.gravity = gravity;
    let mut sim = Simulation::new(e, pores, vec![material], c).unwrap();
    sim.run(400);
    sim
}

fn assert_same(a: &Simulation, b: &Simulation, what: &str) {
    let (x, y) = (&a.elements, &b.elements);
    assert!(
        x.x == y.x && x.z == y.z && x.phi == y.phi,
        "{what}: positions differ"
    );
    assert!(
        x.vx == y.vx && x.vz == y.vz && x.omega == y.omega,
        "{what}: velocities differ"
    );
}

fn base() -> Material {
    let mut m = Material::paper_table_6_1();
    m.element_normal_damping = 2.0e6;
    m.pore_normal_damping = 1e5;
    m.pore_shear_damping = 1e5;
    m
}

#[test]
fn gravity_off_equals_gravity_on_with_g_zero() {
    let on = Effects {
        gravity: true,
        ..Effects::default()
    };
    assert_same(
        &run(base(), Effects::default(), 0.0, 9.8),
        &run(base(), on, 0.0, 0.0),
        "gravity",
    );
    assert_ne!(
        run(base(), on, 0.0, 9.8).elements.z,
        run(base(), on, 0.0, 0.0).elements.z
    );
}

#[test]
fn global_damping_off_equals_on_with_eta_zero() {
    let on = Effects {
        global_damping: true,
        ..Effects::default()
    };
    assert_same(
        &run(base(), Effects::default(), 3.0, 0.0),
        &run(base(), on, 0.0, 0.0),
        "damping",
    );
}

#[test]
fn contact_dashpots_off_equal_zero_contact_dashpots() {
    let mut zero = base();
    zero.element_normal_damping = 0.0;
    zero.element_shear_damping = 0.0;
    let off = Effects {
        contact_dashpots: false,
        ..Effects::default()
    };
    assert_same(
        &run(base(), off, 0.0, 0.0),
        &run(zero, Effects::default(), 0.0, 0.0),
        "dashpots",
    );
    assert_ne!(
        run(base(), Effects::default(), 0.0, 0.0).elements.x,
        run(zero, Effects::default(), 0.0, 0.0).elements.x
    );
}

#[test]
fn pore_dashpots_off_equal_zero_pore_dashpots() {
    let mut zero = base();
    zero.pore_normal_damping = 0.0;
    zero.pore_shear_damping = 0.0;
    let off = Effects {
        pore_dashpots: false,
        ..Effects::default()
    };
    assert_same(
        &run(base(), off, 0.0, 0.0),
        &run(zero, Effects::default(), 0.0, 0.0),
        "pore dashpots",
    );
}

#[test]
fn friction_off_equals_zero_tangential_element_springs() {
    let mut zero = base();
    zero.element_shear_stiffness = 0.0;
    zero.element_shear_damping = 0.0;
    let off = Effects {
        friction: false,
        ..Effects::default()
    };
    assert_same(
        &run(base(), off, 0.0, 0.0),
        &run(zero, Effects::default(), 0.0, 0.0),
        "friction",
    );
}

#[test]
fn pore_springs_off_equal_zero_stiffness_unbreakable_pore_springs() {
    let mut zero = base();
    zero.pore_normal_stiffness = 0.0;
    zero.pore_shear_stiffness = 0.0;
    zero.pore_normal_damping = 0.0;
    zero.pore_shear_damping = 0.0;
    let off = Effects {
        pore_springs: false,
        ..Effects::default()
    };
    assert_same(
        &run(base(), off, 0.0, 0.0),
        &run(zero, Effects::default(), 0.0, 0.0),
        "pore springs",
    );
}

//! A disabled effect gives the same result as the same scene with that effect's coefficients
//! at zero: the specialised passes compute the same physics, minus the effect. The scenes here
//! compute every effect they are configured with (`derive_effects: false`), so the general
//! pass is the one compared; the last tests check that a scene leaves out what its constants
//! make zero, and that doing so changes no bit.

use crate::scenes::*;
use edem_pipe::kernel::*;

fn run(material: Material, effects: Effects, eta: f64, gravity: f64) -> Simulation {
    run_derived(material, effects, eta, gravity, false)
}

fn run_derived(
    material: Material,
    effects: Effects,
    eta: f64,
    gravity: f64,
    derive: bool,
) -> Simulation {
    let (e, pores) = sheared_lattice(material, 0.5);
    let mut c = SceneConfig::new(5e-5, 0.25);
    c.derive_effects = derive;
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

#[test]
fn a_zero_coefficient_selects_the_pass_without_its_term() {
    let mut zero = base();
    zero.element_normal_damping = 0.0;
    zero.element_shear_damping = 0.0;
    let derived = run_derived(zero, Effects::default(), 0.0, 0.0, true);
    let active = derived.active_effects();
    assert!(
        !active.contact_dashpots,
        "c_en = c_es = 0: no contact dashpots"
    );
    assert!(active.pore_dashpots && active.pore_springs && active.friction);
    // what ran is what was active
    assert_eq!(derived.effects_ran(), active);
    // one of the two coefficients is enough to keep the term
    let mut shear_only = zero;
    shear_only.element_shear_damping = 1e5;
    let kept = run_derived(shear_only, Effects::default(), 0.0, 0.0, true);
    assert!(kept.active_effects().contact_dashpots);
    // the pore dashpots likewise, and a model without pore springs runs without them
    let mut no_pore_damping = base();
    no_pore_damping.pore_normal_damping = 0.0;
    no_pore_damping.pore_shear_damping = 0.0;
    let sim = run_derived(no_pore_damping, Effects::default(), 0.0, 0.0, true);
    assert!(!sim.active_effects().pore_dashpots);
    let (e, _) = sheared_lattice(base(), 0.5);
    let bare = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![base()],
        SceneConfig::new(5e-5, 0.25),
    )
    .unwrap();
    assert!(!bare.active_effects().pore_springs);
    // asked to compute everything, the scene does
    let general = run(zero, Effects::default(), 0.0, 0.0);
    assert!(general.active_effects().contact_dashpots);
}

#[test]
fn leaving_a_zero_term_out_changes_no_bit() {
    let mut zero = base();
    zero.element_normal_damping = 0.0;
    zero.element_shear_damping = 0.0;
    zero.pore_normal_damping = 0.0;
    zero.pore_shear_damping = 0.0;
    let derived = run_derived(zero, Effects::default(), 0.0, 0.0, true);
    let general = run_derived(zero, Effects::default(), 0.0, 0.0, false);
    assert!(!derived.active_effects().contact_dashpots && !derived.active_effects().pore_dashpots);
    assert!(general.active_effects().contact_dashpots && general.active_effects().pore_dashpots);
    assert_same(&derived, &general, "derived against general");
    assert_eq!(derived.pore_springs, general.pore_springs);
    assert_eq!(derived.force, general.force);
}

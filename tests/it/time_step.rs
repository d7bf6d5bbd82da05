//! dt above the stability bound is refused with a message that names the bound and its cause.

use crate::scenes::*;
use edem_pipe::kernel::*;

#[test]
fn dt_above_the_stability_bound_is_refused_with_a_clear_message() {
    let m = Material::paper_table_6_1();
    let (e, pores) = sheared_lattice(m, 0.0);
    let bound = {
        let sim = Simulation::new(
            e.clone(),
            pores.clone(),
            vec![m],
            SceneConfig::new(1e-5, 0.25),
        )
        .unwrap();
        sim.stability()
    };
    assert!(
        bound.dt_max < bound.dt_paper_rule,
        "the paper's rule is not sufficient here"
    );
    let err = Simulation::new(
        e.clone(),
        pores.clone(),
        vec![m],
        SceneConfig::new(1.1 * bound.dt_max, 0.25),
    )
    .unwrap_err();
    let KernelError::UnstableTimeStep(message) = err else {
        panic!("expected a time-step refusal, got {err:?}");
    };
    for fragment in [
        "stability bound",
        "'verlet' integrator",
        "radius 2.5 m",
        "N/m",
        "D_min/V",
        "Use dt <=",
    ] {
        assert!(
            message.contains(fragment),
            "message lacks '{fragment}': {message}"
        );
    }
    let mut c = SceneConfig::new(1.1 * bound.dt_max, 0.25);
    c.allow_unstable_dt = true;
    assert!(
        Simulation::new(e, pores, vec![m], c).is_ok(),
        "an explicit override runs"
    );
}

#[test]
fn pair_bound_is_two_over_omega_for_an_undamped_pair() {
    let m = material(1000.0, 1e8, 1e8);
    let e = two_discs(0.0, 2.0, Motion::FIXED, Motion::Free, &m);
    let pores = PoreSpringSet::bond(&e, &[m]);
    let sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(1e-5, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    // Touching and bonded: k = k_en + k_pn against a fixed disc.
    let expected = 2.0 / (2e8f64 / 1000.0).sqrt();
    assert!((sim.stability().dt_max / expected - 1.0).abs() < 1e-12);
}

#[test]
fn lattice_bound_stays_below_the_true_limit_and_a_stable_dt_runs_without_growth() {
    // Undamped Table 6.1 lattice: the bound is conservative, so 0.95 of it must stay bounded.
    let mut m = Material::paper_table_6_1();
    m.element_normal_damping = 0.0;
    m.element_shear_damping = 0.0;
    let (e, pores) = sheared_lattice(m, 0.0);
    let mut probe = SceneConfig::new(1e-6, 0.25);
    probe.effects.contact_dashpots = false;
    let dt = 0.95
        * Simulation::new(e.clone(), pores.clone(), vec![m], probe)
            .unwrap()
            .stability()
            .dt_max;
    let mut c = probe;
    c.dt = dt;
    let mut e = e;
    for i in 0..e.len() {
        if !e.motion[i].is_support() {
            e.vx[i] = 1e-3 * ((i * 7919) % 13) as f64; // rough initial velocities
        }
    }
    let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
    let ke0 = sim.kinetic_energy();
    sim.run(20_000);
    assert!(
        sim.kinetic_energy() < 10.0 * ke0,
        "energy grew: {} -> {}",
        ke0,
        sim.kinetic_energy()
    );
}

#[test]
fn a_material_change_that_breaks_the_bound_is_refused_and_leaves_the_model_unchanged() {
    let m = Material::paper_table_6_1();
    let (e, pores) = sheared_lattice(m, 0.0);
    let mut sim = Simulation::new(e, pores, vec![m], SceneConfig::new(5e-5, 0.25)).unwrap();
    let mut weaker = m;
    weaker.critical_strain = 1.05;
    weaker.cohesion = 5.0e9;
    sim.set_material(0, weaker).unwrap();
    assert_eq!(
        sim.materials()[0],
        weaker,
        "lowering beta and C is accepted"
    );
    let mut stiffer = weaker;
    stiffer.pore_normal_stiffness *= 1e4; // omega up about 70-fold: the dashpots no longer set the bound
    let err = sim.set_material(0, stiffer).unwrap_err();
    assert!(matches!(err, KernelError::UnstableTimeStep(_)), "{err}");
    assert_eq!(
        sim.materials()[0],
        weaker,
        "the refused change is not applied"
    );
}

#[test]
fn pore_springs_added_after_construction_act_like_ones_set_before() {
    let m = material(1000.0, K_TEST, K_TEST);
    let e = two_discs(0.0, 2.1, Motion::FIXED, Motion::Free, &m);
    let pores = PoreSpringSet::bond(&e, &[m]);
    let mut e_moved = e.clone();
    e_moved.x[1] = 2.15;
    let c = config(1e-4, Integrator::Verlet, pore_springs_only());
    let mut before = Simulation::new(e_moved.clone(), pores.clone(), vec![m], c).unwrap();
    let mut after = Simulation::new(e_moved, PoreSpringSet::default(), vec![m], c).unwrap();
    after.pore_springs = pores;
    before.run(50);
    after.run(50);
    assert_eq!(before.elements, after.elements);
    assert!(before.elements.x[1] < 2.15, "the spring pulled");
}

const K_TEST: f64 = 1e8;

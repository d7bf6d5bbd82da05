//! Support elements and global damping against analytic answers: an anchored element
//! oscillates at sqrt(k/m), a fixed support's reaction balances the load on it, global damping
//! decays velocities as exp(-eta*t) and the at-rest test sees it.

use crate::scenes::*;
use edem_pipe::kernel::*;

#[test]
fn anchored_element_oscillates_at_the_restoring_spring_frequency() {
    let m = material(1000.0, 1e8, 0.0);
    let anchor = Anchor {
        x: 0.0,
        z: 0.0,
        vx: 0.0,
        vz: 0.0,
        stiffness: 4e6,
        damping: 0.0,
    };
    let mut e = ElementSet::default();
    e.push(0.01, 0.0, 1.0, 0, &m, Motion::Anchored(anchor));
    let dt = 1e-5;
    let mut sim = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![m],
        config(dt, Integrator::Verlet, Effects::NONE),
    )
    .unwrap();
    // Count upward zero crossings of x over 2 s.
    let (mut crossings, mut first, mut last, mut prev) = (0u32, 0.0, 0.0, sim.elements.x[0]);
    for _ in 0..200_000 {
        sim.step();
        let x = sim.elements.x[0];
        if prev < 0.0 && x >= 0.0 {
            if crossings == 0 {
                first = sim.time;
            }
            last = sim.time;
            crossings += 1;
        }
        prev = x;
    }
    let period = (last - first) / (crossings - 1) as f64;
    let expected = 2.0 * std::f64::consts::PI * (1000.0f64 / 4e6).sqrt();
    assert!(
        (period / expected - 1.0).abs() < 1e-3,
        "period {period}, expected {expected}"
    );
}

#[test]
fn fixed_support_reaction_balances_the_weight_resting_on_it() {
    let mut m = material(1000.0, 1e8, 0.0);
    m.element_normal_damping = 2.0 * 0.5 * (1000.0f64 * 1e8).sqrt();
    let mut e = ElementSet::default();
    e.push(0.0, 0.0, 1.0, 0, &m, Motion::FIXED);
    e.push(0.0, 2.0, 1.0, 0, &m, Motion::Free);
    let effects = Effects {
        gravity: true,
        contact_dashpots: true,
        ..Effects::NONE
    };
    let mut sim = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![m],
        config(1e-5, Integrator::Verlet, effects),
    )
    .unwrap();
    sim.run(100_000);
    let (fx, fz) = sim.reaction(&[0]);
    let weight = 1000.0 * STANDARD_GRAVITY;
    assert!(fx.abs() < 1e-9 * weight);
    assert!(
        (fz + weight).abs() < 1e-6 * weight,
        "reaction {fz} N, weight {weight} N"
    );
    assert!(sim.is_at_rest(4e-3));
}

#[test]
fn global_damping_decays_velocity_as_exp_minus_eta_t_and_brings_the_model_to_rest() {
    let m = material(1000.0, 1e8, 0.0);
    for integrator in [Integrator::Verlet, Integrator::Paper] {
        let mut e = ElementSet::default();
        e.push(0.0, 0.0, 1.0, 0, &m, Motion::Free);
        e.set_velocity(0, 1.0, 0.0);
        let effects = Effects {
            global_damping: true,
            ..Effects::NONE
        };
        let mut c = config(1e-4, integrator, effects);
        c.global_damping = 2.0;
        let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
        sim.run(10_000); // 1 s
        let expected = (-2.0f64).exp();
        let v = sim.elements.vx[0];
        assert!(
            (v / expected - 1.0).abs() < 1e-3,
            "{integrator:?}: v {v}, expected {expected}"
        );
        assert!(!sim.is_at_rest(4e-3));
        sim.run(20_000);
        assert!(
            sim.is_at_rest(4e-3),
            "{integrator:?}: at rest after 3 s: {}",
            sim.mean_free_speed()
        );
    }
}

#[test]
fn an_element_ejected_at_high_speed_neither_panics_nor_grows_memory() {
    let m = material(1000.0, 1e8, 1e8);
    let mut e = random_discs(400, 60.0, 3, Motion::Free, &m);
    e.set_velocity(17, 3.0e8, -1.0e8); // leaves the model at once, far beyond any sensible domain
    let mut c = config(1e-5, Integrator::Verlet, Effects::default());
    c.allow_unstable_dt = true;
    let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
    let list = sim.neighbours.contacts.len();
    for _ in 0..2_000 {
        sim.step();
    }
    assert!(
        sim.elements.x[17] > 5e6,
        "the element flew away: x = {}",
        sim.elements.x[17]
    );
    assert!(sim.elements.x[17].is_finite());
    assert!(sim.neighbours.builds > 1000, "its motion forces rebuilds");
    assert!(
        sim.neighbours.contacts.len() < 4 * list.max(100),
        "the lists stay bounded"
    );
}

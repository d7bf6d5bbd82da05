//! Element contacts against analytic answers: elastic rebound, restitution, Coulomb sliding.

use crate::scenes::*;
use edem_pipe::kernel::*;

/// Runs a head-on collision of two free discs of 1,000 kg (each approaching at 1 m/s) and
/// returns (relative rebound speed / approach speed, contact duration in s).
fn head_on(c_en: f64) -> (f64, f64) {
    let mut m = material(1000.0, 1e8, 0.0);
    m.element_normal_damping = c_en;
    // 1 m apart, ten skins: the contact can only form through a neighbour rebuild.
    let mut e = two_discs(0.0, 3.0, Motion::Free, Motion::Free, &m);
    e.set_velocity(0, 1.0, 0.0);
    e.set_velocity(1, -1.0, 0.0);
    let effects = Effects {
        contact_dashpots: c_en > 0.0,
        ..Effects::NONE
    };
    let dt = 1e-6;
    let mut sim = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![m],
        config(dt, Integrator::Verlet, effects),
    )
    .unwrap();
    let mut contact_steps = 0u64;
    let mut touched = false;
    for _ in 0..2_000_000 {
        sim.step();
        let in_contact = sim.force[0][0] != 0.0;
        touched |= in_contact;
        contact_steps += in_contact as u64;
        if touched && !in_contact {
            break;
        }
    }
    assert!(
        touched && sim.neighbours.builds > 1,
        "the new contact formed after a rebuild"
    );
    let rebound = sim.elements.vx[1] - sim.elements.vx[0];
    (rebound / 2.0, contact_steps as f64 * dt)
}

#[test]
fn undamped_head_on_rebounds_at_approach_speed_after_half_a_period() {
    let (ratio, duration) = head_on(0.0);
    eprintln!("undamped head-on: rebound/approach {ratio:.6}, contact {duration:.6e} s");
    assert!((ratio - 1.0).abs() < 1e-3, "rebound/approach = {ratio}");
    let m_eff: f64 = 500.0;
    let expected = std::f64::consts::PI * (m_eff / 1e8).sqrt();
    assert!(
        (duration / expected - 1.0).abs() < 0.01,
        "contact lasted {duration} s, expected {expected} s"
    );
}

#[test]
fn damped_head_on_has_the_linear_dashpot_restitution() {
    let xi: f64 = 0.3;
    let c = 2.0 * xi * (500.0f64 * 1e8).sqrt();
    let (ratio, _) = head_on(c);
    eprintln!("damped head-on: restitution {ratio:.6}");
    let expected = (-std::f64::consts::PI * xi / (1.0 - xi * xi).sqrt()).exp();
    assert!(
        (ratio / expected - 1.0).abs() < 0.01,
        "restitution {ratio}, expected {expected}"
    );
}

#[test]
fn disc_sliding_on_a_fixed_support_under_gravity_decelerates_at_mu_g() {
    // The support is one fixed disc so large (radius 10 km) that its top is flat over the
    // 0.1 m the slider travels; rotation is off, so the slider slides and does not roll.
    let mut m = material(1000.0, 1e8, 0.0);
    m.friction = 0.4;
    let g = STANDARD_GRAVITY;
    let ground = 1e4;
    let overlap = 1000.0 * g / 1e8; // at rest in z: k*overlap = m*g
    let mut e = ElementSet::default();
    e.push(0.0, -ground, ground, 0, &m, Motion::FIXED);
    e.push(0.0, 1.0 - overlap, 1.0, 0, &m, Motion::Free);
    e.set_velocity(1, 1.0, 0.0);
    let effects = Effects {
        gravity: true,
        friction: true,
        ..Effects::NONE
    };
    let dt = 1e-5;
    let mut sim = Simulation::new(
        e,
        PoreSpringSet::default(),
        vec![m],
        config(dt, Integrator::Verlet, effects),
    )
    .unwrap();
    sim.run(2_000);
    let (t1, v1) = (sim.time, sim.elements.vx[1]);
    sim.run(15_000);
    let (t2, v2) = (sim.time, sim.elements.vx[1]);
    assert!(v2 > 0.0, "still sliding");
    let deceleration = -(v2 - v1) / (t2 - t1);
    let expected = 0.4 * g;
    eprintln!("sliding: deceleration {deceleration:.6} m/s^2, mu*g {expected:.6}");
    assert!(
        (deceleration / expected - 1.0).abs() < 0.01,
        "deceleration {deceleration}, expected {expected}"
    );
    assert!(
        sim.neighbours.builds > 1,
        "the slider moved past the skin: lists were rebuilt"
    );
}

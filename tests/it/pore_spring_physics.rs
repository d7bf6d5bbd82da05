//! Pore springs break at the paper's criteria, with the cause recorded, and a cracked spring
//! carries compression but never tension.

use crate::scenes::*;
use edem_pipe::kernel::*;

const K: f64 = 1e8;

#[test]
fn pore_spring_breaks_in_tension_at_beta_times_rest_length_within_one_step() {
    let mut m = material(1000.0, K, K);
    m.critical_strain = 1.05;
    let speed = 0.1;
    let e = two_discs(
        0.0,
        2.0,
        Motion::FIXED,
        Motion::Prescribed { vx: speed, vz: 0.0 },
        &m,
    );
    let pores = PoreSpringSet::bond(&e, &[m]);
    assert_eq!(pores.len(), 1);
    let dt = 1e-4;
    let mut sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(dt, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    let breaks = sim.run(20_000);
    assert_eq!(breaks, 1);
    let event = sim.take_break_events()[0];
    assert_eq!(event.cause, BreakCause::Tension);
    let beta_l = 1.05 * 2.0;
    let r_at = |step: u64| 2.0 + speed * dt * step as f64;
    assert!(
        r_at(event.step) >= beta_l - 1e-12,
        "broke before R reached beta*L"
    );
    assert!(
        r_at(event.step - 1) < beta_l,
        "broke later than one step after R = beta*L"
    );
    assert!(
        (2.0 * event.x - r_at(event.step)).abs() < 1e-9,
        "midpoint recorded"
    );
    assert!((event.normal_force + K * (r_at(event.step) - 2.0)).abs() < 1e-3 * K);
    assert_eq!(sim.pore_springs.state[0], PoreState::Cracked);
    assert_eq!(sim.pore_springs.cause[0], Some(BreakCause::Tension));
}

#[test]
fn pore_spring_breaks_in_shear_at_cohesion_plus_friction_times_compression() {
    let mut m = material(1000.0, K, K);
    m.cohesion = 2e5;
    m.friction = 0.5;
    let speed = 0.01;
    let mut e = two_discs(
        0.0,
        2.0,
        Motion::FIXED,
        Motion::Prescribed { vx: 0.0, vz: speed },
        &m,
    );
    let pores = PoreSpringSet::bond(&e, &[m]);
    e.x[1] = 1.99; // compress the pore spring by 1 cm: f_pn = 1e6 N
    let dt = 1e-4;
    let mut sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(dt, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    assert_eq!(sim.run(20_000), 1);
    let event = sim.take_break_events()[0];
    assert_eq!(event.cause, BreakCause::Shear);
    let limit = m.cohesion + m.friction * event.normal_force;
    assert!(
        event.normal_force > 0.9e6,
        "under compression: {}",
        event.normal_force
    );
    assert!(event.shear_force.abs() > limit);
    assert!(
        event.shear_force.abs() - limit <= K * speed * dt * 1.01,
        "broke more than one step late: |f_ps| {} vs limit {limit}",
        event.shear_force.abs()
    );
}

#[test]
fn pore_spring_in_tension_breaks_in_shear_above_cohesion_alone() {
    let mut m = material(1000.0, K, K);
    m.cohesion = 2e5;
    let mut e = two_discs(
        0.0,
        2.0,
        Motion::FIXED,
        Motion::Prescribed { vx: 0.0, vz: 0.01 },
        &m,
    );
    let pores = PoreSpringSet::bond(&e, &[m]);
    e.x[1] = 2.01; // tension
    let mut sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(1e-4, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    sim.run(20_000);
    let event = sim.take_break_events()[0];
    assert_eq!(event.cause, BreakCause::Shear);
    assert!(event.normal_force < 0.0);
    assert!(event.shear_force.abs() > 2e5 && event.shear_force.abs() <= 2e5 + K * 1e-6 * 1.01);
}

/// One step of two fixed discs (radius 1) bonded at 2.1 m, with disc 1 moved to `x1`;
/// returns the x force on disc 1.
fn force_on_second_disc(x1: f64, cracked: bool) -> f64 {
    let m = material(1000.0, K, K);
    let mut e = two_discs(0.0, 2.1, Motion::FIXED, Motion::FIXED, &m);
    let mut pores = PoreSpringSet::bond(&e, &[m]);
    if cracked {
        pores.crack(0, BreakCause::Tension, 0);
    }
    e.x[1] = x1;
    let mut sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(1e-4, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    sim.step();
    sim.force[1][0]
}

#[test]
fn cracked_pore_spring_carries_compression_but_no_tension() {
    // Between R = 2.0 and L = 2.1 only the pore spring acts (the discs do not touch).
    let pushed = force_on_second_disc(2.05, true);
    assert!(
        (pushed - K * 0.05).abs() < 1e-6 * K,
        "compression carried: {pushed}"
    );
    assert_eq!(
        force_on_second_disc(2.15, true),
        0.0,
        "no tension once cracked"
    );
    let pulled = force_on_second_disc(2.15, false);
    assert!(
        (pulled + K * 0.05).abs() < 1e-6 * K,
        "intact spring pulls: {pulled}"
    );
}

/// Steps until a two-disc pore spring pulled apart at 0.1 m/s breaks, with a strength factor.
fn tension_break_step(strength: StrengthScale) -> (u64, usize) {
    let mut m = material(1000.0, K, K);
    m.critical_strain = 1.05;
    let e = two_discs(
        0.0,
        2.0,
        Motion::FIXED,
        Motion::Prescribed { vx: 0.1, vz: 0.0 },
        &m,
    );
    let mut pores = PoreSpringSet::bond(&e, &[m]);
    pores.set_strength(0, strength);
    let mut sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(1e-4, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    sim.run(40_000);
    let events = sim.take_break_events();
    (events[0].step, events.len())
}

#[test]
fn a_strength_factor_scales_the_strain_to_failure_of_one_pore_spring() {
    // beta = 1.05 and L = 2 m: R = 2.1 m at factor 1; factor 2 doubles the strain: R = 2.2 m
    let (same, n) = tension_break_step(StrengthScale::SAME);
    assert_eq!(n, 1);
    let (doubled, _) = tension_break_step(StrengthScale {
        strain: 2.0,
        ..StrengthScale::SAME
    });
    let r = |step: u64| 2.0 + 0.1 * 1e-4 * step as f64;
    assert!(r(same) >= 2.1 - 1e-12 && r(same - 1) < 2.1);
    assert!(r(doubled) >= 2.2 - 1e-12 && r(doubled - 1) < 2.2);
}

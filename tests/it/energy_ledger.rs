//! The energy ledger against analytic answers: a linear undamped system conserves its leapfrog
//! energy to rounding; a damped oscillator dissipates exactly what it had; a support that
//! compresses a spring puts in the work 1/2 k d^2 that the spring then holds; gravity puts in
//! m g h; a pore spring that cracks releases 1/2 k_pn ((beta - 1) L)^2; and a scene that does
//! not ask for the ledger has none and moves the same.

use crate::scenes::*;
use edem_pipe::kernel::*;

const MASS: f64 = 1000.0;
const K: f64 = 1e8;

fn ledger(sim: &Simulation) -> EnergyLedger {
    *sim.energy().expect("the scene keeps a ledger")
}

fn with_ledger(mut c: SceneConfig) -> SceneConfig {
    c.energy_ledger = true;
    c
}

#[test]
fn undamped_linear_oscillator_conserves_its_leapfrog_energy_to_rounding() {
    let m = material(MASS, K, K);
    let mut e = two_discs(0.0, 2.1, Motion::FIXED, Motion::Free, &m);
    let v0 = 10.0; // amplitude v0/omega = 3.2 cm: the discs never touch
    e.set_velocity(1, v0, 0.0);
    let pores = PoreSpringSet::bond(&e, &[m]);
    let omega = (K / MASS).sqrt();
    let c = with_ledger(config(0.1 / omega, Integrator::Verlet, pore_springs_only()));
    let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
    let steps = 20_000;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        sim.step();
        worst = worst.max(ledger(&sim).relative_balance_error().abs());
    }
    let l = ledger(&sim);
    // 1/2 m v^2 of the start, to O(h^2) (the shadow energy differs from it by that much)
    let e0 = 0.5 * MASS * v0 * v0;
    assert!((l.initial / e0 - 1.0).abs() < 0.01, "{} vs {e0}", l.initial);
    // Rounding: the position near 2.1 m carries eps*2.1 per step as a random walk; the
    // energy's relative error is twice the displacement's.
    let rounding = 4.0 * (steps as f64).sqrt() * f64::EPSILON * 2.1 / (v0 / omega);
    eprintln!(
        "undamped oscillator: worst balance error {worst:.3e}, rounding bound {rounding:.3e}"
    );
    assert!(
        worst < rounding,
        "balance error {worst:e} above rounding {rounding:e}"
    );
}

#[test]
fn damped_oscillator_dissipates_what_it_had() {
    let mut m = material(MASS, K, K);
    // damping ratio 0.1 on the pore spring alone
    m.pore_normal_damping = 2.0 * 0.1 * (MASS * K).sqrt();
    let mut e = two_discs(0.0, 2.1, Motion::FIXED, Motion::Free, &m);
    e.set_velocity(1, 0.01, 0.0);
    let pores = PoreSpringSet::bond(&e, &[m]);
    let omega = (K / MASS).sqrt();
    let effects = Effects {
        pore_dashpots: true,
        ..pore_springs_only()
    };
    let c = with_ledger(config(0.02 / omega, Integrator::Verlet, effects));
    let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
    // 40 periods: the energy falls by exp(-2 xi omega t) = exp(-0.4*2*pi*40) ~ 1e-44
    sim.run((40.0 * 2.0 * std::f64::consts::PI / 0.02) as u64);
    let l = ledger(&sim);
    assert!(l.stored() < 1e-12 * l.initial, "{l:?}");
    let ratio = l.flows.dashpot / l.initial;
    // linear: the trapezoidal dashpot work is exact, so all of it to rounding
    assert!(
        (ratio - 1.0).abs() < 1e-9,
        "dissipated {ratio} of the initial energy"
    );
    assert!(l.relative_balance_error().abs() < 1e-9, "{l:?}");
}

#[test]
fn a_support_that_compresses_a_spring_puts_in_the_work_the_spring_holds() {
    // A free disc between a fixed wall and a support pushed in by 1 cm, then held; global
    // damping brings the disc to rest: work in = strain at rest + dissipated.
    let m = material(MASS, K, 0.0);
    let mut e = ElementSet::default();
    e.push(0.0, 0.0, 1.0, 0, &m, Motion::FIXED);
    e.push(2.0, 0.0, 1.0, 0, &m, Motion::Free);
    e.push(
        4.0,
        0.0,
        1.0,
        0,
        &m,
        Motion::Prescribed { vx: -0.1, vz: 0.0 },
    );
    let omega = (2.0 * K / MASS).sqrt();
    let dt = 0.05 / omega;
    let effects = Effects {
        global_damping: true,
        ..Effects::NONE
    };
    let mut c = with_ledger(config(dt, Integrator::Verlet, effects));
    c.global_damping = 0.5 * omega;
    let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
    let push_steps = (0.01 / (0.1 * dt)).round() as u64;
    sim.run(push_steps);
    sim.elements.motion.set(2, Motion::FIXED);
    sim.run(200_000);
    let l = ledger(&sim);
    let d = 0.1 * push_steps as f64 * dt;
    // at rest the disc sits midway: two springs each compressed by d/2
    let strain = 2.0 * 0.5 * K * (0.5 * d).powi(2);
    assert!(
        (l.element_strain / strain - 1.0).abs() < 1e-6,
        "strain {} vs {strain}",
        l.element_strain
    );
    assert!(
        l.flows.support_work > strain,
        "the push also shook the disc"
    );
    assert!(
        l.relative_balance_error().abs() < 1e-3,
        "work {} = strain {} + dissipated {}? error {:e}",
        l.flows.support_work,
        l.element_strain,
        l.flows.dissipated(),
        l.relative_balance_error()
    );
}

#[test]
fn gravity_puts_in_m_g_h_as_a_disc_falls_and_comes_to_rest_on_a_support() {
    let mut m = material(MASS, K, 0.0);
    m.element_normal_damping = 2.0 * 0.5 * (MASS * K).sqrt();
    let mut e = ElementSet::default();
    e.push(0.0, 0.0, 1.0, 0, &m, Motion::FIXED);
    e.push(0.0, 3.0, 1.0, 0, &m, Motion::Free);
    let effects = Effects {
        gravity: true,
        contact_dashpots: true,
        ..Effects::NONE
    };
    let c = with_ledger(config(1e-4, Integrator::Verlet, effects));
    let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
    sim.run(100_000);
    let l = ledger(&sim);
    let drop = 3.0 - sim.elements.z[1];
    let expected = MASS * STANDARD_GRAVITY * drop;
    assert!(
        (l.flows.gravity_work / expected - 1.0).abs() < 1e-6,
        "gravity work {} vs m g h {expected}",
        l.flows.gravity_work
    );
    assert!(l.kinetic < 1e-9 * expected, "at rest");
    assert!(
        l.relative_balance_error().abs() < 0.01,
        "{:e}: {l:?}",
        l.relative_balance_error()
    );
}

#[test]
fn a_pore_spring_cracking_in_tension_releases_its_strain() {
    // Pull a bonded disc away slowly until beta*L: the released energy is the strain the
    // intact spring held at the break, 1/2 k_pn ((beta - 1) L)^2 to first order in the speed.
    let mut m = material(MASS, K, K);
    m.critical_strain = 1.01;
    let mut e = two_discs(
        0.0,
        2.0,
        Motion::FIXED,
        Motion::Prescribed { vx: 0.01, vz: 0.0 },
        &m,
    );
    e.set_velocity(1, 0.01, 0.0);
    let pores = PoreSpringSet::bond(&e, &[m]);
    let c = with_ledger(config(1e-4, Integrator::Verlet, pore_springs_only()));
    let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
    let mut cracked = 0;
    for _ in 0..40_000 {
        cracked += sim.step().breaks;
    }
    assert_eq!(cracked, 1);
    let l = ledger(&sim);
    let expected = 0.5 * K * (0.01 * 2.0f64).powi(2);
    assert!(
        (l.flows.released / expected - 1.0).abs() < 1e-3,
        "released {} vs {expected}",
        l.flows.released
    );
    assert_eq!(l.pore_strain, 0.0);
    assert!(
        (l.flows.support_work / expected - 1.0).abs() < 1e-3,
        "the pulling support put it in: {}",
        l.flows.support_work
    );
    assert!(l.relative_balance_error().abs() < 1e-3, "{l:?}");
}

#[test]
fn friction_dissipates_the_work_of_dragging_a_disc_across_another() {
    // A disc pressed onto a fixed one and dragged sideways by a support moving at constant
    // speed: once sliding, every metre dragged costs mu*f_n*... in friction, none stored.
    let mut m = material(MASS, K, 0.0);
    m.friction = 0.5;
    let mut e = ElementSet::default();
    e.push(0.0, 0.0, 1.0, 0, &m, Motion::FIXED);
    e.push(
        0.0,
        1.999,
        1.0,
        0,
        &m,
        Motion::Prescribed { vx: 0.02, vz: 0.0 },
    );
    let effects = Effects {
        friction: true,
        ..Effects::NONE
    };
    let c = with_ledger(config(1e-4, Integrator::Verlet, effects));
    let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
    sim.run(2_000);
    let l = ledger(&sim);
    assert!(l.flows.friction > 0.0);
    assert!(
        l.relative_balance_error().abs() < 1e-3,
        "work {} vs stored {} + friction {}: {:e}",
        l.flows.support_work,
        l.stored(),
        l.flows.friction,
        l.relative_balance_error()
    );
}

#[test]
fn a_scene_without_the_ledger_has_none_and_moves_the_same() {
    let m = Material::paper_table_6_1();
    let (e, pores) = sheared_lattice(m, 0.05);
    let c = SceneConfig::new(5e-5, 0.25);
    let mut plain = Simulation::new(e.clone(), pores.clone(), vec![m], c).unwrap();
    let mut kept = Simulation::new(e, pores, vec![m], with_ledger(c)).unwrap();
    plain.run(500);
    kept.run(500);
    assert!(plain.energy().is_none());
    assert_eq!(plain.elements, kept.elements, "the ledger only watches");
    let l = ledger(&kept);
    assert!(l.flows.support_work > 0.0 && l.stored() > 0.0);
    assert!(
        l.relative_balance_error().abs() < 0.01,
        "{:e}",
        l.relative_balance_error()
    );
}

#[test]
fn a_moving_anchor_puts_in_the_work_of_its_spring_and_of_its_dashpot() {
    // A disc on a moving anchor runs into a fixed disc and is held there while its anchor
    // moves on: the anchor's spring and dashpot stretch, and the dashpot's force c*v_a works
    // on the whole way, put in by the anchor (the shear box's walls against its grains).
    let m = material(MASS, K, K);
    let damping = 2.0 * 0.3 * (MASS * K).sqrt();
    let anchor = Anchor {
        x: 0.0,
        z: 0.0,
        vx: 0.5,
        vz: 0.0,
        stiffness: K,
        damping,
    };
    let e = two_discs(0.0, 2.05, Motion::Anchored(anchor), Motion::FIXED, &m);
    let omega = (2.0 * K / MASS).sqrt();
    let c = with_ledger(config(0.05 / omega, Integrator::Verlet, Effects::NONE));
    let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
    sim.run(20_000);
    let l = ledger(&sim);
    // held by the contact as stiff as its spring, it moves at half its anchor's speed: the
    // dashpot dissipates c (v_a/2)^2 per second, and the anchor puts in c (v_a/2) v_a through it
    let t = sim.time;
    let dissipating = damping * 0.25 * 0.25;
    assert!(
        (l.flows.damping / (dissipating * t) - 1.0).abs() < 0.05,
        "{l:?}"
    );
    // 1.3e-9 here, from the step in which the contact closed; without the dashpot's work
    // through the anchor the balance is off by 1.8e-3
    assert!(
        l.relative_balance_error().abs() < 1e-7,
        "balance error {:e}: {l:?}",
        l.relative_balance_error()
    );
}

//! The integrators' known numerical properties: the paper's scheme amplifies an undamped
//! oscillator by sqrt(1 + (omega*dt)^2/2) per step; leapfrog keeps its energy bounded.

use crate::scenes::*;
use edem_pipe::kernel::*;

const MASS: f64 = 1000.0;
const K: f64 = 1e8;

/// A free disc bonded (pore spring only, no contact) to a fixed one, oscillating along x.
fn oscillator(integrator: Integrator, h: f64) -> (Simulation, f64) {
    let m = material(MASS, K, K);
    let mut e = two_discs(0.0, 2.1, Motion::FIXED, Motion::Free, &m);
    e.set_velocity(1, 0.01, 0.0);
    let pores = PoreSpringSet::bond(&e, &[m]);
    let omega = (K / MASS).sqrt();
    let sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(h / omega, integrator, pore_springs_only()),
    )
    .unwrap();
    (sim, omega)
}

#[test]
fn paper_integrator_amplifies_by_sqrt_one_plus_half_omega_dt_squared_per_step() {
    let h = 0.05;
    let (mut sim, _) = oscillator(Integrator::Paper, h);
    // Peaks of |x - x0| (local maxima of the displacement) over 4,000 steps.
    let mut peaks: Vec<(u64, f64)> = Vec::new();
    let mut prev = [0.0f64; 2];
    for _ in 0..4_000 {
        sim.step();
        let u = (sim.elements.x[1] - 2.1).abs();
        if prev[1] > prev[0] && prev[1] > u {
            peaks.push((sim.step - 1, prev[1]));
        }
        prev = [prev[1], u];
    }
    let (first, last) = (peaks[1], peaks[peaks.len() - 1]);
    let measured = (last.1 / first.1).ln() / (last.0 - first.0) as f64;
    let predicted = (1.0 + 0.5 * h * h).sqrt().ln();
    eprintln!("paper scheme: growth per step {measured:.6e}, predicted {predicted:.6e}");
    assert!(
        (measured / predicted - 1.0).abs() < 0.01,
        "growth per step {measured:e}, predicted {predicted:e}"
    );
}

#[test]
fn verlet_keeps_the_energy_of_an_undamped_oscillator_bounded_over_1e5_steps() {
    let h = 0.05;
    let (mut sim, _) = oscillator(Integrator::Verlet, h);
    let energy = |s: &Simulation| {
        let u = s.elements.x[1] - 2.1;
        0.5 * K * u * u + 0.5 * MASS * s.elements.vx[1].powi(2)
    };
    let e0 = 0.5 * MASS * 0.01f64.powi(2);
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for n in 0..100_000 {
        sim.step();
        let e = energy(&sim);
        assert!(
            (e / e0 - 1.0).abs() < h,
            "step {n}: energy {e} drifted from {e0}"
        );
        if n < 1_000 {
            early = early.max(e);
        }
        if n >= 99_000 {
            late = late.max(e);
        }
    }
    eprintln!("verlet: max energy first/last 1,000 steps {early:.9e} / {late:.9e}");
    assert!(
        (late / early - 1.0).abs() < 1e-4,
        "no secular growth: {early} -> {late}"
    );
}

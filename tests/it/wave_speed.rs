//! A bonded 1D chain carries a longitudinal wave at d*sqrt(k/m).

use crate::scenes::*;
use edem_pipe::kernel::*;

#[test]
fn bonded_chain_carries_the_longitudinal_wave_at_d_sqrt_k_over_m() {
    let (mass, k, d) = (1000.0, 1e8, 2.05); // spacing 2.05 m: bonded, not touching
    let m = material(mass, 1e8, k);
    let mut e = ElementSet::default();
    for n in 0..200 {
        let motion = if n == 0 {
            Motion::Prescribed { vx: 0.01, vz: 0.0 }
        } else {
            Motion::Free
        };
        e.push(n as f64 * d, 0.0, 1.0, 0, &m, motion);
    }
    let pores = PoreSpringSet::bond(&e, &[m]);
    assert_eq!(pores.len(), 199, "nearest neighbours only");
    let dt = 1e-4;
    let mut sim = Simulation::new(
        e,
        pores,
        vec![m],
        config(dt, Integrator::Verlet, pore_springs_only()),
    )
    .unwrap();
    // Arrival: the element's velocity reaches half the driving velocity (the centre of the
    // spreading front of a velocity step moves at the long-wave speed).
    let stations = [40usize, 160];
    let mut arrival = [f64::NAN; 2];
    for _ in 0..20_000 {
        sim.step();
        for (s, &n) in stations.iter().enumerate() {
            if arrival[s].is_nan() && sim.elements.vx[n] >= 0.005 {
                arrival[s] = sim.time;
            }
        }
    }
    let measured = (stations[1] - stations[0]) as f64 * d / (arrival[1] - arrival[0]);
    let expected = d * (k / mass).sqrt();
    eprintln!("chain: wave speed {measured:.3} m/s, d*sqrt(k/m) {expected:.3} m/s");
    assert!(
        (measured / expected - 1.0).abs() < 0.02,
        "wave speed {measured} m/s, expected {expected} m/s"
    );
}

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

/// The section-6 lattice as a medium (pipelines/paper.yaml's `fault-waves`: every row bonded,
/// supports released, no dashpots): a velocity step's centre crosses the stations at the
/// long-wave speeds d*sqrt((k_en + k_pn)/m) = 3,050 m/s in compression and d*sqrt(k_pn/m) =
/// 3,050/sqrt(2) m/s in tension, to 2%.
#[test]
fn the_fault_lattice_carries_p_at_3050_m_per_s_in_compression_and_over_root_two_in_tension() {
    use edem_pipe::tables::summary::{number, text};
    let s = crate::support::paper_summary("fault-waves");
    assert_eq!(text(&s, "dashpots"), "no");
    assert_eq!(text(&s, "supports"), "free");
    let (pc, pt) = (
        number(&s, "p_compression_m_per_s"),
        number(&s, "p_tension_m_per_s"),
    );
    eprintln!("measured P: {pc:.1} m/s in compression, {pt:.1} m/s in tension");
    assert!(
        (pc / 3050.0 - 1.0).abs() < 0.02,
        "P in compression {pc} m/s"
    );
    assert!(
        (pt / (3050.0 / 2f64.sqrt()) - 1.0).abs() < 0.02,
        "P in tension {pt} m/s"
    );
    for case in ["p_compression", "p_tension"] {
        assert_eq!(number(&s, &format!("{case}_stations_reached")), 10.0);
        assert!(number(&s, &format!("{case}_relative_error")) < 0.01);
    }
}

/// A wide block of the same lattice (`fault-waves-wide`, 60 rows): P as in the five rows, and a
/// transverse step that travels as a plane S wave; the ruptures divide by these and classify
/// against them.
#[test]
fn a_wide_block_of_the_fault_lattice_carries_p_and_a_plane_s_and_the_ruptures_use_them() {
    use edem_pipe::tables::summary::{number, text};
    let w = crate::support::paper_summary("fault-waves-wide");
    let (pc, sc, st) = (
        number(&w, "p_compression_m_per_s"),
        number(&w, "s_compression_m_per_s"),
        number(&w, "s_tension_m_per_s"),
    );
    eprintln!("wide block: P {pc:.1} m/s, S {sc:.1} / {st:.1} m/s in compression / tension");
    assert!(
        (pc / 3050.0 - 1.0).abs() < 0.02,
        "P in compression {pc} m/s"
    );
    // d*sqrt(k_ps/(2m)) = 1,525 m/s with the contacts open
    assert!((st / 1525.0 - 1.0).abs() < 0.05, "S in tension {st} m/s");
    assert!(st < sc && sc < number(&w, "p_tension_m_per_s"), "{sc}");
    let r = crate::support::paper_summary("standard");
    let vr = number(&r, "rupture_velocity_m_per_s");
    assert_eq!(number(&r, "measured_p_compression_m_per_s"), pc);
    assert_eq!(number(&r, "measured_s_compression_m_per_s"), sc);
    assert_eq!(number(&r, "vr_over_measured_p_compression"), vr / pc);
    assert!(text(&r, "regime").starts_with("between the shear- and P-wave speeds"));
}

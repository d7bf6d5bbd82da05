//! The same scene gives the same bits on 1, 2 and 4 threads and from run to run.

use crate::scenes::*;
use edem_pipe::kernel::*;

fn run_on(threads: usize) -> (Simulation, Vec<BreakEvent>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut m = Material::paper_table_6_1();
        m.element_normal_damping = 2.0e6;
        m.pore_normal_damping = 1.0e5;
        m.pore_shear_damping = 1.0e5;
        m.critical_strain = 1.002;
        m.cohesion = 1.0e6;
        let (e, pores) = sheared_lattice(m, 2.0);
        let mut c = SceneConfig::new(5e-5, 0.25);
        c.effects = Effects::ALL;
        c.global_damping = 0.5;
        let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
        sim.run(2_000);
        let events = sim.take_break_events();
        (sim, events)
    })
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn bonded_1500_element_model_is_bit_identical_on_1_2_and_4_threads() {
    let (reference, events) = run_on(1);
    assert!(
        events.len() > 10,
        "the scene cracks: {} events",
        events.len()
    );
    assert!(
        reference.neighbours.builds > 1,
        "the scene rebuilds its lists"
    );
    for threads in [1, 2, 4] {
        let (sim, ev) = run_on(threads);
        let (a, b) = (&reference.elements, &sim.elements);
        for (name, x, y) in [
            ("x", &a.x, &b.x),
            ("z", &a.z, &b.z),
            ("phi", &a.phi, &b.phi),
            ("vx", &a.vx, &b.vx),
            ("vz", &a.vz, &b.vz),
            ("omega", &a.omega, &b.omega),
        ] {
            assert_eq!(bits(x), bits(y), "{name} differs on {threads} threads");
        }
        assert_eq!(
            reference.pore_springs, sim.pore_springs,
            "{threads} threads"
        );
        assert_eq!(events, ev, "break events on {threads} threads");
    }
}

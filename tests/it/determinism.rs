//! The same scene gives the same bits on 1, 2 and 4 threads, from run to run, and with the
//! passes compiled for either instruction set (`kernel/isa.rs`).

use crate::scenes::*;
use edem_pipe::kernel::*;

fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(f)
}

fn run_on(threads: usize) -> (Simulation, Vec<BreakEvent>) {
    on_threads(threads, || {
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

/// Asserts that every state array of two element sets has the same bits.
fn same_elements(a: &ElementSet, b: &ElementSet, when: &str) {
    for (name, x, y) in [
        ("x", &a.x, &b.x),
        ("z", &a.z, &b.z),
        ("phi", &a.phi, &b.phi),
        ("vx", &a.vx, &b.vx),
        ("vz", &a.vz, &b.vz),
        ("omega", &a.omega, &b.omega),
    ] {
        assert_eq!(bits(x), bits(y), "{name} differs {when}");
    }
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
        same_elements(
            &reference.elements,
            &sim.elements,
            &format!("on {threads} threads"),
        );
        assert_eq!(
            reference.pore_springs, sim.pore_springs,
            "{threads} threads"
        );
        assert_eq!(events, ev, "break events on {threads} threads");
    }
}

/// A lattice of 40 x 300 (12,000 elements, about 24,000 pore springs): on 1 thread its passes
/// run as one task, on 2 and 3 as several, each summing whole blocks of the ledger.
fn ledger_run_on(threads: usize) -> Simulation {
    ledger_run_with(threads, Isa::best(), Integrator::Verlet)
}

fn ledger_run_with(threads: usize, isa: Isa, integrator: Integrator) -> Simulation {
    on_threads(threads, || {
        let mut m = Material::paper_table_6_1();
        m.pore_normal_damping = 1.0e5;
        m.pore_shear_damping = 1.0e5;
        m.critical_strain = 1.0005;
        m.cohesion = 1.0e6;
        let (e, pores) = sheared_lattice_sized(40, 300, m, 4.0);
        let mut c = SceneConfig::new(5e-5, 0.25);
        c.effects = Effects::ALL;
        c.global_damping = 0.5;
        c.energy_ledger = true;
        c.integrator = integrator;
        let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
        sim.set_isa(isa);
        sim.run(700);
        sim
    })
}

#[test]
fn the_energy_ledger_of_a_12000_element_model_is_bit_identical_on_1_2_and_3_threads() {
    let reference = ledger_run_on(1);
    let l = *reference.energy().unwrap();
    assert!(reference.pore_springs.intact_count() < reference.pore_springs.len());
    assert!(reference.neighbours.builds > 1, "the lists are rebuilt");
    assert!(l.flows.dashpot > 0.0 && l.flows.released > 0.0, "{l:?}");
    for threads in [2, 3] {
        let sim = ledger_run_on(threads);
        assert_eq!(bits(&reference.elements.x), bits(&sim.elements.x));
        let m = *sim.energy().unwrap();
        assert_eq!(format!("{l:?}"), format!("{m:?}"), "{threads} threads");
        assert_eq!(l.balance_error().to_bits(), m.balance_error().to_bits());
    }
}

#[test]
fn the_passes_compiled_for_avx2_give_the_bits_of_the_baseline() {
    assert!(
        Isa::Avx2.available(),
        "this test needs a processor with AVX2 (the development and CI machines have it)"
    );
    for integrator in [Integrator::Verlet, Integrator::Paper] {
        let base = ledger_run_with(2, Isa::Baseline, integrator);
        let wide = ledger_run_with(2, Isa::Avx2, integrator);
        assert_eq!((base.isa(), wide.isa()), (Isa::Baseline, Isa::Avx2));
        assert!(base.pore_springs.intact_count() < base.pore_springs.len());
        same_elements(&base.elements, &wide.elements, &format!("({integrator:?})"));
        assert_eq!(base.pore_springs, wide.pore_springs, "{integrator:?}");
        assert_eq!(bits(&base.force.concat()), bits(&wide.force.concat()));
        let (l, m) = (*base.energy().unwrap(), *wide.energy().unwrap());
        assert!(l.flows.dashpot > 0.0 && l.flows.released > 0.0, "{l:?}");
        assert_eq!(format!("{l:?}"), format!("{m:?}"), "{integrator:?}");
    }
}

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
    ledger_run_with(threads, Isa::best(), Integrator::Verlet, false).0
}

/// The run and the pair-steps it computed in lanes; `barriers`: every third pore spring has a
/// strength of its own.
fn ledger_run_with(
    threads: usize,
    isa: Isa,
    integrator: Integrator,
    barriers: bool,
) -> (Simulation, u64) {
    on_threads(threads, || {
        let mut m = Material::paper_table_6_1();
        m.pore_normal_damping = 1.0e5;
        m.pore_shear_damping = 1.0e5;
        m.critical_strain = 1.0005;
        m.cohesion = 1.0e6;
        let (e, mut pores) = sheared_lattice_sized(40, 300, m, 4.0);
        if barriers {
            // more cohesive, less frictional, far weaker in tension: both criteria crack springs (the
            // lattice's own cracks are all in shear)
            let scale = StrengthScale {
                cohesion: 1.5,
                friction: 0.2,
                strain: 0.002,
            };
            for k in (0..pores.len()).step_by(3) {
                pores.set_strength(k, scale);
            }
        }
        let mut c = SceneConfig::new(5e-5, 0.25);
        c.effects = Effects::ALL;
        c.global_damping = 0.5;
        c.energy_ledger = true;
        c.integrator = integrator;
        let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
        sim.set_isa(isa);
        let in_lanes = (0..700).map(|_| sim.step().pairs_in_lanes as u64).sum();
        (sim, in_lanes)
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
    // the second run's pore springs have strengths of their own (as barriers do)
    for (integrator, barriers) in [(Integrator::Verlet, false), (Integrator::Paper, true)] {
        let (base, none) = ledger_run_with(2, Isa::Baseline, integrator, barriers);
        let (wide, in_lanes) = ledger_run_with(2, Isa::Avx2, integrator, barriers);
        assert_eq!((base.isa(), wide.isa()), (Isa::Baseline, Isa::Avx2));
        // the baseline is the scalar laws alone; with AVX2 most pairs go four at a time
        // (`bond_lanes.rs`), the cracking ones and their groups through the scalar laws
        let pair_steps = 700 * base.pore_springs.len() as u64;
        assert_eq!(none, 0);
        assert!(
            in_lanes > pair_steps / 2,
            "{in_lanes} of {pair_steps} in lanes"
        );
        assert!(base.pore_springs.intact_count() < base.pore_springs.len());
        let causes = |c| {
            base.pore_springs
                .cause
                .iter()
                .filter(|k| **k == Some(c))
                .count()
        };
        assert!(causes(BreakCause::Shear) > 0 && (causes(BreakCause::Tension) > 0) == barriers);
        same_elements(&base.elements, &wide.elements, &format!("({integrator:?})"));
        assert_eq!(base.pore_springs, wide.pore_springs, "{integrator:?}");
        assert_eq!(bits(&base.force.concat()), bits(&wide.force.concat()));
        let (l, m) = (*base.energy().unwrap(), *wide.energy().unwrap());
        assert!(l.flows.dashpot > 0.0 && l.flows.released > 0.0, "{l:?}");
        assert_eq!(format!("{l:?}"), format!("{m:?}"), "{integrator:?}");
    }
}

/// 6,000 overlapping discs of two divisions (the left and the right half of the box) falling
/// under gravity, no pore springs: contacts open, close, stick and slide, with dashpots,
/// rotation and the ledger; the contact pass takes most groups of four in lanes, and those
/// with a pair across the divisions' border through the scalar law.
fn granular_run(isa: Isa, integrator: Integrator) -> (Simulation, u64) {
    on_threads(2, || {
        let mut soft = material(1000.0, 1e8, 0.0);
        soft.element_normal_damping = 2e5;
        soft.element_shear_damping = 1e5;
        let hard = Material {
            element_normal_stiffness: 3e8,
            friction: 0.3,
            ..soft
        };
        let mut e = random_discs(6_000, 140.0, 9, Motion::Free, &soft);
        for k in 0..e.len() {
            e.division[k] = u32::from(e.x[k] > 70.0); // the right half is the hard one
        }
        let mut c = SceneConfig::new(2e-5, 0.1);
        c.effects = Effects::ALL;
        c.energy_ledger = true;
        c.integrator = integrator;
        c.allow_unstable_dt = true; // overlaps of a random placement exceed the bound's view
        let pores = PoreSpringSet::default();
        let mut sim = Simulation::new(e, pores, vec![soft, hard], c).unwrap();
        sim.set_isa(isa);
        let in_lanes = (0..300).map(|_| sim.step().pairs_in_lanes as u64).sum();
        (sim, in_lanes)
    })
}

#[test]
fn the_contact_lanes_give_the_bits_of_the_scalar_law() {
    for integrator in [Integrator::Verlet, Integrator::Paper] {
        let (base, none) = granular_run(Isa::Baseline, integrator);
        let (wide, in_lanes) = granular_run(Isa::Avx2, integrator);
        let candidate_steps = 300 * base.neighbours.contacts.len() as u64;
        assert_eq!(none, 0);
        assert!(
            in_lanes > candidate_steps / 2 && in_lanes < candidate_steps,
            "{in_lanes} of about {candidate_steps} in lanes"
        );
        same_elements(&base.elements, &wide.elements, &format!("({integrator:?})"));
        assert_eq!(base.neighbours.contacts, wide.neighbours.contacts);
        let (l, m) = (*base.energy().unwrap(), *wide.energy().unwrap());
        assert!(l.flows.dashpot > 0.0 && l.flows.friction > 0.0, "{l:?}");
        assert_eq!(format!("{l:?}"), format!("{m:?}"), "{integrator:?}");
    }
}

/// A small bonded lattice sheared far (its top row at 150 m/s sideways over 25 m of height, the
/// springs too strong to crack): the bonds turn well past the bond turn's series (1/16 rad), so
/// the lanes take their turns from the scalar `bond_turn` and keep the rest of the group.
fn far_sheared_run(isa: Isa) -> (ElementSet, Simulation, u64) {
    on_threads(1, || {
        let mut m = Material::paper_table_6_1();
        m.critical_strain = 10.0;
        m.cohesion = 1.0e15;
        let (e, pores) = sheared_lattice_sized(6, 40, m, 150.0);
        let mut c = SceneConfig::new(5e-5, 0.25);
        c.effects = Effects::ALL;
        c.energy_ledger = true;
        let mut sim = Simulation::new(e.clone(), pores, vec![m], c).unwrap();
        sim.set_isa(isa);
        let in_lanes = (0..2_000).map(|_| sim.step().pairs_in_lanes as u64).sum();
        (e, sim, in_lanes)
    })
}

#[test]
fn bonds_turned_past_the_series_stay_in_lanes_with_the_bits_of_the_scalar_law() {
    let (start, base, none) = far_sheared_run(Isa::Baseline);
    let (_, wide, in_lanes) = far_sheared_run(Isa::Avx2);
    let p = &base.pore_springs;
    let turn = |k: usize| {
        let (i, j) = (p.i[k] as usize, p.j[k] as usize);
        let angle = |e: &ElementSet| (e.z[j] - e.z[i]).atan2(e.x[j] - e.x[i]);
        (angle(&base.elements) - angle(&start)).abs()
    };
    let turned = (0..p.len()).filter(|&k| turn(k) > 0.1).count();
    assert!(
        turned > p.len() / 4,
        "{turned} of {} bonds turned past 0.1 rad",
        p.len()
    );
    assert_eq!(p.intact_count(), p.len(), "nothing cracks");
    let pair_steps = 2_000 * p.len() as u64;
    assert_eq!(none, 0);
    assert!(
        in_lanes > pair_steps / 2,
        "{in_lanes} of {pair_steps} in lanes"
    );
    same_elements(&base.elements, &wide.elements, "far sheared");
    assert_eq!(base.pore_springs, wide.pore_springs);
    assert_eq!(bits(&base.force.concat()), bits(&wide.force.concat()));
    let (l, m) = (*base.energy().unwrap(), *wide.energy().unwrap());
    assert_eq!(format!("{l:?}"), format!("{m:?}"));
}

/// Discs placed overlapping at random fly apart and collide, with friction and dashpots; the
/// neighbour list's skin fixed at 0.1 m, or free to grow to 0.5 m (`SceneConfig::skin_max`).
fn flying_run(skin_max: f64) -> (Simulation, Vec<f64>) {
    on_threads(2, || {
        let mut m = material(1000.0, 1e8, 0.0);
        m.element_normal_damping = 2e5;
        m.element_shear_damping = 1e5;
        let e = random_discs(1_500, 70.0, 3, Motion::Free, &m);
        let mut c = SceneConfig::new(2e-5, 0.1);
        c.skin_max = skin_max;
        c.effects = Effects::ALL;
        c.allow_unstable_dt = true; // overlaps of a random placement exceed the bound's view
        let mut sim = Simulation::new(e, PoreSpringSet::default(), vec![m], c).unwrap();
        let skins = (0..1_500)
            .map(|_| {
                sim.step();
                sim.neighbours.skin
            })
            .collect();
        (sim, skins)
    })
}

#[test]
fn a_skin_grown_for_fast_elements_rebuilds_less_and_moves_the_model_the_same() {
    let (fixed, _) = flying_run(0.1);
    let (grown, skins) = flying_run(0.5);
    eprintln!(
        "builds: fixed skin {}, grown {}; skin {:.3}..{:.3} m, at the end {:.3} m",
        fixed.neighbours.builds,
        grown.neighbours.builds,
        skins.iter().copied().fold(f64::INFINITY, f64::min),
        skins.iter().copied().fold(0.0, f64::max),
        skins[skins.len() - 1]
    );
    same_elements(&fixed.elements, &grown.elements, "with the grown skin");
    assert_eq!(bits(&fixed.force.concat()), bits(&grown.force.concat()));
    assert!(
        3 * grown.neighbours.builds < fixed.neighbours.builds,
        "builds: {} grown, {} fixed",
        grown.neighbours.builds,
        fixed.neighbours.builds
    );
    assert!(skins.contains(&0.5), "the skin reached its cap");
    assert!(skins.iter().all(|&s| (0.1..=0.5).contains(&s)));
    assert!(
        skins[skins.len() - 1] < 0.5,
        "and came down as the discs slowed"
    );
}

/// A bonded lattice sheared under gravity with most of its pore springs cracked before the
/// first step (every other group of four, and every third spring of the others): the cracked springs
/// open, close, stick and slide (2.4.2), with dashpots, rotation and the ledger.
fn cracked_run(isa: Isa) -> (Simulation, u64) {
    on_threads(1, || {
        let mut m = Material::paper_table_6_1();
        m.pore_normal_damping = 1.0e5;
        m.pore_shear_damping = 1.0e5;
        m.friction = 0.2;
        m.cohesion = 1.0e15; // the intact springs hold
        let (e, mut pores) = sheared_lattice_sized(8, 40, m, 3.0);
        for k in 0..pores.len() {
            if (k / 4) % 2 == 0 || k % 3 == 0 {
                pores.crack(k, BreakCause::Incited, 0);
            }
        }
        let mut c = SceneConfig::new(5e-5, 0.25);
        c.effects = Effects::ALL;
        c.energy_ledger = true;
        let mut sim = Simulation::new(e, pores, vec![m], c).unwrap();
        sim.set_isa(isa);
        let in_lanes = (0..1_500).map(|_| sim.step().pairs_in_lanes as u64).sum();
        (sim, in_lanes)
    })
}

#[test]
fn cracked_pore_springs_go_through_the_lanes_with_the_bits_of_the_scalar_law() {
    let (base, none) = cracked_run(Isa::Baseline);
    let (wide, in_lanes) = cracked_run(Isa::Avx2);
    let p = &base.pore_springs;
    let cracked = p.len() - p.intact_count();
    assert!(cracked > p.len() / 2, "{cracked} of {} cracked", p.len());
    // held shear: cracked springs closed and sticking or sliding; none: open
    let holding = p.cracked_shear_force.iter().filter(|f| **f != 0.0).count();
    assert!(holding > 0 && holding < cracked, "{holding} of {cracked}");
    // nearly every group has a cracked spring, and the lanes take them all
    let pair_steps = 1_500 * p.len() as u64;
    assert_eq!(none, 0);
    assert!(
        in_lanes >= pair_steps,
        "{in_lanes} in lanes, of {pair_steps} pore-spring pair-steps"
    );
    same_elements(&base.elements, &wide.elements, "cracked");
    assert_eq!(base.pore_springs, wide.pore_springs);
    assert_eq!(bits(&base.force.concat()), bits(&wide.force.concat()));
    let (l, m) = (*base.energy().unwrap(), *wide.energy().unwrap());
    assert!(l.flows.dashpot > 0.0 && l.flows.friction > 0.0, "{l:?}");
    assert_eq!(format!("{l:?}"), format!("{m:?}"));
}

//! Kernel benchmark (`cargo bench`): the cases of the kernel issue, on 1 and 2 threads, and the
//! cost of each effect.
//!
//! - P, paper size: 5 x 300 discs of radius 2.5 m on a 5 m square lattice, bottom row fixed,
//!   neighbours bonded with Table 6.1's constants, top row given 0.1 m/s sideways,
//!   dt = 1e-4 s, 20,000 steps.
//! - S, scale: the same lattice 250 x 400 = 100,000 discs, 2,000 steps.
//!
//! divan reports the time of one whole run and, through its item counter, element-steps per
//! second; the lines printed first give the element and pair counts, so that
//! ns per element-step = time / (elements * steps) and ns per pair-step = time / (pairs * steps).

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use edem_pipe::kernel::*;

fn main() {
    for (name, rows, columns, steps) in CASES {
        let sim = scene(*rows, *columns, Effects::default());
        let pairs = sim.pore_springs.len() + sim.neighbours.contacts.len();
        println!(
            "case {name}: {} elements, {} pairs ({} pore springs + {} contact candidates), \
             {steps} steps; ns/pair-step = ns/element-step x {:.4}",
            sim.elements.len(),
            pairs,
            sim.pore_springs.len(),
            sim.neighbours.contacts.len(),
            sim.elements.len() as f64 / pairs as f64
        );
    }
    divan::main();
}

const CASES: &[(&str, usize, usize, u64)] = &[("P", 5, 300, 20_000), ("S", 250, 400, 2_000)];

fn scene(rows: usize, columns: usize, effects: Effects) -> Simulation {
    scene_with(rows, columns, effects, false)
}

fn scene_with(rows: usize, columns: usize, effects: Effects, ledger: bool) -> Simulation {
    scene_derived(rows, columns, effects, ledger, true)
}

/// `derive`: leave out the terms the constants make zero (Table 6.1's c_pn = c_ps = 0), as
/// every stage does; false computes every effect configured (the general pass).
fn scene_derived(
    rows: usize,
    columns: usize,
    effects: Effects,
    ledger: bool,
    derive: bool,
) -> Simulation {
    let m = Material::paper_table_6_1();
    let supports = LatticeSupports {
        bottom_row: true,
        top_row: false,
        end_columns: false,
    };
    let mut lattice = square_lattice(rows, columns, 2.5, 5.0, supports, 0, &m);
    for &t in &lattice.top {
        lattice.elements.set_velocity(t as usize, 0.1, 0.0);
    }
    let pores = PoreSpringSet::bond(&lattice.elements, &[m]);
    let mut config = SceneConfig::new(1e-4, 0.25);
    config.effects = effects;
    config.energy_ledger = ledger;
    config.derive_effects = derive;
    Simulation::new(lattice.elements, pores, vec![m], config).expect("benchmark scene is valid")
}

fn run_case(
    bencher: Bencher,
    threads: usize,
    rows: usize,
    columns: usize,
    steps: u64,
    fx: Effects,
    ledger: bool,
) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    bencher
        .counter(ItemsCount::new(rows as u64 * columns as u64 * steps))
        .with_inputs(|| scene_with(rows, columns, fx, ledger))
        .bench_local_values(|mut sim| {
            pool.install(|| black_box(sim.run(steps)));
            sim
        });
}

/// Case P, all effects of the fault model (contact and pore springs, dashpots, friction,
/// rotation).
#[divan::bench(args = [1, 2], sample_count = 5, sample_size = 1)]
fn case_p(bencher: Bencher, threads: usize) {
    run_case(bencher, threads, 5, 300, 20_000, Effects::default(), false);
}

/// Case S, all effects.
#[divan::bench(args = [1, 2], sample_count = 3, sample_size = 1)]
fn case_s(bencher: Bencher, threads: usize) {
    run_case(bencher, threads, 250, 400, 2_000, Effects::default(), false);
}

/// What each effect costs: case P on one thread with one effect switched off. `all` is what a
/// stage runs (the zero pore dashpots of Table 6.1 left out by the scene); `every_term`
/// computes them anyway, as every stage did before the scene derived its effects.
#[divan::bench(
    args = ["every_term", "all", "no_rotation", "no_friction", "no_contact_dashpots", "no_pore_dashpots",
            "no_pore_springs", "plus_gravity", "plus_global_damping", "none"],
    sample_count = 3,
    sample_size = 1
)]
fn effect_cost_case_p(bencher: Bencher, variant: &str) {
    let mut fx = Effects::default();
    match variant {
        "no_rotation" => fx.rotation = false,
        "no_friction" => fx.friction = false,
        "no_contact_dashpots" => fx.contact_dashpots = false,
        "no_pore_dashpots" => fx.pore_dashpots = false,
        "no_pore_springs" => fx.pore_springs = false,
        "plus_gravity" => fx.gravity = true,
        "plus_global_damping" => fx.global_damping = true,
        "none" => fx = Effects::NONE,
        _ => {}
    }
    if variant == "every_term" {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        bencher
            .counter(ItemsCount::new(5u64 * 300 * 20_000))
            .with_inputs(|| scene_derived(5, 300, fx, false, false))
            .bench_local_values(|mut sim| {
                pool.install(|| black_box(sim.run(20_000)));
                sim
            });
        return;
    }
    run_case(bencher, 1, 5, 300, 20_000, fx, false);
}

/// What the energy ledger costs: case P on one thread without and with it (the stages keep it).
#[divan::bench(args = [false, true], sample_count = 3, sample_size = 1)]
fn energy_ledger_case_p(bencher: Bencher, ledger: bool) {
    run_case(bencher, 1, 5, 300, 20_000, Effects::default(), ledger);
}

/// What the passes' instruction set buys (`kernel/isa.rs`): case P and case S on one thread,
/// with the energy ledger, the passes' inner loops compiled for the baseline (SSE2) and for
/// AVX2 (the default where the processor has it; the same bits).
#[divan::bench(args = ["P baseline", "P avx2", "S baseline", "S avx2"], sample_count = 3, sample_size = 1)]
fn isa(bencher: Bencher, variant: &str) {
    let (case, set) = variant.split_once(' ').unwrap_or((variant, "avx2"));
    let (rows, columns, steps) = if case == "P" {
        (5, 300, 20_000)
    } else {
        (250, 400, 400)
    };
    let isa = if set == "baseline" {
        Isa::Baseline
    } else {
        Isa::Avx2
    };
    if !isa.available() {
        eprintln!("isa: this processor has no {set}; {variant} runs the baseline");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    bencher
        .counter(ItemsCount::new(rows as u64 * columns as u64 * steps))
        .with_inputs(|| {
            let mut sim = scene_with(rows, columns, Effects::default(), true);
            sim.set_isa(isa);
            sim
        })
        .bench_local_values(|mut sim| {
            pool.install(|| black_box(sim.run(steps)));
            sim
        });
}

/// What a neighbour rebuild costs (`neighbours.rs`, `cell_grid.rs`): the pipeline's rupture
/// stages rebuild about every 15 steps (the fault's elements slip faster than a skin of a tenth
/// of a radius allows), so a rebuild is a large share of their time, unlike cases P and S,
/// whose elements barely move. One thread; the counter is elements, so the figure is ns per
/// element of one rebuild. `P` and `S` are the lattices of the cases; `packing` is case P's
/// lattice with radii 1.5-2.5 m and centres jittered by up to 0.5 m (cells of mixed occupancy).
#[divan::bench(args = ["P", "S", "packing"], sample_count = 5, sample_size = 20)]
fn rebuild(bencher: Bencher, variant: &str) {
    let (rows, columns) = if variant == "S" { (250, 400) } else { (5, 300) };
    let mut sim = scene(rows, columns, Effects::default());
    if variant == "packing" {
        let mut s = 7u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..sim.elements.len() {
            sim.elements.radius[k] = 1.5 + next();
            sim.elements.x[k] += next() - 0.5;
            sim.elements.z[k] += next() - 0.5;
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    bencher
        .counter(ItemsCount::new(sim.elements.len() as u64))
        .bench_local(|| {
            pool.install(|| {
                sim.neighbours
                    .rebuild(black_box(&sim.elements), &sim.pore_springs)
            })
        });
}

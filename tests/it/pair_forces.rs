//! The parallel pair pass and the ordered gather give the forces a plain serial sum over all
//! overlapping pairs gives, on scenes with tens of thousands of contacts, on any thread count.

use crate::scenes::*;
use edem_pipe::kernel::cell_grid::candidate_pairs;
use edem_pipe::kernel::*;

fn forces_on(threads: usize, e: &ElementSet, m: Material) -> Vec<[f64; 3]> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut c = SceneConfig::new(1e-9, 0.1);
        c.allow_unstable_dt = true;
        let mut sim = Simulation::new(e.clone(), PoreSpringSet::default(), vec![m], c).unwrap();
        sim.step();
        sim.force.clone()
    })
}

#[test]
fn pair_pass_forces_equal_a_serial_reference_sum_over_every_overlap() {
    let m = material(1000.0, 1e8, 0.0);
    // 20,000 fixed discs in a 170 m box: heavily overlapped, about 60,000 contacts.
    let e = random_discs(20_000, 170.0, 11, Motion::FIXED, &m);
    let pairs = candidate_pairs(&e, |ri, rj| ri + rj);
    assert!(pairs.len() > 40_000, "{} contacts", pairs.len());
    let mut reference = vec![[0.0f64; 2]; e.len()];
    let mut magnitude = vec![0.0f64; e.len()];
    for &(i, j) in &pairs {
        let (i, j) = (i as usize, j as usize);
        let (dx, dz) = (e.x[j] - e.x[i], e.z[j] - e.z[i]);
        let d = (dx * dx + dz * dz).sqrt();
        let f = 1e8 * (e.radius[i] + e.radius[j] - d);
        reference[i][0] -= f * dx / d;
        reference[i][1] -= f * dz / d;
        reference[j][0] += f * dx / d;
        reference[j][1] += f * dz / d;
        magnitude[i] += f.abs();
        magnitude[j] += f.abs();
    }
    let serial = forces_on(1, &e, m);
    for k in 0..e.len() {
        for c in 0..2 {
            let (a, b) = (serial[k][c], reference[k][c]);
            // Only the summation order differs: rounding of a few ulps of the summed magnitudes.
            assert!(
                (a - b).abs() <= 1e-13 * magnitude[k],
                "element {k}: {a} vs {b}"
            );
        }
        assert_eq!(serial[k][2], 0.0, "no shear without slip");
    }
    for threads in [2, 4] {
        assert_eq!(forces_on(threads, &e, m), serial, "{threads} threads");
    }
}

#[test]
fn granular_collapse_with_many_contacts_is_bit_identical_on_1_2_and_4_threads() {
    let m = {
        let mut m = material(1000.0, 1e8, 0.0);
        m.element_normal_damping = 2e5;
        m.element_shear_damping = 1e5;
        m
    };
    let e = random_discs(12_000, 200.0, 5, Motion::Free, &m);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut c = SceneConfig::new(2e-5, 0.1);
            c.effects.gravity = true;
            c.allow_unstable_dt = true; // overlaps of a random placement exceed the bound's view
            let mut sim = Simulation::new(e.clone(), PoreSpringSet::default(), vec![m], c).unwrap();
            sim.run(200);
            sim
        })
    };
    let a = run(1);
    assert!(a.neighbours.contacts.len() > 20_000);
    for threads in [2, 4] {
        let b = run(threads);
        assert_eq!(a.elements, b.elements, "{threads} threads");
        assert_eq!(
            a.neighbours.contacts, b.neighbours.contacts,
            "{threads} threads"
        );
    }
}

//! The cell grid: every pair of elements closer than a cutoff, found without comparing all
//! pairs. Elements are sorted by their cell key and cells are found by binary search (a sorted
//! cell list, not a dense array): memory is O(N) whatever the extent of the model, so an element
//! that flies far away costs nothing and cannot exhaust memory. O(N log N) per search.
//!
//! Both the neighbour list (`neighbours.rs`) and the setting of pore springs
//! (`pore_springs.rs`) search with it.

use rayon::prelude::*;

use super::elements::ElementSet;

/// Every pair (i < j) whose centres are closer than `cutoff(ri, rj)`, sorted by (i, j).
/// `cutoff` must grow with both radii. The result does not depend on the thread count.
pub fn candidate_pairs<F>(elements: &ElementSet, cutoff: F) -> Vec<(u32, u32)>
where
    F: Fn(f64, f64) -> f64 + Sync,
{
    let n = elements.len();
    if n < 2 {
        return Vec::new();
    }
    let r_max = elements.radius.iter().cloned().fold(0.0, f64::max);
    let cell = cutoff(r_max, r_max);
    let cell = if cell.is_finite() && cell > 0.0 {
        cell
    } else {
        1.0
    };
    let key = |i: usize| -> (i64, i64) {
        // `as` saturates: a non-finite or far-away position gets an extreme key, no panic.
        (
            (elements.x[i] / cell).floor() as i64,
            (elements.z[i] / cell).floor() as i64,
        )
    };
    let mut order: Vec<(i64, i64, u32)> = (0..n)
        .map(|i| {
            let (cx, cz) = key(i);
            (cx, cz, i as u32)
        })
        .collect();
    order.sort_unstable();
    // Unique cells and where their members start in `order`.
    let mut cells: Vec<(i64, i64)> = Vec::new();
    let mut starts: Vec<usize> = Vec::new();
    for (k, &(cx, cz, _)) in order.iter().enumerate() {
        if cells.last() != Some(&(cx, cz)) {
            cells.push((cx, cz));
            starts.push(k);
        }
    }
    starts.push(order.len());
    (0..n)
        .into_par_iter()
        .with_min_len(256)
        .flat_map_iter(|i| {
            let (cx, cz) = key(i);
            let (xi, zi, ri) = (elements.x[i], elements.z[i], elements.radius[i]);
            let mut found: Vec<u32> = Vec::new();
            for dcx in [-1i64, 0, 1] {
                for dcz in [-1i64, 0, 1] {
                    let target = (cx.saturating_add(dcx), cz.saturating_add(dcz));
                    let Ok(c) = cells.binary_search(&target) else {
                        continue;
                    };
                    for &(_, _, j) in &order[starts[c]..starts[c + 1]] {
                        let ju = j as usize;
                        if ju <= i {
                            continue;
                        }
                        let dx = elements.x[ju] - xi;
                        let dz = elements.z[ju] - zi;
                        let reach = cutoff(ri, elements.radius[ju]);
                        if dx * dx + dz * dz < reach * reach {
                            found.push(j);
                        }
                    }
                }
            }
            found.sort_unstable();
            found.dedup();
            found.into_iter().map(move |j| (i as u32, j))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::elements::Motion;
    use crate::kernel::material::Material;

    fn scattered(n: usize, seed: u64) -> ElementSet {
        let m = Material::paper_table_6_1();
        let mut e = ElementSet::default();
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..n {
            let (x, z, r) = (next() * 200.0 - 50.0, next() * 120.0, 0.5 + 3.0 * next());
            e.push(x, z, r, 0, &m, Motion::Free);
        }
        e
    }

    #[test]
    fn grid_finds_exactly_the_pairs_brute_force_finds() {
        let e = scattered(600, 7);
        let cutoff = |ri: f64, rj: f64| ri + rj + 0.7;
        let mut brute = Vec::new();
        for i in 0..e.len() {
            for j in i + 1..e.len() {
                let (dx, dz) = (e.x[j] - e.x[i], e.z[j] - e.z[i]);
                let c = cutoff(e.radius[i], e.radius[j]);
                if dx * dx + dz * dz < c * c {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        assert!(brute.len() > 100, "the scene should have many pairs");
        assert_eq!(candidate_pairs(&e, cutoff), brute);
    }

    #[test]
    fn far_away_and_non_finite_elements_do_not_panic_or_allocate_a_huge_grid() {
        let mut e = scattered(50, 3);
        e.x[3] = 1e300;
        e.z[4] = -1e300;
        e.x[5] = f64::INFINITY;
        e.x[6] = f64::NAN;
        let pairs = candidate_pairs(&e, |ri, rj| ri + rj + 0.5);
        assert!(
            pairs
                .iter()
                .all(|&(i, j)| ![3, 4, 5, 6].contains(&i) && ![3, 4, 5, 6].contains(&j))
        );
    }
}

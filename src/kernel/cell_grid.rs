//! The cell grid: every pair of elements closer than a cutoff, found without comparing all
//! pairs. Where the model's bounding box holds a few cells per element, a dense grid made by a
//! counting sort finds each cell by arithmetic (O(N) per search); otherwise (an element flown
//! far away, a non-finite position) a sorted cell list finds cells by binary search
//! (O(N log N)). Memory is O(N) whatever the extent of the model either way, and both give the
//! same pairs: one predicate decides each.
//!
//! Both the neighbour list (`neighbours.rs`) and the setting of pore springs
//! (`pore_springs.rs`) search with it.

use rayon::prelude::*;

use super::elements::ElementSet;

/// Every pair (i < j) whose centres are closer than `cutoff(ri, rj)`, sorted by (i, j).
/// `cutoff` must grow with both radii. The result does not depend on the thread count, nor on
/// which of the two grids below finds it (the same predicate decides every pair).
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
    match DenseGrid::new(elements, cell) {
        Some(grid) => grid.pairs(elements, &cutoff),
        None => sorted_cells_pairs(elements, cell, &cutoff),
    }
}

/// Cells per element above which the dense grid is not made (the sorted cell list is used):
/// memory stays O(N) whatever the extent.
const DENSE_CELLS_PER_ELEMENT: usize = 4;

/// Elements a rayon task takes at least.
const TASK_ELEMENTS: usize = 512;

/// A dense grid over the model's bounding box, each cell's members listed by element index
/// (a counting sort, O(N)): a cell is found by arithmetic, not by search. Made only when every
/// position is finite and the box holds at most `DENSE_CELLS_PER_ELEMENT` cells per element.
struct DenseGrid {
    x0: f64,
    z0: f64,
    /// 1 / the cell width, 1/m (the width a hair more than the largest cutoff, so a pair is in
    /// the same or a neighbouring cell).
    per_cell: f64,
    columns: usize,
    rows: usize,
    /// Members of cell c are `members[starts[c]..starts[c + 1]]`, in increasing index.
    starts: Vec<u32>,
    members: Vec<u32>,
    /// Each member's x, z and radius, in the order of `members` (read in sequence).
    packed: Vec<[f64; 3]>,
    /// Each element's (column, row).
    places: Vec<(u32, u32)>,
}

impl DenseGrid {
    fn new(elements: &ElementSet, cutoff: f64) -> Option<DenseGrid> {
        let n = elements.len();
        // A hair wider than the largest cutoff, so that rounding in the cell arithmetic cannot
        // put a pair two cells apart.
        let cell = cutoff * (1.0 + 1e-9);
        let (mut x0, mut x1, mut z0, mut z1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (&x, &z) in elements.x.iter().zip(&elements.z) {
            if !(x.is_finite() && z.is_finite()) {
                return None;
            }
            (x0, x1, z0, z1) = (x0.min(x), x1.max(x), z0.min(z), z1.max(z));
        }
        let span = |lo: f64, hi: f64| ((hi - lo) / cell).floor() + 1.0;
        let (columns, rows) = (span(x0, x1), span(z0, z1));
        let limit = (DENSE_CELLS_PER_ELEMENT * n + 64) as f64;
        // the corners are finite, so the count is a number, not NaN (infinite for an absurd box)
        if columns * rows > limit {
            return None;
        }
        let (columns, rows) = (columns as usize, rows as usize);
        let mut grid = DenseGrid {
            x0,
            z0,
            per_cell: 1.0 / cell,
            columns,
            rows,
            starts: vec![0; columns * rows + 1],
            members: vec![0; n],
            packed: vec![[0.0; 3]; n],
            places: Vec::new(),
        };
        grid.places = (0..n)
            .map(|i| {
                let (c, r) = grid.column_row(elements.x[i], elements.z[i]);
                (c as u32, r as u32)
            })
            .collect();
        let cells: Vec<u32> = (grid.places.iter())
            .map(|&(c, r)| r * columns as u32 + c)
            .collect();
        for &c in &cells {
            grid.starts[c as usize + 1] += 1;
        }
        for c in 0..columns * rows {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        for (i, &c) in cells.iter().enumerate() {
            let k = fill[c as usize] as usize;
            grid.members[k] = i as u32;
            grid.packed[k] = [elements.x[i], elements.z[i], elements.radius[i]];
            fill[c as usize] += 1;
        }
        Some(grid)
    }

    /// (column, row) of a position in the box, clamped against rounding at its far edges.
    /// The offsets from the box's corner are not negative, so `as` (truncation) is the floor.
    fn column_row(&self, x: f64, z: f64) -> (usize, usize) {
        let c = (((x - self.x0) * self.per_cell) as usize).min(self.columns - 1);
        let r = (((z - self.z0) * self.per_cell) as usize).min(self.rows - 1);
        (c, r)
    }

    fn pairs<F>(&self, elements: &ElementSet, cutoff: &F) -> Vec<(u32, u32)>
    where
        F: Fn(f64, f64) -> f64 + Sync,
    {
        let n = elements.len();
        let (x, z, radius) = (&elements.x, &elements.z, &elements.radius);
        let tasks: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(TASK_ELEMENTS))
            .into_par_iter()
            .map(|t| {
                let mut out = Vec::new();
                let mut found: Vec<u32> = Vec::new();
                for i in t * TASK_ELEMENTS..((t + 1) * TASK_ELEMENTS).min(n) {
                    let (c, r) = (self.places[i].0 as usize, self.places[i].1 as usize);
                    let (xi, zi, ri) = (x[i], z[i], radius[i]);
                    found.clear();
                    for row in r.saturating_sub(1)..(r + 2).min(self.rows) {
                        // the three cells of a row are contiguous: one run of members
                        let first = row * self.columns + c.saturating_sub(1);
                        let last = row * self.columns + (c + 1).min(self.columns - 1);
                        let run = self.starts[first] as usize..self.starts[last + 1] as usize;
                        for (&j, &[xj, zj, rj]) in
                            self.members[run.clone()].iter().zip(&self.packed[run])
                        {
                            if j as usize <= i {
                                continue;
                            }
                            let dx = xj - xi;
                            let dz = zj - zi;
                            let reach = cutoff(ri, rj);
                            if dx * dx + dz * dz < reach * reach {
                                found.push(j);
                            }
                        }
                    }
                    found.sort_unstable();
                    out.extend(found.iter().map(|&j| (i as u32, j)));
                }
                out
            })
            .collect();
        tasks.concat()
    }
}

/// The sorted cell list: elements sorted by their cell key and cells found by binary search.
/// O(N log N), memory O(N) whatever the extent of the model, so an element that flies far away
/// costs nothing and cannot exhaust memory (the dense grid declines such a model).
fn sorted_cells_pairs<F>(elements: &ElementSet, cell: f64, cutoff: &F) -> Vec<(u32, u32)>
where
    F: Fn(f64, f64) -> f64 + Sync,
{
    let n = elements.len();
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

    fn brute_force<F: Fn(f64, f64) -> f64>(e: &ElementSet, cutoff: F) -> Vec<(u32, u32)> {
        let mut pairs = Vec::new();
        for i in 0..e.len() {
            for j in i + 1..e.len() {
                let (dx, dz) = (e.x[j] - e.x[i], e.z[j] - e.z[i]);
                let c = cutoff(e.radius[i], e.radius[j]);
                if dx * dx + dz * dz < c * c {
                    pairs.push((i as u32, j as u32));
                }
            }
        }
        pairs
    }

    #[test]
    fn both_grids_find_exactly_the_pairs_brute_force_finds() {
        let cutoff = |ri: f64, rj: f64| ri + rj + 0.7;
        let cell = cutoff(3.5, 3.5);
        // several tasks' worth of elements, so the tasks' order is checked too
        for (n, seed) in [(600, 7), (1700, 11)] {
            let e = scattered(n, seed);
            let brute = brute_force(&e, cutoff);
            assert!(brute.len() > n / 6, "the scene should have many pairs");
            let dense = DenseGrid::new(&e, cell).expect("a compact scene gets the dense grid");
            assert_eq!(dense.pairs(&e, &cutoff), brute);
            assert_eq!(sorted_cells_pairs(&e, cell, &cutoff), brute);
            assert_eq!(candidate_pairs(&e, cutoff), brute);
        }
    }

    #[test]
    fn a_far_away_element_leaves_the_dense_grid_for_the_sorted_cells_and_the_same_pairs() {
        let cutoff = |ri: f64, rj: f64| ri + rj + 0.7;
        let mut e = scattered(600, 5);
        e.x[17] = 1.0e7; // 1e7 m away: the box would hold millions of cells
        assert!(DenseGrid::new(&e, cutoff(3.5, 3.5)).is_none());
        let brute = brute_force(&e, cutoff);
        assert!(brute.iter().all(|&(i, j)| i != 17 && j != 17));
        assert_eq!(candidate_pairs(&e, cutoff), brute);
        // a pair exactly on cell boundaries and at the box's far edges
        let mut f = scattered(40, 9);
        f.x[0] = 0.0;
        f.x[1] = 7.7 * (1.0 + 1e-9) * 3.0;
        f.z[1] = f.z[0];
        assert_eq!(candidate_pairs(&f, cutoff), brute_force(&f, cutoff));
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

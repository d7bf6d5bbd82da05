//! A space-filling design: a Latin hypercube of `n` points in `[0, 1]^d` (each coordinate
//! takes each of `n` strata once), the one of [`CANDIDATES`] seeded draws whose closest pair
//! is farthest apart (maximin). Deterministic for a seed.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

use super::snap;

/// Latin hypercubes drawn; the maximin one is kept.
pub const CANDIDATES: usize = 32;

/// `n` points in `[0, 1]^d`, on the grid (`d = 0`: one empty point).
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    if d == 0 || n == 0 {
        return vec![Vec::new(); n.min(1)];
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut best: Option<(f64, Vec<Vec<f64>>)> = None;
    for _ in 0..CANDIDATES {
        let mut points = vec![vec![0.0; d]; n];
        for k in 0..d {
            let mut strata: Vec<usize> = (0..n).collect();
            // Fisher-Yates from the seeded stream
            for i in (1..n).rev() {
                let j = (rng.next_u64() % (i as u64 + 1)) as usize;
                strata.swap(i, j);
            }
            for (p, &s) in points.iter_mut().zip(&strata) {
                p[k] = snap((s as f64 + uniform(&mut rng)) / n as f64);
            }
        }
        let spread = closest_pair(&points);
        if best.as_ref().is_none_or(|(b, _)| spread > *b) {
            best = Some((spread, points));
        }
    }
    best.map(|(_, p)| p).unwrap_or_default()
}

/// The smallest distance between two of the points (infinite for fewer than two).
fn closest_pair(points: &[Vec<f64>]) -> f64 {
    let mut closest = f64::INFINITY;
    for (i, a) in points.iter().enumerate() {
        for b in &points[i + 1..] {
            let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
            closest = closest.min(d.sqrt());
        }
    }
    closest
}

/// A uniform draw in [0, 1) from the top 53 bits of one u64.
fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stratum_of_every_coordinate_is_taken_once() {
        let n = 10;
        let points = latin_hypercube(n, 3, 7);
        assert_eq!(points.len(), n);
        for k in 0..3 {
            let mut strata: Vec<usize> = points
                .iter()
                .map(|p| ((p[k] * n as f64).floor() as usize).min(n - 1))
                .collect();
            strata.sort();
            assert_eq!(strata, (0..n).collect::<Vec<_>>(), "coordinate {k}");
        }
        assert_eq!(points, latin_hypercube(n, 3, 7), "deterministic");
        assert_ne!(points, latin_hypercube(n, 3, 8), "the seed matters");
    }

    #[test]
    fn the_maximin_draw_spreads_better_than_a_typical_one() {
        // 16 points in 2D: a maximin Latin hypercube keeps every pair well apart
        let points = latin_hypercube(16, 2, 1);
        assert!(closest_pair(&points) > 0.08, "{}", closest_pair(&points));
        assert_eq!(latin_hypercube(5, 0, 1), vec![Vec::<f64>::new()]);
    }
}

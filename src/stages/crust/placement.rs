//! Placing the section-4 assembly (4.2, Table 4.2.1): log-normal radii (eq. 4.2.1), seeded
//! overlap-free placement largest first, the wall ring and the outer frame.

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, LogNormal};

use crate::kernel::{ElementSet, Material, Motion};
use crate::stages::shared::random::uniform;
use crate::stages::{ProgressFn, StageError, Tick};

/// Radii from the log-normal distribution of eq. 4.2.1 with mean `mu` and sd `sigma`
/// (lambda = ln mu - zeta^2/2, zeta^2 = ln(1 + sigma^2/mu^2)), redrawn outside [lo, hi].
pub fn log_normal_radii(
    rng: &mut ChaCha8Rng,
    n: usize,
    mu: f64,
    sigma: f64,
    lo: f64,
    hi: f64,
) -> Vec<f64> {
    let zeta2 = (1.0 + sigma * sigma / (mu * mu)).ln(); // (4.2.1b)
    let lambda = mu.ln() - 0.5 * zeta2; // (4.2.1a)
    let dist = LogNormal::new(lambda, zeta2.sqrt()).expect("finite, positive parameters");
    let mut radii = Vec::with_capacity(n);
    while radii.len() < n {
        let r: f64 = dist.sample(rng);
        if (lo..=hi).contains(&r) {
            radii.push(r);
        }
    }
    radii
}

/// The share of the log-normal draws of mean `mu` and standard deviation `sigma` (4.2.1) that
/// fall within [lo, hi]: the draws `log_normal_radii` keeps, so it draws about n / share.
pub fn kept_share(mu: f64, sigma: f64, lo: f64, hi: f64) -> f64 {
    let zeta = (1.0 + sigma * sigma / (mu * mu)).ln().sqrt();
    let lambda = mu.ln() - 0.5 * zeta * zeta;
    let cdf = |r: f64| 0.5 * (1.0 + erf((r.ln() - lambda) / (zeta * std::f64::consts::SQRT_2)));
    cdf(hi) - cdf(lo)
}

/// The error function (Abramowitz and Stegun 7.1.26, within 1.5e-7).
fn erf(x: f64) -> f64 {
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let y = 1.0 - poly * (-x * x).exp();
    if x < 0.0 { -y } else { y }
}

/// Places discs of `radii`, largest first, at seeded uniform positions in a `w` x `h` box
/// where they overlap none placed before; returns (x, z, r) in placement order.
pub fn place(
    rng: &mut ChaCha8Rng,
    radii: &[f64],
    (w, h): (f64, f64),
    loose_fraction: f64,
    progress: ProgressFn,
) -> Result<Vec<(f64, f64, f64)>, StageError> {
    // Largest first; the order of the drawn radii is kept for equal sizes (stable sort).
    let mut order: Vec<usize> = (0..radii.len()).collect();
    order.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]));
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * r_max;
    let columns = ((w / cell).ceil() as usize).max(1);
    let rows = ((h / cell).ceil() as usize).max(1);
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); columns * rows];
    let mut placed: Vec<(f64, f64, f64)> = Vec::with_capacity(radii.len());
    const ATTEMPTS: usize = 20_000;
    let total = order.len() as u64;
    for (n, &k) in order.iter().enumerate() {
        if n % 8192 == 0 {
            progress(Tick::units(n as u64, total).doing("placing discs"));
        }
        let r = radii[k];
        let mut done = false;
        for _ in 0..ATTEMPTS {
            let x = r + uniform(rng) * (w - 2.0 * r);
            let z = r + uniform(rng) * (h - 2.0 * r);
            let (cx, cz) = (
                ((x / cell) as usize).min(columns - 1),
                ((z / cell) as usize).min(rows - 1),
            );
            let free = (cx.saturating_sub(1)..=(cx + 1).min(columns - 1)).all(|gx| {
                (cz.saturating_sub(1)..=(cz + 1).min(rows - 1)).all(|gz| {
                    grid[gz * columns + gx].iter().all(|&o| {
                        let (ox, oz, or) = placed[o];
                        (ox - x).powi(2) + (oz - z).powi(2) >= (or + r).powi(2)
                    })
                })
            });
            if free {
                grid[cz * columns + cx].push(placed.len());
                placed.push((x, z, r));
                done = true;
                break;
            }
        }
        if !done {
            return Err(StageError::new(format!(
                "could not place disc {} of {} (radius {r:.3} m) without overlap in {ATTEMPTS} tries; \
                 lower loose_fraction (now {loose_fraction})",
                n + 1,
                radii.len(),
            )));
        }
    }
    progress(Tick::units(total, total).doing("placing discs"));
    Ok(placed)
}

/// Walls: touching discs along the four sides, just outside the placement box, enlarged with
/// it: the compression shrinks the ring about its centre to wall_radius, touching, around
/// width x height (240 walls for the paper's box). Returns how many.
pub fn walls(
    e: &mut ElementSet,
    groups: &mut Vec<&'static str>,
    material: &Material,
    rw: f64,
    (w, h): (f64, f64),
) -> usize {
    let (nx, nz) = (
        (w / (2.0 * rw)).round() as usize + 1,
        (h / (2.0 * rw)).round() as usize + 1,
    );
    let before = e.len();
    let step_x = (w + 2.0 * rw) / nx as f64;
    let step_z = (h + 2.0 * rw) / nz as f64;
    for i in 0..=nx {
        let x = -rw + i as f64 * step_x;
        for (z, side) in [(-rw, "wall_bottom"), (h + rw, "wall_top")] {
            e.push(x, z, rw, 0, material, Motion::FIXED);
            groups.push(side);
        }
    }
    for j in 1..nz {
        let z = -rw + j as f64 * step_z;
        for (x, side) in [(-rw, "wall_left"), (w + rw, "wall_right")] {
            e.push(x, z, rw, 0, material, Motion::FIXED);
            groups.push(side);
        }
    }
    e.len() - before
}

/// Frame: `count` elements of radius `r` evenly along a rectangle two wall diameters (of
/// radius `rw`) outside the walls.
pub fn frame(
    e: &mut ElementSet,
    groups: &mut Vec<&'static str>,
    material: &Material,
    (r, rw, count): (f64, f64, usize),
    (w, h): (f64, f64),
) {
    let (x0, z0) = (-5.0 * rw, -5.0 * rw);
    let (fw, fh) = (w + 10.0 * rw, h + 10.0 * rw);
    let perimeter = 2.0 * (fw + fh);
    for f in 0..count {
        let s = perimeter * f as f64 / count as f64;
        let (x, z) = if s < fw {
            (x0 + s, z0)
        } else if s < fw + fh {
            (x0 + fw, z0 + s - fw)
        } else if s < 2.0 * fw + fh {
            (x0 + fw - (s - fw - fh), z0 + fh)
        } else {
            (x0, z0 + fh - (s - 2.0 * fw - fh))
        };
        e.push(x, z, r, 0, material, Motion::FIXED);
        groups.push("frame");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kept_share_is_the_log_normal_probability_of_the_range() {
        assert!((erf(0.5) - 0.520_499_877_8).abs() < 2e-7);
        assert!((erf(-1.0) + 0.842_700_792_9).abs() < 2e-7);
        let (mu, sigma) = (3.0, 0.8);
        assert!((kept_share(mu, sigma, 1e-9, 1e9) - 1.0).abs() < 1e-6);
        // half the draws lie above the median exp(lambda)
        let zeta2 = (1.0 + sigma * sigma / (mu * mu)).ln();
        let median = (mu.ln() - 0.5 * zeta2).exp();
        assert!((kept_share(mu, sigma, median, 1e9) - 0.5).abs() < 1e-6);
        // and the sampler keeps that share of its draws
        let mut rng = <ChaCha8Rng as rand_chacha::rand_core::SeedableRng>::seed_from_u64(5);
        let all = log_normal_radii(&mut rng, 100_000, mu, sigma, 1e-9, 1e9);
        let kept = all.iter().filter(|&&r| (2.0..=4.0).contains(&r)).count() as f64;
        assert!((kept / 1e5 - kept_share(mu, sigma, 2.0, 4.0)).abs() < 0.005);
    }
}

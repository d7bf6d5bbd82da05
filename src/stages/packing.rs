//! `packing`: the paper's section-4 assembly before compression (4.2, Table 4.2.1): inner discs
//! with log-normal radii (eq. 4.2.1), placed without overlap by a seeded generator, inside a
//! ring of wall elements and an outer frame.
//!
//! The paper's numbers do not fit together: 1,800 discs of mean radius 3.5 m and sd 1.0 m cover
//! more area (about 75,000 m^2) than the 400 x 200 m box holds (80,000 m^2) at any packing a
//! disc assembly reaches. We keep the count, the box and the shape of the distribution, and
//! scale every radius by one factor so that the discs cover `area_fraction` of the box (default
//! 0.82, a compressed 2D polydisperse assembly); then they are placed in a box enlarged so that
//! they cover only `loose_fraction` of it, from which the compression stage presses them in.
//!
//! Groups: `inner`, `wall_bottom` and `wall_top` (the corners with them), `wall_left`,
//! `wall_right`, `frame`.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_distr::{Distribution, LogNormal};
use serde::{Deserialize, Serialize};

use super::{
    CheckParams, MaterialField, ParamError, StageError, StageInput, StageKind, StageOutput, count,
    parse_params, positive, resolved,
};
use crate::kernel::{ElementSet, Motion};
use crate::pipeline::element_table;
use crate::pipeline::state_tables::divisions_table;
use crate::pipeline::tables::{Figure, summary};

/// Parameters of a `packing` stage (defaults: the paper's Table 4.2.1).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PackingParams {
    /// The material of the inner discs, walls and frame.
    pub material: MaterialField,
    /// Inner discs (default: 1,800).
    #[serde(default = "d_count")]
    pub count: usize,
    /// Width of the compressed model, m (default: 400).
    #[serde(default = "d_width")]
    pub width: f64,
    /// Height of the compressed model, m (default: 200).
    #[serde(default = "d_height")]
    pub height: f64,
    /// mu of eq. 4.2.1, the mean radius before scaling, m (default: 3.5).
    #[serde(default = "d_mean")]
    pub mean_radius: f64,
    /// sigma of eq. 4.2.1, m (default: 1.0).
    #[serde(default = "d_sd")]
    pub sd_radius: f64,
    /// Radii are drawn within [min_radius, max_radius] before scaling, m (default: 2.5, the
    /// paper's smallest element size 5.0 m as a diameter).
    #[serde(default = "d_min")]
    pub min_radius: f64,
    /// Default: 6.25 (the largest size, 12.5 m, as a diameter).
    #[serde(default = "d_max")]
    pub max_radius: f64,
    /// Fraction of the width x height box the scaled discs cover (default: 0.82).
    #[serde(default = "d_area")]
    pub area_fraction: f64,
    /// Fraction of the enlarged placement box they cover (default: 0.5).
    #[serde(default = "d_loose")]
    pub loose_fraction: f64,
    /// Radius of the wall and frame elements, m (default: 2.5).
    #[serde(default = "d_wall")]
    pub wall_radius: f64,
    /// Outer frame elements (default: 166).
    #[serde(default = "d_frame")]
    pub frame_count: usize,
}

fn d_count() -> usize {
    1800
}
fn d_width() -> f64 {
    400.0
}
fn d_height() -> f64 {
    200.0
}
fn d_mean() -> f64 {
    3.5
}
fn d_sd() -> f64 {
    1.0
}
fn d_min() -> f64 {
    2.5
}
fn d_max() -> f64 {
    6.25
}
fn d_area() -> f64 {
    0.82
}
fn d_loose() -> f64 {
    0.5
}
fn d_wall() -> f64 {
    2.5
}
fn d_frame() -> usize {
    166
}

/// Most inner discs a packing stage places.
pub const MAX_DISCS: usize = 2_000_000;

impl CheckParams for PackingParams {
    fn check(&self) -> Result<(), ParamError> {
        count("count", self.count, MAX_DISCS)?;
        for (name, v) in [
            ("width", self.width),
            ("height", self.height),
            ("mean_radius", self.mean_radius),
            ("sd_radius", self.sd_radius),
            ("min_radius", self.min_radius),
            ("max_radius", self.max_radius),
            ("wall_radius", self.wall_radius),
        ] {
            positive(name, v)?;
        }
        if self.min_radius >= self.max_radius {
            return Err(ParamError::new(
                "max_radius",
                "must be larger than min_radius",
            ));
        }
        if !(self.min_radius..=self.max_radius).contains(&self.mean_radius) {
            return Err(ParamError::new(
                "mean_radius",
                "must lie within [min_radius, max_radius]",
            ));
        }
        for (name, v) in [
            ("area_fraction", self.area_fraction),
            ("loose_fraction", self.loose_fraction),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 0.91) {
                return Err(ParamError::new(name, format!("{v} must lie in (0, 0.91)")));
            }
        }
        if self.loose_fraction > self.area_fraction {
            return Err(ParamError::new(
                "loose_fraction",
                "must not exceed area_fraction",
            ));
        }
        if self.frame_count > MAX_DISCS {
            return Err(ParamError::new(
                "frame_count",
                format!("more than {MAX_DISCS}"),
            ));
        }
        Ok(())
    }
}

/// The `packing` kind.
pub const KIND: StageKind = StageKind {
    name: "packing",
    version: 2,
    uses_seed: true,
    reads: &[],
    writes: &["elements", "divisions", "summary"],
    fields: &[
        "material",
        "count",
        "width",
        "height",
        "mean_radius",
        "sd_radius",
        "min_radius",
        "max_radius",
        "area_fraction",
        "loose_fraction",
        "wall_radius",
        "frame_count",
    ],
    parse: parse_params::<PackingParams>,
    run,
};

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

/// A uniform draw in [0, 1) from the top 53 bits of one u64 (the same on every platform).
pub(crate) fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: PackingParams = resolved(input)?;
    let material = p.material.material()?;
    let mut rng = ChaCha8Rng::seed_from_u64(input.seed);
    let mut radii = log_normal_radii(
        &mut rng,
        p.count,
        p.mean_radius,
        p.sd_radius,
        p.min_radius,
        p.max_radius,
    );
    let area: f64 = radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let scale = (p.area_fraction * p.width * p.height / area).sqrt();
    for r in &mut radii {
        *r *= scale;
    }
    let enlarge = (p.area_fraction / p.loose_fraction).sqrt();
    let (w, h) = (p.width * enlarge, p.height * enlarge);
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
            (input.progress)(n as u64, total);
        }
        let r = radii[k];
        let mut done = false;
        for _ in 0..ATTEMPTS {
            let x = r + uniform(&mut rng) * (w - 2.0 * r);
            let z = r + uniform(&mut rng) * (h - 2.0 * r);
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
                 lower loose_fraction (now {})",
                n + 1,
                radii.len(),
                p.loose_fraction
            )));
        }
    }
    (input.progress)(total, total);
    let mut e = ElementSet::default();
    let mut groups: Vec<&str> = Vec::new();
    for &(x, z, r) in &placed {
        e.push(x, z, r, 0, &material, Motion::Free);
        groups.push("inner");
    }
    // Walls: touching discs along the four sides, just outside the placement box, enlarged with
    // it: the compression shrinks the ring about its centre to wall_radius, touching, around
    // width x height (240 walls for the paper's box).
    let rw = p.wall_radius * enlarge;
    let (nx, nz) = (
        (w / (2.0 * rw)).round() as usize + 1,
        (h / (2.0 * rw)).round() as usize + 1,
    );
    let walls_before = e.len();
    let step_x = (w + 2.0 * rw) / nx as f64;
    let step_z = (h + 2.0 * rw) / nz as f64;
    for i in 0..=nx {
        let x = -rw + i as f64 * step_x;
        for (z, side) in [(-rw, "wall_bottom"), (h + rw, "wall_top")] {
            e.push(x, z, rw, 0, &material, Motion::FIXED);
            groups.push(side);
        }
    }
    for j in 1..nz {
        let z = -rw + j as f64 * step_z;
        for (x, side) in [(-rw, "wall_left"), (w + rw, "wall_right")] {
            e.push(x, z, rw, 0, &material, Motion::FIXED);
            groups.push(side);
        }
    }
    let walls = e.len() - walls_before;
    // Frame: evenly along a rectangle two wall diameters further out.
    let (x0, z0) = (-5.0 * rw, -5.0 * rw);
    let (fw, fh) = (w + 10.0 * rw, h + 10.0 * rw);
    let perimeter = 2.0 * (fw + fh);
    for f in 0..p.frame_count {
        let s = perimeter * f as f64 / p.frame_count as f64;
        let (x, z) = if s < fw {
            (x0 + s, z0)
        } else if s < fw + fh {
            (x0 + fw, z0 + s - fw)
        } else if s < 2.0 * fw + fh {
            (x0 + fw - (s - fw - fh), z0 + fh)
        } else {
            (x0, z0 + fh - (s - 2.0 * fw - fh))
        };
        e.push(x, z, p.wall_radius, 0, &material, Motion::FIXED);
        groups.push("frame");
    }
    let n = placed.len() as f64;
    let mean = placed.iter().map(|p| p.2).sum::<f64>() / n;
    let sd = (placed.iter().map(|p| (p.2 - mean).powi(2)).sum::<f64>() / n).sqrt();
    let (lo, hi) = placed.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.2), b.max(p.2))
    });
    let table = element_table::to_table(&e, &groups);
    let summary = summary(&[
        ("inner_elements", Figure::Count(placed.len() as i64)),
        ("wall_elements", Figure::Count(walls as i64)),
        ("frame_elements", Figure::Count(p.frame_count as i64)),
        ("elements", Figure::Count(e.len() as i64)),
        ("radius_scale", Figure::Number(scale)),
        ("mean_radius_m", Figure::Number(mean)),
        ("sd_radius_m", Figure::Number(sd)),
        ("min_radius_m", Figure::Number(lo)),
        ("max_radius_m", Figure::Number(hi)),
        ("placement_width_m", Figure::Number(w)),
        ("placement_height_m", Figure::Number(h)),
    ]);
    Ok(StageOutput {
        documents: Vec::new(),
        tables: vec![table, divisions_table(&[material]), summary],
        key_figure: format!("{} discs, mean r {mean:.3} m, sd {sd:.3} m", placed.len()),
    })
}

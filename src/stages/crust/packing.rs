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
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use super::placement::{frame, kept_share, log_normal_radii, place, walls};
use crate::kernel::{ElementSet, Motion};
use crate::stages::params::{MaterialParam, StageParams, count, parse, positive};
use crate::stages::plan::{ModelShape, Plan, PlanInput, Work, check_discs, model_memory};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::elements;
use crate::tables::materials::divisions_table;
use crate::tables::summary::Figures;

/// Parameters of a `packing` stage (defaults: the paper's Table 4.2.1).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PackingParams {
    /// The material of the inner discs, walls and frame.
    pub material: MaterialParam,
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

impl StageParams for PackingParams {
    fn material(&mut self) -> Option<&mut MaterialParam> {
        Some(&mut self.material)
    }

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
    names_upstream: false,
    reads: &[],
    writes: &["elements", "divisions", "summary"],
    figures: &["radii"],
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
    dynamic: false,
    parse: parse::<PackingParams>,
    plan,
    run,
};

/// The groups of a packing's elements.
pub const GROUPS: &[&str] = &[
    "inner",
    "wall_bottom",
    "wall_top",
    "wall_left",
    "wall_right",
    "frame",
];

/// Most radii drawn for a packing (about a second of sampling per 1e8).
const MAX_DRAWS: f64 = 1e9;

/// The packing's shape: its discs (radii scaled to fill `area_fraction` of the box), the
/// wall ring of the enlarged box and the frame; the smallest disc's derived values checked.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let p: &PackingParams = input.params()?;
    let material = p.material.resolved()?;
    let enlarge = (p.area_fraction / p.loose_fraction).sqrt();
    let (w, h) = (p.width * enlarge, p.height * enlarge);
    let mean =
        (p.area_fraction * p.width * p.height / (p.count as f64 * std::f64::consts::PI)).sqrt();
    let share = kept_share(p.mean_radius, p.sd_radius, p.min_radius, p.max_radius);
    let draws = p.count as f64 / share;
    if !(draws.is_finite() && draws <= MAX_DRAWS) {
        return Err(ParamError::new(
            "min_radius",
            format!(
                "only {share:.3e} of the log-normal radii (mean {}, sd {}) fall within [{}, {}] \
                 m: {draws:.3e} draws for {} discs, more than {MAX_DRAWS:e}; widen the range",
                p.mean_radius, p.sd_radius, p.min_radius, p.max_radius, p.count
            ),
        ));
    }
    let smallest = mean * p.min_radius / p.mean_radius;
    let min_mass = check_discs("min_radius", &material, smallest)?;
    let rw = p.wall_radius * enlarge;
    let walls = 2.0 * ((w / (2.0 * rw)).round() + 2.0) + 2.0 * (h / (2.0 * rw)).round();
    if !(walls.is_finite() && walls < MAX_DISCS as f64) {
        return Err(ParamError::new(
            "wall_radius",
            format!(
                "{} m rings the {w:.4e} x {h:.4e} m box with {walls:e} walls, more than {MAX_DISCS}",
                p.wall_radius
            ),
        ));
    }
    let elements = (p.count + p.frame_count) as u64 + walls as u64;
    Ok(Plan {
        model: Some(ModelShape {
            elements,
            pore_springs: 0,
            pore_springs_exact: true,
            groups: GROUPS,
            x: (0.0, w),
            z: (0.0, h),
            spacing: 2.0 * mean,
            material,
            min_mass,
            min_radius: smallest,
            disc_area: p.area_fraction * p.width * p.height,
            lattice: None,
        }),
        work: Work::model(model_memory(elements, 0), "count"),
    })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: &PackingParams = input.params()?;
    let material = *p
        .material
        .get()
        .ok_or_else(|| StageError::new("packing: its material was not resolved"))?;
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
    let placed = place(&mut rng, &radii, (w, h), p.loose_fraction, input.progress)?;
    let mut e = ElementSet::default();
    let mut groups: Vec<&str> = Vec::new();
    for &(x, z, r) in &placed {
        e.push(x, z, r, 0, &material, Motion::Free);
        groups.push("inner");
    }
    let rw = p.wall_radius * enlarge;
    let walls = walls(&mut e, &mut groups, &material, rw, (w, h));
    let frame_sizes = (p.wall_radius, rw, p.frame_count);
    frame(&mut e, &mut groups, &material, frame_sizes, (w, h));
    let n = placed.len() as f64;
    let mean = placed.iter().map(|p| p.2).sum::<f64>() / n;
    let sd = (placed.iter().map(|p| (p.2 - mean).powi(2)).sum::<f64>() / n).sqrt();
    let (lo, hi) = placed.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.2), b.max(p.2))
    });
    let mut f = Figures::new();
    f.count(
        "inner_elements",
        placed.len(),
        "discs placed inside the walls",
    )
    .key("{} discs");
    f.count("wall_elements", walls, "elements of the wall ring");
    f.count(
        "frame_elements",
        p.frame_count,
        "elements of the outer frame",
    );
    f.count("elements", e.len(), "all elements");
    f.number(
        "radius_scale",
        scale,
        "1",
        "the factor on every drawn radius that makes the discs cover area_fraction of the box",
    );
    f.number(
        "mean_radius_m",
        mean,
        "m",
        "mean radius of the placed discs",
    )
    .key("mean r {}");
    f.number("sd_radius_m", sd, "m", "standard deviation of their radii")
        .key("sd {}");
    f.number("min_radius_m", lo, "m", "smallest radius");
    f.number("max_radius_m", hi, "m", "largest radius");
    f.number(
        "placement_width_m",
        w,
        "m",
        "width of the enlarged placement box",
    );
    f.number(
        "placement_height_m",
        h,
        "m",
        "height of the enlarged placement box",
    );
    Ok(StageOutput::new(
        vec![
            elements::to_table(&e, &groups),
            divisions_table(&[material]),
        ],
        f,
    ))
}

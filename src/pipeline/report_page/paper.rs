//! What the paper says of the figures of its experiments, for the report page: the crust
//! experiments' (sections 4-5) statements by kind and figure, and the rupture cases' (sections
//! 6-7) from the report stage's `cases` table, which carries the paper's values itself.

use crate::tables::{Columns, Table};

/// (kind, stage it applies to or any, figure, what the paper says).
const STATEMENTS: &[(&str, Option<&str>, &str, &str)] = &[
    (
        "packing",
        None,
        "inner_elements",
        "1,800 inner elements (Figure 4.2.2)",
    ),
    (
        "packing",
        None,
        "wall_elements",
        "240 wall elements of radius 2.5 m (Figure 4.2.2; 248 in Figure 5.2.2)",
    ),
    (
        "packing",
        None,
        "mean_radius_m",
        "mu = 3.5 m in eq. 4.2.1 (we scale every radius to fill the box: README)",
    ),
    ("packing", None, "sd_radius_m", "sigma = 1.0 m in eq. 4.2.1"),
    (
        "packing",
        None,
        "placement_width_m",
        "a region of 400 m by 200 m (4.2)",
    ),
    (
        "shear-box",
        None,
        "area_falls_then_rises",
        "yes: the area first decreases, then increases (Figure 4.3.4)",
    ),
    (
        "shear-box",
        None,
        "force_drops",
        "the forces rise and drop, stick-slip (Figure 4.3.3)",
    ),
    (
        "shear-box",
        None,
        "crack_axis_deg",
        "cracks align to one of the diagonals (Figure 4.3.2)",
    ),
    (
        "preshear",
        Some("preshear-base"),
        "displacement_m",
        "7.5 m (5.2)",
    ),
    (
        "preshear",
        Some("preshear-base"),
        "mean_inner_speed_at_rest_m_per_s",
        "about 4 mm/s at rest (Figure 5.2.3)",
    ),
    (
        "fracture-by-beta",
        None,
        "base_shear_drop_fraction",
        "the base shear force drops as the cracks occur (Figure 5.3.2)",
    ),
];

/// What the paper says of `figure` of stage `stage` of kind `kind`, if anything.
pub fn statement(kind: &str, stage: &str, figure: &str) -> Option<&'static str> {
    STATEMENTS
        .iter()
        .find(|(k, s, f, _)| *k == kind && *f == figure && s.is_none_or(|s| s == stage))
        .map(|(_, _, _, said)| *said)
}

/// The rows of a report stage's `cases` table: (case, stage, Vr km/s, Vr/Vp, outcome, paper).
pub fn cases(t: &Table) -> Vec<[String; 6]> {
    let c = Columns(&t.batch);
    let words = |name: &str| c.opt_strings(name).unwrap_or_default();
    let numbers = |name: &str| c.opt_f64s(name).unwrap_or_default();
    let (label, stage, outcome, paper) = (
        words("label"),
        words("case_stage"),
        words("outcome"),
        words("paper"),
    );
    let (vr, ratio) = (numbers("rupture_velocity_m_per_s"), numbers("vr_over_vp"));
    let text = |v: &[Option<String>], k: usize| v.get(k).cloned().flatten().unwrap_or_default();
    let number = |v: &[Option<f64>], k: usize, scale: f64| {
        v.get(k)
            .copied()
            .flatten()
            .map(|x| format!("{:.2}", x * scale))
            .unwrap_or_else(|| "-".into())
    };
    (0..t.batch.num_rows())
        .map(|k| {
            [
                text(&label, k),
                text(&stage, k),
                number(&vr, k, 1e-3),
                number(&ratio, k, 1.0),
                text(&outcome, k),
                text(&paper, k),
            ]
        })
        .collect()
}

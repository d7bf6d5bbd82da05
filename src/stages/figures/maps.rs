//! Maps of the model: cracks at time stations (Figure 6.3.1: tension cracks bold, shear cracks
//! thin), the shear box's displacement vectors (4.3.1) and a prepared model's displacement
//! from the model it was given (5.3.1b).

use std::collections::HashMap;

use super::{FigureKind, Input, f64s, strings};
use crate::report::chart::{Axis, Figure, GREY, Layer, Mark, Panel};
use crate::tables::Table;

pub const CRACK_MAP: FigureKind = FigureKind {
    name: "crack_map",
    about: "cracks at four time stations, tension bold and shear thin (Figure 6.3.1)",
    draw: crack_map,
};

pub const DISPLACEMENTS: FigureKind = FigureKind {
    name: "displacements",
    about: "displacement vectors of the inner elements at each station (Figure 4.3.1)",
    draw: displacements,
};

pub const MODEL_DISPLACEMENT: FigureKind = FigureKind {
    name: "model_displacement",
    about: "each element's displacement from the model the stage was given (Figure 5.3.1b)",
    draw: model_displacement,
};

/// A segment between two points, m.
type Segment = [(f64, f64); 2];

/// Models longer than this for their height are drawn with the vertical scale exaggerated.
const LONGEST_TRUE_ASPECT: f64 = 4.0;

/// Element positions and radii by id.
struct Elements {
    at: HashMap<u32, (f64, f64, f64)>,
}

impl Elements {
    fn of(t: &Table) -> Result<Elements, String> {
        let id = super::Columns(&t.batch)
            .u32s("id")
            .map_err(|e| format!("table {}: {e}", t.name))?;
        let (x, z, r) = (f64s(t, "x")?, f64s(t, "z")?, f64s(t, "radius")?);
        let at = (0..id.len()).map(|k| (id[k], (x[k], z[k], r[k]))).collect();
        Ok(Elements { at })
    }

    fn extent(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for &(x, z, _) in self.at.values() {
            lo = (lo.0.min(x), lo.1.min(z));
            hi = (hi.0.max(x), hi.1.max(z));
        }
        (hi.0 - lo.0, (hi.1 - lo.1).max(f64::MIN_POSITIVE))
    }

    /// The elements as a background: outlines when the map keeps its aspect, else centres.
    fn background(&self, true_aspect: bool) -> Layer {
        let mut ids: Vec<&u32> = self.at.keys().collect();
        ids.sort();
        let mark = if true_aspect {
            Mark::Discs(ids.iter().map(|k| self.at[k]).collect())
        } else {
            Mark::Points(
                ids.iter().map(|k| (self.at[k].0, self.at[k].1)).collect(),
                1,
            )
        };
        Layer::new("elements", GREY, mark).width(1).unlabelled()
    }
}

fn elements_of(input: &Input) -> Result<Option<Elements>, String> {
    match input
        .table("elements")
        .or_else(|| input.upstream_table("elements"))
    {
        Some(t) => Elements::of(t).map(Some),
        None => Ok(None),
    }
}

fn crack_map(input: &Input) -> Result<Option<Figure>, String> {
    let Some(cracks) = input.table("cracks") else {
        return Ok(None);
    };
    let time = f64s(cracks, "time_s")?;
    let cause = strings(cracks, "cause")?;
    let (x, z) = (f64s(cracks, "x_m")?, f64s(cracks, "z_m")?);
    let ij = |c: &str| {
        super::Columns(&cracks.batch)
            .u32s(c)
            .map_err(|e| format!("table cracks: {e}"))
    };
    let (i, j) = (ij("i")?, ij("j")?);
    let elements = elements_of(input)?;
    let (w, h) = elements
        .as_ref()
        .map(Elements::extent)
        .unwrap_or((1.0, 1.0));
    let true_aspect = w / h <= LONGEST_TRUE_ASPECT;
    let (t0, t1) = time
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    let mut panels = Vec::new();
    // four stations, or one when every crack came at one time
    let stations = if t1 > t0 { 4 } else { 1 };
    for k in 1..=stations {
        let station = t0 + (t1 - t0) * k as f64 / stations as f64;
        let mut layers: Vec<Layer> = elements.iter().map(|e| e.background(true_aspect)).collect();
        let mut by_cause: Vec<(String, Vec<Segment>)> = Vec::new();
        for n in 0..time.len() {
            if time[n] > station {
                continue;
            }
            let segment = elements
                .as_ref()
                .and_then(|e| Some([e.at.get(&i[n])?, e.at.get(&j[n])?]))
                .map(|[a, b]| [(a.0, a.1), (b.0, b.1)])
                .unwrap_or([(x[n], z[n]), (x[n], z[n])]);
            match by_cause.iter_mut().find(|(c, _)| *c == cause[n]) {
                Some((_, s)) => s.push(segment),
                None => by_cause.push((cause[n].clone(), vec![segment])),
            }
        }
        by_cause.sort_by_key(|(c, _)| c != "shear");
        let count: usize = by_cause.iter().map(|(_, s)| s.len()).sum();
        for (c, segments) in by_cause {
            let (colour, width) = match c.as_str() {
                "tension" => (1, 3),
                "shear" => (0, 1),
                _ => (3, 3),
            };
            let n = segments.len();
            // on a strip drawn with its height exaggerated a pore spring is a dot at its middle
            let mark = if true_aspect {
                Mark::Segments(segments)
            } else {
                let middle =
                    |s: &[(f64, f64); 2]| ((s[0].0 + s[1].0) / 2.0, (s[0].1 + s[1].1) / 2.0);
                Mark::Points(segments.iter().map(middle).collect(), width + 1)
            };
            layers.push(Layer::new(format!("{c} ({n})"), colour, mark).width(width));
        }
        let exaggerated = if true_aspect {
            ""
        } else {
            ", vertical scale exaggerated"
        };
        panels.push(Panel {
            title: format!(
                "{}: t = {station:.4} s, {count} cracks{exaggerated}",
                input.stage
            ),
            x: Axis::linear("x, m"),
            y: Axis::linear("z, m"),
            layers,
            equal_aspect: true_aspect,
        });
    }
    Ok(Some(Figure {
        name: "crack_map".into(),
        title: format!("{}: cracks at {stations} time stations", input.stage),
        columns: if true_aspect && stations > 1 { 2 } else { 1 },
        panels,
    }))
}

/// A scale that draws the largest of `lengths` as `share` of `extent`.
fn arrow_scale(lengths: impl Iterator<Item = f64>, extent: f64, share: f64) -> Option<f64> {
    let largest = lengths.filter(|l| l.is_finite()).fold(0.0, f64::max);
    (largest > 0.0).then(|| share * extent / largest)
}

fn arrows(points: &[(f64, f64, f64, f64)], scale: f64) -> Vec<[(f64, f64); 2]> {
    points
        .iter()
        .map(|&(x, z, ux, uz)| [(x, z), (x + scale * ux, z + scale * uz)])
        .collect()
}

fn displacements(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("displacements") else {
        return Ok(None);
    };
    let time = f64s(t, "time_since_shear_start_s")?;
    let (x, z, ux, uz) = (
        f64s(t, "x_m")?,
        f64s(t, "z_m")?,
        f64s(t, "ux_m")?,
        f64s(t, "uz_m")?,
    );
    let mut stations: Vec<f64> = time.clone();
    stations.dedup();
    stations.sort_by(f64::total_cmp);
    stations.dedup();
    let width = x.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
        - x.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let Some(scale) = arrow_scale((0..x.len()).map(|k| ux[k].hypot(uz[k])), width, 0.06) else {
        return Ok(None);
    };
    let elements = elements_of(input)?;
    let panels = stations
        .iter()
        .map(|&s| {
            let points: Vec<_> = (0..time.len())
                .filter(|&k| time[k] == s)
                .map(|k| (x[k], z[k], ux[k], uz[k]))
                .collect();
            let mut layers: Vec<Layer> = elements.iter().map(|e| e.background(true)).collect();
            layers.push(
                Layer::new("displacement", 0, Mark::Arrows(arrows(&points, scale)))
                    .width(1)
                    .unlabelled(),
            );
            Panel {
                title: format!(
                    "t = {s:.3} s after the shear starts, arrows x {}",
                    super::tick_scale(scale)
                ),
                x: Axis::linear("x, m"),
                y: Axis::linear("z, m"),
                layers,
                equal_aspect: true,
            }
        })
        .collect();
    Ok(Some(Figure {
        name: "displacements".into(),
        title: format!("{}: displacement vectors at each station", input.stage),
        columns: 2,
        panels,
    }))
}

fn model_displacement(input: &Input) -> Result<Option<Figure>, String> {
    let (Some(now), Some(before)) = (input.table("elements"), input.upstream_table("elements"))
    else {
        return Ok(None);
    };
    let (now, before) = (Elements::of(now)?, Elements::of(before)?);
    let mut ids: Vec<&u32> = now
        .at
        .keys()
        .filter(|k| before.at.contains_key(k))
        .collect();
    ids.sort();
    let moved: Vec<(f64, f64, f64, f64)> = ids
        .iter()
        .map(|k| {
            let (a, b) = (before.at[k], now.at[k]);
            (a.0, a.1, b.0 - a.0, b.1 - a.1)
        })
        .collect();
    let (w, h) = before.extent();
    let panels = if w / h <= LONGEST_TRUE_ASPECT {
        let Some(scale) = arrow_scale(moved.iter().map(|m| m.2.hypot(m.3)), w, 0.06) else {
            return Ok(None);
        };
        vec![Panel {
            title: format!(
                "{}: displacement from the model it was given, arrows x {}",
                input.stage,
                super::tick_scale(scale)
            ),
            x: Axis::linear("x, m"),
            y: Axis::linear("z, m"),
            layers: vec![
                before.background(true),
                Layer::new("displacement", 0, Mark::Arrows(arrows(&moved, scale)))
                    .width(1)
                    .unlabelled(),
            ],
            equal_aspect: true,
        }]
    } else {
        // a long strip: the displacement's two components along it
        let ux = moved.iter().map(|m| (m.0, m.2)).collect();
        let uz = moved.iter().map(|m| (m.0, m.3)).collect();
        vec![Panel {
            title: format!(
                "{}: displacement from the model it was given, by position along it",
                input.stage
            ),
            x: Axis::linear("x of the element before, m"),
            y: Axis::linear("displacement, m"),
            layers: vec![
                Layer::new("ux", 0, Mark::Points(ux, 2)),
                Layer::new("uz", 1, Mark::Points(uz, 2)),
            ],
            equal_aspect: false,
        }]
    };
    Ok(Some(Figure {
        name: "model_displacement".into(),
        title: format!("{}: displacement of each element", input.stage),
        columns: 1,
        panels,
    }))
}

//! Distributions: the sizes of the shear box's crack events with the fitted power law (Figure
//! 4.3.5) and the packing's radii with a log-normal fitted to them (4.2.3, eq. 4.2.1).

use super::{FigureKind, Input, f64s, strings};
use crate::analysis::crust_fracture::{events, power_law_exponent};
use crate::report::chart::{Axis, BLACK_INK, Figure, Layer, Mark, Panel};

pub const EVENT_SIZES: FigureKind = FigureKind {
    name: "event_sizes",
    about: "how often crack events of each size occur, with the fitted discrete power law \
            (Figure 4.3.5)",
    draw: event_sizes,
};

pub const RADII: FigureKind = FigureKind {
    name: "radii",
    about: "histogram of the inner elements' radii with the log-normal fitted to them \
            (Figure 4.2.3, eq. 4.2.1)",
    draw: radii,
};

/// sum over k >= 1 of k^-b (b > 1): to 2,000 terms, the tail as its integral and half a term.
fn zeta(b: f64) -> f64 {
    const K: usize = 2000;
    let head: f64 = (1..K).map(|k| (k as f64).powf(-b)).sum();
    let t = (K as f64).powf(-b);
    head + K as f64 * t / (b - 1.0) + 0.5 * t
}

fn event_sizes(input: &Input) -> Result<Option<Figure>, String> {
    let (Some(cracks), Some(window)) =
        (input.table("cracks"), input.params["event_window"].as_f64())
    else {
        return Ok(None);
    };
    let mut times = f64s(cracks, "time_s")?;
    times.sort_by(f64::total_cmp);
    let sizes = events(&times, window);
    if sizes.is_empty() {
        return Ok(None);
    }
    let largest = sizes.iter().copied().max().unwrap_or(1);
    let n = sizes.len() as f64;
    let frequency: Vec<(f64, f64)> = (1..=largest)
        .filter_map(|s| {
            let count = sizes.iter().filter(|&&x| x == s).count();
            (count > 0).then(|| (s as f64, count as f64 / n))
        })
        .collect();
    let mut layers = vec![Layer::new(
        format!("{} events", sizes.len()),
        0,
        Mark::Points(frequency, 5),
    )];
    let (b, error) = power_law_exponent(&sizes);
    if b.is_finite() && b > 1.0 {
        let z = zeta(b);
        let law = (1..=largest.max(2))
            .map(|s| (s as f64, (s as f64).powf(-b) / z))
            .collect();
        let pm = if error.is_finite() {
            format!(" ± {error:.2}")
        } else {
            String::new()
        };
        layers.push(Layer::new(
            format!("fit: P(s) = s^-b / zeta(b), b = {b:.2}{pm}"),
            BLACK_INK,
            Mark::Line(law),
        ));
    }
    Ok(Some(Figure::one(
        "event_sizes",
        format!("{}: sizes of the crack events", input.stage),
        Panel {
            title: format!(
                "{}: crack events (cracks closer than {window} s in time)",
                input.stage
            ),
            x: Axis::log("event size, cracks"),
            y: Axis::log("share of events"),
            layers,
            equal_aspect: false,
        },
    )))
}

const BINS: usize = 24;

fn radii(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("elements") else {
        return Ok(None);
    };
    let group = strings(t, "element_group")?;
    let radius = f64s(t, "radius")?;
    let r: Vec<f64> = (0..radius.len())
        .filter(|&k| group[k] == "inner")
        .map(|k| radius[k])
        .collect();
    if r.len() < 2 {
        return Ok(None);
    }
    let (lo, hi) = r
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let width = ((hi - lo) / BINS as f64).max(f64::MIN_POSITIVE);
    let mut counts = [0usize; BINS];
    for &v in &r {
        counts[(((v - lo) / width) as usize).min(BINS - 1)] += 1;
    }
    let bars = (0..BINS)
        .map(|k| {
            (
                lo + k as f64 * width,
                lo + (k + 1) as f64 * width,
                counts[k] as f64,
            )
        })
        .collect();
    let n = r.len() as f64;
    let m = r.iter().map(|v| v.ln()).sum::<f64>() / n;
    let s = (r.iter().map(|v| (v.ln() - m).powi(2)).sum::<f64>() / n).sqrt();
    let pdf = |x: f64| {
        (-(x.ln() - m).powi(2) / (2.0 * s * s)).exp()
            / (x * s * (2.0 * std::f64::consts::PI).sqrt())
    };
    let curve = (0..=100)
        .map(|k| lo + (hi - lo) * k as f64 / 100.0)
        .map(|x| (x, n * width * pdf(x)))
        .collect();
    Ok(Some(Figure::one(
        "radii",
        format!("{}: radii of the inner elements", input.stage),
        Panel {
            title: format!("{}: {} inner elements", input.stage, r.len()),
            x: Axis::linear("radius, m"),
            y: Axis::linear("elements per bin"),
            layers: vec![
                Layer::new("radii", 0, Mark::Bars(bars)),
                Layer::new(
                    format!("log-normal fit: median {:.3} m, sd of ln r {s:.3}", m.exp()),
                    BLACK_INK,
                    Mark::Line(curve),
                ),
            ],
            equal_aspect: false,
        },
    )))
}

//! Fronts against time: the rupture front with its fitted line (Figure 6.3.2), every
//! collected rupture's front in one plot (the barrier family, 6.3.7), and the wave arrivals
//! that measure the lattice's speeds.

use super::{FigureKind, Input, f64s, grouped, label, strings};
use crate::report::chart::{Axis, BLACK_INK, Figure, Layer, Mark, Panel};
use crate::tables::Table;
use crate::tables::summary::maybe_number;

pub const RUPTURE_FRONT: FigureKind = FigureKind {
    name: "rupture_front",
    about: "the rupture front's distance from the incitation against time, with the line of \
            the fitted rupture velocity (Figure 6.3.2)",
    draw: rupture_front,
};

pub const COLLECTED_FRONTS: FigureKind = FigureKind {
    name: "fronts",
    about: "the rupture fronts of every collected stage in one plot (the barrier cases, \
            Figure 6.3.7)",
    draw: collected_fronts,
};

pub const WAVE_ARRIVALS: FigureKind = FigureKind {
    name: "wave_arrivals",
    about: "arrival of each wave at the stations against distance, with the measured speed",
    draw: wave_arrivals,
};

/// The points of a `rupture_front` table: (time since incitation, distance).
fn front_points(t: &Table) -> Result<Vec<(f64, f64)>, String> {
    let (time, distance) = (f64s(t, "time_since_incitation_s")?, f64s(t, "distance_m")?);
    Ok(time.into_iter().zip(distance).collect())
}

/// A fitted line: its label, its two ends, whether it is the headline Vr.
type FitLine = (String, Vec<(f64, f64)>, bool);

/// The fitted lines of a `rupture_fits` table.
fn fits(input: &Input) -> Result<Vec<FitLine>, String> {
    let Some(t) = input.table("rupture_fits") else {
        return Ok(Vec::new());
    };
    let segment = strings(t, "segment")?;
    let (v, c) = (f64s(t, "slope_m_per_s")?, f64s(t, "intercept_m")?);
    let (from, to) = (f64s(t, "from_m")?, f64s(t, "to_m")?);
    let headline = crate::tables::Columns(&t.batch)
        .bools("headline")
        .map_err(|e| format!("table rupture_fits: {e}"))?;
    Ok((0..v.len())
        .filter(|&k| v[k] > 0.0)
        .map(|k| {
            let at = |d: f64| ((d - c[k]) / v[k], d);
            let label = format!("fit {}: {} m/s", segment[k], grouped(v[k]));
            (label, vec![at(from[k]), at(to[k])], headline[k])
        })
        .collect())
}

fn rupture_front(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("rupture_front") else {
        return Ok(None);
    };
    let points = front_points(t)?;
    let mut layers = vec![Layer::new(
        "cracks at the front",
        0,
        Mark::Points(points, 3),
    )];
    let ratio = input
        .figure("vr_over_vp")
        .map(|r| format!(" = {r:.3} Vp, the Vr reported"))
        .unwrap_or_default();
    for (k, (label, ends, headline)) in fits(input)?.into_iter().enumerate() {
        let label = if headline {
            format!("{label}{ratio}")
        } else {
            label
        };
        let colour = if k == 0 { BLACK_INK } else { 1 };
        layers.push(Layer::new(label, colour, Mark::Line(ends)));
    }
    Ok(Some(Figure::one(
        "rupture_front",
        format!("{}: rupture front against time", input.stage),
        Panel {
            title: format!("{}: rupture front", input.stage),
            x: Axis::linear(label(t, "time_since_incitation_s", "time since incitation")),
            y: Axis::linear(label(t, "distance_m", "distance from the incitation")),
            layers,
            equal_aspect: false,
        },
    )))
}

fn collected_fronts(input: &Input) -> Result<Option<Figure>, String> {
    let mut layers = Vec::new();
    for (k, (name, tables)) in input.upstream.iter().enumerate() {
        let Some(front) = Table::find(tables, "rupture_front").filter(|t| t.batch.num_rows() > 0)
        else {
            continue;
        };
        let summary = Table::find(tables, "summary");
        let speed = summary
            .and_then(|s| maybe_number(s, "rupture_velocity_m_per_s"))
            .map(|v| format!("Vr = {} m/s", grouped(v)))
            .unwrap_or_else(|| "no steady speed".into());
        let arrest = summary
            .and_then(|s| maybe_number(s, "arrest_x_m"))
            .map(|x| format!(", arrested at x = {x:.0} m"))
            .unwrap_or_default();
        layers.push(Layer::new(
            format!("{name}: {speed}{arrest}"),
            k,
            Mark::Line(front_points(front)?),
        ));
    }
    if layers.len() < 2 {
        return Ok(None);
    }
    Ok(Some(Figure {
        name: "fronts".into(),
        title: format!(
            "{}: the rupture fronts of every collected stage",
            input.stage
        ),
        columns: 1,
        panels: vec![Panel {
            title: format!("{}: rupture fronts", input.stage),
            x: Axis::linear("time since incitation, s"),
            y: Axis::linear("distance from the incitation, m"),
            layers,
            equal_aspect: false,
        }],
    }))
}

fn wave_arrivals(input: &Input) -> Result<Option<Figure>, String> {
    let Some(t) = input.table("arrivals") else {
        return Ok(None);
    };
    let case = strings(t, "case")?;
    let (d, time) = (
        f64s(t, "distance_m")?,
        super::opt_f64s(t, "arrival_since_drive_start_s")?,
    );
    let speeds = input.table("wave_speeds");
    let mut cases: Vec<String> = case.clone();
    cases.dedup();
    let mut layers = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let points: Vec<(f64, f64)> = (0..case.len())
            .filter(|&n| &case[n] == c)
            .filter_map(|n| Some((d[n], time[n]?)))
            .collect();
        let speed = speeds
            .and_then(|s| {
                let names = strings(s, "case").ok()?;
                let v = super::opt_f64s(s, "speed_m_per_s").ok()?;
                names.iter().position(|n| n == c).and_then(|n| v[n])
            })
            .map(|v| format!(": {} m/s", grouped(v)))
            .unwrap_or_default();
        layers.push(Layer::new(format!("{c}{speed}"), k, Mark::Line(points)));
    }
    Ok(Some(Figure::one(
        "wave_arrivals",
        format!("{}: wave arrivals at the stations", input.stage),
        Panel {
            title: format!("{}: arrivals", input.stage),
            x: Axis::linear(label(t, "distance_m", "distance from the driven end")),
            y: Axis::linear(label(
                t,
                "arrival_since_drive_start_s",
                "arrival since the drive starts",
            )),
            layers,
            equal_aspect: false,
        },
    )))
}

//! `shear-box`: shearing the bonded crust model with displacement control (paper 4.3). The
//! walls stay on their restoring springs; the springs' anchors move: the top wall's by +d/2,
//! the bottom wall's by -d/2 and the side walls' linearly in between (simple shear), at a
//! constant rate. Recorded: every crack; at each of `stations` the displacement of every inner
//! element; the sum of the wall forces FX, FZ of the upper half of the model (top wall and
//! the upper halves of the side walls, the paper's "one half of the model", Figure 4.3.3);
//! the area inside the wall ring (Figure 4.3.4) every millisecond.
//!
//! The summary: force drops (`analysis::crust_fracture::drops`, threshold `drop_fraction` of
//! the series' range, on |FX|), the area's minimum, when and the final change, the crack
//! cloud's principal axis, crack counts per `bin`, events (`event_window`) and their
//! power-law exponent.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt32Array};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};

use super::compress::WALLS;
use super::scene::{Scene, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::analysis::crust_fracture::{
    drops, events, histogram, power_law_exponent, principal_axis, ring_area,
};
use crate::kernel::{BreakCause, Motion};
use crate::pipeline::event_tables::{ForceSeries, cracks_table};
use crate::pipeline::tables::{Figure, Table, summary};

/// Parameters of a `shear-box` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShearBoxParams {
    /// Time step, s (default: the pipeline's).
    #[serde(default)]
    pub dt: Option<f64>,
    /// `verlet` or `paper` (default: the pipeline's).
    #[serde(default)]
    pub integrator: Option<String>,
    /// Keep the energy ledger and report its balance (default: the pipeline's
    /// `energy_ledger`, else true).
    #[serde(default)]
    pub energy_ledger: Option<bool>,
    /// Shear displacement of the top wall's anchors relative to the bottom's, m.
    pub displacement: f64,
    /// Relative speed of the top and bottom anchors, m/s.
    pub rate: f64,
    /// Times (s from the start) at which the displacement field is recorded.
    pub stations: Vec<f64>,
    /// Width of the crack-count bins, s.
    pub bin: f64,
    /// Cracks closer in time than this form one event, s.
    pub event_window: f64,
    /// A force drop counts when |FX| falls by this fraction of its range (default 0.05).
    #[serde(default = "drop_fraction")]
    pub drop_fraction: f64,
    /// `horizontal` (default): the top and bottom walls move along x in opposite senses, the
    /// side walls' anchors linearly in between; `vertical`: the side walls move along z in
    /// opposite senses (left up), the top and bottom walls' anchors linearly in between.
    #[serde(default = "horizontal")]
    pub direction: Direction,
}

/// The sense of the simple shear a shear box applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Top wall along +x, bottom along -x.
    Horizontal,
    /// Left wall along +z, right along -z.
    Vertical,
}

fn horizontal() -> Direction {
    Direction::Horizontal
}

fn drop_fraction() -> f64 {
    0.05
}

impl CheckParams for ShearBoxParams {
    fn check(&self) -> Result<(), ParamError> {
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
        if !(self.displacement.is_finite() && self.displacement != 0.0) {
            return Err(ParamError::new("displacement", "must be finite and not 0"));
        }
        positive("rate", self.rate)?;
        positive("bin", self.bin)?;
        positive("event_window", self.event_window)?;
        positive("drop_fraction", self.drop_fraction)?;
        if self.stations.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(ParamError::new(
                "stations",
                "every time must be finite and >= 0",
            ));
        }
        Ok(())
    }
}

/// The `shear-box` kind.
pub const KIND: StageKind = StageKind {
    name: "shear-box",
    version: 1,
    uses_seed: false,
    reads: super::scene::MODEL_TABLES,
    writes: &[
        "cracks",
        "forces",
        "area",
        "displacements",
        "crack_counts",
        "summary",
    ],
    fields: &[
        "dt",
        "integrator",
        "energy_ledger",
        "displacement",
        "rate",
        "stations",
        "bin",
        "event_window",
        "drop_fraction",
        "direction",
    ],
    parse: parse_params::<ShearBoxParams>,
    run,
};

fn floats(name: &str, v: impl IntoIterator<Item = f64>) -> (Field, ArrayRef) {
    (
        Field::new(name, DataType::Float64, false),
        Arc::new(Float64Array::from_iter_values(v)),
    )
}

fn table(name: &str, columns: Vec<(Field, ArrayRef)>) -> Table {
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns.into_iter().unzip();
    Table::new(
        name,
        RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).expect("schema"),
    )
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: ShearBoxParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "shear-box")?;
    let dt = config.dt;
    let walls: Vec<u32> = WALLS.iter().flat_map(|g| scene.group(g)).collect();
    if walls.is_empty() {
        return Err(StageError::new("shear-box: the model has no wall groups"));
    }
    let e = &scene.sim.elements;
    let span = |v: &[f64]| {
        walls
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
                (a.min(v[m as usize]), b.max(v[m as usize]))
            })
    };
    let ((x_lo, x_hi), (z_lo, z_hi)) = (span(&e.x), span(&e.z));
    let (xc, zc) = (0.5 * (x_lo + x_hi), 0.5 * (z_lo + z_hi));
    let steps = (p.displacement.abs() / (p.rate * dt)).ceil().max(1.0) as u64;
    let speed = p.displacement / (steps as f64 * dt);
    for &m in &walls {
        let m = m as usize;
        let (x, z) = (scene.sim.elements.x[m], scene.sim.elements.z[m]);
        // -1/2 .. +1/2 across the box
        let (vx, vz) = match p.direction {
            Direction::Horizontal => (speed * (z - zc) / (z_hi - z_lo), 0.0),
            Direction::Vertical => (0.0, speed * (xc - x) / (x_hi - x_lo)),
        };
        if let Motion::Anchored(a) = &mut scene.sim.elements.motion[m] {
            a.vx = vx;
            a.vz = vz;
        } else {
            return Err(StageError::new(format!(
                "shear-box: wall element {m} is not on a restoring spring (run compress first)"
            )));
        }
    }
    let upper: Vec<u32> = walls
        .iter()
        .copied()
        .filter(|&m| scene.sim.elements.z[m as usize] > zc)
        .collect();
    let inner: Vec<u32> = (0..scene.sim.elements.len() as u32)
        .filter(|&i| !scene.sim.elements.motion[i as usize].is_support())
        .collect();
    let (x0, z0) = (scene.sim.elements.x.clone(), scene.sim.elements.z.clone());
    let ring = |scene: &Scene| {
        let e = &scene.sim.elements;
        let pts: Vec<(f64, f64)> = walls
            .iter()
            .map(|&m| (e.x[m as usize], e.z[m as usize]))
            .collect();
        ring_area(&pts)
    };
    let t0 = scene.sim.time;
    let mut forces = ForceSeries::new(&["upper_half"]);
    let (mut area_t, mut area) = (vec![0.0], vec![ring(&scene)]);
    let mut cracks = Vec::new();
    let mut stations: Vec<f64> = p.stations.clone();
    stations.sort_by(f64::total_cmp);
    let mut station_rows: Vec<(f64, u32, f64, f64, f64, f64)> = Vec::new();
    let mut next_station = 0;
    let every = ((1e-3 / dt).round() as u64).max(1);
    for k in 0..steps {
        if scene.step()? > 0 {
            cracks.extend(scene.sim.take_break_events());
        }
        let t = scene.sim.time - t0;
        if k % every == 0 || k + 1 == steps {
            forces.push(t, scene.sim.step, &[scene.sim.reaction(&upper)]);
            area_t.push(t);
            area.push(ring(&scene));
            (input.progress)(k, steps);
        }
        while next_station < stations.len() && t >= stations[next_station] {
            let e = &scene.sim.elements;
            for &i in &inner {
                let i = i as usize;
                station_rows.push((
                    stations[next_station],
                    i as u32,
                    e.x[i],
                    e.z[i],
                    e.x[i] - x0[i],
                    e.z[i] - z0[i],
                ));
            }
            next_station += 1;
        }
    }
    // figures
    let fx: Vec<f64> = forces.fx[0].iter().map(|f| f.abs()).collect();
    let range = fx.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - fx.iter().cloned().fold(f64::INFINITY, f64::min);
    let force_drops = drops(&forces.time, &fx, p.drop_fraction * range);
    let (k_min, &a_min) = area
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("the area series has its first row");
    let a0 = area[0];
    let a_end = *area.last().expect("rows");
    let crack_points: Vec<(f64, f64)> = cracks.iter().map(|c| (c.x, c.z)).collect();
    let (angle, elongation) = principal_axis(&crack_points);
    let times: Vec<f64> = cracks.iter().map(|c| c.time - t0).collect();
    let duration = steps as f64 * dt;
    let counts = histogram(&times, 0.0, duration, p.bin);
    let sizes = events(&times, p.event_window);
    let (exponent, exponent_error) = power_law_exponent(&sizes);
    let by = |c: BreakCause| cracks.iter().filter(|e| e.cause == c).count() as i64;
    let diagonal = (200.0f64 / 400.0).atan().to_degrees();
    let summary = summary(
        &scene.with_numerics([
            ("displacement_m", Figure::Number(p.displacement)),
            ("duration_s", Figure::Number(duration)),
            ("cracks", Figure::Count(cracks.len() as i64)),
            ("tension_cracks", Figure::Count(by(BreakCause::Tension))),
            ("shear_cracks", Figure::Count(by(BreakCause::Shear))),
            ("force_drops", Figure::Count(force_drops.len() as i64)),
            (
                "largest_force_drop_n",
                Figure::Number(force_drops.iter().map(|d| d.size).fold(0.0, f64::max)),
            ),
            ("area_start_m2", Figure::Number(a0)),
            ("area_min_m2", Figure::Number(a_min)),
            ("area_min_time_s", Figure::Number(area_t[k_min])),
            ("area_end_m2", Figure::Number(a_end)),
            ("area_final_change", Figure::Number(a_end / a0 - 1.0)),
            (
                "area_falls_then_rises",
                Figure::Text(
                    if a_min < a0 && a_end > a_min {
                        "yes"
                    } else {
                        "no"
                    }
                    .into(),
                ),
            ),
            ("crack_axis_deg", Figure::Number(angle)),
            ("crack_axis_elongation", Figure::Number(elongation)),
            ("box_diagonal_deg", Figure::Number(diagonal)),
            ("crack_events", Figure::Count(sizes.len() as i64)),
            (
                "largest_event_cracks",
                Figure::Count(sizes.iter().copied().max().unwrap_or(0) as i64),
            ),
            ("event_size_exponent", Figure::Number(exponent)),
            ("event_size_exponent_error", Figure::Number(exponent_error)),
        ]),
    );
    let displacements = table(
        "displacements",
        vec![
            floats("station_s", station_rows.iter().map(|r| r.0)),
            (
                Field::new("id", DataType::UInt32, false),
                Arc::new(UInt32Array::from_iter_values(
                    station_rows.iter().map(|r| r.1),
                )),
            ),
            floats("x", station_rows.iter().map(|r| r.2)),
            floats("z", station_rows.iter().map(|r| r.3)),
            floats("ux", station_rows.iter().map(|r| r.4)),
            floats("uz", station_rows.iter().map(|r| r.5)),
        ],
    );
    let area_table = table(
        "area",
        vec![
            floats("time", area_t.iter().copied()),
            floats("area_m2", area.iter().copied()),
        ],
    );
    let count_table = table(
        "crack_counts",
        vec![
            floats("bin_start_s", (0..counts.len()).map(|b| b as f64 * p.bin)),
            floats("cracks", counts.iter().map(|&c| c as f64)),
        ],
    );
    Ok(StageOutput {
        documents: Vec::new(),
        key_figure: format!(
            "{} cracks, {} force drops, area {:+.2}% at its least then {:+.2}% at the end, crack axis {angle:.0} deg",
            cracks.len(),
            force_drops.len(),
            100.0 * (a_min / a0 - 1.0),
            100.0 * (a_end / a0 - 1.0)
        ),
        tables: vec![
            cracks_table(&cracks),
            forces.to_table(),
            area_table,
            displacements,
            count_table,
            summary,
        ],
    })
}

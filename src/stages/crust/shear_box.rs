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

use serde::{Deserialize, Serialize};

use super::compress::WALLS;
use crate::analysis::crust_fracture::{
    drops, events, histogram, power_law_exponent, principal_axis, ring_area,
};
use crate::kernel::{Anchor, BreakEvent, Motion};
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, check_speed, dynamic_base, num};
use crate::stages::shared::scene::{Scene, crack_figures};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::{ForceSeries, cracks_table};
use crate::tables::series::{DisplacementRow, area_table, crack_counts_table, displacements_table};
use crate::tables::summary::Figures;

/// Parameters of a `shear-box` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ShearBoxParams {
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

impl StageParams for ShearBoxParams {
    fn check(&self) -> Result<(), ParamError> {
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
    names_upstream: false,
    reads: crate::stages::shared::scene::MODEL_TABLES,
    writes: &[
        "cracks",
        "forces",
        "area",
        "displacements",
        "crack_counts",
        "summary",
    ],
    figures: &[
        "crack_map",
        "displacements",
        "forces",
        "area",
        "crack_counts",
        "event_sizes",
    ],
    fields: &[
        "displacement",
        "rate",
        "stations",
        "bin",
        "event_window",
        "drop_fraction",
        "direction",
    ],
    dynamic: true,
    parse: parse_dynamic::<ShearBoxParams>,
    plan,
    run,
};

/// Sets the walls' anchors moving in simple shear: -1/2 .. +1/2 of `speed` across the box.
fn set_shear(
    scene: &mut Scene,
    walls: &[u32],
    speed: f64,
    direction: Direction,
) -> Result<(f64, f64), StageError> {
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
    for &m in walls {
        let m = m as usize;
        let (x, z) = (scene.sim.elements.x[m], scene.sim.elements.z[m]);
        let (vx, vz) = match direction {
            Direction::Horizontal => (speed * (z - zc) / (z_hi - z_lo), 0.0),
            Direction::Vertical => (0.0, speed * (xc - x) / (x_hi - x_lo)),
        };
        if let Motion::Anchored(a) = scene.sim.elements.motion[m] {
            let a = Anchor { vx, vz, ..a };
            scene.sim.elements.motion.set(m, Motion::Anchored(a));
        } else {
            return Err(StageError::new(format!(
                "shear-box: wall element {m} is not on a restoring spring (run compress first)"
            )));
        }
    }
    Ok((xc, zc))
}

/// What a shear box records while it shears.
struct ShearLog {
    cracks: Vec<BreakEvent>,
    forces: ForceSeries,
    area_t: Vec<f64>,
    area: Vec<f64>,
    stations: Vec<DisplacementRow>,
}

/// Shears for `steps` steps from t0 = now: cracks, the upper half's wall forces and the ring's
/// area every millisecond, every inner element's displacement at each station.
fn shear(
    scene: &mut Scene,
    p: &ShearBoxParams,
    walls: &[u32],
    zc: f64,
    steps: u64,
    input: &StageInput,
) -> Result<ShearLog, StageError> {
    let dt = scene.sim.config().dt;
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
    let mut log = ShearLog {
        cracks: Vec::new(),
        forces: ForceSeries::new(&["upper_half"]),
        area_t: vec![0.0],
        area: vec![ring(scene)],
        stations: Vec::new(),
    };
    let mut stations: Vec<f64> = p.stations.clone();
    stations.sort_by(f64::total_cmp);
    let mut next_station = 0;
    let every = ((1e-3 / dt).round() as u64).max(1);
    for k in 0..steps {
        if scene.step()? > 0 {
            log.cracks.extend(scene.sim.take_break_events());
        }
        let t = scene.sim.time - t0;
        if k % every == 0 || k + 1 == steps {
            log.forces
                .push(t, scene.sim.step, &[scene.sim.reaction(&upper)]);
            log.area_t.push(t);
            log.area.push(ring(scene));
            (input.progress)(Tick::units(k, steps).at("shearing", t, steps as f64 * dt));
        }
        while next_station < stations.len() && t >= stations[next_station] {
            let e = &scene.sim.elements;
            for &i in &inner {
                let i = i as usize;
                log.stations.push(DisplacementRow {
                    station: stations[next_station],
                    id: i as u32,
                    x: e.x[i],
                    z: e.z[i],
                    ux: e.x[i] - x0[i],
                    uz: e.z[i] - z0[i],
                });
            }
            next_station += 1;
        }
    }
    Ok(log)
}

/// Most bins of the crack-count histogram.
const MAX_BINS: f64 = 1e6;

/// The walls checked; the shear of `displacement` at `rate`.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<ShearBoxParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    for wall in WALLS {
        model.has_group("needs", wall)?;
    }
    let speed = p.rate.min(p.displacement.abs() / integration.dt());
    check_speed("rate", speed, model, integration)?;
    let duration = p.displacement.abs() / p.rate;
    let bins = duration / p.bin;
    if bins > MAX_BINS {
        return Err(ParamError::new(
            "bin",
            format!(
                "{} s cuts the {duration:.4e} s shear into {bins:.3e} bins, more than {MAX_BINS}",
                p.bin
            ),
        ));
    }
    let what = format!(
        "displacement {} m / rate {} m/s =",
        num(p.displacement),
        num(p.rate)
    );
    work.phase("rate", &what, duration, integration.dt());
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<ShearBoxParams>()?;
    let mut scene = Scene::load(input, integration, "shear-box")?;
    let dt = integration.dt();
    let walls: Vec<u32> = WALLS.iter().flat_map(|g| scene.group(g)).collect();
    if walls.is_empty() {
        return Err(StageError::new("shear-box: the model has no wall groups"));
    }
    let steps = (p.displacement.abs() / (p.rate * dt)).ceil().max(1.0) as u64;
    let speed = p.displacement / (steps as f64 * dt);
    let (_, zc) = set_shear(&mut scene, &walls, speed, p.direction)?;
    let t0 = scene.sim.time;
    let log = shear(&mut scene, p, &walls, zc, steps, input)?;
    let duration = steps as f64 * dt;
    let times: Vec<f64> = log.cracks.iter().map(|c| c.time - t0).collect();
    let counts = histogram(&times, 0.0, duration, p.bin);
    let mut f = Figures::new();
    f.number(
        "displacement_m",
        p.displacement,
        "m",
        "the relative displacement of the top and bottom walls' anchors",
    );
    f.number("duration_s", duration, "s", "how long it sheared");
    shear_figures(&mut f, p, &log, &times);
    scene.numerics(&mut f);
    let mut tables = vec![
        cracks_table(&log.cracks),
        log.forces.to_table(),
        area_table(&log.area_t, &log.area),
        displacements_table(&log.stations),
        crack_counts_table(p.bin, &counts),
    ];
    tables.extend(scene.frames_table());
    Ok(StageOutput::new(tables, f))
}

/// Cracks, force drops and the ring's area.
fn shear_figures(f: &mut Figures, p: &ShearBoxParams, log: &ShearLog, times: &[f64]) {
    let cracks = &log.cracks;
    let fx: Vec<f64> = log.forces.fx[0].iter().map(|v| v.abs()).collect();
    let range = fx.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - fx.iter().cloned().fold(f64::INFINITY, f64::min);
    let force_drops = drops(&log.forces.time, &fx, p.drop_fraction * range);
    let area = &log.area;
    let (k_min, &a_min) = area
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("the area series has its first row");
    let a0 = area[0];
    let a_end = *area.last().expect("rows");
    crack_figures(f, cracks, "pore springs that cracked while it sheared");
    f.count(
        "force_drops",
        force_drops.len(),
        "drops of the upper half's |FX| by more than drop_fraction of its range",
    )
    .key("{} force drops");
    f.number(
        "largest_force_drop_n",
        force_drops.iter().map(|d| d.size).fold(0.0, f64::max),
        "N",
        "the largest of them",
    );
    f.number(
        "area_start_m2",
        a0,
        "m^2",
        "area inside the wall ring at the start",
    );
    f.number("area_min_m2", a_min, "m^2", "its least value");
    f.number(
        "area_min_time_s",
        log.area_t[k_min],
        "s",
        "when it was least",
    );
    f.number("area_end_m2", a_end, "m^2", "its value at the end");
    f.number(
        "area_final_change",
        a_end / a0 - 1.0,
        "1",
        "relative change of the area from start to end: dilatation if positive",
    )
    .key("area change {}");
    f.yes_no(
        "area_falls_then_rises",
        a_min < a0 && a_end > a_min,
        "whether the area first fell, then rose (Figure 4.3.4)",
    );
    crack_cloud_figures(f, p, &log.cracks, times);
}

/// The crack cloud's principal axis against the box's diagonal, and the bursts of cracks.
fn crack_cloud_figures(f: &mut Figures, p: &ShearBoxParams, cracks: &[BreakEvent], times: &[f64]) {
    let crack_points: Vec<(f64, f64)> = cracks.iter().map(|c| (c.x, c.z)).collect();
    let (angle, elongation) = principal_axis(&crack_points);
    let sizes = events(times, p.event_window);
    let (exponent, exponent_error) = power_law_exponent(&sizes);
    let diagonal = (200.0f64 / 400.0).atan().to_degrees();
    f.number(
        "crack_axis_deg",
        angle,
        "deg",
        "direction of the crack cloud's principal axis from the x axis",
    )
    .key("crack axis {}")
    .digits(3);
    f.number(
        "crack_axis_elongation",
        elongation,
        "1",
        "the ratio of the crack cloud's principal spreads",
    );
    f.number(
        "box_diagonal_deg",
        diagonal,
        "deg",
        "direction of the 400 x 200 m box's diagonal",
    );
    f.count(
        "crack_events",
        sizes.len(),
        "bursts of cracks separated by event_window",
    );
    f.count(
        "largest_event_cracks",
        sizes.iter().copied().max().unwrap_or(0),
        "cracks in the largest burst",
    );
    f.number(
        "event_size_exponent",
        exponent,
        "1",
        "the power-law exponent of the burst sizes, by discrete maximum likelihood",
    );
    f.number(
        "event_size_exponent_error",
        exponent_error,
        "1",
        "its standard error",
    );
}

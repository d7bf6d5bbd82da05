//! `rupture`: an incited rupture in a model at its critical state (paper 6.3): a few pore
//! springs broken at a chosen place (the paper: the bottom-left corner), then the model runs
//! until no crack has appeared for `limits.quiet_time`. An optional strength barrier (6.3.2)
//! makes part of the fault stronger. Every crack is logged; the summary gives the rupture
//! front's speed over its steady part (`analysis::rupture_front`), whether it arrested, the
//! cracks by cause and the base's stress drop.

use serde::{Deserialize, Serialize};

use super::barrier::BarrierParams;
use super::incite::{RunLimits, Site, run_cracking};
use super::scene::{Scene, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::analysis::lattice_waves::lattice_waves;
use crate::analysis::rupture_front::{
    CrackPoint, LineFit, fit_window, front_advances, late_cracks, regime, segment_speeds,
};
use crate::kernel::{BreakCause, BreakEvent};
use crate::pipeline::event_tables::cracks_table;
use crate::pipeline::tables::{Figure, summary};

/// Parameters of a `rupture` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RuptureParams {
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
    /// Where the rupture is incited.
    pub incite: Site,
    /// A strength barrier (none by default).
    #[serde(default)]
    pub barrier: Option<BarrierParams>,
    /// When the run stops.
    pub limits: RunLimits,
    /// The steady part's window in distance from the incitation, m (default: see
    /// `analysis::rupture_front`).
    #[serde(default)]
    pub fit: Option<[f64; 2]>,
    /// Spacing of the bottom support elements whose reactions are logged, m (default 150).
    #[serde(default = "watch_spacing")]
    pub watch_spacing: f64,
}

fn watch_spacing() -> f64 {
    150.0
}

impl CheckParams for RuptureParams {
    fn check(&self) -> Result<(), ParamError> {
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
        self.incite.check("incite")?;
        if let Some(b) = &self.barrier {
            b.check("barrier")?;
        }
        self.limits.check("limits")?;
        positive("watch_spacing", self.watch_spacing)?;
        if let Some([a, b]) = self.fit
            && !(a.is_finite() && b.is_finite() && a < b)
        {
            return Err(ParamError::new(
                "fit",
                format!("[{a}, {b}] must be finite with from < to"),
            ));
        }
        Ok(())
    }
}

/// The `rupture` kind.
pub const KIND: StageKind = StageKind {
    name: "rupture",
    version: 1,
    uses_seed: true,
    reads: super::scene::MODEL_TABLES,
    writes: super::scene::state_tables_and!("cracks", "rupture_front", "forces", "summary"),
    fields: &[
        "dt",
        "integrator",
        "energy_ledger",
        "incite",
        "barrier",
        "limits",
        "fit",
        "watch_spacing",
    ],
    parse: parse_params::<RuptureParams>,
    run,
};

/// What a rupture's front did, for the summary.
pub struct FrontFigures {
    /// The fit over the steady part before any barrier (the whole fault without one).
    pub before: Option<LineFit>,
    /// The fit inside the barrier.
    pub inside: Option<LineFit>,
    /// Farthest crack from the incitation, m.
    pub reach: f64,
    /// Time of the last advance, s after incitation.
    pub last_advance: f64,
    /// Whether the front got within three spacings of the fault's far end.
    pub reached_end: bool,
    /// Cracks that broke well behind the front.
    pub late: usize,
    /// Speeds over consecutive 50 m windows inside the barrier (or the whole fault).
    pub segments: Vec<(f64, f64)>,
}

/// The front's figures for cracks `points` (time since incitation, x) from `origin` to the
/// right along a fault that ends at `end`, with a barrier from `barrier` (if any).
pub fn front_figures(
    points: &[CrackPoint],
    origin: f64,
    end: f64,
    spacing: f64,
    barrier: Option<f64>,
    fit: Option<[f64; 2]>,
) -> FrontFigures {
    let advances = front_advances(points, origin, 1.0, 3.0 * spacing);
    let length = end - origin;
    let edge = barrier.map(|b| b - origin).unwrap_or(length);
    let [from, to] = fit.unwrap_or([0.1 * length, edge - 0.05 * length]);
    let before = fit_window(&advances, from, to.min(edge));
    let inside =
        barrier.and_then(|_| fit_window(&advances, edge + 0.05 * length, length - 0.05 * length));
    let last = advances
        .last()
        .copied()
        .unwrap_or(CrackPoint { time: 0.0, x: 0.0 });
    FrontFigures {
        before,
        inside,
        reach: last.x,
        last_advance: last.time,
        reached_end: last.x >= length - 3.0 * spacing,
        late: late_cracks(points, origin, 1.0, 3.0 * spacing, 10.0 * spacing),
        segments: segment_speeds(&advances, if barrier.is_some() { edge } else { 0.0 }, 50.0),
    }
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: RuptureParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "rupture")?;
    let material = scene.sim.materials()[0];
    let e = &scene.sim.elements;
    let (x_min, x_max) =
        e.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
    let spacing = scene.spacing();
    let inner: Vec<usize> = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .collect();
    let mass = inner.iter().map(|&i| e.mass[i]).sum::<f64>() / inner.len().max(1) as f64;
    let mut in_barrier = 0;
    if let Some(b) = &p.barrier {
        let x = scene.sim.elements.x.clone();
        in_barrier = b.apply(
            &mut scene.sim.pore_springs,
            &x,
            material.critical_strain,
            material.friction,
            input.seed,
        );
    }
    // the watched support elements: the bottom row every watch_spacing metres, and all of it
    let bottom = scene.group("bottom");
    let mut names = vec!["bottom".to_string()];
    let mut watch = vec![bottom.clone()];
    let mut next = x_min + p.watch_spacing;
    for &m in &bottom {
        let x = scene.sim.elements.x[m as usize];
        if x >= next && x < x_max - 0.5 * p.watch_spacing {
            names.push(format!("bottom_x{:04.0}", x));
            watch.push(vec![m]);
            next += p.watch_spacing;
        }
    }
    let names_ref: Vec<&str> = names.iter().map(String::as_str).collect();
    let t0 = scene.sim.time;
    let (incited, mut cracks) = p.incite.incite(&mut scene);
    let origin = cracks.iter().map(|c| c.x).sum::<f64>() / cracks.len().max(1) as f64;
    let origin = if cracks.is_empty() {
        p.incite.x
    } else {
        origin
    };
    let log = run_cracking(&mut scene, &p.limits, &names_ref, &watch, input.progress)?;
    cracks.extend(log.cracks);
    let points = crack_points(&cracks, t0);
    let barrier_start = p.barrier.as_ref().map(|b| b.start);
    let front = front_figures(&points, origin, x_max, spacing, barrier_start, p.fit);
    let waves = lattice_waves(&material, spacing, mass);
    let vp = material.p_wave_speed();
    // with a barrier the headline is the speed inside it (none if the front arrested first)
    let headline = if p.barrier.is_some() {
        front.inside
    } else {
        front.before
    };
    let vr = headline.map(|f| f.slope).unwrap_or(f64::NAN);
    let by = |cause: BreakCause| cracks.iter().filter(|c| c.cause == cause).count() as i64;
    let base = &log.forces.fx[0];
    let (fx_before, fx_after) = (
        base.first().copied().unwrap_or(0.0),
        base.last().copied().unwrap_or(0.0),
    );
    let arrested = !front.reached_end;
    let speeds: Vec<f64> = front.segments.iter().map(|s| s.1).collect();
    let zigzag = alternations(&speeds);
    let fit_number = |f: Option<LineFit>, pick: fn(&LineFit) -> f64| {
        Figure::Number(f.as_ref().map(pick).unwrap_or(f64::NAN))
    };
    let summary = summary(&scene.with_numerics([
        ("incited_pore_springs", Figure::Count(incited.len() as i64)),
        ("incitation_x_m", Figure::Number(origin)),
        ("barrier_pore_springs", Figure::Count(in_barrier as i64)),
        ("cracks", Figure::Count(cracks.len() as i64)),
        ("tension_cracks", Figure::Count(by(BreakCause::Tension))),
        ("shear_cracks", Figure::Count(by(BreakCause::Shear))),
        ("rupture_velocity_m_per_s", Figure::Number(vr)),
        (
            "rupture_velocity_relative_error",
            fit_number(headline, LineFit::relative_error),
        ),
        ("vr_over_vp", Figure::Number(vr / vp)),
        (
            "vr_over_lattice_p_tension",
            Figure::Number(vr / waves.p_tension),
        ),
        (
            "velocity_before_barrier_m_per_s",
            fit_number(front.before, |f| f.slope),
        ),
        (
            "velocity_in_barrier_m_per_s",
            fit_number(front.inside, |f| f.slope),
        ),
        (
            "fit_points",
            Figure::Count(headline.map(|f| f.points as i64).unwrap_or(0)),
        ),
        (
            "regime",
            Figure::Text(regime(vr, waves.s_compression, waves.p_compression).into()),
        ),
        ("nominal_vp_m_per_s", Figure::Number(vp)),
        (
            "lattice_p_compression_m_per_s",
            Figure::Number(waves.p_compression),
        ),
        ("lattice_p_tension_m_per_s", Figure::Number(waves.p_tension)),
        (
            "lattice_s_compression_m_per_s",
            Figure::Number(waves.s_compression),
        ),
        ("lattice_s_tension_m_per_s", Figure::Number(waves.s_tension)),
        ("reached_end", Figure::Text(yes_no(front.reached_end))),
        ("arrested", Figure::Text(yes_no(arrested))),
        ("front_reach_m", Figure::Number(front.reach)),
        (
            "arrest_x_m",
            Figure::Number(if arrested {
                origin + front.reach
            } else {
                f64::NAN
            }),
        ),
        ("last_advance_s", Figure::Number(front.last_advance)),
        ("late_cracks", Figure::Count(front.late as i64)),
        ("speed_alternations", Figure::Count(zigzag as i64)),
        ("base_fx_before_n", Figure::Number(fx_before)),
        ("base_fx_after_n", Figure::Number(fx_after)),
        ("base_stress_drop_n", Figure::Number(fx_before - fx_after)),
        ("run_time_s", Figure::Number(scene.sim.time - t0)),
        ("stopped", Figure::Text(log.stopped.into())),
        ("beta", Figure::Number(material.critical_strain)),
        ("cohesion_n", Figure::Number(material.cohesion)),
    ]));
    let mut tables = scene.tables();
    tables.push(cracks_table(&cracks));
    tables.push(front_table(&points, origin, spacing));
    tables.push(log.forces.to_table());
    tables.push(summary);
    Ok(StageOutput {
        documents: Vec::new(),
        tables,
        key_figure: format!(
            "Vr {:.0} m/s ({:.2} Vp), {} cracks ({} tension, {} shear), {}",
            vr,
            vr / vp,
            cracks.len(),
            by(BreakCause::Tension),
            by(BreakCause::Shear),
            if arrested {
                format!("arrested at x = {:.0} m", origin + front.reach)
            } else {
                "reached the end".into()
            }
        ),
    })
}

fn yes_no(b: bool) -> String {
    if b { "yes" } else { "no" }.into()
}

/// How often a sequence of speeds crosses its median: the zigzag of 6.3.2.2.
pub fn alternations(speeds: &[f64]) -> usize {
    if speeds.len() < 3 {
        return 0;
    }
    let mut sorted = speeds.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    speeds
        .windows(2)
        .filter(|w| (w[0] - median).signum() * (w[1] - median).signum() < 0.0)
        .count()
}

/// The `rupture_front` table: each advance of the front to the right (a cracked zone grown
/// from the incitation, gaps of up to three spacings bridged): time since incitation (s),
/// distance from the incitation (m) and x (m).
fn front_table(points: &[CrackPoint], origin: f64, spacing: f64) -> crate::pipeline::tables::Table {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let advances = front_advances(points, origin, 1.0, 3.0 * spacing);
    let schema = Schema::new(vec![
        Field::new("time", DataType::Float64, false),
        Field::new("distance", DataType::Float64, false),
        Field::new("x", DataType::Float64, false),
    ]);
    let columns: Vec<ArrayRef> = vec![
        Arc::new(Float64Array::from_iter_values(
            advances.iter().map(|a| a.time),
        )),
        Arc::new(Float64Array::from_iter_values(advances.iter().map(|a| a.x))),
        Arc::new(Float64Array::from_iter_values(
            advances.iter().map(|a| a.x + origin),
        )),
    ];
    crate::pipeline::tables::Table::new(
        "rupture_front",
        RecordBatch::try_new(Arc::new(schema), columns).expect("schema"),
    )
}

/// Cracks as (time since `t0`, x) points for the front analysis.
pub fn crack_points(cracks: &[BreakEvent], t0: f64) -> Vec<CrackPoint> {
    cracks
        .iter()
        .map(|c| CrackPoint {
            time: c.time - t0,
            x: c.x,
        })
        .collect()
}

//! `rupture`: an incited rupture in a model at its critical state (paper 6.3): a few pore
//! springs broken at a chosen place (the paper: the bottom-left corner), then the model runs
//! until no crack has appeared for `limits.quiet_time`. An optional strength barrier (6.3.2)
//! makes part of the fault stronger. Every crack is logged; the summary gives the rupture
//! front's speed over its steady part (`analysis::rupture_front`), whether it arrested, the
//! cracks by cause and the base's stress drop.

use serde::{Deserialize, Serialize};

use super::barrier::BarrierParams;
use super::front::{crack_points, front_figures, front_table};
use super::incite::{DURATION_REACHED, RunLimits, Site, run_cracking};
use super::rupture_figures::{End, MeasuredWaves, front_speed_figures, outcome_figures};
use crate::analysis::lattice_waves::lattice_waves;
use crate::kernel::PoreState;
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, dynamic_base};
use crate::stages::shared::scene::{Scene, crack_figures};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::events::cracks_table;
use crate::tables::summary::Figures;
use crate::tables::waves::measured_speed;

/// Parameters of a `rupture` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RuptureParams {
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
    /// A front that stops within this distance of the last breakable pore springs before the
    /// end columns is an end effect, not an arrest, m (default: ten element spacings).
    #[serde(default)]
    pub end_zone: Option<f64>,
}

fn watch_spacing() -> f64 {
    150.0
}

impl StageParams for RuptureParams {
    fn check(&self) -> Result<(), ParamError> {
        self.incite.check("incite")?;
        if let Some(b) = &self.barrier {
            b.check("barrier")?;
        }
        self.limits.check("limits")?;
        positive("watch_spacing", self.watch_spacing)?;
        if let Some(z) = self.end_zone {
            positive("end_zone", z)?;
        }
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
    names_upstream: false,
    reads: crate::stages::shared::scene::MODEL_TABLES,
    writes: crate::stages::shared::scene::state_tables_and!(
        "cracks",
        "rupture_front",
        "rupture_fits",
        "forces",
        "summary"
    ),
    figures: &["crack_map", "rupture_front", "forces"],
    fields: &[
        "incite",
        "barrier",
        "limits",
        "fit",
        "watch_spacing",
        "end_zone",
    ],
    dynamic: true,
    parse: parse_dynamic::<RuptureParams>,
    plan,
    run,
};

/// A fault model's extent along x, its element spacing (the mean rest length), the mean
/// mass of its inner elements and the x of its last breakable pore spring (the farthest
/// intact one with an inner element, at its midpoint).
struct Fault {
    x_min: f64,
    x_max: f64,
    spacing: f64,
    mass: f64,
    last_breakable: f64,
}

fn fault(scene: &Scene) -> Fault {
    let e = &scene.sim.elements;
    let (x_min, x_max) = scene.x_extent();
    let p = &scene.sim.pore_springs;
    let last_breakable = (0..p.len())
        .filter(|&k| p.state[k] == PoreState::Intact)
        .filter(|&k| {
            let (i, j) = (p.i[k] as usize, p.j[k] as usize);
            !(e.motion[i].is_support() && e.motion[j].is_support())
        })
        .map(|k| 0.5 * (e.x[p.i[k] as usize] + e.x[p.j[k] as usize]))
        .fold(f64::NEG_INFINITY, f64::max);
    Fault {
        x_min,
        x_max,
        spacing: scene.spacing(),
        mass: scene.mean_inner_mass(),
        last_breakable,
    }
}

/// The bottom row's FX before and after, and its drop: the rupture's stress drop.
fn base_figures(f: &mut Figures, base: &[f64]) {
    let (fx_before, fx_after) = (
        base.first().copied().unwrap_or(0.0),
        base.last().copied().unwrap_or(0.0),
    );
    f.number(
        "base_fx_before_n",
        fx_before,
        "N",
        "FX of the bottom row when it started",
    );
    f.number(
        "base_fx_after_n",
        fx_after,
        "N",
        "FX of the bottom row when it stopped",
    );
    f.number(
        "base_stress_drop_n",
        fx_before - fx_after,
        "N",
        "the drop of the bottom row's FX: the stress drop of the rupture",
    );
}

/// The bottom row as a whole and one support element every `spacing` metres along it (named
/// `bottom_x0150`, ...): the groups whose reactions a rupture logs.
fn watched(scene: &Scene, spacing: f64, x_min: f64, x_max: f64) -> (Vec<String>, Vec<Vec<u32>>) {
    let bottom = scene.group("bottom");
    let mut names = vec!["bottom".to_string()];
    let mut watch = vec![bottom.clone()];
    let mut next = x_min + spacing;
    for &m in &bottom {
        let x = scene.sim.elements.x[m as usize];
        if x >= next && x < x_max - 0.5 * spacing {
            names.push(format!("bottom_x{:04.0}", x));
            watch.push(vec![m]);
            next += spacing;
        }
    }
    (names, watch)
}

/// The incitation and the barrier checked against the model; at most `limits.duration`.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<RuptureParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    model.has_group("needs", "bottom")?;
    p.incite.plan("incite", model)?;
    if let Some(b) = &p.barrier {
        model.within_x("barrier.start", b.start, 0.0)?;
    }
    work.phase(
        "limits.duration",
        "limits.duration",
        p.limits.duration,
        integration.dt(),
    );
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<RuptureParams>()?;
    let mut scene = Scene::load(input, integration, "rupture")?;
    let material = scene.sim.materials()[0];
    let Fault {
        x_min,
        x_max,
        spacing,
        mass,
        last_breakable,
    } = fault(&scene);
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
    let (names, watch) = watched(&scene, p.watch_spacing, x_min, x_max);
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
    let measured = input
        .upstream_table("wave_speeds")
        .ok()
        .map(|t| MeasuredWaves {
            p_compression: measured_speed(t, "p_compression"),
            p_tension: measured_speed(t, "p_tension"),
            s_compression: measured_speed(t, "s_compression"),
        });
    let mut f = Figures::new();
    f.count(
        "incited_pore_springs",
        incited.len(),
        "pore springs broken or weakened to start it",
    );
    f.number(
        "incitation_x_m",
        origin,
        "m",
        "where it started: the mean x of the incited cracks",
    );
    f.count(
        "barrier_pore_springs",
        in_barrier,
        "pore springs inside the barrier",
    );
    crack_figures(
        &mut f,
        &cracks,
        "pore springs that broke, the incited ones included",
    );
    for (name, template) in [
        ("tension_cracks", "{} tension"),
        ("shear_cracks", "{} shear"),
    ] {
        f.key_of(name, template);
    }
    front_speed_figures(
        &mut f,
        &front,
        p.barrier.is_some(),
        &material,
        &waves,
        measured.as_ref(),
    );
    let end = End {
        last_breakable,
        spacing,
        zone: p.end_zone.unwrap_or(10.0 * spacing),
        duration_ended: log.stopped == DURATION_REACHED,
    };
    outcome_figures(&mut f, &front, origin, &end);
    base_figures(&mut f, &log.forces.fx[0]);
    f.number(
        "run_time_s",
        scene.sim.time - t0,
        "s",
        "simulated time from incitation to the end",
    );
    f.text("stopped", log.stopped, "why the run stopped");
    f.number(
        "beta",
        material.critical_strain,
        "1",
        "beta of the fault (2.4.4)",
    );
    f.number(
        "cohesion_n",
        material.cohesion,
        "N",
        "C of the fault (2.4.5)",
    );
    scene.numerics(&mut f);
    let mut tables = scene.tables();
    tables.push(cracks_table(&cracks));
    tables.push(front_table(&points, origin, t0, spacing));
    tables.push(front.fits_table(barrier_start.is_some()));
    tables.push(log.forces.to_table());
    Ok(StageOutput::new(tables, f))
}

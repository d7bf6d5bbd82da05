//! `rupture`: an incited rupture in a model at its critical state (paper 6.3): a few pore
//! springs broken at a chosen place (the paper: the bottom-left corner), then the model runs
//! until no crack has appeared for `limits.quiet_time`. An optional strength barrier (6.3.2)
//! makes part of the fault stronger. Every crack is logged; the summary gives the rupture
//! front's speed over its steady part (`analysis::rupture_front`), whether it arrested, the
//! cracks by cause and the base's stress drop.

use serde::{Deserialize, Serialize};

use super::barrier::BarrierParams;
use super::front::{FrontFigures, alternations, crack_points, front_figures, front_table};
use super::incite::{RunLimits, Site, run_cracking};
use crate::analysis::lattice_waves::{LatticeWaves, lattice_waves};
use crate::analysis::rupture_front::{LineFit, regime};

use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::shared::scene::{Scene, crack_figures};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput};
use crate::tables::events::cracks_table;
use crate::tables::summary::Figures;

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
    reads: crate::stages::shared::scene::MODEL_TABLES,
    writes: crate::stages::shared::scene::state_tables_and!(
        "cracks",
        "rupture_front",
        "forces",
        "summary"
    ),
    fields: &["incite", "barrier", "limits", "fit", "watch_spacing"],
    dynamic: true,
    parse: parse_dynamic::<RuptureParams>,
    run,
};

/// A fault model's extent along x, its element spacing (the mean rest length) and the mean
/// mass of its inner elements.
struct Fault {
    x_min: f64,
    x_max: f64,
    spacing: f64,
    mass: f64,
}

fn fault(scene: &Scene) -> Fault {
    let e = &scene.sim.elements;
    let (x_min, x_max) =
        e.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
    let inner: Vec<usize> = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .collect();
    Fault {
        x_min,
        x_max,
        spacing: scene.spacing(),
        mass: inner.iter().map(|&i| e.mass[i]).sum::<f64>() / inner.len().max(1) as f64,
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

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<RuptureParams>()?;
    let mut scene = Scene::load(input, integration, "rupture")?;
    let material = scene.sim.materials()[0];
    let Fault {
        x_min,
        x_max,
        spacing,
        mass,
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
    front_speed_figures(&mut f, &front, p.barrier.is_some(), &material, &waves);
    outcome_figures(&mut f, &front, origin);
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
    tables.push(front_table(&points, origin, spacing));
    tables.push(log.forces.to_table());
    Ok(StageOutput::new(tables, f))
}

/// The rupture velocity and the wave speeds it is compared with.
fn front_speed_figures(
    f: &mut Figures,
    front: &FrontFigures,
    barrier: bool,
    material: &crate::kernel::Material,
    waves: &LatticeWaves,
) {
    // with a barrier the headline is the speed inside it (none if the front arrested first)
    let headline = if barrier { front.inside } else { front.before };
    let vr = headline.map(|h| h.slope).unwrap_or(f64::NAN);
    let vp = material.p_wave_speed();
    let fit =
        |h: Option<LineFit>, pick: fn(&LineFit) -> f64| h.as_ref().map(pick).unwrap_or(f64::NAN);
    f.number(
        "rupture_velocity_m_per_s",
        vr,
        "m/s",
        "Vr: the least-squares slope of the front over its steady part (inside the barrier if there is one)",
    )
    .key("Vr {}");
    f.number(
        "rupture_velocity_relative_error",
        fit(headline, LineFit::relative_error),
        "1",
        "the slope's standard error over the slope: how regular the front is, not how close Vr is to its dt -> 0 limit",
    );
    f.number(
        "vr_over_vp",
        vr / vp,
        "1",
        "Vr over the nominal P-wave speed (3.1.2a)",
    )
    .key("{} Vp")
    .digits(2);
    f.number(
        "vr_over_lattice_p_tension",
        vr / waves.p_tension,
        "1",
        "Vr over the lattice's P-wave speed in tension (pore springs only)",
    );
    f.number(
        "velocity_before_barrier_m_per_s",
        fit(front.before, |h| h.slope),
        "m/s",
        "the front's speed before the barrier (the whole fault without one)",
    );
    f.number(
        "velocity_in_barrier_m_per_s",
        fit(front.inside, |h| h.slope),
        "m/s",
        "the front's speed inside the barrier",
    );
    f.count(
        "fit_points",
        headline.map(|h| h.points).unwrap_or(0),
        "front advances the velocity fit used",
    );
    f.text(
        "regime",
        regime(vr, waves.s_compression, waves.p_compression),
        "sub-Rayleigh, intersonic or supersonic against the lattice's wave speeds",
    );
    wave_figures(f, material, waves);
}

/// The wave speeds a rupture velocity is compared with: the nominal Vp and the lattice's.
fn wave_figures(f: &mut Figures, material: &crate::kernel::Material, waves: &LatticeWaves) {
    let vp = material.p_wave_speed();
    f.number(
        "nominal_vp_m_per_s",
        vp,
        "m/s",
        "Vp the material's constants imply (3.1.2a)",
    );
    f.number(
        "lattice_p_compression_m_per_s",
        waves.p_compression,
        "m/s",
        "P-wave speed of the lattice in compression (element and pore springs)",
    );
    f.number(
        "lattice_p_tension_m_per_s",
        waves.p_tension,
        "m/s",
        "P-wave speed of the lattice in tension (pore springs only)",
    );
    f.number(
        "lattice_s_compression_m_per_s",
        waves.s_compression,
        "m/s",
        "S-wave speed of the lattice in compression",
    );
    f.number(
        "lattice_s_tension_m_per_s",
        waves.s_tension,
        "m/s",
        "S-wave speed of the lattice in tension",
    );
}

/// Whether the front reached the fault's end or arrested, and how it moved on the way.
fn outcome_figures(f: &mut Figures, front: &FrontFigures, origin: f64) {
    let arrested = !front.reached_end;
    f.yes_no(
        "reached_end",
        front.reached_end,
        "whether the front got within three spacings of the fault's far end",
    )
    .key("reached the end: {}");
    f.yes_no(
        "arrested",
        arrested,
        "whether the front stopped before the far end",
    );
    f.number(
        "front_reach_m",
        front.reach,
        "m",
        "the farthest advance from the incitation",
    );
    f.number(
        "arrest_x_m",
        if arrested {
            origin + front.reach
        } else {
            f64::NAN
        },
        "m",
        "where the front stopped (NaN if it reached the end)",
    )
    .key("arrested at x = {}");
    f.number(
        "last_advance_s",
        front.last_advance,
        "s",
        "time of the front's last advance after incitation",
    );
    f.count(
        "late_cracks",
        front.late,
        "cracks that broke well behind the front",
    );
    let speeds: Vec<f64> = front.segments.iter().map(|s| s.1).collect();
    f.count(
        "speed_alternations",
        alternations(&speeds),
        "how often the speed over 50 m windows crosses its median: the zigzag of 6.3.2.2",
    );
}

//! `fracture-by-beta`: fracture of the pre-strained model by lowering beta (paper 5.3).
//! From the model at its critical state, beta is lowered linearly from the division's value
//! (beta_cr, handed on by `critical`) at `beta_rate` per second for `duration`. Recorded:
//! every crack; the reaction sums FX, FZ of the base (`base` group) every millisecond; and the
//! horizontal displacement history of the inner element nearest each of `lines` (x, m) at
//! height `line_height` (Figure 5.2.5: seven vertical lines across the model).
//!
//! The summary: the base shear reaction before the first crack and at the end (the stress
//! drop), its high-frequency variation early and late in the fracturing (the standard
//! deviation of its step-to-step change over the first and the last third of the time after
//! the first crack), and for each displacement history how far it is from a linear ramp (the
//! coefficient of determination of a straight-line fit: 1 for a ramp).

use serde::{Deserialize, Serialize};

use crate::analysis::rupture_front::{CrackPoint, fit_line};
use crate::kernel::BreakEvent;
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, dynamic_base};
use crate::stages::shared::scene::{Scene, crack_figures};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::{ForceSeries, cracks_table};
use crate::tables::series::histories_table;
use crate::tables::summary::Figures;

/// Parameters of a `fracture-by-beta` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FractureParams {
    /// How fast beta falls, 1/s.
    pub beta_rate: f64,
    /// How long the run lasts, s.
    pub duration: f64,
    /// The group whose reactions are the base's (default `wall_bottom`).
    #[serde(default = "base")]
    pub base: String,
    /// x of the vertical lines whose elements' displacements are recorded, m.
    pub lines: Vec<f64>,
    /// Height of the recorded element on each line, m.
    pub line_height: f64,
}

fn base() -> String {
    "wall_bottom".into()
}

impl StageParams for FractureParams {
    fn check(&self) -> Result<(), ParamError> {
        positive("beta_rate", self.beta_rate)?;
        positive("duration", self.duration)?;
        if self
            .lines
            .iter()
            .chain([&self.line_height])
            .any(|v| !v.is_finite())
        {
            return Err(ParamError::new("lines", "every position must be finite"));
        }
        Ok(())
    }
}

/// The `fracture-by-beta` kind.
pub const KIND: StageKind = StageKind {
    name: "fracture-by-beta",
    version: 1,
    uses_seed: false,
    names_upstream: false,
    reads: crate::stages::shared::scene::MODEL_TABLES,
    writes: &["cracks", "forces", "histories", "summary"],
    figures: &["crack_map", "forces", "histories"],
    fields: &["beta_rate", "duration", "base", "lines", "line_height"],
    dynamic: true,
    parse: parse_dynamic::<FractureParams>,
    plan,
    run,
};

/// The standard deviation of the step-to-step change of `v`.
fn roughness(v: &[f64]) -> f64 {
    if v.len() < 3 {
        return f64::NAN;
    }
    let d: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt()
}

/// The coefficient of determination of a straight-line fit of (t, v).
fn linearity(t: &[f64], v: &[f64]) -> f64 {
    let points: Vec<CrackPoint> = t
        .iter()
        .zip(v)
        .map(|(&time, &x)| CrackPoint { time, x })
        .collect();
    let Some(fit) = fit_line(&points) else {
        return f64::NAN;
    };
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let total: f64 = v.iter().map(|x| (x - mean).powi(2)).sum();
    let residual: f64 = points
        .iter()
        .map(|p| (p.x - fit.intercept - fit.slope * p.time).powi(2))
        .sum();
    if total > 0.0 {
        1.0 - residual / total
    } else {
        1.0
    }
}

/// The inner element nearest (x, `height`) for each x of `lines` (ties: the lower index).
fn nearest_inner(scene: &Scene, lines: &[f64], height: f64) -> Vec<usize> {
    let e = &scene.sim.elements;
    let inner: Vec<usize> = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .collect();
    lines
        .iter()
        .map(|&x| {
            *inner
                .iter()
                .min_by(|&&a, &&b| {
                    let d = |i: usize| (e.x[i] - x).hypot(e.z[i] - height);
                    d(a).total_cmp(&d(b)).then(a.cmp(&b))
                })
                .expect("a model with inner elements")
        })
        .collect()
}

/// What lowering beta records: every crack, the base's reactions, the watched elements'
/// horizontal displacements, every millisecond.
struct FractureLog {
    cracks: Vec<BreakEvent>,
    forces: ForceSeries,
    histories: Vec<Vec<f64>>,
}

fn lower_beta(
    scene: &mut Scene,
    p: &FractureParams,
    base_group: &[u32],
    watched: &[usize],
    input: &StageInput,
) -> Result<FractureLog, StageError> {
    let dt = scene.sim.config().dt;
    let x0: Vec<f64> = watched.iter().map(|&i| scene.sim.elements.x[i]).collect();
    let start = scene.sim.materials()[0];
    let steps = (p.duration / dt).ceil() as u64;
    let every = ((1e-3 / dt).round() as u64).max(1);
    let mut log = FractureLog {
        cracks: Vec::new(),
        forces: ForceSeries::new(&[p.base.as_str()]),
        histories: vec![Vec::new(); watched.len()],
    };
    let t0 = scene.sim.time;
    for k in 0..steps {
        let mut m = start;
        m.critical_strain = (start.critical_strain - p.beta_rate * k as f64 * dt).max(1.0 + 1e-9);
        scene
            .sim
            .set_material(0, m)
            .map_err(|e| StageError::new(format!("fracture-by-beta: {e}")))?;
        if scene.step()? > 0 {
            log.cracks.extend(scene.sim.take_break_events());
        }
        if k % every == 0 {
            log.forces.push(
                scene.sim.time - t0,
                scene.sim.step,
                &[scene.sim.reaction(base_group)],
            );
            for (h, &i) in watched.iter().enumerate() {
                log.histories[h].push(scene.sim.elements.x[i] - x0[h]);
            }
            (input.progress)(Tick::units(k, steps).at(
                "lowering beta",
                k as f64 * dt,
                steps as f64 * dt,
            ));
        }
    }
    Ok(log)
}

/// The base group checked; at most `duration`.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<FractureParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    model.has_group("base", &p.base)?;
    for (k, &x) in p.lines.iter().enumerate() {
        model.within_x(&format!("lines[{k}]"), x, 2.0)?;
    }
    model.within_z("line_height", p.line_height, 2.0)?;
    work.phase("duration", "duration", p.duration, integration.dt());
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<FractureParams>()?;
    let mut scene = Scene::load(input, integration, "fracture-by-beta")?;
    let base_group = scene.group(&p.base);
    if base_group.is_empty() {
        return Err(StageError::new(format!(
            "fracture-by-beta: the model has no '{}' group",
            p.base
        )));
    }
    let watched = nearest_inner(&scene, &p.lines, p.line_height);
    let beta_start = scene.sim.materials()[0].critical_strain;
    let t0 = scene.sim.time;
    let log = lower_beta(&mut scene, p, &base_group, &watched, input)?;
    let mut f = Figures::new();
    fracture_figures(&mut f, &log, beta_start, t0);
    scene.numerics(&mut f);
    let mut tables = vec![
        cracks_table(&log.cracks),
        log.forces.to_table(),
        histories_table(&log.forces.time, &log.histories),
    ];
    tables.extend(scene.frames_table());
    Ok(StageOutput::new(tables, f))
}

/// The cracks, the base's shear before and after them and how rough it is early and late,
/// and how far each watched history is from a ramp; times from `t0`.
fn fracture_figures(f: &mut Figures, log: &FractureLog, beta_start: f64, t0: f64) {
    let cracks = &log.cracks;
    let times = &log.forces.time;
    let fx = &log.forces.fx[0];
    let first = cracks.first().map(|c| c.time - t0);
    let before: Vec<f64> = times
        .iter()
        .zip(fx)
        .filter(|(t, _)| first.is_none_or(|f| **t < f))
        .map(|(_, f)| *f)
        .collect();
    let fx_before = before.last().copied().unwrap_or(f64::NAN);
    let fx_end = fx.last().copied().unwrap_or(f64::NAN);
    let after: Vec<f64> = times
        .iter()
        .zip(fx)
        .filter(|(t, _)| first.is_some_and(|f| **t >= f))
        .map(|(_, f)| *f)
        .collect();
    let third = after.len() / 3;
    crack_figures(f, cracks, "pore springs that cracked while beta fell");
    f.number(
        "beta_start",
        beta_start,
        "1",
        "beta when the lowering started (beta_cr handed on)",
    );
    f.number(
        "first_crack_s",
        first.unwrap_or(f64::NAN),
        "s",
        "time of the first crack after the lowering started",
    );
    f.number(
        "base_fx_before_cracks_n",
        fx_before,
        "N",
        "FX of the base before the first crack",
    )
    .key("base FX {}");
    f.number("base_fx_end_n", fx_end, "N", "FX of the base at the end")
        .key("-> {}");
    f.number(
        "base_shear_drop_fraction",
        1.0 - fx_end.abs() / fx_before.abs(),
        "1",
        "the base shear's drop over its value before the cracks: the stress drop",
    );
    f.number(
        "base_fx_roughness_early_n",
        roughness(&after[..third]),
        "N",
        "standard deviation of the step-to-step change of the base FX over the first third after the first crack",
    );
    f.number(
        "base_fx_roughness_late_n",
        roughness(&after[after.len() - third..]),
        "N",
        "the same over the last third",
    );
    for (h, series) in log.histories.iter().enumerate() {
        f.number(
            &format!("line{}_ramp_r2", h + 1),
            linearity(times, series),
            "1",
            "how close a watched element's displacement history is to a ramp (R^2 of a line fit)",
        );
    }
}

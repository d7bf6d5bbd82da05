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

use super::scene::{Scene, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::analysis::rupture_front::{CrackPoint, fit_line};
use crate::kernel::BreakCause;
use crate::pipeline::event_tables::{ForceSeries, cracks_table};
use crate::pipeline::tables::{Figure, float_table, summary};

/// Parameters of a `fracture-by-beta` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FractureParams {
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

impl CheckParams for FractureParams {
    fn check(&self) -> Result<(), ParamError> {
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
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
    reads: super::scene::MODEL_TABLES,
    writes: &["cracks", "forces", "histories", "summary"],
    fields: &[
        "dt",
        "integrator",
        "energy_ledger",
        "beta_rate",
        "duration",
        "base",
        "lines",
        "line_height",
    ],
    parse: parse_params::<FractureParams>,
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

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: FractureParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "fracture-by-beta")?;
    let dt = config.dt;
    let base_group = scene.group(&p.base);
    if base_group.is_empty() {
        return Err(StageError::new(format!(
            "fracture-by-beta: the model has no '{}' group",
            p.base
        )));
    }
    let e = &scene.sim.elements;
    let inner: Vec<usize> = (0..e.len())
        .filter(|&i| !e.motion[i].is_support())
        .collect();
    let watched: Vec<usize> = p
        .lines
        .iter()
        .map(|&x| {
            *inner
                .iter()
                .min_by(|&&a, &&b| {
                    let d = |i: usize| (e.x[i] - x).hypot(e.z[i] - p.line_height);
                    d(a).total_cmp(&d(b)).then(a.cmp(&b))
                })
                .expect("a model with inner elements")
        })
        .collect();
    let x0: Vec<f64> = watched.iter().map(|&i| e.x[i]).collect();
    let start = scene.sim.materials()[0];
    let steps = (p.duration / dt).ceil() as u64;
    let every = ((1e-3 / dt).round() as u64).max(1);
    let mut forces = ForceSeries::new(&[p.base.as_str()]);
    let mut histories: Vec<Vec<f64>> = vec![Vec::new(); watched.len()];
    let mut cracks = Vec::new();
    let t0 = scene.sim.time;
    for k in 0..steps {
        let mut m = start;
        m.critical_strain = (start.critical_strain - p.beta_rate * k as f64 * dt).max(1.0 + 1e-9);
        scene
            .sim
            .set_material(0, m)
            .map_err(|e| StageError::new(format!("fracture-by-beta: {e}")))?;
        if scene.step()? > 0 {
            cracks.extend(scene.sim.take_break_events());
        }
        if k % every == 0 {
            forces.push(
                scene.sim.time - t0,
                scene.sim.step,
                &[scene.sim.reaction(&base_group)],
            );
            for (h, &i) in watched.iter().enumerate() {
                histories[h].push(scene.sim.elements.x[i] - x0[h]);
            }
            (input.progress)(k, steps);
        }
    }
    let times = &forces.time;
    let fx = &forces.fx[0];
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
    let early = roughness(&after[..third]);
    let late = roughness(&after[after.len() - third..]);
    let linear: Vec<f64> = histories.iter().map(|h| linearity(times, h)).collect();
    let by = |c: BreakCause| cracks.iter().filter(|e| e.cause == c).count() as i64;
    let mut figures: Vec<(String, Figure)> = vec![
        ("cracks".into(), Figure::Count(cracks.len() as i64)),
        (
            "tension_cracks".into(),
            Figure::Count(by(BreakCause::Tension)),
        ),
        ("shear_cracks".into(), Figure::Count(by(BreakCause::Shear))),
        ("beta_start".into(), Figure::Number(start.critical_strain)),
        (
            "first_crack_s".into(),
            Figure::Number(first.unwrap_or(f64::NAN)),
        ),
        ("base_fx_before_cracks_n".into(), Figure::Number(fx_before)),
        ("base_fx_end_n".into(), Figure::Number(fx_end)),
        (
            "base_shear_drop_fraction".into(),
            Figure::Number(1.0 - fx_end.abs() / fx_before.abs()),
        ),
        ("base_fx_roughness_early_n".into(), Figure::Number(early)),
        ("base_fx_roughness_late_n".into(), Figure::Number(late)),
    ];
    for (h, r2) in linear.iter().enumerate() {
        figures.push((format!("line{}_ramp_r2", h + 1), Figure::Number(*r2)));
    }
    figures.extend(
        scene
            .numerics_figures()
            .into_iter()
            .map(|(n, f)| (n.to_string(), f)),
    );
    let refs: Vec<(&str, Figure)> = figures
        .iter()
        .map(|(n, f)| (n.as_str(), f.clone()))
        .collect();
    // the `histories` table: time, then line<k>_ux (m) for each line
    let mut columns = vec![("time".to_string(), times.clone())];
    for (h, series) in histories.iter().enumerate() {
        columns.push((format!("line{}_ux", h + 1), series.clone()));
    }
    let histories_table = float_table("histories", columns);
    Ok(StageOutput {
        documents: Vec::new(),
        key_figure: format!(
            "{} cracks; base FX {fx_before:.3e} -> {fx_end:.3e} N",
            cracks.len()
        ),
        tables: vec![
            cracks_table(&cracks),
            forces.to_table(),
            histories_table,
            summary(&refs),
        ],
    })
}

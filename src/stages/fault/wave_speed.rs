//! `wave-speed`: the P and S wave speeds of a fault model as it is (fresh, or at rest after
//! press and pre-shear), measured by a pulse rather than computed from the constants
//! (`analysis::lattice_waves`), in compression and in tension.
//!
//! Each of the four measurements runs on its own copy of the model: the copy is strained
//! uniformly along x about the source column by `-prestrain` (compression: the contacts
//! close, element and pore springs carry the wave) or `+prestrain` (tension: the contacts
//! open, the pore springs alone carry it), its pore springs made unbreakable (the measurement
//! is of elastic waves) and, unless `dashpots: true`, its dashpots and global damping taken
//! out. Then the whole source column is driven at `amplitude` along x (P: pushed in
//! compression, pulled in tension) or along z (S), a velocity step. A station, a column at a
//! distance along +x, is reached when the mean velocity of its inner elements along the drive
//! first passes `threshold` x `amplitude` (interpolated within the step). The speed is the
//! least-squares slope of distance against arrival time over the stations reached, with its
//! standard error; the stations the step never reached (its amplitude decays against the
//! fixed support rows) are counted, not fitted.

use serde::{Deserialize, Serialize};

use super::wave_measure::{CASES, layout, measure, prepared};
use crate::analysis::lattice_waves::{LatticeWaves, lattice_waves};
use crate::analysis::rupture_front::{CrackPoint, LineFit, fit_line};
use crate::stages::params::{ParamError, StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, dynamic_base};
use crate::stages::shared::scene::{MODEL_TABLES, Scene, Tally};
use crate::stages::{StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::summary::Figures;
use crate::tables::waves::{Arrival, Measured, arrivals_table, wave_speeds_table};

/// Parameters of a `wave-speed` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WaveSpeedParams {
    /// x of the driven column, m (default: a fifth of the way along the model).
    #[serde(default)]
    pub source: Option<f64>,
    /// Distances of the stations from the source along +x, m (default: 10 from 50 m, 50 m
    /// apart, those inside the model).
    #[serde(default)]
    pub stations: Option<Vec<f64>>,
    /// Velocity of the drive, m/s (default 1e-3: a wave strain of about 3e-7).
    #[serde(default = "amplitude")]
    pub amplitude: f64,
    /// Uniform strain along x that puts the model in compression or tension (default 1e-3).
    #[serde(default = "prestrain")]
    pub prestrain: f64,
    /// A station is reached when its velocity passes this fraction of the drive's. Default
    /// 0.5 with `supports: free` (the centre of a velocity step moves at the long-wave speed
    /// of a lattice without ground, `tests/it/wave_speed.rs`), 0.01 with `supports: held`
    /// (the step decays against the fixed rows and its centre may never arrive: its earliest
    /// part is timed, which moves at the fastest group velocity of the guided wave).
    #[serde(default)]
    pub threshold: Option<f64>,
    /// Keep the model's dashpots and global damping (default false: the elastic speeds).
    #[serde(default)]
    pub dashpots: bool,
    /// The supports during the measurement: `held` (default: the model as it is, a wave
    /// guided between its fixed rows) or `free` (released: the lattice as a medium, where a
    /// plane P wave meets no ground and travels at the long-wave speed).
    #[serde(default)]
    pub supports: Supports,
    /// Longest run of each measurement, s (default: four times the farthest station over the
    /// nominal Vp).
    #[serde(default)]
    pub duration: Option<f64>,
}

/// The supports during a wave measurement.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Supports {
    /// Held where the model has them.
    #[default]
    Held,
    /// Released: every element free but the driven column.
    Free,
}

fn amplitude() -> f64 {
    1e-3
}
fn prestrain() -> f64 {
    1e-3
}
impl WaveSpeedParams {
    pub(super) fn threshold(&self) -> f64 {
        self.threshold.unwrap_or(match self.supports {
            Supports::Free => 0.5,
            Supports::Held => 0.01,
        })
    }
}

impl StageParams for WaveSpeedParams {
    fn check(&self) -> Result<(), ParamError> {
        if let Some(x) = self.source
            && !x.is_finite()
        {
            return Err(ParamError::new("source", format!("{x} must be finite")));
        }
        if let Some(s) = &self.stations {
            if s.len() < 3 || s.len() > 1000 {
                return Err(ParamError::new(
                    "stations",
                    format!("{} stations: give 3 to 1000", s.len()),
                ));
            }
            for (k, &d) in s.iter().enumerate() {
                positive(&format!("stations[{k}]"), d)?;
            }
        }
        positive("amplitude", self.amplitude)?;
        positive("prestrain", self.prestrain)?;
        if self.prestrain >= 0.05 {
            return Err(ParamError::new(
                "prestrain",
                format!("{} must be below 0.05", self.prestrain),
            ));
        }
        if let Some(t) = self.threshold
            && !(t > 0.0 && t < 1.0)
        {
            return Err(ParamError::new(
                "threshold",
                format!("{t} must be between 0 and 1"),
            ));
        }
        if let Some(d) = self.duration {
            positive("duration", d)?;
        }
        Ok(())
    }
}

/// The `wave-speed` kind.
pub const KIND: StageKind = StageKind {
    name: "wave-speed",
    version: 1,
    uses_seed: false,
    names_upstream: false,
    reads: MODEL_TABLES,
    writes: &["wave_speeds", "arrivals", "summary"],
    figures: &["wave_arrivals"],
    fields: &[
        "source",
        "stations",
        "amplitude",
        "prestrain",
        "threshold",
        "dashpots",
        "supports",
        "duration",
    ],
    dynamic: true,
    parse: parse_dynamic::<WaveSpeedParams>,
    plan,
    run,
};

/// The source and at least three stations inside the model (as `layout` places them); one
/// run per case of `duration` (default: four times the farthest station's P-wave time).
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<WaveSpeedParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    let (x_min, x_max) = model.x;
    let source = p.source.unwrap_or(x_min + 0.2 * (x_max - x_min));
    model.within_x("source", source, 0.0)?;
    let distances: Vec<f64> = match &p.stations {
        Some(s) => s.clone(),
        None => (1..=10).map(|k| 50.0 * k as f64).collect(),
    };
    let inside: Vec<f64> = distances
        .iter()
        .copied()
        .filter(|&d| source + d < x_max - model.spacing)
        .collect();
    if inside.len() < 3 {
        return Err(ParamError::new(
            "stations",
            format!(
                "{} of the stations lie inside the model beyond source x = {source} m (it ends \
                 at x = {x_max} m); it needs 3",
                inside.len()
            ),
        ));
    }
    let farthest = inside.iter().copied().fold(0.0, f64::max);
    let duration = p
        .duration
        .unwrap_or(4.0 * farthest / model.material.p_wave_speed());
    let mut one = crate::stages::plan::Work::default();
    one.phase("duration", "duration", duration, integration.dt());
    work = work.then(one.repeated(CASES.len(), "cases"));
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<WaveSpeedParams>()?;
    let scene = Scene::load(input, integration, "wave-speed")?;
    let layout = layout(&scene, p)?;
    let material = scene.sim.materials()[0];
    let mass = scene.mean_inner_mass();
    let computed = lattice_waves(&material, scene.spacing(), mass);
    let farthest = layout.stations.last().map(|s| s.0).unwrap_or(0.0);
    let duration = p
        .duration
        .unwrap_or(4.0 * farthest / material.p_wave_speed());
    let dt = scene.sim.config().dt;
    let steps = (duration / dt).ceil() as u64;
    let mut measured = Vec::new();
    let mut fits = Vec::new();
    let mut arrivals = Vec::new();
    let mut tally = Tally::default();
    for (k, case) in CASES.iter().enumerate() {
        (input.progress)(Tick::units(k as u64, CASES.len() as u64).doing("wave cases"));
        let copy = prepared(&scene, p, *case, layout.source)?;
        let times = measure(copy, &layout, *case, p, steps, &mut tally)?;
        let points: Vec<CrackPoint> = layout
            .stations
            .iter()
            .zip(&times)
            .filter_map(|((d, _), t)| t.map(|time| CrackPoint { time, x: *d }))
            .collect();
        for ((d, _), t) in layout.stations.iter().zip(&times) {
            arrivals.push(Arrival {
                case: case.name,
                distance: *d,
                x: layout.source + d,
                time: t.unwrap_or(f64::NAN),
                reached: t.is_some(),
            });
        }
        let fit = fit_line(&points);
        fits.push(fit);
        measured.push(Measured {
            case: case.name,
            speed: fit.map_or(f64::NAN, |l| l.slope),
            error: fit.map_or(f64::NAN, |l| l.slope_error),
            stations: layout.stations.len(),
            reached: points.len(),
            computed: computed_speed(&computed, case.name),
        });
    }
    let mut f = Figures::new();
    for (m, fit) in measured.iter().zip(&fits) {
        speed_figures(&mut f, m, fit.as_ref());
    }
    f.number("source_x_m", layout.source, "m", "x of the driven column");
    scene.effect_figures_with(&mut f, tally);
    f.number(
        "prestrain",
        p.prestrain,
        "1",
        "the uniform strain along x of the measurement",
    );
    f.number(
        "threshold",
        p.threshold(),
        "1",
        "the fraction of the drive's velocity that times a station's arrival",
    );
    f.text(
        "supports",
        match p.supports {
            Supports::Held => "held",
            Supports::Free => "free",
        },
        "the supports during the measurement: held (the model as it is) or free (the lattice as a medium)",
    );
    f.yes_no(
        "dashpots",
        p.dashpots,
        "whether the model's dashpots and global damping were kept",
    );
    f.number(
        "nominal_vp_m_per_s",
        material.p_wave_speed(),
        "m/s",
        "Vp the material's constants imply (3.1.2a)",
    );
    Ok(StageOutput::new(
        vec![wave_speeds_table(&measured), arrivals_table(&arrivals)],
        f,
    ))
}

fn computed_speed(w: &LatticeWaves, case: &str) -> f64 {
    match case {
        "p_compression" => w.p_compression,
        "p_tension" => w.p_tension,
        "s_compression" => w.s_compression,
        _ => w.s_tension,
    }
}

/// A measured speed, its error and the stations behind it, beside the computed one.
fn speed_figures(f: &mut Figures, m: &Measured, fit: Option<&LineFit>) {
    let speed = m.speed;
    let (key, meaning): (&'static str, &'static str) = match m.case {
        "p_compression" => (
            "P {} in compression",
            "P-wave speed measured in compression",
        ),
        "p_tension" => ("{} in tension", "P-wave speed measured in tension"),
        "s_compression" => (
            "S {} in compression",
            "S-wave speed measured in compression",
        ),
        _ => ("{} in tension", "S-wave speed measured in tension"),
    };
    f.number(&format!("{}_m_per_s", m.case), speed, "m/s", meaning)
        .key(key)
        .digits(4);
    f.number(
        &format!("{}_relative_error", m.case),
        fit.map_or(f64::NAN, LineFit::relative_error),
        "1",
        "the fit's standard error over its slope",
    );
    f.count(
        &format!("{}_stations_reached", m.case),
        m.reached,
        "stations the step reached (of those inside the model), the points of the fit",
    );
    f.number(
        &format!("{}_computed_m_per_s", m.case),
        m.computed,
        "m/s",
        "the same speed from the constants (analysis::lattice_waves)",
    );
}

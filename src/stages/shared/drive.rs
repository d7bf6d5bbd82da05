//! `press` and `preshear`: the preparation of a stressed model (paper 5.2, 6.2). A support
//! group (the bottom row) is moved at a constant rate to a set displacement, vertically
//! (`press`) or horizontally (`preshear`), with strengths high enough that nothing breaks;
//! then the model is damped to rest, the decay of the mean speed and of the base reactions
//! recorded (Figures 5.2.3, 5.2.4).
//!
//! The paper does not say what the end columns do meanwhile; `end_columns` chooses: `fixed`
//! (held where they are), `follow` (each moves with the driven group, scaled linearly from 1
//! at the driven row to 0 at the opposite row: a uniform strain), or `free` (released: they
//! become inner elements and move with the interior from then on).

use serde::{Deserialize, Serialize};

use super::demand::{Demand, fracture_demand};
use super::rest::{RestDecay, RestParams, damp_to_rest};
use super::scene::Scene;
use super::support_motion::Drive;
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, check_speed, dynamic_base, num};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::ForceSeries;
use crate::tables::summary::Figures;

/// What the end columns do while the driven group moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EndColumns {
    /// Held where they are.
    Fixed,
    /// Moved with the driven group, scaled linearly with height.
    Follow,
    /// Released to move with the interior.
    Free,
}

/// Parameters of `press` and `preshear`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DriveParams {
    /// Signed displacement of the driven group, m: along z for `press` (negative pulls the
    /// bottom down and stretches the model), along x for `preshear`.
    pub displacement: f64,
    /// Drive speed, m/s.
    pub rate: f64,
    /// The driven group (default: `bottom`).
    #[serde(default = "bottom")]
    pub driven: String,
    /// The group opposite the driven one, held fixed (default: `top`).
    #[serde(default = "top")]
    pub opposite: String,
    /// What the end columns do (default: `fixed`).
    #[serde(default = "fixed")]
    pub end_columns: EndColumns,
    /// The end columns' groups (default: `[left, right]`, a lattice's).
    #[serde(default = "ends")]
    pub ends: Vec<String>,
    /// Horizontal shortening of the whole model while the driven group moves (default 0):
    /// every support element also moves along x towards the model's middle, by this fraction
    /// of its distance from it (section 7.2: pore springs brought into compression).
    #[serde(default)]
    pub lateral_strain: f64,
    /// beta set for the drive and handed on (default: the material's). The paper keeps beta
    /// and C "at a higher value during application of shear displacement so that no cracks
    /// are produced" (5.2).
    #[serde(default)]
    pub beta: Option<f64>,
    /// C set for the drive and handed on, N (default: the material's).
    #[serde(default)]
    pub cohesion: Option<f64>,
    /// How the model is brought to rest afterwards.
    #[serde(default)]
    pub rest: RestParams,
}

fn bottom() -> String {
    "bottom".into()
}
fn top() -> String {
    "top".into()
}
fn ends() -> Vec<String> {
    vec!["left".into(), "right".into()]
}
fn fixed() -> EndColumns {
    EndColumns::Fixed
}

impl StageParams for DriveParams {
    fn check(&self) -> Result<(), ParamError> {
        if !(self.displacement.is_finite() && self.displacement != 0.0) {
            return Err(ParamError::new(
                "displacement",
                format!("{} must be finite and not 0", self.displacement),
            ));
        }
        positive("rate", self.rate)?;
        if let Some(b) = self.beta
            && !(b.is_finite() && b > 1.0)
        {
            return Err(ParamError::new("beta", format!("{b} must be > 1")));
        }
        if let Some(c) = self.cohesion {
            positive("cohesion", c)?;
        }
        if !(self.lateral_strain.is_finite() && self.lateral_strain.abs() < 0.5) {
            return Err(ParamError::new(
                "lateral_strain",
                format!(
                    "{} must be finite and within (-0.5, 0.5)",
                    self.lateral_strain
                ),
            ));
        }
        self.rest.check("rest")
    }
}

const FIELDS: &[&str] = &[
    "displacement",
    "rate",
    "driven",
    "opposite",
    "end_columns",
    "ends",
    "lateral_strain",
    "beta",
    "cohesion",
    "rest",
];
const WRITES: &[&str] = super::scene::state_tables_and!("forces", "rest_decay", "summary");

/// A drive kind: `press` or `preshear`.
const fn drive_kind(name: &'static str, run: crate::stages::RunFn) -> StageKind {
    StageKind {
        name,
        version: 1,
        uses_seed: false,
        names_upstream: false,
        reads: super::scene::MODEL_TABLES,
        writes: WRITES,
        figures: &["forces", "rest_decay", "model_displacement"],
        fields: FIELDS,
        dynamic: true,
        parse: parse_dynamic::<DriveParams>,
        plan,
        run,
    }
}

/// The drive's groups checked against the model; its steps: the drive, then at most
/// `rest.max_time` damped.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<DriveParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    model.has_group("driven", &p.driven)?;
    model.has_group("opposite", &p.opposite)?;
    for (k, group) in p.ends.iter().enumerate() {
        model.has_group(&format!("ends[{k}]"), group)?;
    }
    // the drive takes whole steps: a displacement shorter than one step's travel is done in one
    let speed = p.rate.min(p.displacement.abs() / integration.dt());
    check_speed("rate", speed, model, integration)?;
    model.within_size("displacement", p.displacement)?;
    let dt = integration.dt();
    let drive = p.displacement.abs() / p.rate;
    let what = format!(
        "displacement {} m / rate {} m/s =",
        num(p.displacement),
        num(p.rate)
    );
    work.phase("rate", &what, drive, dt);
    work.phase("rest.max_time", "rest.max_time", p.rest.max_time, dt);
    Ok(Plan { model: None, work })
}

/// The `press` kind: the driven group moves along z.
pub const PRESS: StageKind = drive_kind("press", run_press);

/// The `preshear` kind: the driven group moves along x.
pub const PRESHEAR: StageKind = drive_kind("preshear", run_preshear);

fn run_press(input: &StageInput) -> Result<StageOutput, StageError> {
    drive(input, false, "press")
}

fn run_preshear(input: &StageInput) -> Result<StageOutput, StageError> {
    drive(input, true, "preshear")
}

/// Sets the drive's beta and C (if given) into every division.
fn hold_strength(scene: &mut Scene, p: &DriveParams, stage: &str) -> Result<(), StageError> {
    for d in 0..scene.sim.materials().len() {
        let mut m = scene.sim.materials()[d];
        m.critical_strain = p.beta.unwrap_or(m.critical_strain);
        m.cohesion = p.cohesion.unwrap_or(m.cohesion);
        scene
            .sim
            .set_material(d, m)
            .map_err(|e| StageError::new(format!("{stage}: {e}")))?;
    }
    Ok(())
}

fn drive(
    input: &StageInput,
    horizontal: bool,
    stage: &'static str,
) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<DriveParams>()?;
    let mut scene = Scene::load(input, integration, stage)?;
    let dt = integration.dt();
    hold_strength(&mut scene, p, stage)?;
    if scene.group(&p.driven).is_empty() {
        return Err(StageError::new(format!(
            "{stage}: the model has no '{}' group",
            p.driven
        )));
    }
    // whole steps, the speed adjusted so the displacement is exact
    let steps = (p.displacement.abs() / (p.rate * dt)).ceil().max(1.0) as u64;
    let speed = p.displacement / (steps as f64 * dt);
    let drive = Drive::new(&scene, p, horizontal, steps as f64 * dt);
    drive.set(&mut scene, speed);
    let names = [p.driven.as_str(), p.opposite.as_str()];
    let watch = [drive.driven.clone(), drive.opposite.clone()];
    let mut forces = ForceSeries::new(&names);
    let every = ((1e-3 / dt).round() as u64).max(1);
    for k in 0..steps {
        scene.step()?;
        if k % every == 0 || k + 1 == steps {
            let sums: Vec<(f64, f64)> = watch.iter().map(|g| scene.sim.reaction(g)).collect();
            forces.push(scene.sim.time, scene.sim.step, &sums);
            (input.progress)(Tick::units(k, 2 * steps).at(
                "moving the support",
                k as f64 * dt,
                steps as f64 * dt,
            ));
        }
    }
    drive.set(&mut scene, 0.0);
    let (damp_step, damp_time) = (scene.sim.step, scene.sim.time);
    let decay = damp_to_rest(&mut scene, &p.rest, &watch, &|tick: Tick| {
        (input.progress)(tick.within(steps, steps, 2 * steps))
    })?;
    for (k, row) in decay.reactions.iter().enumerate() {
        let t = decay.time[k];
        forces.push(damp_time + t, damp_step + (t / dt).round() as u64, row);
    }
    let cracks = scene.sim.take_break_events().len();
    let broken = scene.sim.pore_springs.len() - scene.sim.pore_springs.intact_count();
    if cracks > 0 || broken > 0 {
        return Err(StageError::new(format!(
            "{stage}: {broken} pore springs cracked while preparing the model; the paper keeps \
             beta and C high enough that none does (5.2): raise them in the material"
        )));
    }
    let mut f = Figures::new();
    let drove = Drove {
        speed,
        duration: steps as f64 * dt,
        reaction: scene.sim.reaction(&drive.driven),
    };
    drive_figures(&mut f, p, &drove, &decay, &fracture_demand(&scene.sim));
    scene.numerics(&mut f);
    let mut tables = scene.tables();
    tables.push(forces.to_table());
    tables.push(decay.table(&names));
    Ok(StageOutput::new(tables, f))
}

/// What the drive did, for its figures.
struct Drove {
    speed: f64,
    duration: f64,
    reaction: (f64, f64),
}

/// The drive, the rest after it and the fracture demand of the state at rest.
fn drive_figures(f: &mut Figures, p: &DriveParams, d: &Drove, decay: &RestDecay, demand: &Demand) {
    f.number(
        "displacement_m",
        p.displacement,
        "m",
        "the driven group's displacement",
    )
    .key("{}");
    f.number(
        "drive_speed_m_per_s",
        d.speed,
        "m/s",
        "its speed, adjusted to whole steps",
    );
    f.number("drive_time_s", d.duration, "s", "how long it moved")
        .key("in {}");
    f.number(
        "rest_time_s",
        decay.rest_time,
        "s",
        "damping time until the model was at rest",
    )
    .key("at rest after {}");
    f.number(
        "mean_inner_speed_at_rest_m_per_s",
        *decay.mean_speed.last().unwrap_or(&0.0),
        "m/s",
        "mean speed of the inner elements when damping stopped",
    );
    f.number(
        "base_fx_n",
        d.reaction.0,
        "N",
        "reaction sum FX of the driven group at rest",
    );
    f.number(
        "base_fz_n",
        d.reaction.1,
        "N",
        "reaction sum FZ of the driven group at rest",
    );
    f.number(
        "largest_stretch",
        demand.largest_stretch,
        "1",
        "the largest R/L of an intact pore spring at rest (the beta at which it would crack)",
    )
    .key("largest R/L {}")
    .digits(5);
    f.number(
        "largest_shear_demand_n",
        demand.shear_demand,
        "N",
        "the largest |f_ps| - mu*f_pn of an intact pore spring at rest (the C at which it would crack)",
    );
    f.count(
        "cracks",
        0,
        "pore springs that cracked (a drive fails if any does)",
    );
    f.text(
        "end_columns",
        format!("{:?}", p.end_columns).to_lowercase(),
        "what the end columns did: fixed, follow or free",
    );
}

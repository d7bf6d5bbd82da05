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

use super::demand::fracture_demand;
use super::rest::{RestParams, damp_to_rest};
use super::scene::Scene;
use crate::kernel::Motion;
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput};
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
        reads: super::scene::MODEL_TABLES,
        writes: WRITES,
        fields: FIELDS,
        dynamic: true,
        parse: parse_dynamic::<DriveParams>,
        run,
    }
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

fn mean_z(scene: &Scene, members: &[u32]) -> f64 {
    members
        .iter()
        .map(|&m| scene.sim.elements.z[m as usize])
        .sum::<f64>()
        / members.len().max(1) as f64
}

/// The prescribed motion of the supports while the driven group moves.
struct Drive<'a> {
    p: &'a DriveParams,
    horizontal: bool,
    driven: Vec<u32>,
    opposite: Vec<u32>,
    ends: Vec<u32>,
    supports: Vec<u32>,
    x0: Vec<f64>,
    x_mid: f64,
    z_driven: f64,
    z_opposite: f64,
    lateral_rate: f64,
}

impl<'a> Drive<'a> {
    fn new(scene: &Scene, p: &'a DriveParams, horizontal: bool, duration: f64) -> Drive<'a> {
        let driven = scene.group(&p.driven);
        let opposite = scene.group(&p.opposite);
        let ends: Vec<u32> = p.ends.iter().flat_map(|g| scene.group(g)).collect();
        let (z_driven, z_opposite) = (mean_z(scene, &driven), mean_z(scene, &opposite));
        // a uniform horizontal shortening of every support element about the model's middle
        let supports: Vec<u32> = (0..scene.sim.elements.len() as u32)
            .filter(|&m| scene.sim.elements.motion[m as usize].is_support())
            .collect();
        let x0: Vec<f64> = scene.sim.elements.x.clone();
        let x_mid = {
            let (lo, hi) = x0
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            0.5 * (lo + hi)
        };
        Drive {
            p,
            horizontal,
            driven,
            opposite,
            ends,
            supports,
            x0,
            x_mid,
            z_driven,
            z_opposite,
            lateral_rate: p.lateral_strain / duration,
        }
    }

    fn along(&self, v: f64) -> (f64, f64) {
        if self.horizontal { (v, 0.0) } else { (0.0, v) }
    }

    /// Sets the supports' motion for the driven group moving at `v` (0: at rest).
    fn set(&self, scene: &mut Scene, v: f64) {
        let on = if v == 0.0 { 0.0 } else { 1.0 };
        let lateral = |m: usize| -on * self.lateral_rate * (self.x0[m] - self.x_mid);
        let motion = &mut scene.sim.elements.motion;
        for &m in &self.supports {
            let m = m as usize;
            if let Motion::Prescribed { .. } = motion[m] {
                motion[m] = Motion::Prescribed {
                    vx: lateral(m),
                    vz: 0.0,
                };
            }
        }
        for &m in &self.driven {
            let (vx, vz) = self.along(v);
            let m = m as usize;
            motion[m] = Motion::Prescribed {
                vx: vx + lateral(m),
                vz,
            };
        }
        for &m in &self.ends {
            let m = m as usize;
            match self.p.end_columns {
                EndColumns::Fixed => {}
                EndColumns::Follow => {
                    let share = if self.opposite.is_empty() || self.z_opposite == self.z_driven {
                        1.0
                    } else {
                        ((self.z_opposite - scene.sim.elements.z[m])
                            / (self.z_opposite - self.z_driven))
                            .clamp(0.0, 1.0)
                    };
                    let (vx, vz) = self.along(v * share);
                    scene.sim.elements.motion[m] = Motion::Prescribed {
                        vx: vx + lateral(m),
                        vz,
                    };
                }
                EndColumns::Free => scene.sim.elements.motion[m] = Motion::Free,
            }
        }
    }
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
            (input.progress)(k, 2 * steps);
        }
    }
    drive.set(&mut scene, 0.0);
    let (damp_step, damp_time) = (scene.sim.step, scene.sim.time);
    let decay = damp_to_rest(&mut scene, &p.rest, &watch, &|d, t| {
        (input.progress)(steps + d * steps / t.max(1), 2 * steps)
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
    let demand = fracture_demand(&scene.sim);
    let (fx, fz) = scene.sim.reaction(&drive.driven);
    let mut f = Figures::new();
    f.number(
        "displacement_m",
        p.displacement,
        "m",
        "the driven group's displacement",
    )
    .key("{}");
    f.number(
        "drive_speed_m_per_s",
        speed,
        "m/s",
        "its speed, adjusted to whole steps",
    );
    f.number("drive_time_s", steps as f64 * dt, "s", "how long it moved")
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
        fx,
        "N",
        "reaction sum FX of the driven group at rest",
    );
    f.number(
        "base_fz_n",
        fz,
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
    scene.numerics(&mut f);
    let mut tables = scene.tables();
    tables.push(forces.to_table());
    tables.push(decay.table(&names));
    Ok(StageOutput::new(tables, f))
}

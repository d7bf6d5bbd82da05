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
use super::scene::{RestParams, Scene, damp_to_rest, rest_decay_table, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::kernel::Motion;
use crate::pipeline::event_tables::ForceSeries;
use crate::pipeline::tables::{Figure, summary};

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

impl CheckParams for DriveParams {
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
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
        self.rest.check("rest")
    }
}

const FIELDS: &[&str] = &[
    "dt",
    "integrator",
    "energy_ledger",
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

/// The `press` kind: the driven group moves along z.
pub const PRESS: StageKind = StageKind {
    name: "press",
    version: 1,
    uses_seed: false,
    reads: super::scene::MODEL_TABLES,
    writes: WRITES,
    fields: FIELDS,
    parse: parse_params::<DriveParams>,
    run: run_press,
};

/// The `preshear` kind: the driven group moves along x.
pub const PRESHEAR: StageKind = StageKind {
    name: "preshear",
    version: 1,
    uses_seed: false,
    reads: super::scene::MODEL_TABLES,
    writes: WRITES,
    fields: FIELDS,
    parse: parse_params::<DriveParams>,
    run: run_preshear,
};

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

fn drive(
    input: &StageInput,
    horizontal: bool,
    stage: &'static str,
) -> Result<StageOutput, StageError> {
    let p: DriveParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, stage)?;
    let dt = config.dt;
    for d in 0..scene.sim.materials().len() {
        let mut m = scene.sim.materials()[d];
        m.critical_strain = p.beta.unwrap_or(m.critical_strain);
        m.cohesion = p.cohesion.unwrap_or(m.cohesion);
        scene
            .sim
            .set_material(d, m)
            .map_err(|e| StageError::new(format!("{stage}: {e}")))?;
    }
    let driven = scene.group(&p.driven);
    let opposite = scene.group(&p.opposite);
    if driven.is_empty() {
        return Err(StageError::new(format!(
            "{stage}: the model has no '{}' group",
            p.driven
        )));
    }
    let ends: Vec<u32> = p.ends.iter().flat_map(|g| scene.group(g)).collect();
    let (z_driven, z_opposite) = (mean_z(&scene, &driven), mean_z(&scene, &opposite));
    // whole steps, the speed adjusted so the displacement is exact
    let steps = (p.displacement.abs() / (p.rate * dt)).ceil().max(1.0) as u64;
    let speed = p.displacement / (steps as f64 * dt);
    let along = |v: f64| if horizontal { (v, 0.0) } else { (0.0, v) };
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
    let lateral_rate = p.lateral_strain / (steps as f64 * dt);
    let set_drive = |scene: &mut Scene, v: f64| {
        let on = if v == 0.0 { 0.0 } else { 1.0 };
        let lateral = |m: usize| -on * lateral_rate * (x0[m] - x_mid);
        for &m in &supports {
            let m = m as usize;
            if let Motion::Prescribed { .. } = scene.sim.elements.motion[m] {
                scene.sim.elements.motion[m] = Motion::Prescribed {
                    vx: lateral(m),
                    vz: 0.0,
                };
            }
        }
        for &m in &driven {
            let (vx, vz) = along(v);
            let m = m as usize;
            scene.sim.elements.motion[m] = Motion::Prescribed {
                vx: vx + lateral(m),
                vz,
            };
        }
        for &m in &ends {
            let m = m as usize;
            match p.end_columns {
                EndColumns::Fixed => {}
                EndColumns::Follow => {
                    let share = if opposite.is_empty() || z_opposite == z_driven {
                        1.0
                    } else {
                        ((z_opposite - scene.sim.elements.z[m]) / (z_opposite - z_driven))
                            .clamp(0.0, 1.0)
                    };
                    let (vx, vz) = along(v * share);
                    scene.sim.elements.motion[m] = Motion::Prescribed {
                        vx: vx + lateral(m),
                        vz,
                    };
                }
                EndColumns::Free => scene.sim.elements.motion[m] = Motion::Free,
            }
        }
    };
    set_drive(&mut scene, speed);
    let names = [p.driven.as_str(), p.opposite.as_str()];
    let watch = [driven.clone(), opposite.clone()];
    let mut cracks = 0u64;
    let mut forces = ForceSeries::new(&names);
    let every = ((1e-3 / dt).round() as u64).max(1);
    let total = steps;
    for k in 0..steps {
        scene.step()?;
        if k % every == 0 || k + 1 == steps {
            let sums: Vec<(f64, f64)> = watch.iter().map(|g| scene.sim.reaction(g)).collect();
            forces.push(scene.sim.time, scene.sim.step, &sums);
            (input.progress)(k, 2 * total);
        }
    }
    set_drive(&mut scene, 0.0);
    let (damp_step, damp_time) = (scene.sim.step, scene.sim.time);
    let decay = damp_to_rest(&mut scene, &p.rest, &watch, &|d, t| {
        (input.progress)(total + d * total / t.max(1), 2 * total)
    })?;
    for (k, row) in decay.reactions.iter().enumerate() {
        let t = decay.time[k];
        forces.push(damp_time + t, damp_step + (t / dt).round() as u64, row);
    }
    cracks += scene.sim.take_break_events().len() as u64;
    let broken = scene.sim.pore_springs.len() - scene.sim.pore_springs.intact_count();
    if cracks > 0 || broken > 0 {
        return Err(StageError::new(format!(
            "{stage}: {broken} pore springs cracked while preparing the model; the paper keeps \
             beta and C high enough that none does (5.2): raise them in the material"
        )));
    }
    let demand = fracture_demand(&scene.sim);
    let (fx, fz) = scene.sim.reaction(&driven);
    let summary = summary(&scene.with_numerics([
        ("displacement_m", Figure::Number(p.displacement)),
        ("drive_speed_m_per_s", Figure::Number(speed)),
        ("drive_time_s", Figure::Number(steps as f64 * dt)),
        ("rest_time_s", Figure::Number(decay.rest_time)),
        (
            "mean_inner_speed_at_rest_m_per_s",
            Figure::Number(*decay.mean_speed.last().unwrap_or(&0.0)),
        ),
        ("base_fx_n", Figure::Number(fx)),
        ("base_fz_n", Figure::Number(fz)),
        ("largest_stretch", Figure::Number(demand.beta)),
        ("largest_shear_demand_n", Figure::Number(demand.cohesion)),
        ("cracks", Figure::Count(0)),
        (
            "end_columns",
            Figure::Text(format!("{:?}", p.end_columns).to_lowercase()),
        ),
    ]));
    let mut tables = scene.tables();
    tables.push(forces.to_table());
    tables.push(rest_decay_table(&decay, &names));
    tables.push(summary);
    Ok(StageOutput {
        documents: Vec::new(),
        tables,
        key_figure: format!(
            "{:+.3} m in {:.3} s, at rest after {:.3} s; largest R/L {:.4}",
            p.displacement,
            steps as f64 * dt,
            decay.rest_time,
            demand.beta
        ),
    })
}

//! `critical`: the critical parameters beta_cr and C_cr of a prepared model (paper 5.2, 6.2):
//! "without applying any external load", beta and C are lowered gradually as functions of time
//! until the first pore spring cracks; their values at that moment are the critical ones.
//!
//! Each parameter is lowered in its own run from the same state at rest (the other held at the
//! material's value): beta linearly from the material's beta towards 1 over `ramp_time`, C
//! geometrically from the material's C towards `cohesion_floor` over `ramp_time`. The
//! critical value is the ramp's value one step before the first crack, the lowest at which
//! nothing has cracked; the resolution is one step of the ramp. Beside each ramp result the stage reports the static
//! demand of the state at rest (the largest R/L, the largest shear excess over friction), which
//! the ramp must meet to within the model's residual motion.
//!
//! It hands on the model at rest, unchanged, with its division's beta and C set to the critical
//! values (`apply`; beta_cr - 1 and C_cr times `margin`, 1: exactly critical), for the rupture
//! stages; a parameter not applied keeps the material's value or the one given.

use serde::{Deserialize, Serialize};

use super::demand::fracture_demand;
use super::scene::{Scene, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::kernel::BreakEvent;
use crate::pipeline::event_tables::cracks_table;
use crate::pipeline::tables::{Figure, summary};

/// Parameters of a `critical` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalParams {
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
    /// How long each ramp would take to reach its floor, s (default 1).
    #[serde(default = "one")]
    pub ramp_time: f64,
    /// The C the cohesion ramp ends at, N (default 1e3).
    #[serde(default = "floor")]
    pub cohesion_floor: f64,
    /// The factor on beta_cr - 1 and on C_cr in the model handed on (default 1).
    #[serde(default = "one")]
    pub margin: f64,
    /// The division whose beta and C are lowered (default 0).
    #[serde(default)]
    pub division: u32,
    /// The critical values set into the model handed on (default both: `[beta, cohesion]`).
    #[serde(default = "both")]
    pub apply: Vec<Parameter>,
    /// The C handed on when `cohesion` is not applied, N (default: the material's). Table 6.1
    /// prints 5.0e9 as the critical cohesion.
    #[serde(default)]
    pub cohesion_otherwise: Option<f64>,
    /// The beta handed on when `beta` is not applied (default: the material's).
    #[serde(default)]
    pub beta_otherwise: Option<f64>,
}

/// A critical parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Parameter {
    /// beta (2.4.4).
    Beta,
    /// C (2.4.5).
    Cohesion,
}

fn both() -> Vec<Parameter> {
    vec![Parameter::Beta, Parameter::Cohesion]
}

fn one() -> f64 {
    1.0
}
fn floor() -> f64 {
    1e3
}

impl CheckParams for CriticalParams {
    fn check(&self) -> Result<(), ParamError> {
        positive("ramp_time", self.ramp_time)?;
        positive("cohesion_floor", self.cohesion_floor)?;
        positive("margin", self.margin)?;
        if let Some(c) = self.cohesion_otherwise {
            positive("cohesion_otherwise", c)?;
        }
        if let Some(b) = self.beta_otherwise
            && !(b.is_finite() && b > 1.0)
        {
            return Err(ParamError::new(
                "beta_otherwise",
                format!("{b} must be > 1"),
            ));
        }
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
        Ok(())
    }
}

/// The `critical` kind.
pub const KIND: StageKind = StageKind {
    name: "critical",
    version: 1,
    uses_seed: false,
    reads: super::scene::MODEL_TABLES,
    writes: super::scene::state_tables_and!("cracks", "summary"),
    fields: &[
        "dt",
        "integrator",
        "energy_ledger",
        "ramp_time",
        "cohesion_floor",
        "margin",
        "division",
        "apply",
        "cohesion_otherwise",
        "beta_otherwise",
    ],
    parse: parse_params::<CriticalParams>,
    run,
};

/// Which parameter a ramp lowers.
#[derive(Clone, Copy, PartialEq)]
enum Lowered {
    Beta,
    Cohesion,
}

/// Lowers one parameter from the model at rest until the first crack; returns the value one
/// ramp step before it (the lowest at which nothing cracked: a model handed on with it does
/// not crack by itself), the first crack records and the ramp's relative energy balance error.
fn ramp(
    input: &StageInput,
    p: &CriticalParams,
    lowered: Lowered,
    offset: u64,
) -> Result<(f64, Vec<BreakEvent>, f64), StageError> {
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "critical")?;
    let division = p.division as usize;
    let base =
        *scene.sim.materials().get(division).ok_or_else(|| {
            StageError::new(format!("critical: division {division} does not exist"))
        })?;
    let steps = (p.ramp_time / config.dt).ceil() as u64;
    let value_at = |k: u64| {
        let f = k as f64 / steps as f64;
        match lowered {
            Lowered::Beta => base.critical_strain - (base.critical_strain - 1.0) * f,
            Lowered::Cohesion => base.cohesion * (p.cohesion_floor / base.cohesion).powf(f),
        }
    };
    for k in 0..=steps {
        let value = value_at(k);
        let mut m = base;
        match lowered {
            Lowered::Beta => m.critical_strain = value,
            Lowered::Cohesion => m.cohesion = value,
        }
        scene
            .sim
            .set_material(division, m)
            .map_err(|e| StageError::new(format!("critical: {e}")))?;
        let breaks = scene.step()?;
        if k % 512 == 0 {
            (input.progress)(offset + k, 2 * steps);
        }
        if breaks > 0 {
            // the critical value: the last one at which nothing had cracked
            let balance = scene
                .sim
                .energy()
                .map_or(0.0, |l| l.relative_balance_error());
            return Ok((
                value_at(k.saturating_sub(1)),
                scene.sim.take_break_events(),
                balance,
            ));
        }
    }
    Err(StageError::new(format!(
        "critical: no pore spring cracked while {} fell to {:.6e}; the model carries no load \
         that a lower value would release",
        if lowered == Lowered::Beta {
            "beta"
        } else {
            "C"
        },
        value_at(steps)
    )))
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: CriticalParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "critical")?;
    let demand = fracture_demand(&scene.sim);
    let steps = (p.ramp_time / config.dt).ceil() as u64;
    let lowered = |which: Parameter, offset| -> Result<(f64, Vec<BreakEvent>, f64), StageError> {
        if p.apply.contains(&which) {
            let l = if which == Parameter::Beta {
                Lowered::Beta
            } else {
                Lowered::Cohesion
            };
            ramp(input, &p, l, offset)
        } else {
            Ok((f64::NAN, Vec::new(), 0.0))
        }
    };
    let (beta_cr, beta_first, beta_balance) = lowered(Parameter::Beta, 0)?;
    let (cohesion_cr, cohesion_first, cohesion_balance) = lowered(Parameter::Cohesion, steps)?;
    let division = p.division as usize;
    let mut m = scene.sim.materials()[division];
    m.critical_strain = if p.apply.contains(&Parameter::Beta) {
        1.0 + p.margin * (beta_cr - 1.0)
    } else {
        p.beta_otherwise.unwrap_or(m.critical_strain)
    };
    m.cohesion = if p.apply.contains(&Parameter::Cohesion) {
        p.margin * cohesion_cr
    } else {
        p.cohesion_otherwise.unwrap_or(m.cohesion)
    };
    scene
        .sim
        .set_material(division, m)
        .map_err(|e| StageError::new(format!("critical: {e}")))?;
    let none = BreakEvent {
        time: f64::NAN,
        step: 0,
        pore_spring: u32::MAX,
        i: 0,
        j: 0,
        x: f64::NAN,
        z: f64::NAN,
        cause: crate::kernel::BreakCause::Incited,
        normal_force: f64::NAN,
        shear_force: f64::NAN,
    };
    let first = |events: &[BreakEvent]| events.first().copied().unwrap_or(none);
    let (b, c) = (first(&beta_first), first(&cohesion_first));
    let cause = |e: &BreakEvent| {
        if e.pore_spring == u32::MAX {
            "not lowered"
        } else {
            e.cause.as_str()
        }
        .to_string()
    };
    let summary = summary(&[
        ("beta_cr", Figure::Number(beta_cr)),
        ("cohesion_cr_n", Figure::Number(cohesion_cr)),
        ("beta_demand_at_rest", Figure::Number(demand.beta)),
        ("cohesion_demand_at_rest_n", Figure::Number(demand.cohesion)),
        ("beta_first_crack_x_m", Figure::Number(b.x)),
        ("beta_first_crack_z_m", Figure::Number(b.z)),
        ("beta_first_crack_cause", Figure::Text(cause(&b))),
        ("cohesion_first_crack_x_m", Figure::Number(c.x)),
        ("cohesion_first_crack_z_m", Figure::Number(c.z)),
        ("cohesion_first_crack_cause", Figure::Text(cause(&c))),
        ("margin", Figure::Number(p.margin)),
        ("beta_handed_on", Figure::Number(m.critical_strain)),
        ("cohesion_handed_on_n", Figure::Number(m.cohesion)),
        (
            "method",
            Figure::Text("ramp over time from the state at rest".into()),
        ),
        (
            "energy_balance_error_relative",
            Figure::Number(beta_balance.abs().max(cohesion_balance.abs())),
        ),
    ]);
    let mut events = beta_first;
    events.extend(cohesion_first);
    let mut tables = scene.tables();
    tables.push(cracks_table(&events));
    tables.push(summary);
    Ok(StageOutput {
        documents: Vec::new(),
        tables,
        key_figure: format!(
            "beta_cr {beta_cr:.5} (demand {:.5}), C_cr {cohesion_cr:.4e} N (demand {:.4e}); \
             handed on beta {:.5}, C {:.3e} N",
            demand.beta, demand.cohesion, m.critical_strain, m.cohesion
        ),
    })
}

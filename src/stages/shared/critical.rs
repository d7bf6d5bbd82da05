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

use super::demand::{Demand, fracture_demand};
use super::scene::{Scene, Tally};
use crate::kernel::{BreakEvent, Material};
use crate::stages::params::{Integration, StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, dynamic_base};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::cracks_table;
use crate::tables::summary::Figures;

/// Parameters of a `critical` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalParams {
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
    /// How the critical values are found: `ramp` (default: lowered over time until the first
    /// crack, as the paper does), `static` (the demand of the model at rest, read off at once:
    /// its largest R/L and its largest shear excess over friction) or `both` (the ramp's values
    /// are handed on; the summary shows the two side by side).
    #[serde(default)]
    pub method: Method,
}

/// How a `critical` stage finds its values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Lowered over time until the first crack (5.2, 6.2).
    #[default]
    Ramp,
    /// The static demand of the model at rest. With `margin: 1` this is exactly at the edge:
    /// the break tests are R >= beta*L and |f_ps| >= C + mu*f_pn, so the most loaded pore
    /// spring cracks at the first step; a margin above 1 keeps the model intact.
    Static,
    /// Both; the ramp's values are handed on.
    Both,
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

impl StageParams for CriticalParams {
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
        Ok(())
    }
}

/// The `critical` kind.
pub const KIND: StageKind = StageKind {
    name: "critical",
    version: 1,
    uses_seed: false,
    names_upstream: false,
    reads: super::scene::MODEL_TABLES,
    writes: super::scene::state_tables_and!("cracks", "summary"),
    figures: &["crack_map"],
    fields: &[
        "ramp_time",
        "cohesion_floor",
        "margin",
        "division",
        "apply",
        "cohesion_otherwise",
        "beta_otherwise",
        "method",
    ],
    dynamic: true,
    parse: parse_dynamic::<CriticalParams>,
    plan,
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
    integration: &Integration,
    p: &CriticalParams,
    lowered: Lowered,
    offset: u64,
    tally: &mut Tally,
) -> Result<(f64, Vec<BreakEvent>, f64), StageError> {
    let mut scene = Scene::load(input, integration, "critical")?;
    let result = ramp_scene(&mut scene, input, integration, p, lowered, offset);
    tally.add(&scene);
    result
}

/// [`ramp`] on its scene.
fn ramp_scene(
    scene: &mut Scene,
    input: &StageInput,
    integration: &Integration,
    p: &CriticalParams,
    lowered: Lowered,
    offset: u64,
) -> Result<(f64, Vec<BreakEvent>, f64), StageError> {
    let division = p.division as usize;
    let base =
        *scene.sim.materials().get(division).ok_or_else(|| {
            StageError::new(format!("critical: division {division} does not exist"))
        })?;
    let steps = (p.ramp_time / integration.dt()).ceil() as u64;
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
            let phase = match lowered {
                Lowered::Beta => "lowering beta",
                Lowered::Cohesion => "lowering C",
            };
            let dt = integration.dt();
            let tick = Tick::units(offset + k, 2 * steps);
            (input.progress)(tick.at(phase, k as f64 * dt, steps as f64 * dt));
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

/// At most one ramp of `ramp_time` per parameter lowered.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<CriticalParams>()?;
    let (_, mut work) = dynamic_base(input, integration)?;
    if p.method != Method::Static {
        for _ in &p.apply {
            work.phase("ramp_time", "ramp_time", p.ramp_time, integration.dt());
        }
    }
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<CriticalParams>()?;
    let mut scene = Scene::load(input, integration, "critical")?;
    let demand = fracture_demand(&scene.sim);
    let steps = (p.ramp_time / integration.dt()).ceil() as u64;
    let mut tally = Tally::default();
    let mut lowered =
        |which: Parameter, offset| -> Result<(f64, Vec<BreakEvent>, f64), StageError> {
            if p.apply.contains(&which) && p.method != Method::Static {
                let l = if which == Parameter::Beta {
                    Lowered::Beta
                } else {
                    Lowered::Cohesion
                };
                ramp(input, integration, p, l, offset, &mut tally)
            } else {
                Ok((f64::NAN, Vec::new(), 0.0))
            }
        };
    let (beta_cr, beta_first, beta_balance) = lowered(Parameter::Beta, 0)?;
    let (cohesion_cr, cohesion_first, cohesion_balance) = lowered(Parameter::Cohesion, steps)?;
    let division = p.division as usize;
    let mut m = scene.sim.materials()[division];
    let (beta_from, cohesion_from) = if p.method == Method::Static {
        (demand.largest_stretch, demand.shear_demand)
    } else {
        (beta_cr, cohesion_cr)
    };
    m.critical_strain = if p.apply.contains(&Parameter::Beta) {
        1.0 + p.margin * (beta_from - 1.0)
    } else {
        p.beta_otherwise.unwrap_or(m.critical_strain)
    };
    m.cohesion = if p.apply.contains(&Parameter::Cohesion) {
        p.margin * cohesion_from
    } else {
        p.cohesion_otherwise.unwrap_or(m.cohesion)
    };
    scene
        .sim
        .set_material(division, m)
        .map_err(|e| StageError::new(format!("critical: {e}")))?;
    let mut f = Figures::new();
    let found = Found {
        beta_cr,
        cohesion_cr,
        balance: beta_balance.abs().max(cohesion_balance.abs()),
        beta_first: beta_first.first().copied(),
        cohesion_first: cohesion_first.first().copied(),
    };
    critical_figures(&mut f, p, &found, &demand, &m);
    scene.effect_figures_with(&mut f, tally);
    let mut events = beta_first;
    events.extend(cohesion_first);
    let mut tables = scene.tables();
    tables.push(cracks_table(&events));
    Ok(StageOutput::new(tables, f))
}

/// What the two ramps found.
struct Found {
    beta_cr: f64,
    cohesion_cr: f64,
    /// The larger |relative energy balance error| of the two ramps.
    balance: f64,
    beta_first: Option<BreakEvent>,
    cohesion_first: Option<BreakEvent>,
}

/// The critical values, the demand they must meet, where the ramps' first cracks were and
/// what is handed on.
fn critical_figures(
    f: &mut Figures,
    p: &CriticalParams,
    found: &Found,
    demand: &Demand,
    m: &Material,
) {
    f.number(
        "beta_cr",
        found.beta_cr,
        "1",
        "critical beta: the lowest beta of the ramp at which nothing had cracked (5.2, 6.2)",
    )
    .key("beta_cr {}")
    .digits(6);
    f.number(
        "cohesion_cr_n",
        found.cohesion_cr,
        "N",
        "critical C: the lowest C of the ramp at which nothing had cracked (5.2, 6.2)",
    )
    .key("C_cr {}");
    f.number(
        "beta_demand_at_rest",
        demand.largest_stretch,
        "1",
        "the largest R/L of an intact pore spring at rest: what beta_cr must meet",
    );
    f.number(
        "cohesion_demand_at_rest_n",
        demand.shear_demand,
        "N",
        "the largest shear excess over friction at rest: what C_cr must meet",
    );
    first_crack_figures(f, "beta", found.beta_first.as_ref());
    first_crack_figures(f, "cohesion", found.cohesion_first.as_ref());
    f.number(
        "margin",
        p.margin,
        "1",
        "the factor on beta_cr - 1 and C_cr handed on",
    );
    f.number(
        "beta_handed_on",
        m.critical_strain,
        "1",
        "beta of the model handed on",
    )
    .key("handed on beta {}")
    .digits(6);
    f.number(
        "cohesion_handed_on_n",
        m.cohesion,
        "N",
        "C of the model handed on",
    )
    .key("C {}");
    f.text(
        "method",
        match p.method {
            Method::Ramp => "ramp over time from the state at rest",
            Method::Static => "static demand of the state at rest",
            Method::Both => "ramp over time from the state at rest, beside the static demand",
        },
        "how the critical values were found (the demand at rest is reported either way)",
    );
    if p.method == Method::Both {
        f.number(
            "beta_ramp_over_static",
            (found.beta_cr - 1.0) / (demand.largest_stretch - 1.0),
            "1",
            "(beta_cr - 1) of the ramp over (largest R/L - 1) at rest: 1 when the ramp meets the static demand",
        );
        f.number(
            "cohesion_ramp_over_static",
            found.cohesion_cr / demand.shear_demand,
            "1",
            "C_cr of the ramp over the largest shear excess at rest",
        );
    }
    f.number(
        "energy_balance_error_relative",
        found.balance,
        "1",
        "the larger |relative energy balance error| of the two ramps at their first crack",
    );
}

/// Where and why the first crack of a ramp broke (null and `not lowered` without a ramp).
fn first_crack_figures(f: &mut Figures, ramp: &str, first: Option<&BreakEvent>) {
    let (x, z) = (first.map(|e| e.x), first.map(|e| e.z));
    let cause = first.map_or("not lowered", |e| e.cause.as_str());
    f.maybe(
        &format!("{ramp}_first_crack_x_m"),
        x,
        "m",
        "x of the first crack of the ramp",
    );
    f.maybe(
        &format!("{ramp}_first_crack_z_m"),
        z,
        "m",
        "z of the first crack of the ramp",
    );
    f.text(
        &format!("{ramp}_first_crack_cause"),
        cause,
        "why the first crack of the ramp broke: tension or shear",
    );
}

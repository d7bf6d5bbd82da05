//! `second-crack`: triggering by a second crack approaching an existing one (paper 7.3.1).
//!
//! A first crack is created at `first` by weakening its pore springs (C and mu to zero, "by
//! reducing the shear strength parameters mu and C_EDEM"), the model runs `settle_time` and is
//! damped to rest: the state every trial starts from ("every time the second crack is created
//! in a trial, the model employed is the same"). Each trial then weakens a second site
//! `offset` element spacings to the left of the first and runs until quiet. A trial propagates
//! when the cracked zone grows past both sites by at least `spread` element spacings. The
//! threshold is the largest offset that propagates (the paper: 9 of 100, 10, 9).

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use super::incite::{Method, RunLimits, Site, run_cracking};
use super::scene::{RestParams, Scene, damp_to_rest, rest_decay_table, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::kernel::{BreakCause, BreakEvent};
use crate::pipeline::event_tables::cracks_table;
use crate::pipeline::tables::{Figure, Table, summary};

/// Parameters of a `second-crack` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SecondCrackParams {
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
    /// The first crack (the paper: bottom centre); its method is `weaken`.
    pub first: Site,
    /// How long the first crack is left to form before damping, s.
    pub settle_time: f64,
    /// How the model is brought to rest after the first crack.
    #[serde(default)]
    pub rest: RestParams,
    /// Distances of the second crack to the left of the first, in element spacings, in the
    /// order tried (the paper: 100, 10, 9).
    pub offsets: Vec<u32>,
    /// When each trial stops.
    pub limits: RunLimits,
    /// Spacings past both sites the cracked zone must grow for a trial to count as
    /// propagating (default 10).
    #[serde(default = "spread")]
    pub spread: f64,
}

fn spread() -> f64 {
    10.0
}

impl CheckParams for SecondCrackParams {
    fn check(&self) -> Result<(), ParamError> {
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
        self.first.check("first")?;
        positive("settle_time", self.settle_time)?;
        self.rest.check("rest")?;
        if self.offsets.is_empty() {
            return Err(ParamError::new("offsets", "name at least one offset"));
        }
        self.limits.check("limits")?;
        positive("spread", self.spread)
    }
}

/// The `second-crack` kind.
pub const KIND: StageKind = StageKind {
    name: "second-crack",
    version: 1,
    uses_seed: false,
    reads: super::scene::MODEL_TABLES,
    writes: &["trials", "cracks", "rest_decay", "summary"],
    fields: &[
        "dt",
        "integrator",
        "energy_ledger",
        "first",
        "settle_time",
        "rest",
        "offsets",
        "limits",
        "spread",
    ],
    parse: parse_params::<SecondCrackParams>,
    run,
};

/// One trial's outcome.
struct Trial {
    offset: u32,
    cracks: Vec<BreakEvent>,
    left: f64,
    right: f64,
    propagated: bool,
    start_delay: f64,
}

/// Weakens `site` and returns its springs (no crack records: they crack by the criterion).
fn weaken(scene: &mut Scene, site: &Site) -> Vec<usize> {
    let site = Site {
        method: Method::Weaken,
        ..site.clone()
    };
    site.incite(scene).0
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: SecondCrackParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "second-crack")?;
    let spacing = scene.spacing();
    // the first crack, left to form, then damped to rest
    weaken(&mut scene, &p.first);
    let settle = RunLimits {
        duration: p.settle_time,
        quiet_time: p.settle_time,
    };
    let below_first = scene
        .nearest_in_group("bottom", p.first.x)
        .ok_or_else(|| StageError::new("second-crack: the model has no bottom group"))?;
    let first_log = run_cracking(
        &mut scene,
        &settle,
        &["below_first"],
        &[vec![below_first]],
        &|_, _| {},
    )?;
    let decay = damp_to_rest(&mut scene, &p.rest, &[vec![below_first]], &|_, _| {})?;
    let first_cracks = first_log.cracks.len() + decay.cracks.len();
    // "this does not lead to the propagation of a rupture": a first crack that spreads by
    // itself leaves nothing for the trials to show
    let first_alone_spreads = first_cracks as f64 > p.spread;
    let base = scene.clone();
    let mut trials = Vec::new();
    for (n, &offset) in p.offsets.iter().enumerate() {
        (input.progress)(n as u64, p.offsets.len() as u64);
        let mut trial = base.clone();
        let second = Site {
            x: p.first.x - offset as f64 * spacing,
            ..p.first.clone()
        };
        weaken(&mut trial, &second);
        let t0 = trial.sim.time;
        let log = run_cracking(&mut trial, &p.limits, &[], &[], &|_, _| {})?;
        let xs: Vec<f64> = log.cracks.iter().map(|c| c.x).collect();
        let left = xs.iter().copied().fold(second.x, f64::min);
        let right = xs.iter().copied().fold(p.first.x, f64::max);
        let reach = p.spread * spacing;
        let propagated = second.x - left >= reach || right - p.first.x >= reach;
        // the first crack beyond the two sites marks the start of propagation
        let start_delay = log
            .cracks
            .iter()
            .find(|c| c.x < second.x - 1.5 * spacing || c.x > p.first.x + 1.5 * spacing)
            .map(|c| c.time - t0)
            .unwrap_or(f64::NAN);
        trials.push(Trial {
            offset,
            cracks: log.cracks,
            left,
            right,
            propagated,
            start_delay,
        });
    }
    let threshold = trials
        .iter()
        .filter(|t| t.propagated && !first_alone_spreads)
        .map(|t| t.offset)
        .max();
    let no_far = trials
        .iter()
        .filter(|t| threshold.is_some_and(|th| t.offset > th))
        .all(|t| !t.propagated);
    let shown = trials
        .iter()
        .filter(|t| Some(t.offset) == threshold)
        .chain(trials.iter())
        .next()
        .expect("at least one trial");
    let by = |c: BreakCause| shown.cracks.iter().filter(|e| e.cause == c).count() as i64;
    let fx = &decay.reactions;
    let summary = summary(
        &scene.with_numerics([
            (
                "first_crack_pore_springs_cracked",
                Figure::Count(first_cracks as i64),
            ),
            (
                "first_crack_alone_propagated",
                Figure::Text(if first_alone_spreads { "yes" } else { "no" }.into()),
            ),
            (
                "threshold_offset_elements",
                Figure::Count(threshold.map(i64::from).unwrap_or(-1)),
            ),
            (
                "farther_offsets_do_not_propagate",
                Figure::Text(if no_far { "yes" } else { "no" }.into()),
            ),
            ("shown_trial_offset", Figure::Count(shown.offset as i64)),
            (
                "shown_trial_cracks",
                Figure::Count(shown.cracks.len() as i64),
            ),
            (
                "shown_trial_tension_cracks",
                Figure::Count(by(BreakCause::Tension)),
            ),
            (
                "shown_trial_shear_cracks",
                Figure::Count(by(BreakCause::Shear)),
            ),
            (
                "shown_trial_bilateral",
                Figure::Text(
                    if shown.propagated
                        && shown.left < p.first.x - (shown.offset as f64 + p.spread) * spacing
                        && shown.right > p.first.x + p.spread * spacing
                    {
                        "yes"
                    } else {
                        "no"
                    }
                    .into(),
                ),
            ),
            ("rest_time_s", Figure::Number(decay.rest_time)),
            (
                "fx_below_first_crack_at_rest_n",
                Figure::Number(fx.last().map(|r| r[0].0).unwrap_or(f64::NAN)),
            ),
        ]),
    );
    Ok(StageOutput {
        documents: Vec::new(),
        key_figure: match threshold {
            _ if first_alone_spreads => format!(
                "the first crack alone spread ({first_cracks} pore springs): the model is too close to critical for this experiment"
            ),
            Some(t) => format!("propagates from {t} elements; tried {:?}", p.offsets),
            None => format!("no offset of {:?} propagates", p.offsets),
        },
        tables: vec![
            trials_table(&trials),
            cracks_table(&shown.cracks),
            rest_decay_table(&decay, &["below_first"]),
            summary,
        ],
    })
}

/// The `trials` table: offset (elements), propagated, cracks, left and right extent of the
/// cracked zone (m), and the delay from the second crack to the first crack beyond the sites (s).
fn trials_table(trials: &[Trial]) -> Table {
    let schema = Schema::new(vec![
        Field::new("offset_elements", DataType::Int64, false),
        Field::new("propagated", DataType::Boolean, false),
        Field::new("cracks", DataType::Int64, false),
        Field::new("left_m", DataType::Float64, false),
        Field::new("right_m", DataType::Float64, false),
        Field::new("start_delay_s", DataType::Float64, false),
    ]);
    let columns: Vec<ArrayRef> = vec![
        Arc::new(Int64Array::from_iter_values(
            trials.iter().map(|t| t.offset as i64),
        )),
        Arc::new(BooleanArray::from(
            trials.iter().map(|t| t.propagated).collect::<Vec<_>>(),
        )),
        Arc::new(Int64Array::from_iter_values(
            trials.iter().map(|t| t.cracks.len() as i64),
        )),
        Arc::new(Float64Array::from_iter_values(
            trials.iter().map(|t| t.left),
        )),
        Arc::new(Float64Array::from_iter_values(
            trials.iter().map(|t| t.right),
        )),
        Arc::new(Float64Array::from_iter_values(
            trials.iter().map(|t| t.start_delay),
        )),
    ];
    Table::new(
        "trials",
        RecordBatch::try_new(Arc::new(schema), columns).expect("schema"),
    )
}

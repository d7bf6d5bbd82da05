//! `second-crack`: triggering by a second crack approaching an existing one (paper 7.3.1).
//!
//! A first crack is created at `first` by weakening its pore springs (C and mu to zero, "by
//! reducing the shear strength parameters mu and C_EDEM"), the model runs `settle_time` and is
//! damped to rest: the state every trial starts from ("every time the second crack is created
//! in a trial, the model employed is the same"). Each trial then weakens a second site
//! `offset` element spacings to the left of the first and runs until quiet. A trial propagates
//! when the cracked zone grows past both sites by at least `spread` element spacings. The
//! threshold is the largest offset that propagates (the paper: 9 of 100, 10, 9).

use serde::{Deserialize, Serialize};

use super::incite::{Method, RunLimits, Site, run_cracking};
use crate::kernel::{BreakCause, BreakEvent};
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, dynamic_base};
use crate::stages::shared::rest::{RestParams, damp_to_rest};
use crate::stages::shared::scene::Scene;
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::cracks_table;
use crate::tables::series::{TrialRow, trials_table};
use crate::tables::summary::Figures;

/// Parameters of a `second-crack` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SecondCrackParams {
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

impl StageParams for SecondCrackParams {
    fn check(&self) -> Result<(), ParamError> {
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
    names_upstream: false,
    reads: crate::stages::shared::scene::MODEL_TABLES,
    writes: &["trials", "cracks", "rest_decay", "summary"],
    figures: &["trials", "crack_map", "rest_decay"],
    fields: &[
        "first",
        "settle_time",
        "rest",
        "offsets",
        "limits",
        "spread",
    ],
    dynamic: true,
    parse: parse_dynamic::<SecondCrackParams>,
    plan,
    run,
};

/// One trial's outcome.
struct Trial {
    offset: u32,
    cracks: Vec<BreakEvent>,
    left: f64,
    right: f64,
    propagated: bool,
    start_delay: Option<f64>,
}

/// Weakens `site` and returns its springs (no crack records: they crack by the criterion).
fn weaken(scene: &mut Scene, site: &Site) -> Vec<usize> {
    let site = Site {
        method: Method::Weaken,
        ..site.clone()
    };
    site.incite(scene).0
}

/// The first crack checked against the model; the settling, the rest and one trial of at
/// most `limits.duration` per offset.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<SecondCrackParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    model.has_group("needs", "bottom")?;
    p.first.plan("first", model)?;
    let dt = integration.dt();
    for (k, &offset) in p.offsets.iter().enumerate() {
        model.within_x(
            &format!("offsets[{k}]"),
            p.first.x + offset as f64 * model.spacing,
            0.0,
        )?;
    }
    let mut trials = crate::stages::plan::Work::default();
    trials.phase("limits.duration", "limits.duration", p.limits.duration, dt);
    work.phase("settle_time", "settle_time", p.settle_time, dt);
    work.phase("rest.max_time", "rest.max_time", p.rest.max_time, dt);
    let work = work.then(trials.repeated(p.offsets.len(), "offsets"));
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<SecondCrackParams>()?;
    let mut scene = Scene::load(input, integration, "second-crack")?;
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
        &|_| {},
    )?;
    let decay = damp_to_rest(&mut scene, &p.rest, &[vec![below_first]], &|_| {})?;
    let first_cracks = first_log.cracks.len() + decay.cracks.len();
    // "this does not lead to the propagation of a rupture": a first crack that spreads by
    // itself leaves nothing for the trials to show
    let first_alone_spreads = first_cracks as f64 > p.spread;
    let base = scene.clone();
    let mut trials = Vec::new();
    for (n, &offset) in p.offsets.iter().enumerate() {
        (input.progress)(Tick::units(n as u64, p.offsets.len() as u64).doing("trying offsets"));
        trials.push(trial(&base, p, offset, spacing)?);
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
    let mut f = Figures::new();
    let outcome = Outcome {
        first_cracks,
        first_alone_spreads,
        threshold,
        no_far,
    };
    trial_figures(&mut f, p, &outcome, shown, spacing);
    f.number(
        "rest_time_s",
        decay.rest_time,
        "s",
        "damping time until the first crack's model was at rest",
    );
    f.number(
        "fx_below_first_crack_at_rest_n",
        decay.reactions.last().map(|r| r[0].0).unwrap_or(f64::NAN),
        "N",
        "FX of the support element below the first crack at rest",
    );
    scene.numerics(&mut f);
    let rows: Vec<TrialRow> = trials
        .iter()
        .map(|t| TrialRow {
            offset: t.offset as i64,
            propagated: t.propagated,
            cracks: t.cracks.len() as i64,
            left: t.left,
            right: t.right,
            start_delay: t.start_delay,
        })
        .collect();
    Ok(StageOutput::new(
        vec![
            trials_table(&rows),
            cracks_table(&shown.cracks),
            decay.table(&["below_first"]),
        ],
        f,
    ))
}

/// What the trials found, before any figure.
struct Outcome {
    first_cracks: usize,
    first_alone_spreads: bool,
    threshold: Option<u32>,
    no_far: bool,
}

/// The threshold and the trial whose cracks are written.
fn trial_figures(f: &mut Figures, p: &SecondCrackParams, o: &Outcome, shown: &Trial, spacing: f64) {
    let (first_cracks, first_alone_spreads, threshold, no_far) =
        (o.first_cracks, o.first_alone_spreads, o.threshold, o.no_far);
    let by = |c: BreakCause| shown.cracks.iter().filter(|e| e.cause == c).count();
    f.count(
        "first_crack_pore_springs_cracked",
        first_cracks,
        "pore springs that cracked while the first crack formed and the model came to rest",
    );
    f.yes_no(
        "first_crack_alone_propagated",
        first_alone_spreads,
        "whether the first crack spread by itself (then the experiment shows nothing)",
    )
    .key("first crack alone spread: {}");
    f.count_i64(
        "threshold_offset_elements",
        threshold.map(i64::from).unwrap_or(-1),
        "the largest offset from which a rupture propagated (-1: none did), in element spacings",
    )
    .unit("elements")
    .key("propagates from {}");
    f.yes_no(
        "farther_offsets_do_not_propagate",
        no_far,
        "whether every offset beyond the threshold failed to propagate",
    );
    f.count(
        "shown_trial_offset",
        shown.offset as usize,
        "the offset of the trial whose cracks are written",
    );
    f.count("shown_trial_cracks", shown.cracks.len(), "its cracks");
    f.count(
        "shown_trial_tension_cracks",
        by(BreakCause::Tension),
        "its tension cracks",
    );
    f.count(
        "shown_trial_shear_cracks",
        by(BreakCause::Shear),
        "its shear cracks",
    );
    let bilateral = shown.propagated
        && shown.left < p.first.x - (shown.offset as f64 + p.spread) * spacing
        && shown.right > p.first.x + p.spread * spacing;
    f.yes_no(
        "shown_trial_bilateral",
        bilateral,
        "whether its cracked zone grew both ways past the two sites",
    );
}

/// One trial: from `base`, a second crack `offset` spacings to the left of the first, run
/// until quiet.
fn trial(
    base: &Scene,
    p: &SecondCrackParams,
    offset: u32,
    spacing: f64,
) -> Result<Trial, StageError> {
    let mut trial = base.clone();
    let second = Site {
        x: p.first.x - offset as f64 * spacing,
        ..p.first.clone()
    };
    weaken(&mut trial, &second);
    let t0 = trial.sim.time;
    let log = run_cracking(&mut trial, &p.limits, &[], &[], &|_| {})?;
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
        .map(|c| c.time - t0);
    Ok(Trial {
        offset,
        cracks: log.cracks,
        left,
        right,
        propagated,
        start_delay,
    })
}

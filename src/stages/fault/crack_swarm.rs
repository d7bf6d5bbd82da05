//! `crack-swarm`: triggering a rupture by creating several isolated cracks (paper 7.3.2).
//!
//! Pairs of cracks are created one pair at a time (each site weakened: C and mu to zero), each
//! pair left to form for `settle_time` and the model damped to rest before the next ("every
//! time allowing the model to come practically to an at-rest condition"). Then the rupture is
//! triggered by setting the cohesion to zero, friction kept, at two `trigger` sites, and the
//! model runs until quiet. The summary says whether any pair alone started a rupture, how far
//! the cracked zone grew to each side (bilateral propagation), the delay before it started, and
//! for each watched bottom support element its reaction FX at the trigger, its peak before the
//! cracked zone reached it and its final value (the rise and the stress drop of Figure 7.3.14).

use serde::{Deserialize, Serialize};

use super::incite::{Method, RunLimits, RunLog, Site, run_cracking};
use crate::kernel::StrengthScale;
use crate::stages::params::{StageParams, parse_dynamic, positive};
use crate::stages::plan::{Plan, PlanInput, dynamic_base};
use crate::stages::shared::rest::{RestParams, damp_to_rest};
use crate::stages::shared::scene::{Scene, crack_figures};
use crate::stages::{ParamError, StageError, StageInput, StageKind, StageOutput, Tick};
use crate::tables::events::cracks_table;
use crate::tables::summary::Figures;

/// Parameters of a `crack-swarm` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CrackSwarmParams {
    /// Height of every site, m.
    pub z: f64,
    /// The x of the two cracks of each pair, m, in the order created.
    pub pairs: Vec<[f64; 2]>,
    /// How long each pair is left to form before damping, s.
    pub settle_time: f64,
    /// How the model is brought to rest after each pair.
    #[serde(default)]
    pub rest: RestParams,
    /// The x of the two sites whose cohesion is set to zero to trigger the rupture, m.
    pub trigger: [f64; 2],
    /// The factor on mu at the trigger sites (default 1: "keeping the same friction
    /// coefficient"; 0 weakens them like the pairs).
    #[serde(default = "one")]
    pub trigger_friction: f64,
    /// When the triggered run stops.
    pub limits: RunLimits,
    /// The x of the bottom support elements whose reactions are logged, m.
    pub watch: Vec<f64>,
}

fn one() -> f64 {
    1.0
}

impl StageParams for CrackSwarmParams {
    fn check(&self) -> Result<(), ParamError> {
        if !self.z.is_finite() {
            return Err(ParamError::new("z", "must be finite"));
        }
        if self.pairs.iter().flatten().any(|x| !x.is_finite()) {
            return Err(ParamError::new("pairs", "every x must be finite"));
        }
        positive("settle_time", self.settle_time)?;
        if !(self.trigger_friction.is_finite() && self.trigger_friction >= 0.0) {
            return Err(ParamError::new(
                "trigger_friction",
                "must be finite and >= 0",
            ));
        }
        self.rest.check("rest")?;
        self.limits.check("limits")?;
        if self
            .trigger
            .iter()
            .chain(&self.watch)
            .any(|x| !x.is_finite())
        {
            return Err(ParamError::new("trigger", "every x must be finite"));
        }
        Ok(())
    }
}

/// The `crack-swarm` kind.
pub const KIND: StageKind = StageKind {
    name: "crack-swarm",
    version: 1,
    uses_seed: false,
    names_upstream: false,
    reads: crate::stages::shared::scene::MODEL_TABLES,
    writes: &["cracks", "forces", "summary"],
    figures: &["crack_map", "forces"],
    fields: &[
        "z",
        "pairs",
        "settle_time",
        "rest",
        "trigger",
        "trigger_friction",
        "limits",
        "watch",
    ],
    dynamic: true,
    parse: parse_dynamic::<CrackSwarmParams>,
    plan,
    run,
};

/// A weakened site of one pore spring at `x`.
fn site(p: &CrackSwarmParams, x: f64) -> Site {
    Site {
        x,
        z: p.z,
        count: 1,
        method: Method::Weaken,
    }
}

/// The isolated pairs, one at a time, each left to form and damped to rest; returns the
/// cracks of each.
fn create_pairs(
    scene: &mut Scene,
    p: &CrackSwarmParams,
    input: &StageInput,
) -> Result<Vec<usize>, StageError> {
    let settle = RunLimits {
        duration: p.settle_time,
        quiet_time: p.settle_time,
    };
    let mut pair_cracks = Vec::new();
    for (n, pair) in p.pairs.iter().enumerate() {
        (input.progress)(Tick::units(n as u64, p.pairs.len() as u64 + 1).doing("isolated pairs"));
        for &x in pair {
            site(p, x).incite(scene);
        }
        let log = run_cracking(scene, &settle, &[], &[], &|_| {})?;
        let decay = damp_to_rest(scene, &p.rest, &[], &|_| {})?;
        pair_cracks.push(log.cracks.len() + decay.cracks.len());
    }
    Ok(pair_cracks)
}

/// The trigger: C to zero at the trigger sites, friction kept (or scaled).
fn trigger(scene: &mut Scene, p: &CrackSwarmParams) {
    for &x in &p.trigger {
        for k in site(p, x).springs(scene) {
            let s = scene.sim.pore_springs.strength_of(k);
            scene.sim.pore_springs.set_strength(
                k,
                StrengthScale {
                    cohesion: 0.0,
                    friction: s.friction * p.trigger_friction,
                    ..s
                },
            );
        }
    }
}

/// The sites checked against the model; per pair the settling and at most `rest.max_time`,
/// then the trigger's run of at most `limits.duration`.
fn plan(input: &PlanInput) -> Result<Plan, ParamError> {
    let (integration, p) = input.dynamic::<CrackSwarmParams>()?;
    let (model, mut work) = dynamic_base(input, integration)?;
    model.within_z("z", p.z, 1.0)?;
    for (k, pair) in p.pairs.iter().enumerate() {
        for (n, &x) in pair.iter().enumerate() {
            model.within_x(&format!("pairs[{k}][{n}]"), x, 1.0)?;
        }
    }
    for (n, &x) in p.watch.iter().enumerate() {
        model.within_x(&format!("watch[{n}]"), x, 1.0)?;
    }
    for (n, &x) in p.trigger.iter().enumerate() {
        model.within_x(&format!("trigger[{n}]"), x, 1.0)?;
    }
    let dt = integration.dt();
    let mut pair = crate::stages::plan::Work::default();
    pair.phase("settle_time", "settle_time", p.settle_time, dt);
    pair.phase("rest.max_time", "rest.max_time", p.rest.max_time, dt);
    work.phase("limits.duration", "limits.duration", p.limits.duration, dt);
    let work = work.then(pair.repeated(p.pairs.len(), "pairs"));
    Ok(Plan { model: None, work })
}

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let (integration, p) = input.dynamic::<CrackSwarmParams>()?;
    let mut scene = Scene::load(input, integration, "crack-swarm")?;
    let spacing = scene.spacing();
    let pair_cracks = create_pairs(&mut scene, p, input)?;
    let isolated = pair_cracks.iter().all(|&c| c <= 4);
    trigger(&mut scene, p);
    let watched: Vec<u32> = p
        .watch
        .iter()
        .map(|&x| scene.nearest_in_group("bottom", x))
        .collect::<Option<_>>()
        .ok_or_else(|| StageError::new("crack-swarm: the model has no bottom group"))?;
    let names: Vec<String> = watched
        .iter()
        .map(|&m| format!("bottom_x{:04.0}", scene.sim.elements.x[m as usize]))
        .collect();
    let names_ref: Vec<&str> = names.iter().map(String::as_str).collect();
    let groups: Vec<Vec<u32>> = watched.iter().map(|&m| vec![m]).collect();
    let t0 = scene.sim.time;
    let pairs = p.pairs.len() as u64;
    let log = run_cracking(&mut scene, &p.limits, &names_ref, &groups, &|tick: Tick| {
        let t = tick.total.max(1);
        (input.progress)(tick.within(pairs * t, t, (pairs + 1) * t))
    })?;
    let mut f = Figures::new();
    f.count(
        "pairs",
        p.pairs.len(),
        "pairs of isolated cracks created before the trigger",
    )
    .key("{} pairs");
    f.text(
        "cracks_per_pair",
        format!("{pair_cracks:?}"),
        "pore springs that cracked as each pair formed and came to rest",
    );
    f.yes_no(
        "pairs_stayed_isolated",
        isolated,
        "whether every pair stayed isolated (at most 4 cracks each)",
    )
    .key("isolated: {}");
    spread_figures(&mut f, p, &log, t0, spacing);
    let (per_watched, rises_and_drops) = watched_figures(&scene, &log, &names, &watched, spacing);
    f.count(
        "watched_rise_then_drop",
        rises_and_drops,
        "watched support elements whose FX rose before the zone reached them, then dropped",
    );
    f.extend(per_watched);
    scene.numerics(&mut f);
    let mut tables = vec![cracks_table(&log.cracks), log.forces.to_table()];
    tables.extend(scene.frames_table());
    Ok(StageOutput::new(tables, f))
}

/// How the cracked zone spread after the trigger: its cracks, its extent both ways, whether
/// bilaterally, and the delay before it started.
fn spread_figures(f: &mut Figures, p: &CrackSwarmParams, log: &RunLog, t0: f64, spacing: f64) {
    let (lo, hi) = (
        p.trigger[0].min(p.trigger[1]),
        p.trigger[0].max(p.trigger[1]),
    );
    let left = log.cracks.iter().map(|c| c.x).fold(lo, f64::min);
    let right = log.cracks.iter().map(|c| c.x).fold(hi, f64::max);
    let beyond = |x: f64| x < lo - 1.5 * spacing || x > hi + 1.5 * spacing;
    let start_delay = log
        .cracks
        .iter()
        .find(|c| beyond(c.x))
        .map(|c| c.time - t0)
        .unwrap_or(f64::NAN);
    let bilateral = lo - left >= 10.0 * spacing && right - hi >= 10.0 * spacing;
    crack_figures(
        f,
        &log.cracks,
        "pore springs that cracked after the trigger",
    );
    f.number("left_extent_m", left, "m", "left end of the cracked zone")
        .key("from x = {}");
    f.number(
        "right_extent_m",
        right,
        "m",
        "right end of the cracked zone",
    )
    .key("to {}");
    f.yes_no(
        "bilateral",
        bilateral,
        "whether the zone grew at least ten spacings beyond both trigger sites",
    )
    .key("bilateral: {}");
    f.number(
        "start_delay_s",
        start_delay,
        "s",
        "from the trigger to the first crack beyond the trigger sites",
    );
}

/// Each watched support element: its FX at the trigger, its peak |FX| before the cracked zone
/// reached it and its final FX (the rise and the drop of Figure 7.3.14); and how many rose,
/// then dropped.
fn watched_figures(
    scene: &Scene,
    log: &RunLog,
    names: &[String],
    watched: &[u32],
    spacing: f64,
) -> (Figures, usize) {
    let mut rises_and_drops = 0;
    let mut f = Figures::new();
    for (g, name) in names.iter().enumerate() {
        let x = scene.sim.elements.x[watched[g] as usize];
        let arrival = log
            .cracks
            .iter()
            .find(|c| (c.x - x).abs() <= spacing)
            .map(|c| c.time);
        let series = &log.forces.fx[g];
        let times = &log.forces.time;
        let start = series.first().copied().unwrap_or(0.0);
        let before: Vec<f64> = series
            .iter()
            .zip(times)
            .filter(|(_, t)| arrival.is_none_or(|a| **t <= a))
            .map(|(f, _)| *f)
            .collect();
        let peak = before
            .iter()
            .copied()
            .fold(start, |a, b| if b.abs() > a.abs() { b } else { a });
        let last = series.last().copied().unwrap_or(0.0);
        if arrival.is_some() && peak.abs() > start.abs() && last.abs() < peak.abs() {
            rises_and_drops += 1;
        }
        f.number(
            &format!("{name}_fx_at_trigger_n"),
            start,
            "N",
            "FX of a watched support element at the trigger",
        );
        f.number(
            &format!("{name}_fx_peak_before_front_n"),
            peak,
            "N",
            "its largest |FX| before the cracked zone reached it",
        );
        f.number(
            &format!("{name}_fx_final_n"),
            last,
            "N",
            "its FX when the run stopped",
        );
    }
    (f, rises_and_drops)
}

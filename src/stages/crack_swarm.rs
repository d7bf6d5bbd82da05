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

use super::incite::{Method, RunLimits, Site, run_cracking};
use super::scene::{RestParams, Scene, damp_to_rest, scene_config};
use super::{
    CheckParams, ParamError, StageError, StageInput, StageKind, StageOutput, parse_params,
    positive, resolved,
};
use crate::kernel::{BreakCause, StrengthScale};
use crate::pipeline::event_tables::cracks_table;
use crate::pipeline::tables::{Figure, summary};

/// Parameters of a `crack-swarm` stage.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CrackSwarmParams {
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

impl CheckParams for CrackSwarmParams {
    fn check(&self) -> Result<(), ParamError> {
        if let Some(dt) = self.dt {
            positive("dt", dt)?;
        }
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
    reads: super::scene::MODEL_TABLES,
    writes: &["cracks", "forces", "summary"],
    fields: &[
        "dt",
        "integrator",
        "energy_ledger",
        "z",
        "pairs",
        "settle_time",
        "rest",
        "trigger",
        "trigger_friction",
        "limits",
        "watch",
    ],
    parse: parse_params::<CrackSwarmParams>,
    run,
};

fn run(input: &StageInput) -> Result<StageOutput, StageError> {
    let p: CrackSwarmParams = resolved(input)?;
    let config = scene_config(p.dt, p.integrator.as_deref(), p.energy_ledger)?;
    let mut scene = Scene::load(input, config, "crack-swarm")?;
    let spacing = scene.spacing();
    let site = |x: f64| Site {
        x,
        z: p.z,
        count: 1,
        method: Method::Weaken,
    };
    let settle = RunLimits {
        duration: p.settle_time,
        quiet_time: p.settle_time,
    };
    // the isolated pairs, each damped to rest
    let mut pair_cracks = Vec::new();
    for (n, pair) in p.pairs.iter().enumerate() {
        (input.progress)(n as u64, p.pairs.len() as u64 + 1);
        for &x in pair {
            site(x).incite(&mut scene);
        }
        let log = run_cracking(&mut scene, &settle, &[], &[], &|_, _| {})?;
        let decay = damp_to_rest(&mut scene, &p.rest, &[], &|_, _| {})?;
        pair_cracks.push(log.cracks.len() + decay.cracks.len());
    }
    let isolated = pair_cracks.iter().all(|&c| c <= 4);
    // the trigger: cohesion to zero, friction kept (or scaled)
    for &x in &p.trigger {
        for k in site(x).springs(&scene) {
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
    let log = run_cracking(&mut scene, &p.limits, &names_ref, &groups, &|d, t| {
        (input.progress)(p.pairs.len() as u64 * t + d, (p.pairs.len() as u64 + 1) * t)
    })?;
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
    let by = |c: BreakCause| log.cracks.iter().filter(|e| e.cause == c).count() as i64;
    // each watched element: FX at the trigger, peak |FX| before the zone reached it, final FX
    let mut rises_and_drops = 0;
    let mut figures: Vec<(String, Figure)> = Vec::new();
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
        figures.push((format!("{name}_fx_at_trigger_n"), Figure::Number(start)));
        figures.push((
            format!("{name}_fx_peak_before_front_n"),
            Figure::Number(peak),
        ));
        figures.push((format!("{name}_fx_final_n"), Figure::Number(last)));
    }
    let mut all: Vec<(String, Figure)> = vec![
        ("pairs".into(), Figure::Count(p.pairs.len() as i64)),
        (
            "cracks_per_pair".into(),
            Figure::Text(format!("{pair_cracks:?}")),
        ),
        (
            "pairs_stayed_isolated".into(),
            Figure::Text(if isolated { "yes" } else { "no" }.into()),
        ),
        ("cracks".into(), Figure::Count(log.cracks.len() as i64)),
        (
            "tension_cracks".into(),
            Figure::Count(by(BreakCause::Tension)),
        ),
        ("shear_cracks".into(), Figure::Count(by(BreakCause::Shear))),
        ("left_extent_m".into(), Figure::Number(left)),
        ("right_extent_m".into(), Figure::Number(right)),
        (
            "bilateral".into(),
            Figure::Text(if bilateral { "yes" } else { "no" }.into()),
        ),
        ("start_delay_s".into(), Figure::Number(start_delay)),
        (
            "watched_rise_then_drop".into(),
            Figure::Count(rises_and_drops as i64),
        ),
    ];
    all.extend(figures);
    all.extend(
        scene
            .numerics_figures()
            .into_iter()
            .map(|(n, f)| (n.to_string(), f)),
    );
    let refs: Vec<(&str, Figure)> = all.iter().map(|(n, f)| (n.as_str(), f.clone())).collect();
    Ok(StageOutput {
        documents: Vec::new(),
        key_figure: format!(
            "{} pairs ({}), then {} cracks from x = {left:.0} to {right:.0} m{}",
            p.pairs.len(),
            if isolated {
                "isolated"
            } else {
                "one propagated"
            },
            log.cracks.len(),
            if bilateral { ", bilateral" } else { "" }
        ),
        tables: vec![
            cracks_table(&log.cracks),
            log.forces.to_table(),
            summary(&refs),
        ],
    })
}

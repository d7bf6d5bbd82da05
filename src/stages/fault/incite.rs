//! Inciting cracks (paper 6.3.1: "instantaneously breaking a few pore springs"; 7.3.1: "by
//! reducing the shear strength parameters mu and C") and running a model while cracks
//! spread, logging every crack and the reactions of watched support elements.

use serde::{Deserialize, Serialize};

use crate::kernel::{BreakCause, BreakEvent, PoreState, StrengthScale};
use crate::stages::params::{count, positive};
use crate::stages::plan::ModelShape;
use crate::stages::shared::scene::Scene;
use crate::stages::{ParamError, ProgressFn, StageError, Tick};
use crate::tables::events::ForceSeries;

/// How the springs at a site are cracked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Cracked at once by the stage (cause `incited`).
    Break,
    /// Their C and mu set to zero, so they crack by the shear criterion as the model moves.
    Weaken,
}

/// Where and how cracks are incited.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Site {
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub z: f64,
    /// How many intact pore springs: those with at least one inner element whose midpoints
    /// are nearest to (x, z) (ties by index).
    pub count: usize,
    /// `break` (default) or `weaken`.
    #[serde(default = "break_")]
    pub method: Method,
}

fn break_() -> Method {
    Method::Break
}

impl Site {
    /// Checks the site against the model it will be applied to (named `prefix.field`): a
    /// place near the model, fewer pore springs than the model has.
    pub fn plan(&self, prefix: &str, model: &ModelShape) -> Result<(), ParamError> {
        model.within_x(&format!("{prefix}.x"), self.x, 1.0)?;
        model.within_z(&format!("{prefix}.z"), self.z, 1.0)?;
        model.has_pore_springs(&format!("{prefix}.count"), self.count)
    }

    /// Checks the fields (named `prefix.field`).
    pub fn check(&self, prefix: &str) -> Result<(), ParamError> {
        if !(self.x.is_finite() && self.z.is_finite()) {
            return Err(ParamError::new(prefix, "x and z must be finite"));
        }
        count(&format!("{prefix}.count"), self.count, 10_000)
    }

    /// The pore springs of this site in `scene`, nearest first.
    pub fn springs(&self, scene: &Scene) -> Vec<usize> {
        let p = &scene.sim.pore_springs;
        let e = &scene.sim.elements;
        let mut near: Vec<(f64, usize)> = (0..p.len())
            .filter(|&k| p.state[k] == PoreState::Intact)
            .filter(|&k| {
                !e.motion[p.i[k] as usize].is_support() || !e.motion[p.j[k] as usize].is_support()
            })
            .map(|k| {
                let (i, j) = (p.i[k] as usize, p.j[k] as usize);
                let mx = 0.5 * (e.x[i] + e.x[j]) - self.x;
                let mz = 0.5 * (e.z[i] + e.z[j]) - self.z;
                (mx * mx + mz * mz, k)
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        near.into_iter().take(self.count).map(|(_, k)| k).collect()
    }

    /// Incites the site; returns the springs and, for `break`, their crack records.
    pub fn incite(&self, scene: &mut Scene) -> (Vec<usize>, Vec<BreakEvent>) {
        let springs = self.springs(scene);
        let mut events = Vec::new();
        let step = scene.sim.step;
        for &k in &springs {
            match self.method {
                Method::Break => {
                    let p = &mut scene.sim.pore_springs;
                    p.crack(k, BreakCause::Incited, step);
                    let e = &scene.sim.elements;
                    let (i, j) = (p.i[k] as usize, p.j[k] as usize);
                    events.push(BreakEvent {
                        time: scene.sim.time,
                        step,
                        pore_spring: k as u32,
                        i: i as u32,
                        j: j as u32,
                        x: 0.5 * (e.x[i] + e.x[j]),
                        z: 0.5 * (e.z[i] + e.z[j]),
                        cause: BreakCause::Incited,
                        normal_force: 0.0,
                        shear_force: 0.0,
                    });
                }
                Method::Weaken => {
                    let p = &mut scene.sim.pore_springs;
                    let s = p.strength_of(k);
                    p.set_strength(
                        k,
                        StrengthScale {
                            cohesion: 0.0,
                            friction: 0.0,
                            ..s
                        },
                    );
                }
            }
        }
        if self.method == Method::Break {
            // cracked by hand: their strain left the model without a force doing it
            scene.restart_ledger();
        }
        (springs, events)
    }
}

/// When a run of spreading cracks stops.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunLimits {
    /// Longest run, s.
    pub duration: f64,
    /// Stop once no pore spring has cracked for this long, s.
    pub quiet_time: f64,
}

impl RunLimits {
    /// Checks the fields (named `prefix.field`).
    pub fn check(&self, prefix: &str) -> Result<(), ParamError> {
        positive(&format!("{prefix}.duration"), self.duration)?;
        positive(&format!("{prefix}.quiet_time"), self.quiet_time)
    }
}

/// `RunLog::stopped` when `limits.duration` ended the run.
pub const DURATION_REACHED: &str = "duration reached";

/// What a run of spreading cracks logged.
pub struct RunLog {
    /// Every crack, in (step, pore spring) order.
    pub cracks: Vec<BreakEvent>,
    /// The reactions of the watched groups every millisecond.
    pub forces: ForceSeries,
    /// Why it stopped.
    pub stopped: &'static str,
}

/// Runs `scene` until `limits` stop it, logging cracks and the reactions of `watch` (named
/// `names`) every millisecond of simulated time.
pub fn run_cracking(
    scene: &mut Scene,
    limits: &RunLimits,
    names: &[&str],
    watch: &[Vec<u32>],
    progress: ProgressFn,
) -> Result<RunLog, StageError> {
    let dt = scene.sim.config().dt;
    let steps = (limits.duration / dt).ceil() as u64;
    let quiet = (limits.quiet_time / dt).ceil() as u64;
    let every = ((1e-3 / dt).round() as u64).max(1);
    let mut forces = ForceSeries::new(names);
    let mut cracks = Vec::new();
    let mut last_crack = 0;
    let mut stopped = DURATION_REACHED;
    let record = |scene: &Scene, forces: &mut ForceSeries| {
        let sums: Vec<(f64, f64)> = watch.iter().map(|g| scene.sim.reaction(g)).collect();
        forces.push(scene.sim.time, scene.sim.step, &sums);
    };
    for k in 0..steps {
        if scene.step()? > 0 {
            cracks.extend(scene.sim.take_break_events());
            last_crack = k;
        }
        if k % every == 0 {
            record(scene, &mut forces);
            progress(Tick::units(k, steps).at("rupture running", k as f64 * dt, limits.duration));
        }
        if k - last_crack > quiet {
            stopped = "no crack for quiet_time";
            break;
        }
    }
    record(scene, &mut forces);
    scene.check_guards()?;
    Ok(RunLog {
        cracks,
        forces,
        stopped,
    })
}

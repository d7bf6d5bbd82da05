//! Damping a model to rest (paper 4.2, 5.2: "viscous damping ... until the model comes
//! practically to an at-rest condition"), with the decay of its motion recorded (Figures
//! 5.2.3, 5.2.4).

use super::scene::Scene;
use crate::kernel::BreakEvent;
use crate::stages::{ParamError, ProgressFn, StageError, Tick};
use crate::tables::Table;
use crate::tables::series::rest_decay_table;

/// How a stage brings its model to rest (paper 4.2, 5.2: "viscous damping ... until the model
/// comes practically to an at-rest condition", checked with the mean speed of the inner
/// elements, about 4 mm/s in Figure 5.2.3).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RestParams {
    /// Global viscous damping eta used to reach rest, 1/s (-eta*m*v on every inner element).
    pub damping: f64,
    /// At rest when the inner elements' mean speed is below this, m/s (the paper: 4e-3).
    pub speed: f64,
    /// Least time damped, s (the slow modes settle only after the fast ones).
    pub min_time: f64,
    /// Most time damped, s: a model not at rest by then fails the stage.
    pub max_time: f64,
}

impl RestParams {
    /// Checks the fields (named `prefix.field` in errors).
    pub fn check(&self, prefix: &str) -> Result<(), ParamError> {
        crate::stages::params::positive(&format!("{prefix}.damping"), self.damping)?;
        crate::stages::params::positive(&format!("{prefix}.speed"), self.speed)?;
        crate::stages::params::positive(&format!("{prefix}.max_time"), self.max_time)?;
        if !(self.min_time.is_finite() && self.min_time >= 0.0 && self.min_time <= self.max_time) {
            return Err(ParamError::new(
                &format!("{prefix}.min_time"),
                format!(
                    "{} must lie in [0, max_time = {}]",
                    self.min_time, self.max_time
                ),
            ));
        }
        Ok(())
    }
}

impl Default for RestParams {
    fn default() -> Self {
        RestParams {
            damping: 20.0,
            speed: 4e-3,
            min_time: 0.2,
            max_time: 20.0,
        }
    }
}

/// The decay of motion while a model is damped to rest (the paper's Figures 5.2.3, 5.2.4):
/// every `every` steps the mean inner speed and the reaction sums of the watched groups.
#[derive(Clone, Debug, Default)]
pub struct RestDecay {
    /// Time since damping started, s.
    pub time: Vec<f64>,
    /// Mean speed of the inner elements, m/s.
    pub mean_speed: Vec<f64>,
    /// Reaction sums (FX, FZ) of each watched group, per row, N.
    pub reactions: Vec<Vec<(f64, f64)>>,
    /// Time it took to come to rest, s.
    pub rest_time: f64,
    /// Pore springs that cracked while damping (the model's own crack records, drained).
    pub cracks: Vec<BreakEvent>,
}

/// Damps `scene` to rest with `rest`; records the decay with the reactions of `watch`. Global
/// damping is switched off again afterwards, and the elements' velocities are left as they are.
pub fn damp_to_rest(
    scene: &mut Scene,
    rest: &RestParams,
    watch: &[Vec<u32>],
    progress: ProgressFn,
) -> Result<RestDecay, StageError> {
    let dt = scene.sim.config().dt;
    let mut effects = scene.sim.config().effects;
    let before = effects;
    effects.global_damping = true;
    scene.sim.set_effects(effects);
    scene.sim.set_global_damping(rest.damping);
    let max_steps = (rest.max_time / dt).ceil() as u64;
    let min_steps = (rest.min_time / dt).ceil() as u64;
    let every = ((1e-3 / dt).round() as u64).max(1);
    let mut decay = RestDecay::default();
    let mut k = 0;
    loop {
        if k % every == 0 {
            let speed = scene.sim.mean_free_speed();
            decay.time.push(k as f64 * dt);
            decay.mean_speed.push(speed);
            decay
                .reactions
                .push(watch.iter().map(|g| scene.sim.reaction(g)).collect());
            progress(Tick::units(k.min(max_steps), max_steps).at(
                "damping to rest",
                k as f64 * dt,
                rest.max_time,
            ));
            if k >= min_steps && speed < rest.speed {
                break;
            }
        }
        if k >= max_steps {
            return Err(StageError::new(format!(
                "{}: not at rest after {} s of damping (eta = {} 1/s): mean inner speed {:.3e} \
                 m/s, the threshold is {:.1e} m/s; raise rest.max_time or rest.damping",
                scene.stage(),
                rest.max_time,
                rest.damping,
                scene.sim.mean_free_speed(),
                rest.speed
            )));
        }
        scene.step()?;
        k += 1;
    }
    decay.rest_time = k as f64 * dt;
    decay.cracks = scene.sim.take_break_events();
    scene.sim.set_effects(before);
    scene.sim.set_global_damping(0.0);
    scene.check_guards()?;
    Ok(decay)
}

impl RestDecay {
    /// The `rest_decay` table, with the watched groups named `names`.
    pub fn table(&self, names: &[&str]) -> Table {
        rest_decay_table(&self.time, &self.mean_speed, names, &self.reactions)
    }
}

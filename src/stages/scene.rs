//! What the dynamic stages share: a model loaded from the stage it needs (continued exactly if
//! that stage ran one), handed on as state tables; damping to rest (paper 4.2, 5.2); and the
//! guards that stop a stage going bad (`kernel/guards.rs`), with its last good state for the
//! diagnostic folder; and the energy ledger every stage keeps and reports.

use crate::kernel::{Guard, GuardLimits, GuardTrip, Integrator, SceneConfig, Simulation};
use crate::pipeline::state_tables::snapshot_tables;
use crate::pipeline::tables::Table;

use super::{StageError, StageInput};

/// The tables a dynamic stage needs from upstream; the other state tables are read when there
/// (a model that a stage already ran continues exactly).
pub const MODEL_TABLES: &[&str] = &["elements", "divisions", "pore_springs"];

/// The list of table names a stage writes: every state table, then the given ones.
macro_rules! state_tables_and {
    ($($name:literal),* $(,)?) => {
        &[
            "elements",
            "divisions",
            "pore_springs",
            "contacts",
            "clock",
            "neighbour_reference",
            $($name),*
        ]
    };
}
pub(crate) use state_tables_and;

/// Every table a model carries from one stage to the next.
pub const STATE_TABLES: &[&str] = state_tables_and!();

/// A model being run by a stage, with its elements' group names.
#[derive(Clone)]
pub struct Scene {
    /// The model.
    pub sim: Simulation,
    /// Group name of each element (`bottom`, `top`, `left`, `right`, `inner`, ...).
    pub groups: Vec<String>,
    /// The stage's name for messages.
    stage: &'static str,
    /// The runtime guards.
    pub guard: Guard,
    /// The largest |relative balance error| of the ledger's earlier segments and of the
    /// current one at the guards' checks.
    worst_balance: f64,
    /// Whether the stage keeps the energy ledger.
    ledger: bool,
}

/// The integration settings of a stage: its resolved `dt`, `integrator` and `energy_ledger`
/// (on unless a stage or the pipeline turns it off).
pub fn scene_config(
    dt: Option<f64>,
    integrator: Option<&str>,
    energy_ledger: Option<bool>,
) -> Result<SceneConfig, StageError> {
    let dt = dt.ok_or_else(|| {
        StageError::new("dt is not set: give the stage a dt or the pipeline defaults.dt")
    })?;
    let integrator = match integrator.unwrap_or("verlet") {
        "verlet" => Integrator::Verlet,
        "paper" => Integrator::Paper,
        other => return Err(StageError::new(format!("unknown integrator '{other}'"))),
    };
    let mut config = SceneConfig::new(dt, 0.0);
    config.integrator = integrator;
    config.energy_ledger = energy_ledger.unwrap_or(true);
    Ok(config)
}

impl Scene {
    /// The model of the stage it needs: continued where it stopped if that stage ran it
    /// (its clock is there), else a new simulation of its elements and pore springs. The
    /// neighbour skin is a tenth of the smallest radius. The guards check the model before the
    /// first step: a model that starts with deep overlaps is refused.
    pub fn load(
        input: &StageInput,
        mut config: SceneConfig,
        stage: &'static str,
    ) -> Result<Scene, StageError> {
        let mut tables: Vec<Table> = Vec::new();
        for name in STATE_TABLES {
            if let Ok(t) = super::upstream_table(input, name) {
                tables.push(t.clone());
            }
        }
        let has = |tables: &[Table], n: &str| tables.iter().any(|t| t.name == n);
        if !has(&tables, "pore_springs") {
            tables.push(crate::pipeline::state_tables::pore_springs_table(
                &Default::default(),
            ));
        }
        let fresh = !has(&tables, "clock");
        if fresh {
            let empty = crate::kernel::Snapshot {
                elements: Default::default(),
                pore_springs: Default::default(),
                materials: Vec::new(),
                contacts: Default::default(),
                list_x: Vec::new(),
                list_z: Vec::new(),
                step: 0,
                builds: 0,
                needs_rebuild: true,
            };
            for t in snapshot_tables(&empty, &[]) {
                if !has(&tables, &t.name) {
                    tables.push(t);
                }
            }
        }
        let (snapshot, groups) =
            crate::pipeline::state_tables::snapshot_from(&tables).map_err(|e| {
                StageError::new(format!("{stage}: the model it needs is unreadable: {e}"))
            })?;
        let smallest = snapshot
            .elements
            .radius
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if !smallest.is_finite() {
            return Err(StageError::new(format!(
                "{stage}: the model has no elements"
            )));
        }
        config.skin = 0.1 * smallest;
        let sim = if fresh {
            Simulation::new(
                snapshot.elements,
                snapshot.pore_springs,
                snapshot.materials,
                config,
            )
        } else {
            Simulation::resume(snapshot, config)
        }
        .map_err(|e| StageError::new(format!("{stage}: {e}")))?;
        let mut scene = Scene {
            sim,
            groups,
            stage,
            guard: Guard::new(GuardLimits::default()),
            worst_balance: 0.0,
            ledger: config.energy_ledger,
        };
        if let Err(trip) = scene.guard.check(&scene.sim) {
            return Err(StageError::new(format!(
                "{stage}: refused before the first step: {trip}"
            )));
        }
        Ok(scene)
    }

    /// The mean rest length of the pore springs, m: the element spacing of a lattice.
    pub fn spacing(&self) -> f64 {
        let l = &self.sim.pore_springs.rest_length;
        l.iter().sum::<f64>() / l.len().max(1) as f64
    }

    /// The element of group `name` whose centre is nearest to x (ties: the lower index).
    pub fn nearest_in_group(&self, name: &str, x: f64) -> Option<u32> {
        let d = |m: u32| (self.sim.elements.x[m as usize] - x).abs();
        self.group(name)
            .into_iter()
            .min_by(|&a, &b| d(a).total_cmp(&d(b)).then(a.cmp(&b)))
    }

    /// The elements of group `name`, ascending.
    pub fn group(&self, name: &str) -> Vec<u32> {
        (0..self.groups.len() as u32)
            .filter(|&i| self.groups[i as usize] == name)
            .collect()
    }

    /// The model's state tables, to hand on.
    pub fn tables(&self) -> Vec<Table> {
        let groups: Vec<&str> = self.groups.iter().map(String::as_str).collect();
        snapshot_tables(&self.sim.snapshot(), &groups)
    }

    /// One step, then the guards when it is their time; a stage they stop fails with their
    /// diagnosis and its last good state.
    pub fn step(&mut self) -> Result<u32, StageError> {
        let report = self.sim.step();
        if let Err(trip) = self.guard.after_step(&self.sim) {
            return Err(self.stopped(trip));
        }
        if self.sim.step.is_multiple_of(self.guard.limits.every) {
            self.note_balance();
        }
        Ok(report.breaks)
    }

    /// Starts a new segment of the energy ledger: a stage that changes the model between steps
    /// in a way no force accounts for (cracking pore springs by hand, resizing elements) calls
    /// it after the change, so that the balance covers what the physics did.
    pub fn restart_ledger(&mut self) {
        self.note_balance();
        self.sim.set_energy_ledger(self.ledger);
    }

    fn note_balance(&mut self) {
        if let Some(l) = self.sim.energy() {
            self.worst_balance = self.worst_balance.max(l.relative_balance_error().abs());
        }
    }

    /// Runs the guards now (a stage calls it before it hands its model on).
    pub fn check_guards(&mut self) -> Result<(), StageError> {
        self.guard
            .check(&self.sim)
            .map_err(|trip| self.stopped(trip))
    }

    fn stopped(&self, trip: GuardTrip) -> StageError {
        let groups: Vec<&str> = self.groups.iter().map(String::as_str).collect();
        StageError {
            message: format!("{}: {trip}", self.stage),
            diagnostic: self
                .guard
                .last_good()
                .map(|snapshot| snapshot_tables(snapshot, &groups)),
        }
    }

    /// A stage's own figures followed by [`Scene::numerics_figures`].
    pub fn with_numerics<'a>(
        &self,
        figures: impl IntoIterator<Item = (&'a str, crate::pipeline::tables::Figure)>,
    ) -> Vec<(&'a str, crate::pipeline::tables::Figure)> {
        figures.into_iter().chain(self.numerics_figures()).collect()
    }

    /// The numerical figures every dynamic stage reports: the energy ledger since its last
    /// restart and the worst balance error of the whole stage, the guards' checks and the
    /// elements that left the domain.
    pub fn numerics_figures(&self) -> Vec<(&'static str, crate::pipeline::tables::Figure)> {
        use crate::pipeline::tables::Figure;
        let mut out = Vec::new();
        if let Some(l) = self.sim.energy() {
            out.push(("energy_stored_j", Figure::Number(l.stored())));
            out.push(("energy_work_in_j", Figure::Number(l.flows.work_in())));
            out.push(("energy_dissipated_j", Figure::Number(l.flows.dissipated())));
            out.push((
                "energy_released_by_cracks_j",
                Figure::Number(l.flows.released),
            ));
            out.push(("energy_balance_error_j", Figure::Number(l.balance_error())));
            out.push((
                "energy_balance_error_relative",
                Figure::Number(l.relative_balance_error()),
            ));
            out.push((
                "energy_balance_error_relative_worst",
                Figure::Number(self.worst_balance.max(l.relative_balance_error().abs())),
            ));
        }
        out.push(("guard_checks", Figure::Count(self.guard.checks() as i64)));
        out.push((
            "elements_outside_domain",
            Figure::Count(self.guard.outside().len() as i64),
        ));
        out
    }
}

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
    pub fn check(&self, prefix: &str) -> Result<(), super::ParamError> {
        super::positive(&format!("{prefix}.damping"), self.damping)?;
        super::positive(&format!("{prefix}.speed"), self.speed)?;
        super::positive(&format!("{prefix}.max_time"), self.max_time)?;
        if !(self.min_time.is_finite() && self.min_time >= 0.0 && self.min_time <= self.max_time) {
            return Err(super::ParamError::new(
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
    pub cracks: Vec<crate::kernel::BreakEvent>,
}

/// Damps `scene` to rest with `rest`; records the decay with the reactions of `watch`. Global
/// damping is switched off again afterwards, and the elements' velocities are left as they are.
pub fn damp_to_rest(
    scene: &mut Scene,
    rest: &RestParams,
    watch: &[Vec<u32>],
    progress: &(dyn Fn(u64, u64) + Sync),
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
            progress(k.min(max_steps), max_steps);
            if k >= min_steps && speed < rest.speed {
                break;
            }
        }
        if k >= max_steps {
            return Err(StageError::new(format!(
                "{}: not at rest after {} s of damping (eta = {} 1/s): mean inner speed {:.3e} \
                 m/s, the threshold is {:.1e} m/s; raise rest.max_time or rest.damping",
                scene.stage,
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

/// The `rest_decay` table: time (s, since damping started), mean_speed (m/s), then
/// `<group>_fx`, `<group>_fz` (N) for each watched group.
pub fn rest_decay_table(decay: &RestDecay, names: &[&str]) -> Table {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let mut fields = vec![
        Field::new("time", DataType::Float64, false),
        Field::new("mean_speed", DataType::Float64, false),
    ];
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(Float64Array::from(decay.time.clone())),
        Arc::new(Float64Array::from(decay.mean_speed.clone())),
    ];
    for (g, name) in names.iter().enumerate() {
        for (axis, pick) in [("fx", 0), ("fz", 1)] {
            fields.push(Field::new(
                format!("{name}_{axis}"),
                DataType::Float64,
                false,
            ));
            columns.push(Arc::new(Float64Array::from_iter_values(
                decay
                    .reactions
                    .iter()
                    .map(|row| if pick == 0 { row[g].0 } else { row[g].1 }),
            )));
        }
    }
    let batch = RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).expect("schema");
    Table::new("rest_decay", batch)
}

//! The scene a dynamic stage runs: a model loaded from the stage it needs (continued exactly
//! if that stage ran one), handed on as state tables; the guards that stop a stage going bad
//! (`kernel/guards.rs`), with its last good state for the diagnostic folder; and the energy
//! ledger every stage keeps and reports with its numerical figures.

use super::frames::FrameLog;
use crate::kernel::{
    BreakCause, BreakEvent, Effects, Guard, GuardLimits, GuardTrip, SceneConfig, Simulation,
    Snapshot,
};
use crate::stages::params::Integration;
use crate::stages::{StageError, StageInput};
use crate::tables::Table;
use crate::tables::state::{pore_springs_table, snapshot_from, snapshot_tables};
use crate::tables::summary::Figures;

/// The tables a dynamic stage needs from upstream; the other state tables are read when there
/// (a model that a stage already ran continues exactly).
pub const MODEL_TABLES: &[&str] = &["elements", "divisions", "pore_springs"];

/// The list of table names a stage writes: every state table, then the given ones.
pub(crate) use crate::tables::provenance::state_tables_and;

/// Every table a model carries from one stage to the next.
pub use crate::tables::provenance::STATE_TABLES;

/// A guard parameter's value in a set of limits, as written.
type LimitValue = fn(&GuardLimits) -> String;

/// The guard parameter that relaxes the guard of `quantity`, with its value now.
fn relaxed_by(quantity: &str) -> Option<(&'static str, LimitValue)> {
    match quantity {
        "step displacement" => Some(("step_fraction", |l| l.step_fraction.to_string())),
        "overlap" => Some(("overlap_fraction", |l| l.overlap_fraction.to_string())),
        "energy balance" => Some(("energy_margin", |l| l.energy_margin.to_string())),
        "kinetic energy growth" => Some(("runaway_factor", |l| l.runaway_factor.to_string())),
        _ => None,
    }
}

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
    /// The step the stage started from.
    first_step: u64,
    /// The stability bound of the model as loaded, s.
    bound_at_load: f64,
    /// The frames recorded, when the stage asks for them (`frames: {every: ..}`).
    frames: Option<FrameLog>,
}

impl Scene {
    /// The model of the stage it needs: continued where it stopped if that stage ran it
    /// (its clock is there), else a new simulation of its elements and pore springs. The
    /// neighbour skin is a tenth of the smallest radius, growing to half of it where elements
    /// move fast (`SceneConfig::skin_max`). The guards check the model before the
    /// first step: a model that starts with deep overlaps is refused.
    pub fn load(
        input: &StageInput,
        integration: &Integration,
        stage: &'static str,
    ) -> Result<Scene, StageError> {
        Scene::load_checked(input, integration, stage, true)
    }

    /// [`Scene::load`], with the kernel's refusal of a time step above the stability bound
    /// (`check_dt`) or without it (to report the bound).
    fn load_checked(
        input: &StageInput,
        integration: &Integration,
        stage: &'static str,
        check_dt: bool,
    ) -> Result<Scene, StageError> {
        let mut config = integration.scene_config();
        config.allow_unstable_dt = !check_dt;
        let mut tables: Vec<Table> = Vec::new();
        for name in STATE_TABLES {
            if let Ok(t) = input.upstream_table(name) {
                tables.push(t.clone());
            }
        }
        let has = |tables: &[Table], n: &str| tables.iter().any(|t| t.name == n);
        if !has(&tables, "pore_springs") {
            tables.push(pore_springs_table(&Default::default()));
        }
        let fresh = !has(&tables, "clock");
        if fresh {
            let empty = Snapshot {
                elements: Default::default(),
                pore_springs: Default::default(),
                materials: Vec::new(),
                contacts: Default::default(),
                list_x: Vec::new(),
                list_z: Vec::new(),
                step: 0,
                builds: 0,
                needs_rebuild: true,
                skin: None,
                built_at: 0,
            };
            for t in snapshot_tables(&empty, &[]) {
                if !has(&tables, &t.name) {
                    tables.push(t);
                }
            }
        }
        let (snapshot, groups) = snapshot_from(&tables).map_err(|e| {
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
        config.skin_max = 0.5 * smallest;
        let make = |config: SceneConfig| {
            let snapshot = snapshot.clone();
            if fresh {
                Simulation::new(
                    snapshot.elements,
                    snapshot.pore_springs,
                    snapshot.materials,
                    config,
                )
            } else {
                Simulation::resume(snapshot, config)
            }
            .map_err(|e| StageError::new(format!("{stage}: {e}")))
        };
        if integration.dt.is_none() {
            // dt_fraction: the bound of this model, then the model with that fraction of it
            let probe = make(SceneConfig {
                dt: 1.0,
                allow_unstable_dt: true,
                ..config
            })?;
            config.dt = integration.set_bound(probe.stability().dt_max);
            integration
                .within_plan()
                .map_err(|e| StageError::new(format!("{stage}: {e}")))?;
            if !(config.dt.is_finite() && config.dt > 0.0) {
                return Err(StageError::new(format!(
                    "{stage}: the model has no finite stability bound (nothing is connected), so dt_fraction gives no time step; give dt"
                )));
            }
        }
        let mut sim = make(config)?;
        sim.set_pool_share(input.pool_share);
        let mut scene = Scene {
            groups,
            stage,
            guard: Guard::new(integration.guard_limits()),
            worst_balance: 0.0,
            ledger: config.energy_ledger,
            first_step: sim.step,
            bound_at_load: sim.stability().dt_max,
            frames: integration.frames.map(|f| FrameLog::new(f.every, &sim)),
            sim,
        };
        if let Err(trip) = scene.guard.check(&scene.sim) {
            return Err(StageError::new(format!(
                "{stage}: refused before the first step: {trip}"
            )));
        }
        Ok(scene)
    }

    /// The stability bound of a dynamic stage whose resolved parameters are `canonical`, on
    /// the model that the stages it needs hand on (`upstream`): what `edem-pipe timestep
    /// PIPELINE STAGE` reports, with the stage's own dt and integrator.
    pub fn stability_of(
        canonical: &serde_json::Value,
        upstream: Vec<(&str, &[Table])>,
    ) -> Result<(crate::kernel::timestep::StabilityBound, f64), StageError> {
        let fields = crate::stages::params::integration::FIELDS;
        let picked: serde_json::Map<String, serde_json::Value> = fields
            .iter()
            .filter_map(|f| Some((f.to_string(), canonical.get(*f)?.clone())))
            .collect();
        let integration: Integration = serde_json::from_value(serde_json::Value::Object(picked))
            .map_err(|e| StageError::new(format!("not a dynamic stage's parameters: {e}")))?;
        let input = StageInput {
            params: &(),
            seed: 0,
            upstream,
            progress: &|_| {},
            pool_share: Default::default(),
        };
        let scene = Scene::load_checked(&input, &integration, "timestep", false)?;
        Ok((scene.sim.stability(), integration.dt()))
    }

    /// The stage's name, for messages.
    pub fn stage(&self) -> &'static str {
        self.stage
    }

    /// The mean rest length of the pore springs, m: the element spacing of a lattice.
    pub fn spacing(&self) -> f64 {
        let l = &self.sim.pore_springs.rest_length;
        l.iter().sum::<f64>() / l.len().max(1) as f64
    }

    /// The least and the largest x of the elements' centres, m.
    pub fn x_extent(&self) -> (f64, f64) {
        self.sim
            .elements
            .x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    }

    /// The mean mass of the inner (free) elements, kg: with the spacing, what a lattice's
    /// wave speeds follow from.
    pub fn mean_inner_mass(&self) -> f64 {
        let e = &self.sim.elements;
        let inner: Vec<usize> = (0..e.len())
            .filter(|&i| !e.motion[i].is_support())
            .collect();
        inner.iter().map(|&i| e.mass[i]).sum::<f64>() / inner.len().max(1) as f64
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
        let mut tables = snapshot_tables(&self.sim.snapshot(), &groups);
        tables.extend(self.frames_table());
        tables
    }

    /// The `frames` table, when the stage records frames.
    pub fn frames_table(&self) -> Option<Table> {
        self.frames.as_ref().map(FrameLog::table)
    }

    /// One step, then the guards when it is their time; a stage they stop fails with their
    /// diagnosis and its last good state.
    pub fn step(&mut self) -> Result<u32, StageError> {
        let report = self.sim.step();
        if let Err(trip) = self.guard.after_step(&self.sim) {
            return Err(self.stopped(trip));
        }
        if let Some(frames) = &mut self.frames {
            frames.after_step(&self.sim);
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
        let relax = relaxed_by(&trip.quantity)
            .map(|(field, now)| {
                format!(
                    " If the run is right and the limit too tight, `guards: {{{field}: ...}}` in the stage (or under the pipeline's `defaults`) relaxes it (now {}).",
                    now(&self.guard.limits)
                )
            })
            .unwrap_or_default();
        StageError {
            message: format!("{}: {trip}{relax}", self.stage),
            diagnostic: self
                .guard
                .last_good()
                .map(|snapshot| snapshot_tables(snapshot, &groups)),
        }
    }

    /// The numerical figures every dynamic stage reports, after its own: the energy ledger
    /// since its last restart and the worst balance error of the whole stage, the guards'
    /// checks and the elements that left the domain.
    pub fn numerics(&self, f: &mut Figures) {
        if let Some(l) = self.sim.energy() {
            f.number(
                "energy_stored_j",
                l.stored(),
                "J",
                "kinetic plus elastic energy at the end (since the ledger's last restart)",
            );
            f.number(
                "energy_work_in_j",
                l.flows.work_in(),
                "J",
                "work done on the model by supports, anchors and gravity",
            );
            f.number(
                "energy_dissipated_j",
                l.flows.dissipated(),
                "J",
                "energy taken by dashpots, friction and global damping",
            );
            f.number(
                "energy_released_by_cracks_j",
                l.flows.released,
                "J",
                "elastic energy of pore springs at the moment they cracked",
            );
            f.number(
                "energy_balance_error_j",
                l.balance_error(),
                "J",
                "stored minus (start + work in - dissipated - released): zero for an exact scheme",
            );
            f.number(
                "energy_balance_error_relative",
                l.relative_balance_error(),
                "1",
                "the balance error over the largest energy involved, at the end",
            );
            f.number(
                "energy_balance_error_relative_worst",
                self.worst_balance.max(l.relative_balance_error().abs()),
                "1",
                "the largest |relative balance error| at any guard check of the stage",
            );
        }
        self.effect_figures(f);
        f.count(
            "guard_checks",
            self.guard.checks() as usize,
            "times the runtime guards checked the model",
        );
        f.count(
            "elements_outside_domain",
            self.guard.outside().len(),
            "elements farther from the model than its own size at the last check",
        );
    }
}

/// The steps and effects of the scenes a stage ran besides its own (the ramps of `critical`,
/// the measurements of `wave-speed`).
#[derive(Clone, Copy, Debug)]
pub struct Tally {
    /// Time steps taken.
    pub steps: u64,
    /// The effects some step computed.
    pub ran: Effects,
}

impl Default for Tally {
    fn default() -> Self {
        Tally {
            steps: 0,
            ran: Effects::NONE,
        }
    }
}

impl Tally {
    /// Adds what `scene` did.
    pub fn add(&mut self, scene: &Scene) {
        self.steps += scene.steps_taken();
        self.ran = self.ran.or(scene.sim.effects_ran());
    }
}

impl Scene {
    /// Time steps taken since the stage loaded it.
    pub fn steps_taken(&self) -> u64 {
        self.sim.step - self.first_step
    }

    /// The time step and the effects the stage ran with: `steps`, `dt_s`, `integrator`,
    /// `dt_bound_s`, `dt_fraction`, and a yes/no `effect_<name>` for each effect (yes: some step computed
    /// it; the scene leaves out a term its constants make zero, `kernel/effects.rs`) and for
    /// the energy ledger.
    fn effect_figures(&self, f: &mut Figures) {
        let mut own = Tally::default();
        own.add(self);
        self.effect_figures_with(f, own);
    }

    /// [`Scene::effect_figures`] for a stage whose steps ran in other scenes, `tally`.
    pub fn effect_figures_with(&self, f: &mut Figures, tally: Tally) {
        let dt = self.sim.config().dt;
        f.count("steps", tally.steps as usize, "time steps the stage took");
        f.number("dt_s", dt, "s", "the time step");
        let integrator = match self.sim.config().integrator {
            crate::kernel::Integrator::Verlet => "verlet",
            crate::kernel::Integrator::Paper => "paper",
        };
        f.text("integrator", integrator, "the integrator (verlet or paper)");
        f.number(
            "dt_bound_s",
            self.bound_at_load,
            "s",
            "the stability bound of the model as the stage loaded it (kernel/timestep.rs)",
        );
        f.number(
            "dt_fraction",
            dt / self.bound_at_load,
            "1",
            "the time step over that bound",
        );
        for (name, on) in tally.ran.named() {
            f.yes_no(&format!("effect_{name}"), on, effect_meaning(name));
        }
        f.yes_no(
            "effect_energy_ledger",
            self.ledger,
            "whether the energy ledger was kept",
        );
    }
}

/// What `effect_<name>` says.
fn effect_meaning(name: &str) -> &'static str {
    match name {
        "rotation" => "whether some step integrated the elements' rotation",
        "friction" => "whether some step computed tangential springs with the Coulomb cap",
        "contact_dashpots" => "whether some step computed the element dashpots c_en, c_es",
        "pore_springs" => "whether some step computed pore springs",
        "pore_dashpots" => "whether some step computed the pore dashpots c_pn, c_ps",
        "gravity" => "whether some step applied gravity",
        _ => "whether some step applied global damping (bringing the model to rest)",
    }
}

/// The cracks of a stage by cause: `cracks` (a key figure), `tension_cracks`, `shear_cracks`.
/// `what` says which pore springs count ("pore springs that cracked after the trigger").
pub fn crack_figures(f: &mut Figures, cracks: &[BreakEvent], what: &'static str) {
    let by = |cause: BreakCause| cracks.iter().filter(|c| c.cause == cause).count();
    f.count("cracks", cracks.len(), what).key("{} cracks");
    f.count(
        "tension_cracks",
        by(BreakCause::Tension),
        "of them in tension: R >= beta*L (2.4.4)",
    );
    f.count(
        "shear_cracks",
        by(BreakCause::Shear),
        "of them in shear: |f_ps| > C + mu*f_pn (2.4.5)",
    );
}

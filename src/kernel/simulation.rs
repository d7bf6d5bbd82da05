//! The model and its time step: [`Simulation::step`] is the EDEM cycle of paper 2.2-2.3.
//!
//! Determinism: the pair pass evaluates each pair once into its own slot (the force on i, which
//! j takes negated, and both moments); the element pass sums each element's sides of the slots
//! in a fixed order (pore springs by index, then contacts by index); the only reductions across
//! threads are a maximum and an integer count, which do not depend on order. A step therefore
//! gives the same bits on any number of threads.

use super::bond_pass::bond_pass;
use super::effects::Effects;
use super::element_pass::{ElementInputs, element_pass};
use super::elements::ElementSet;
use super::energy::{BLOCK, DashpotCarry, ElementEnergy, EnergyLedger, PairSums};
pub use super::error::KernelError;
use super::gather::PairSlot;
use super::integrators::Integrator;
use super::isa::Isa;
use super::kinematics_pass::pack_kinematics;
use super::ledger_lanes::{BondCarries, DashpotCarries, resize_groups};
use super::material::{ContactConstants, Material};
use super::neighbours::{ContactList, Neighbours};
use super::packing::{BondRest, Kinematics, pack_bonds};
use super::packing::{Carried, PairInputs};
use super::pair_pass::{contact_pass, dispatch};
use super::pore_law::BreakCause;
use super::pore_law::PoreConstants;
use super::pore_springs::{BreakEvent, PoreSpringSet};
use super::tasks::PoolShare;
use super::timestep::{StabilityBound, StabilityInputs, stability_bound};

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// How a scene is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneConfig {
    /// Time step, s.
    pub dt: f64,
    /// The scheme (default: `Verlet`).
    pub integrator: Integrator,
    /// The physics computed.
    pub effects: Effects,
    /// g, m/s^2, when `effects.gravity` (default: 9.80665).
    pub gravity: f64,
    /// eta, 1/s, when `effects.global_damping` (default: 0).
    pub global_damping: f64,
    /// Verlet skin of the neighbour list, m (default: 0.1 of the smallest radius, set by
    /// [`SceneConfig::new`] callers as they like): the list's skin, and its least where it
    /// grows (`skin_max`).
    pub skin: f64,
    /// The largest skin the list grows to, m (default: `skin`, a fixed skin). Where the
    /// elements cross half the skin quickly, each rebuild that motion triggers sets the skin
    /// to what the fastest element would cross in `neighbours::SKIN_STEPS` steps at the pace it moved
    /// since the last build, within `skin..=skin_max` (`Neighbours::adapt_skin`). The list
    /// holds more pairs and is rebuilt less often; the forces are the same (a pair farther
    /// apart than its radii adds nothing).
    pub skin_max: f64,
    /// Run even if dt is above the stability bound (default: false).
    pub allow_unstable_dt: bool,
    /// Keep the energy ledger (`energy.rs`); off, the passes that run do not compute it
    /// (default: false).
    pub energy_ledger: bool,
    /// Leave out the terms that the scene's constants make zero (`effects.rs`; default: true).
    /// Off, every effect in `effects` is computed, zero or not (to test that leaving them out
    /// changes nothing).
    pub derive_effects: bool,
}

impl SceneConfig {
    /// A configuration with the given dt and skin and the defaults above.
    pub fn new(dt: f64, skin: f64) -> SceneConfig {
        SceneConfig {
            dt,
            integrator: Integrator::Verlet,
            effects: Effects::default(),
            gravity: STANDARD_GRAVITY,
            global_damping: 0.0,
            skin,
            skin_max: skin,
            allow_unstable_dt: false,
            energy_ledger: false,
            derive_effects: true,
        }
    }
}

/// Everything needed to continue a simulation exactly where it was.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// The elements.
    pub elements: ElementSet,
    /// The pore springs.
    pub pore_springs: PoreSpringSet,
    /// The divisions' materials.
    pub materials: Vec<Material>,
    /// The contact list with its tangential history.
    pub contacts: ContactList,
    /// Element positions at the last neighbour build, m.
    pub list_x: Vec<f64>,
    /// Element positions at the last neighbour build, m.
    pub list_z: Vec<f64>,
    /// Steps taken.
    pub step: u64,
    /// Neighbour builds so far.
    pub builds: u64,
    /// Whether the next step starts with a neighbour build.
    pub needs_rebuild: bool,
    /// The skin of the neighbour list (or of the next build, when `needs_rebuild`), m; `None`:
    /// the configuration's (a model never built).
    pub skin: Option<f64>,
    /// The step at which the neighbour list was last built.
    pub built_at: u64,
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct StepReport {
    /// Pore springs that cracked in this step.
    pub breaks: u32,
    /// Whether the neighbour list was rebuilt at its start.
    pub rebuilt: bool,
    /// Pairs (pore-spring pairs and contact candidates) computed four at a time in AVX2 lanes
    /// (`bond_lanes.rs`, `contact_lanes.rs`); the rest went through the scalar laws. The same
    /// results either way.
    pub pairs_in_lanes: u32,
}

/// An EDEM model being integrated.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The elements.
    pub elements: ElementSet,
    /// The pore springs.
    pub pore_springs: PoreSpringSet,
    materials: Vec<Material>,
    config: SceneConfig,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The neighbour lists.
    pub neighbours: Neighbours,
    /// Each element's pair resultant [FX, FZ, M] of the last step (2.2.13 without gravity and
    /// anchors): the reactions of support elements.
    pub force: Vec<[f64; 3]>,
    pair_force: Vec<PairSlot>,
    kinematics: Vec<Kinematics>,
    bond_rest: Vec<BondRest>,
    contact_table: Vec<ContactConstants>,
    pore_table: Vec<PoreConstants>,
    needs_rebuild: bool,
    events: Vec<BreakEvent>,
    /// The ledger's carries from one step to the next (`energy.rs`), a group per four pairs
    /// (`ledger_lanes.rs`).
    bond_carry: Vec<BondCarries>,
    contact_carry: Vec<DashpotCarries>,
    /// What the last step's passes left in the carries.
    carried: Carried,
    /// The ledger's block sums: the pore springs', the contacts', and one for the carries
    /// closed outside the passes.
    pair_sums: Vec<PairSums>,
    element_sums: Vec<ElementEnergy>,
    ledger: Option<EnergyLedger>,
    /// The effects the next step computes: the configuration's, less what the scene makes zero.
    active: Effects,
    /// The effects some step computed.
    ran: Effects,
    /// The instruction set of the passes' inner loops (`isa.rs`): the best the processor has.
    isa: Isa,
    /// The share of its rayon pool the passes split into (`tasks::PoolShare`).
    pool_share: PoolShare,
}

impl Simulation {
    /// A simulation of these elements and pore springs. Refuses bad parameters and a dt above
    /// the stability bound (unless `config.allow_unstable_dt`).
    pub fn new(
        elements: ElementSet,
        pore_springs: PoreSpringSet,
        materials: Vec<Material>,
        config: SceneConfig,
    ) -> Result<Simulation, KernelError> {
        if materials.is_empty() {
            return Err(KernelError::Invalid(
                "a model needs at least one division".into(),
            ));
        }
        for (d, m) in materials.iter().enumerate() {
            m.validate()
                .map_err(|e| KernelError::Invalid(format!("division {d}: {e}")))?;
        }
        elements.validate(materials.len())?;
        for (name, v) in [("dt", config.dt), ("skin", config.skin)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(KernelError::Invalid(format!(
                    "{name} = {v}: must be finite and > 0"
                )));
            }
        }
        if !(config.skin_max.is_finite() && config.skin_max >= config.skin) {
            return Err(KernelError::Invalid(format!(
                "skin_max = {}: must be finite and >= skin ({})",
                config.skin_max, config.skin
            )));
        }
        for (name, v) in [
            ("gravity", config.gravity),
            ("global_damping", config.global_damping),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(KernelError::Invalid(format!(
                    "{name} = {v}: must be finite and >= 0"
                )));
            }
        }
        let n = elements.len() as u32;
        if pore_springs
            .i
            .iter()
            .chain(&pore_springs.j)
            .any(|&k| k >= n)
        {
            return Err(KernelError::Invalid(
                "a pore spring names a missing element".into(),
            ));
        }
        let neighbours = Neighbours::new(&elements, &pore_springs, config.skin);
        let mut sim = Simulation {
            force: vec![[0.0; 3]; elements.len()],
            elements,
            pore_springs,
            materials,
            config,
            time: 0.0,
            step: 0,
            neighbours,
            pair_force: Vec::new(),
            kinematics: Vec::new(),
            bond_rest: Vec::new(),
            contact_table: Vec::new(),
            pore_table: Vec::new(),
            needs_rebuild: true,
            events: Vec::new(),
            bond_carry: Vec::new(),
            contact_carry: Vec::new(),
            carried: Carried::default(),
            pair_sums: Vec::new(),
            element_sums: Vec::new(),
            ledger: config.energy_ledger.then(EnergyLedger::default),
            active: config.effects,
            ran: Effects::NONE,
            isa: Isa::best(),
            pool_share: PoolShare::default(),
        };
        sim.rebuild_tables();
        sim.bond_rest = pack_bonds(&sim.pore_springs);
        sim.neighbours.rebuild(&sim.elements, &sim.pore_springs);
        sim.needs_rebuild = false;
        let bound = sim.stability();
        if let Some(message) = bound.refusal(config.dt)
            && !config.allow_unstable_dt
        {
            return Err(KernelError::UnstableTimeStep(message));
        }
        Ok(sim)
    }

    /// The state to continue from (see [`Simulation::resume`]).
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            elements: self.elements.clone(),
            pore_springs: self.pore_springs.clone(),
            materials: self.materials.clone(),
            contacts: self.neighbours.contacts.clone(),
            list_x: self.neighbours.x_ref.clone(),
            list_z: self.neighbours.z_ref.clone(),
            step: self.step,
            builds: self.neighbours.builds,
            needs_rebuild: self.needs_rebuild,
            skin: Some(self.neighbours.skin),
            built_at: self.neighbours.built_at,
        }
    }

    /// Continues from a snapshot with `config`: with the configuration it was taken under, the
    /// continued run is bit-identical to one that never stopped.
    pub fn resume(snapshot: Snapshot, config: SceneConfig) -> Result<Simulation, KernelError> {
        let n = snapshot.elements.len();
        let c = &snapshot.contacts;
        if snapshot.list_x.len() != n || snapshot.list_z.len() != n {
            return Err(KernelError::Invalid(
                "the neighbour reference has the wrong length".into(),
            ));
        }
        if let Some(skin) = snapshot.skin
            && !(skin.is_finite() && skin > 0.0)
        {
            return Err(KernelError::Invalid(format!(
                "the neighbour list's skin is {skin}: must be finite and > 0"
            )));
        }
        if c.i.len() != c.j.len() || c.i.len() != c.shear_force.len() {
            return Err(KernelError::Invalid(
                "contact columns differ in length".into(),
            ));
        }
        if c.i
            .iter()
            .zip(&c.j)
            .any(|(&i, &j)| i >= j || j as usize >= n)
        {
            return Err(KernelError::Invalid(
                "a contact names a missing element".into(),
            ));
        }
        let mut sim = Simulation::new(
            snapshot.elements,
            snapshot.pore_springs,
            snapshot.materials,
            config,
        )?;
        sim.neighbours.restore(
            snapshot.contacts,
            snapshot.list_x,
            snapshot.list_z,
            &sim.pore_springs,
            snapshot.builds,
        );
        // the skin the list was built with (or the next build's), whatever the configuration's
        sim.neighbours.skin = snapshot.skin.unwrap_or(config.skin);
        sim.neighbours.built_at = snapshot.built_at;
        sim.step = snapshot.step;
        sim.time = snapshot.step as f64 * config.dt;
        sim.needs_rebuild = snapshot.needs_rebuild;
        Ok(sim)
    }

    /// The divisions' materials.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The configuration.
    pub fn config(&self) -> &SceneConfig {
        &self.config
    }

    /// Changes a division's material between steps (stages lower beta and C over time).
    /// A change that would put dt above the stability bound is refused and leaves the model
    /// as it was (unless `allow_unstable_dt`).
    pub fn set_material(&mut self, division: usize, material: Material) -> Result<(), KernelError> {
        material
            .validate()
            .map_err(|e| KernelError::Invalid(format!("division {division}: {e}")))?;
        let slot = self
            .materials
            .get_mut(division)
            .ok_or_else(|| KernelError::Invalid(format!("division {division} does not exist")))?;
        let old = std::mem::replace(slot, material);
        let stiffer = material.composite_normal_stiffness() > old.composite_normal_stiffness()
            || material.composite_shear_stiffness() > old.composite_shear_stiffness()
            || material.density < old.density
            || material.element_normal_damping > old.element_normal_damping
            || material.element_shear_damping > old.element_shear_damping
            || material.pore_normal_damping > old.pore_normal_damping
            || material.pore_shear_damping > old.pore_shear_damping;
        if stiffer
            && !self.config.allow_unstable_dt
            && let Some(message) = self.stability().refusal(self.config.dt)
        {
            self.materials[division] = old;
            return Err(KernelError::UnstableTimeStep(message));
        }
        self.rebuild_tables();
        Ok(())
    }

    /// Sets the global damping eta (1/s), used while `effects.global_damping` is on.
    pub fn set_global_damping(&mut self, eta: f64) {
        self.config.global_damping = eta.max(0.0);
    }

    /// Starts the energy ledger afresh (its initial energy is that of the next step) or stops it.
    pub fn set_energy_ledger(&mut self, on: bool) {
        self.config.energy_ledger = on;
        self.ledger = on.then(EnergyLedger::default);
    }

    /// Compiles the passes' inner loops for `isa` from the next step on (a set this processor
    /// lacks runs the baseline). Results are the same bits with any; the default is
    /// [`Isa::best`].
    pub fn set_isa(&mut self, isa: Isa) {
        self.isa = isa;
    }

    /// Splits each step's passes into this simulation's share of its rayon pool's threads (by
    /// default all of them). The results are the same bits with any.
    pub fn set_pool_share(&mut self, share: PoolShare) {
        self.pool_share = share;
    }

    /// The instruction set the passes run with.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// The energy ledger after the last step, when the scene keeps one.
    pub fn energy(&self) -> Option<&EnergyLedger> {
        self.ledger.as_ref()
    }

    /// Turns effects on or off between steps.
    pub fn set_effects(&mut self, effects: Effects) {
        self.config.effects = effects;
        self.update_active();
    }

    /// The effects the next step computes: the configuration's, less the terms the scene's
    /// constants make zero (dashpots with zero coefficients in every division, pore springs in
    /// a model without any).
    pub fn active_effects(&self) -> Effects {
        self.active
    }

    /// The effects that some step of this simulation computed (since it was made or resumed).
    pub fn effects_ran(&self) -> Effects {
        self.ran
    }

    fn update_active(&mut self) {
        let mut needed = Effects::ALL;
        if self.config.derive_effects {
            needed.contact_dashpots = self
                .contact_table
                .iter()
                .any(|c| c.normal_damping != 0.0 || c.shear_damping != 0.0);
            needed.pore_dashpots = self
                .pore_table
                .iter()
                .any(|c| c.normal_damping != 0.0 || c.shear_damping != 0.0);
            needed.pore_springs = !self.pore_springs.is_empty();
        }
        self.active = self.config.effects.and(needed);
    }

    /// After element positions were set by hand (a uniform strain, say): the neighbour list
    /// is rebuilt before the next pair pass.
    pub fn positions_changed(&mut self) {
        self.needs_rebuild = true;
    }

    /// After elements or pore springs were added: new bonded lists, packed rest data and a
    /// neighbour rebuild before the next pair pass.
    fn restructure(&mut self) {
        self.neighbours = Neighbours::new(&self.elements, &self.pore_springs, self.config.skin);
        self.bond_rest = pack_bonds(&self.pore_springs);
        self.force.resize(self.elements.len(), [0.0; 3]);
        self.needs_rebuild = true;
        self.update_active();
    }

    fn rebuild_tables(&mut self) {
        let d = self.materials.len();
        self.contact_table = (0..d * d)
            .map(|k| ContactConstants::between(&self.materials[k / d], &self.materials[k % d]))
            .collect();
        self.pore_table = self.materials.iter().map(PoreConstants::of).collect();
        self.update_active();
    }

    /// The time-step bound of the scene as it is now.
    pub fn stability(&self) -> StabilityBound {
        stability_bound(&StabilityInputs {
            elements: &self.elements,
            pores: &self.pore_springs,
            contacts: &self.neighbours.contacts,
            materials: &self.materials,
            effects: self.active,
            integrator: self.config.integrator,
            global_damping: self.config.global_damping,
        })
    }

    /// One EDEM cycle (paper 2.2-2.3):
    /// 1. rebuild the neighbour lists if an element moved more than half the skin;
    /// 2. pair pass: element contacts and pore springs at time t, cracks recorded (2.2, 2.4, 2.5);
    /// 3. element pass: resultants FX, FZ, M (2.2.13), body forces, integration (2.3);
    /// 4. advance the clock.
    pub fn step(&mut self) -> StepReport {
        let mut report = StepReport::default();
        let ledger = self.ledger.is_some();
        // 1. neighbours (and the packed pair data, if a stage added elements or pore springs)
        let (carried, closed_now) = self.restructure_and_carry();
        let fx = self.active;
        if self.needs_rebuild {
            self.neighbours.rebuild(&self.elements, &self.pore_springs);
            self.neighbours.built_at = self.step;
            report.rebuilt = true;
        }
        // 2. pairs
        let threads = self.pool_share.threads();
        pack_kinematics(&self.elements, &mut self.kinematics, self.isa, threads);
        self.ran = self.ran.or(fx);
        let (nb, nc) = (self.pore_springs.len(), self.neighbours.contacts.len());
        self.pair_force.resize(nb + nc, [0.0; 4]);
        let (bond_out, contact_out) = self.pair_force.split_at_mut(nb);
        // Sized always, so that the passes zip evenly; written only by the ledger's passes. A
        // pore spring set since the last step has no known strain.
        resize_groups(&mut self.bond_carry, nb);
        resize_groups(&mut self.contact_carry, nc);
        let (bb, cb) = (nb.div_ceil(BLOCK), nc.div_ceil(BLOCK));
        self.pair_sums.resize(bb + cb + 1, PairSums::default());
        self.element_sums.resize(
            self.elements.len().div_ceil(BLOCK),
            ElementEnergy::default(),
        );
        let (bond_sums, rest) = self.pair_sums.split_at_mut(bb);
        let (contact_sums, outside) = rest.split_at_mut(cb);
        outside[0] = PairSums {
            dashpot_after_last: closed_now,
            ..PairSums::default()
        };
        let input = PairInputs {
            kinematics: &self.kinematics,
            contact_table: &self.contact_table,
            pore_table: &self.pore_table,
            divisions: self.materials.len(),
            rate: 1.0 / self.config.dt,
            step: self.step,
            carried,
            isa: self.isa,
            threads,
        };
        let pores = &mut self.pore_springs;
        (report.breaks, report.pairs_in_lanes) = dispatch!(bond_pass [];
            [fx.friction, fx.contact_dashpots, fx.pore_springs, fx.pore_dashpots, fx.rotation,
                ledger];
            (&input, &self.bond_rest, pores, bond_out, &mut self.bond_carry, bond_sums));
        let contacts = &mut self.neighbours.contacts;
        report.pairs_in_lanes += dispatch!(contact_pass [];
            [fx.friction, fx.contact_dashpots, fx.rotation, ledger];
            (&input, contacts, contact_out, &mut self.contact_carry, contact_sums));
        self.carried = Carried {
            bond_dashpots: ledger && (fx.contact_dashpots || fx.pore_dashpots),
            bond_strains: ledger && fx.pore_springs,
            contact_dashpots: ledger && fx.contact_dashpots,
        };
        if report.breaks > 0 {
            self.record_breaks();
        }
        // 3. elements
        let input = ElementInputs {
            pair_force: &self.pair_force,
            gather: &self.neighbours.gather,
            x_ref: &self.neighbours.x_ref,
            z_ref: &self.neighbours.z_ref,
            dt: self.config.dt,
            gravity: self.config.gravity,
            global_damping: self.config.global_damping,
            isa: self.isa,
            threads,
        };
        let elements = &mut self.elements;
        let force = &mut self.force;
        let paper = self.config.integrator == Integrator::Paper;
        let moved = dispatch!(element_pass [];
            [paper, fx.rotation, fx.gravity, fx.global_damping, ledger];
            (&input, elements, force, &mut self.element_sums));
        if let Some(l) = &mut self.ledger {
            l.record(&self.pair_sums, &self.element_sums);
        }
        let half_skin = 0.5 * self.neighbours.skin;
        let crossed = moved > half_skin * half_skin;
        self.needs_rebuild = crossed || moved.is_nan();
        if crossed {
            // the steps since the build, this one included
            let steps = (self.step + 1).saturating_sub(self.neighbours.built_at);
            let (floor, cap) = (self.config.skin, self.config.skin_max);
            self.neighbours.adapt_skin(moved.sqrt(), steps, floor, cap);
        }
        // 4. clock
        self.step += 1;
        self.time = self.step as f64 * self.config.dt;
        report
    }

    /// Repacks the pair data if a stage added elements or pore springs, and says which of the
    /// last step's ledger carries this step's passes may read; the others are closed now,
    /// before their lists change (returned: the work they book, J).
    fn restructure_and_carry(&mut self) -> (Carried, f64) {
        let continues = self.ledger.as_ref().is_some_and(|l| l.steps > 0);
        let last = if continues {
            self.carried
        } else {
            Carried::default()
        };
        let restructure = self.force.len() != self.elements.len()
            || self.bond_rest.len() != self.pore_springs.len();
        if restructure {
            let closed = self.close_carries(last.bond_dashpots, last.contact_dashpots);
            self.restructure();
            let carried = Carried {
                bond_strains: last.bond_strains,
                ..Carried::default()
            };
            return (carried, closed);
        }
        let fx = self.active;
        let carried = Carried {
            bond_dashpots: last.bond_dashpots && (fx.contact_dashpots || fx.pore_dashpots),
            bond_strains: last.bond_strains,
            contact_dashpots: last.contact_dashpots && !self.needs_rebuild && fx.contact_dashpots,
        };
        let closed = self.close_carries(
            last.bond_dashpots && !carried.bond_dashpots,
            last.contact_dashpots && !carried.contact_dashpots,
        );
        (carried, closed)
    }

    /// The dashpots' work over the half step after the last step, for the carries that this
    /// step's passes will not read (their list is about to change, or their effect is off):
    /// from the elements' increments of the last step, as the passes would take it.
    fn close_carries(&self, bonds: bool, contacts: bool) -> f64 {
        let e = &self.elements;
        let rotation = self.active.rotation;
        let work = |carry: &DashpotCarry, i: usize, j: usize| {
            let turn = if rotation {
                e.radius[i] * e.step_dphi[i] + e.radius[j] * e.step_dphi[j]
            } else {
                0.0
            };
            carry.half_work(
                e.step_dx[i] - e.step_dx[j],
                e.step_dz[i] - e.step_dz[j],
                turn,
            )
        };
        let mut sum = 0.0;
        if bonds {
            for (k, bond) in self.bond_rest.iter().enumerate() {
                let carry = self.bond_carry[k / 4].dashpot.get(k % 4);
                sum += work(&carry, bond.i as usize, bond.j as usize);
            }
        }
        if contacts {
            let c = &self.neighbours.contacts;
            for (k, (&i, &j)) in c.i.iter().zip(&c.j).enumerate() {
                sum += work(
                    &self.contact_carry[k / 4].get(k % 4),
                    i as usize,
                    j as usize,
                );
            }
        }
        sum
    }

    /// Takes `steps` steps and returns the number of pore springs that cracked.
    pub fn run(&mut self, steps: u64) -> u64 {
        (0..steps).map(|_| self.step().breaks as u64).sum()
    }

    fn record_breaks(&mut self) {
        let p = &self.pore_springs;
        let e = &self.elements;
        for k in 0..p.len() {
            // cracks a stage made ([`PoreSpringSet::crack`]) are its own to record
            if p.broken_at_step[k] != self.step || p.cause[k] == Some(BreakCause::Incited) {
                continue;
            }
            let (i, j) = (p.i[k] as usize, p.j[k] as usize);
            self.events.push(BreakEvent {
                time: self.step as f64 * self.config.dt,
                step: self.step,
                pore_spring: k as u32,
                i: i as u32,
                j: j as u32,
                x: 0.5 * (e.x[i] + e.x[j]),
                z: 0.5 * (e.z[i] + e.z[j]),
                cause: p.cause[k].expect("a cracked pore spring has a cause"),
                normal_force: p.break_normal_force[k],
                shear_force: p.break_shear_force[k],
            });
        }
    }

    /// The cracks recorded since the last call, in (step, pore spring) order.
    pub fn take_break_events(&mut self) -> Vec<BreakEvent> {
        std::mem::take(&mut self.events)
    }

    /// The reaction sums FX, FZ over a group of elements: the pair forces on them in the last
    /// step, summed in the group's order.
    pub fn reaction(&self, members: &[u32]) -> (f64, f64) {
        members.iter().fold((0.0, 0.0), |(x, z), &m| {
            let f = self.force[m as usize];
            (x + f[0], z + f[1])
        })
    }

    /// Mean speed of the inner (free) elements, m/s: the at-rest test compares it with a
    /// threshold (the paper: about 4 mm/s).
    pub fn mean_free_speed(&self) -> f64 {
        let e = &self.elements;
        let (sum, count) = (0..e.len())
            .filter(|&i| !e.motion[i].is_support())
            .fold((0.0, 0usize), |(s, c), i| {
                (s + e.vx[i].hypot(e.vz[i]), c + 1)
            });
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// Whether the model is at rest: mean inner-element speed below `threshold` (m/s).
    pub fn is_at_rest(&self, threshold: f64) -> bool {
        self.mean_free_speed() < threshold
    }

    /// Kinetic energy of the model, translational and rotational, J (masses are per disc).
    pub fn kinetic_energy(&self) -> f64 {
        let e = &self.elements;
        (0..e.len())
            .map(|i| {
                0.5 * e.mass[i] * (e.vx[i] * e.vx[i] + e.vz[i] * e.vz[i])
                    + 0.5 * e.inertia[i] * e.omega[i] * e.omega[i]
            })
            .sum()
    }
}

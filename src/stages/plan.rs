//! What a stage's parameters say before anything runs: the model it hands on (its size, its
//! groups, its extent, from the parameters alone) and the work it plans (time steps, memory).
//! The pipeline plans every stage against the plans of the stages it needs and against the
//! budget before the first stage starts (`pipeline/budget.rs`), so a group that the model will
//! not have, a count larger than the model, or a run of 1e12 steps is refused at once, with
//! the field that causes it, instead of after its upstream stages ran or never.

use crate::kernel::Material;
use crate::stages::ParamError;
use crate::stages::params::Params;

/// The model a stage hands on, as far as its parameters tell.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelShape {
    /// Its elements (walls, supports and frame included).
    pub elements: u64,
    /// Its pore springs: exact for a bonded lattice, an upper bound otherwise (0 unbonded).
    pub pore_springs: u64,
    /// Whether `pore_springs` is exact.
    pub pore_springs_exact: bool,
    /// The groups its elements belong to.
    pub groups: &'static [&'static str],
    /// The range of its element centres along x, m.
    pub x: (f64, f64),
    /// The range of its element centres along z, m.
    pub z: (f64, f64),
    /// The typical distance between neighbouring centres, m.
    pub spacing: f64,
    /// Its material (division 0).
    pub material: Material,
    /// The smallest element mass, kg.
    pub min_mass: f64,
    /// The smallest element radius, m.
    pub min_radius: f64,
    /// The area its inner discs cover, m^2.
    pub disc_area: f64,
    /// The lattice it was built as, if it is one (bond counts its pore springs exactly).
    pub lattice: Option<LatticeShape>,
}

/// A square lattice's parameters, enough to rebuild it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeShape {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub columns: usize,
    /// Element radius, m.
    pub radius: f64,
    /// Centre spacing, m.
    pub spacing: f64,
    /// The supports (bottom row, top row, end columns).
    pub supports: crate::kernel::LatticeSupports,
}

impl ModelShape {
    /// Refuses a group the model will not have; `field` names the parameter.
    pub fn has_group(&self, field: &str, group: &str) -> Result<(), ParamError> {
        if self.groups.contains(&group) {
            return Ok(());
        }
        let hint = crate::words::suggestion(group, self.groups.iter().copied());
        Err(ParamError::new(
            field,
            format!(
                "the model has no group '{group}' (its groups: {}){hint}",
                self.groups.join(", ")
            ),
        ))
    }

    /// Refuses a place outside the model's centres by more than `margin` spacings.
    pub fn within_x(&self, field: &str, x: f64, margin: f64) -> Result<(), ParamError> {
        self.within(field, "x", x, self.x, margin)
    }

    /// Refuses a height outside the model's centres by more than `margin` spacings.
    pub fn within_z(&self, field: &str, z: f64, margin: f64) -> Result<(), ParamError> {
        self.within(field, "z", z, self.z, margin)
    }

    fn within(
        &self,
        field: &str,
        axis: &str,
        v: f64,
        (low, high): (f64, f64),
        margin: f64,
    ) -> Result<(), ParamError> {
        let pad = margin * self.spacing;
        if v.is_finite() && v >= low - pad && v <= high + pad {
            return Ok(());
        }
        Err(ParamError::new(
            field,
            format!(
                "{axis} = {} m lies outside the model, whose element centres span {axis} = {low} \
                 to {high} m",
                num(v)
            ),
        ))
    }

    /// Refuses a displacement larger than the model itself.
    pub fn within_size(&self, field: &str, displacement: f64) -> Result<(), ParamError> {
        let size = (self.x.1 - self.x.0).max(self.z.1 - self.z.0) + self.spacing;
        if displacement.abs() <= size {
            return Ok(());
        }
        Err(ParamError::new(
            field,
            format!(
                "{} m is more than the model's size ({size} m)",
                num(displacement)
            ),
        ))
    }

    /// Refuses a count of pore springs larger than the model has.
    pub fn has_pore_springs(&self, field: &str, count: usize) -> Result<(), ParamError> {
        if (count as u64) < self.pore_springs || self.pore_springs == 0 && !self.pore_springs_exact
        {
            return Ok(());
        }
        let (how, n) = if self.pore_springs_exact {
            ("", self.pore_springs)
        } else {
            ("at most ", self.pore_springs)
        };
        Err(ParamError::new(
            field,
            format!(
                "{count} is not fewer than the model's pore springs ({how}{n}): it would break \
                 every one of them"
            ),
        ))
    }
}

/// The work a stage plans.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Work {
    /// Time steps, at most.
    pub steps: u64,
    /// The field whose value sets most of them (`limits.duration`), "" for none.
    pub steps_field: String,
    /// How they come about, in words ("duration 1.5 s / dt 1e-4 s").
    pub steps_why: String,
    /// Memory its model needs while it runs, bytes, about.
    pub memory: u64,
    /// The field that sets the model's size (`columns`), "" when it is the model given.
    pub memory_field: String,
    /// The steps of the longest phase so far.
    phase_max: u64,
    /// The time step of its phases, s (0 when it has none).
    pub dt: f64,
}

impl Work {
    /// No steps; a model of `memory` bytes whose size `field` sets.
    pub fn model(memory: u64, field: &str) -> Work {
        Work {
            memory,
            memory_field: field.to_string(),
            ..Work::default()
        }
    }

    /// Adds the steps of a phase of `time` seconds at `dt`, set by `field`; the phase with
    /// the most steps names the field.
    pub fn phase(&mut self, field: &str, what: &str, time: f64, dt: f64) {
        self.dt = dt;
        let steps = steps_for(time, dt);
        if steps >= self.phase_max {
            self.phase_max = steps;
            self.steps_field = field.to_string();
            self.steps_why = format!("{what} {} s / dt {} s", num(time), num(dt));
        }
        self.steps = self.steps.saturating_add(steps);
    }

    /// The same work repeated `n` times (trials, pairs), the field naming the repetition.
    pub fn repeated(mut self, n: usize, field: &str) -> Work {
        if n > 1 {
            self.steps = self.steps.saturating_mul(n as u64);
            self.steps_why = format!("{} x {n} ({field})", self.steps_why);
        }
        self
    }

    /// Adds another's steps.
    pub fn then(mut self, other: Work) -> Work {
        if other.phase_max > self.phase_max {
            self.phase_max = other.phase_max;
            self.steps_field = other.steps_field;
            self.steps_why = other.steps_why;
        }
        self.steps = self.steps.saturating_add(other.steps);
        self.memory = self.memory.max(other.memory);
        self
    }
}

/// A number as a person reads it: 0.5, 1500, 1e-9, 1e300 (not 0.000000001 or 300 digits).
pub fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Whole steps to cover `time` at `dt`, saturating (1e300 s is `u64::MAX` steps).
pub fn steps_for(time: f64, dt: f64) -> u64 {
    let s = (time / dt).ceil();
    if s.is_finite() && s < u64::MAX as f64 {
        s.max(0.0) as u64
    } else {
        u64::MAX
    }
}

/// Memory of a running model: its elements and pore springs in the kernel (state, forces,
/// neighbour lists, the guards' last good state) and in its tables, bytes, about: a lattice
/// of 100 x 1,000 elements with its 196,704 pore springs peaked at 282 MB while pressed (the
/// estimate: 280 MB).
pub fn model_memory(elements: u64, pore_springs: u64) -> u64 {
    elements
        .saturating_mul(BYTES_PER_ELEMENT)
        .saturating_add(pore_springs.saturating_mul(BYTES_PER_PORE_SPRING))
}

/// Bytes per element of a running model, about.
pub const BYTES_PER_ELEMENT: u64 = 1800;
/// Bytes per pore spring of a running model, about.
pub const BYTES_PER_PORE_SPRING: u64 = 500;

/// A stage's plan.
#[derive(Clone, Debug, Default)]
pub struct Plan {
    /// The model it hands on (None: none, or the one it was given unchanged in size).
    pub model: Option<ModelShape>,
    /// The work it plans.
    pub work: Work,
}

/// What a kind plans from: its parameters, the model of the first stage it needs that hands
/// one on, and the names of the stages it needs.
pub struct PlanInput<'a> {
    /// Its parameters, resolved.
    pub params: &'a dyn Params,
    /// The model it is given.
    pub model: Option<&'a ModelShape>,
    /// The stages it needs, by name.
    pub needs: &'a [String],
}

impl PlanInput<'_> {
    /// The parameters as the kind's own type (the pipeline parsed them with its kind).
    pub fn params<P: 'static>(&self) -> Result<&P, ParamError> {
        self.params
            .as_any()
            .downcast_ref::<P>()
            .ok_or_else(|| ParamError::new("", "parameters of another kind"))
    }

    /// A dynamic stage's parameters.
    pub fn dynamic<P: 'static>(
        &self,
    ) -> Result<(&crate::stages::params::Integration, &P), ParamError> {
        let d = self.params::<crate::stages::params::Dynamic<P>>()?;
        Ok((&d.integration, &d.params))
    }

    /// The model it is given; a kind that needs one says so.
    pub fn model(&self) -> Result<&ModelShape, ParamError> {
        self.model
            .ok_or_else(|| ParamError::new("needs", "none of the stages it needs hands on a model"))
    }
}

/// How a kind plans.
pub type PlanFn = fn(&PlanInput) -> Result<Plan, ParamError>;

/// The plan of a kind that runs no model: nothing.
pub fn nothing(_: &PlanInput) -> Result<Plan, ParamError> {
    Ok(Plan::default())
}

/// What every dynamic stage plans alike: the model it is given, the memory that model needs,
/// and its time step against the model's fastest pair mode. Two equal elements joined by one
/// spring k oscillate at omega^2 = 2k/m, and leapfrog is unstable above omega*dt = 2 whatever
/// the rest of the scene, so a dt above 2/omega is refused here; the kernel's bound, which
/// sees every contact, is checked again when the stage starts.
pub fn dynamic_base<'a>(
    input: &'a PlanInput,
    integration: &crate::stages::params::Integration,
) -> Result<(&'a ModelShape, Work), ParamError> {
    let model = input.model()?;
    let m = &model.material;
    let k = if model.pore_springs > 0 {
        m.element_normal_stiffness.max(m.pore_normal_stiffness)
    } else {
        m.element_normal_stiffness
    };
    let omega = (2.0 * k / model.min_mass).sqrt();
    let limit = 2.0 / omega;
    // A dt_fraction stage plans with a twentieth of the pair limit as the model's bound. The
    // kernel's bound sees every contact, the shear springs with the elements' rotation and the
    // dashpots: on the paper's models it is 0.065 (the pre-sheared crust), 0.080 (the fault
    // lattice, at radius 2.5 m and 1.25 m alike) and 0.12 (the compressed packing) of the pair
    // limit, so a twentieth over- rather than under-estimates the steps; a model whose bound is
    // lower still is refused when the stage loads it (`Integration::within_plan`), so a stage
    // never takes more steps than its budget was checked for.
    let dt = integration.plan_bound(0.05 * limit);
    let verlet = integration
        .integrator
        .is_none_or(|i| i == crate::stages::params::IntegratorName::Verlet);
    if verlet && dt > limit {
        return Err(ParamError::new(
            "dt",
            format!(
                "{} s is above {limit:.3e} s, where two of the model's elements joined by one \
                 spring (k = {k:e} N/m, m = {:.4e} kg) already blow up (omega*dt > 2); lower it",
                num(dt),
                model.min_mass
            ),
        ));
    }
    let work = Work::model(model_memory(model.elements, model.pore_springs), "");
    Ok((model, work))
}

/// Refuses a boundary speed that moves elements by more than the smallest radius in one step:
/// they would pass through their neighbours between two force evaluations. (A speed below
/// that but above `guards.step_fraction` of the radius is left to the guard, which stops the
/// stage with its diagnosis and last good state.)
pub fn check_speed(
    field: &str,
    speed: f64,
    model: &ModelShape,
    integration: &crate::stages::params::Integration,
) -> Result<(), ParamError> {
    let dt = integration.dt();
    if speed * dt <= model.min_radius {
        return Ok(());
    }
    Err(ParamError::new(
        field,
        format!(
            "moves elements {:.3e} m per step (dt {} s), more than the smallest radius \
             ({:.4e} m): they would pass through each other; lower it",
            speed * dt,
            num(dt),
            model.min_radius
        ),
    ))
}

/// Refuses discs whose mass, moment of inertia or spring frequency are not finite and
/// positive: the derived values of a geometry stage (2.3.2: m = rho*pi*r^2, I = m*r^2/2).
pub fn check_discs(field: &str, material: &Material, radius: f64) -> Result<f64, ParamError> {
    let mass = material.density * std::f64::consts::PI * radius * radius;
    let inertia = 0.5 * mass * radius * radius;
    let omega2 = material.element_normal_stiffness / mass;
    let fine = |v: f64| v.is_finite() && v > 0.0;
    if fine(mass) && fine(inertia) && fine(omega2) {
        return Ok(mass);
    }
    Err(ParamError::new(
        field,
        format!(
            "{} m gives discs of mass {mass:e} kg (rho*pi*r^2 with rho = {} kg/m^2), \
             moment of inertia {inertia:e} kg m^2 and k_en/m = {omega2:e} 1/s^2: each must be \
             finite and > 0",
            num(radius),
            material.density
        ),
    ))
}

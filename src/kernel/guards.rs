//! Runtime guards: cheap checks, every few hundred steps, that stop a run going bad before it
//! writes anything, with a diagnosis (what, where, when, the likely cause and the dt that would
//! be stable).
//!
//! - a position or velocity that is not finite;
//! - an element that moved more than a fraction of its radius in one step (an explicit scheme
//!   only resolves motions much smaller than the elements);
//! - two elements, one of them free, overlapping by more than a fraction of the smaller radius
//!   (20% before the first step: a bad placement; 50% later: elements passing into each
//!   other);
//! - with the energy ledger: stored energy above what was there plus the work put in, by more
//!   than a margin of the energies involved;
//! - kinetic energy growing by more than a factor over each of a few consecutive windows while
//!   nothing drives the model (no moving support or anchor, no gravity). A rupture grows its
//!   kinetic energy fast once, as it starts; a numerical instability grows it by the same
//!   factor window after window.
//!
//! The guard also keeps the state of its last passing check, for the diagnostic folder.

use super::elements::Motion;
use super::integrators::Integrator;
use super::simulation::{Simulation, Snapshot};

/// The thresholds of the guards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuardLimits {
    /// Steps between checks.
    pub every: u64,
    /// Most displacement in one step over the element's radius.
    pub step_fraction: f64,
    /// Most overlap r_i + r_j - R over the smaller radius before the first step: a placement
    /// that overlaps more is refused.
    pub initial_overlap_fraction: f64,
    /// Most overlap r_i + r_j - R over the smaller radius during a run: elements passing into
    /// each other.
    pub overlap_fraction: f64,
    /// With the ledger: most balance error over the largest energy involved.
    pub energy_margin: f64,
    /// Without the ledger: a window whose kinetic energy grows by more than this is growing.
    pub runaway_factor: f64,
    /// Steps per window.
    pub runaway_window: u64,
    /// Growing windows in a row that stop the run.
    pub runaway_windows: u32,
}

impl Default for GuardLimits {
    fn default() -> Self {
        GuardLimits {
            every: 256,
            step_fraction: 0.1,
            initial_overlap_fraction: 0.2,
            overlap_fraction: 0.5,
            energy_margin: 0.1,
            runaway_factor: 10.0,
            runaway_window: 1024,
            runaway_windows: 3,
        }
    }
}

/// Why a guard stopped a run.
#[derive(Clone, Debug, PartialEq)]
pub struct GuardTrip {
    /// The step at which the check failed.
    pub step: u64,
    /// Its time, s.
    pub time: f64,
    /// The quantity that failed ("x", "step displacement", "overlap", ...).
    pub quantity: String,
    /// The elements concerned (at most a few).
    pub elements: Vec<u32>,
    /// Its value.
    pub value: f64,
    /// The limit it crossed.
    pub limit: f64,
    /// What went wrong and the likely cause, in full.
    pub diagnosis: String,
}

impl std::fmt::Display for GuardTrip {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.diagnosis)
    }
}

/// The guards of one run.
#[derive(Clone, Debug)]
pub struct Guard {
    /// The thresholds.
    pub limits: GuardLimits,
    window_step: Option<u64>,
    window_kinetic: f64,
    window_peak: f64,
    growing: u32,
    checks: u64,
    domain: Option<[f64; 4]>,
    outside: Vec<u32>,
    last_good: Option<Snapshot>,
}

impl Guard {
    /// Guards with these limits.
    pub fn new(limits: GuardLimits) -> Guard {
        Guard {
            limits,
            window_step: None,
            window_kinetic: f64::NAN,
            window_peak: 0.0,
            growing: 0,
            checks: 0,
            domain: None,
            outside: Vec::new(),
            last_good: None,
        }
    }

    /// Checks after a step when it is time to.
    pub fn after_step(&mut self, sim: &Simulation) -> Result<(), GuardTrip> {
        if sim.step.is_multiple_of(self.limits.every.max(1)) {
            self.check(sim)
        } else {
            Ok(())
        }
    }

    /// Checks now. On success the state is kept as the last good one.
    pub fn check(&mut self, sim: &Simulation) -> Result<(), GuardTrip> {
        self.checks += 1;
        not_finite(sim)
            .or_else(|| large_step(sim, &self.limits))
            .or_else(|| deep_overlap(sim, &self.limits, self.checks == 1))
            .or_else(|| self.energy(sim))
            .map_or(Ok(()), Err)?;
        self.note_outside(sim);
        self.last_good = Some(sim.snapshot());
        Ok(())
    }

    /// Checks made so far.
    pub fn checks(&self) -> u64 {
        self.checks
    }

    /// The state at the last passing check.
    pub fn last_good(&self) -> Option<&Snapshot> {
        self.last_good.as_ref()
    }

    /// Elements outside the domain at the last check: the bounding box of the model at the
    /// first check, widened by its own size on every side.
    pub fn outside(&self) -> &[u32] {
        &self.outside
    }

    fn note_outside(&mut self, sim: &Simulation) {
        let e = &sim.elements;
        let domain = *self.domain.get_or_insert_with(|| {
            let (mut x0, mut x1, mut z0, mut z1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for i in 0..e.len() {
                x0 = x0.min(e.x[i] - e.radius[i]);
                x1 = x1.max(e.x[i] + e.radius[i]);
                z0 = z0.min(e.z[i] - e.radius[i]);
                z1 = z1.max(e.z[i] + e.radius[i]);
            }
            let (w, h) = ((x1 - x0).max(0.0), (z1 - z0).max(0.0));
            [x0 - w, x1 + w, z0 - h, z1 + h]
        });
        self.outside = (0..e.len())
            .filter(|&i| {
                !(e.x[i] >= domain[0]
                    && e.x[i] <= domain[1]
                    && e.z[i] >= domain[2]
                    && e.z[i] <= domain[3])
            })
            .map(|i| i as u32)
            .collect();
    }

    fn energy(&mut self, sim: &Simulation) -> Option<GuardTrip> {
        if let Some(ledger) = sim.energy() {
            let relative = ledger.relative_balance_error();
            if relative > self.limits.energy_margin {
                let what = format!(
                    "the stored energy {:.4e} J exceeds the energy there at the start plus the \
                     work put in minus what was dissipated by {:.4e} J, {:.1}% of the largest \
                     energy involved (the margin is {:.1}%)",
                    ledger.stored(),
                    ledger.balance_error(),
                    100.0 * relative,
                    100.0 * self.limits.energy_margin
                );
                return Some(trip(
                    sim,
                    "energy balance",
                    Suspect::Integration,
                    vec![],
                    relative,
                    self.limits.energy_margin,
                    &what,
                ));
            }
        }
        self.runaway(sim)
    }

    /// Kinetic energy growing window after window with nothing driving the model. Each window
    /// is judged by the largest kinetic energy sampled at its checks, so that the phase of a
    /// few dominant modes does not hide the growth.
    fn runaway(&mut self, sim: &Simulation) -> Option<GuardTrip> {
        let driven = sim.config().effects.gravity
            || sim.elements.motion.iter().any(|m| match m {
                Motion::Prescribed { vx, vz } => *vx != 0.0 || *vz != 0.0,
                Motion::Anchored(a) => a.vx != 0.0 || a.vz != 0.0,
                Motion::Free => false,
            });
        let kinetic = sim.kinetic_energy();
        let Some(start) = self.window_step.filter(|_| !driven) else {
            self.window_step = Some(sim.step);
            self.window_kinetic = f64::NAN;
            self.window_peak = kinetic;
            self.growing = 0;
            return None;
        };
        self.window_peak = self.window_peak.max(kinetic);
        if sim.step - start < self.limits.runaway_window {
            return None;
        }
        let (before, now) = (self.window_kinetic, self.window_peak);
        let grew = now > self.limits.runaway_factor * before;
        self.growing = if grew { self.growing + 1 } else { 0 };
        self.window_step = Some(sim.step);
        self.window_kinetic = now;
        self.window_peak = kinetic;
        if self.growing >= self.limits.runaway_windows {
            let what = format!(
                "the kinetic energy ran away with nothing driving the model: its peak grew by \
                 more than {}x in each of {} windows of {} steps in a row (the last from \
                 {before:.4e} J to {now:.4e} J)",
                self.limits.runaway_factor, self.growing, self.limits.runaway_window
            );
            return Some(trip(
                sim,
                "kinetic energy growth",
                Suspect::Integration,
                vec![],
                now / before,
                self.limits.runaway_factor,
                &what,
            ));
        }
        None
    }
}

fn not_finite(sim: &Simulation) -> Option<GuardTrip> {
    let e = &sim.elements;
    for i in 0..e.len() {
        for (name, v) in [
            ("x", e.x[i]),
            ("z", e.z[i]),
            ("vx", e.vx[i]),
            ("vz", e.vz[i]),
            ("omega", e.omega[i]),
        ] {
            if !v.is_finite() {
                let what = format!("element {i} has {name} = {v}");
                return Some(trip(
                    sim,
                    name,
                    Suspect::Integration,
                    vec![i as u32],
                    v,
                    f64::MAX,
                    &what,
                ));
            }
        }
    }
    None
}

fn large_step(sim: &Simulation, limits: &GuardLimits) -> Option<GuardTrip> {
    let e = &sim.elements;
    let mut worst: Option<(usize, f64)> = None;
    for i in 0..e.len() {
        let fraction = e.step_dx[i].hypot(e.step_dz[i]) / e.radius[i];
        if fraction > limits.step_fraction && worst.is_none_or(|(_, w)| fraction > w) {
            worst = Some((i, fraction));
        }
    }
    let (i, fraction) = worst?;
    let support = matches!(e.motion[i], Motion::Prescribed { .. });
    let what = format!(
        "{} {i} (radius {} m, at x = {:.4e} m, z = {:.4e} m) moved {:.4e} m in one step, \
         {:.1}% of its radius (the limit is {:.1}%), at {:.4e} m/s",
        if support {
            "support element"
        } else {
            "element"
        },
        e.radius[i],
        e.x[i],
        e.z[i],
        fraction * e.radius[i],
        100.0 * fraction,
        100.0 * limits.step_fraction,
        e.vx[i].hypot(e.vz[i])
    );
    let suspect = if support {
        Suspect::DrivenSupport
    } else {
        Suspect::Ejected
    };
    Some(trip(
        sim,
        "step displacement",
        suspect,
        vec![i as u32],
        fraction,
        limits.step_fraction,
        &what,
    ))
}

/// The deepest overlap above the limit: at the guard's first check (before it has seen a
/// step) the placement's limit, later the running one.
fn deep_overlap(sim: &Simulation, limits: &GuardLimits, first: bool) -> Option<GuardTrip> {
    let e = &sim.elements;
    let p = &sim.pore_springs;
    let c = &sim.neighbours.contacts;
    let pairs = p.i.iter().zip(&p.j).chain(c.i.iter().zip(&c.j));
    let limit = if first {
        limits.initial_overlap_fraction
    } else {
        limits.overlap_fraction
    };
    let mut worst: Option<(u32, u32, f64)> = None;
    for (&i, &j) in pairs {
        let (a, b) = (i as usize, j as usize);
        if e.motion[a].is_support() && e.motion[b].is_support() {
            continue; // walls that overlap each other hold nothing in between
        }
        let distance = (e.x[b] - e.x[a]).hypot(e.z[b] - e.z[a]);
        let fraction = (e.radius[a] + e.radius[b] - distance) / e.radius[a].min(e.radius[b]);
        if fraction > limit && worst.is_none_or(|w| fraction > w.2) {
            worst = Some((i, j, fraction));
        }
    }
    let (i, j, fraction) = worst?;
    let what = format!(
        "elements {i} and {j} overlap by {:.1}% of the smaller radius (the limit is {:.1}%{})",
        100.0 * fraction,
        100.0 * limit,
        if first { " before the first step" } else { "" }
    );
    let suspect = if first {
        Suspect::Placement
    } else {
        Suspect::Overload
    };
    Some(trip(
        sim,
        "overlap",
        suspect,
        vec![i, j],
        fraction,
        limit,
        &what,
    ))
}

/// What a guard suspects when dt is within the stability bound.
#[derive(Clone, Copy, PartialEq)]
enum Suspect {
    /// A placement that overlaps before the first step.
    Placement,
    /// Loads too large for the contact stiffness.
    Overload,
    /// A prescribed support moving too far per step.
    DrivenSupport,
    /// An element moving too far per step.
    Ejected,
    /// Energy gained: the integrator or the dt.
    Integration,
}

/// A trip with the diagnosis: what, when, and the likely cause with the stable dt (a dt above
/// the bound first, else what the guard suspects).
fn trip(
    sim: &Simulation,
    quantity: &str,
    suspect: Suspect,
    elements: Vec<u32>,
    value: f64,
    limit: f64,
    what: &str,
) -> GuardTrip {
    let bound = sim.stability();
    let dt = sim.config().dt;
    let cause = if dt > bound.limit() {
        format!(
            "Likely cause: dt = {dt:.4e} s is above the stability bound {:.4e} s of the '{}' \
             integrator, set by element {} (division {}, radius {} m) with an effective \
             stiffness of {:.4e} N/m and damping ratio {:.3}; use dt <= {:.4e} s.",
            bound.dt_max,
            bound.integrator.name(),
            bound.element,
            bound.division,
            bound.radius,
            bound.stiffness,
            bound.damping_ratio,
            bound.limit()
        )
    } else if suspect == Suspect::Placement {
        "Likely cause: the initial placement overlaps; place the elements without overlaps \
         or relax them with conventional DEM (a `compress` stage) before bonding."
            .to_string()
    } else if suspect == Suspect::Overload {
        "Likely cause: loads too large for the element stiffness k_en (or too fast a driving \
         rate), so that elements pass into each other."
            .to_string()
    } else if suspect == Suspect::DrivenSupport {
        format!(
            "Likely cause: the support is driven too fast for dt = {dt:.4e} s; lower the drive \
             rate or dt so that it moves well under a tenth of its radius per step."
        )
    } else if suspect == Suspect::Ejected {
        format!(
            "Likely cause: an element ejected at high speed, or a dt too large for the motion \
             (dt = {dt:.4e} s is within the stability bound {:.4e} s); a smaller dt resolves it.",
            bound.limit()
        )
    } else if sim.config().integrator == Integrator::Paper {
        "Likely cause: the 'paper' integrator gains energy by sqrt(1 + (omega dt)^2/2) per step \
         when undamped; use 'verlet', add damping or lower dt."
            .to_string()
    } else if dt > 0.3 * bound.limit() {
        format!(
            "Likely cause: dt = {dt:.4e} s is {:.0}% of the stability bound {:.4e} s: stable, \
             but contacts that open and close within a step carry a large energy error that \
             close to the bound; dt <= {:.4e} s (30% of the bound) keeps it small.",
            100.0 * dt / bound.limit(),
            bound.limit(),
            0.3 * bound.limit()
        )
    } else {
        format!(
            "dt = {dt:.4e} s is within the stability bound {:.4e} s; look for a stiffness or \
             load that changed during the run.",
            bound.limit()
        )
    };
    GuardTrip {
        step: sim.step,
        time: sim.time,
        quantity: quantity.to_string(),
        elements,
        value,
        limit,
        diagnosis: format!(
            "guard '{quantity}' stopped the run at step {} (t = {:.6} s): {what}. {cause}",
            sim.step, sim.time
        ),
    }
}

//! The energy ledger: where the energy of a scene is and where it went, computed only when the
//! scene asks for it (`SceneConfig::energy_ledger`; the passes are specialised on it, so a scene
//! without it runs the same code as before the ledger existed).
//!
//! Stored energy at step n:
//! - kinetic, translational and rotational. With leapfrog the velocities live at half steps and
//!   we take 1/2 m v(t - dt/2).v(t + dt/2): with it, the leapfrog energy of a linear system is
//!   conserved exactly (its "shadow" energy), so the balance error measures only what is not
//!   linear or not conservative.
//! - strain: element springs 1/2 k_en overlap^2 + f_es^2/(2 k_es) (2.2.5, 2.2.10); pore
//!   springs 1/2 k_pn (L - R)^2 + 1/2 k_ps c_s'^2 while intact (2.5.1, 2.5.5), their compressive
//!   and frictional part once cracked; anchors 1/2 k |x - a|^2.
//!
//! Flows, each from its own formula (none is a residual):
//! - work put in by moving supports, by moving anchors (through their springs, and through their
//!   dashpots over the anchor's own motion) and by gravity, by the trapezoidal rule
//!   1/2 F(t).(du(t - dt) + du(t)) that makes the leapfrog balance exact for linear forces;
//! - dashpots (contact and pore, 2.2.5b, 3.1.6c) and the anchor dashpots: their force at a step
//!   times half the relative motion of the step before and half of the step after;
//! - global damping (4.2): eta m |v_mean|^2 dt, v_mean the mean of the old and the new velocity
//!   (the centred form the integrator uses);
//! - friction (2.2.11): a capped shear spring loses the work done on it in the step minus what
//!   it stores ([`sliding_loss`]); a contact that opens loses its f_es^2/(2 k_s);
//! - breaking (2.4.4, 2.4.5): what the pore spring held minus what the cracked spring holds,
//!   with the spring's work over the half steps around its last intact force taken as the
//!   leapfrog takes it (`pore_law::pore_spring`).
//!
//! Balance: (kinetic + strain) - (initial + work in - dissipated), reported absolute and relative
//! to the largest of the energies involved. All sums are in index order on one thread: the same
//! bits for any thread count.

/// One pair's share of the ledger in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairEnergy {
    /// Strain of the element contact, J.
    pub element_strain: f64,
    /// Strain of the pore spring, J.
    pub pore_strain: f64,
    /// Dissipated by its dashpots over the half step before, J: half their force times the
    /// last step's relative motion.
    pub dashpot_before: f64,
    /// Dissipated by its dashpots over the half step after, J (set after the element pass).
    pub dashpot_after: f64,
    /// Normal dashpot force, N (compression positive), for `dashpot_after`.
    pub dashpot_normal_force: f64,
    /// Shear dashpot force, N, for `dashpot_after`.
    pub dashpot_shear_force: f64,
    /// The pair's direction at this step.
    pub nx: f64,
    /// The pair's direction at this step.
    pub nz: f64,
    /// Dissipated by friction in this step, J.
    pub friction: f64,
    /// Released by a pore spring cracking in this step, J.
    pub released: f64,
    /// The intact pore spring's shear displacement s at this step, m (0 otherwise): what a
    /// crack at the next step needs to book the work of its last half step.
    pub pore_shear_strain: f64,
}

impl PairEnergy {
    /// Adds a dashpot's forces (normal and shear, N) acting on the pair's relative motion of
    /// the last step (`approach`, `slip`, m).
    #[inline(always)]
    pub fn dashpot(&mut self, normal_force: f64, shear_force: f64, approach: f64, slip: f64) {
        self.dashpot_normal_force += normal_force;
        self.dashpot_shear_force += shear_force;
        self.dashpot_before += 0.5 * (normal_force * approach + shear_force * slip);
    }

    /// The work of its dashpot forces over the step after, from the elements' new increments
    /// (i's minus j's, `ddx`, `ddz`, and r_i dphi_i + r_j dphi_j): half of it is dissipated
    /// in the half step after.
    #[inline(always)]
    pub fn close(&mut self, ddx: f64, ddz: f64, rotation: f64) {
        let approach = ddx * self.nx + ddz * self.nz;
        let slip = -ddx * self.nz + ddz * self.nx + rotation;
        self.dashpot_after =
            0.5 * (self.dashpot_normal_force * approach + self.dashpot_shear_force * slip);
    }
}

/// f^2/(2k), the energy of a spring of stiffness k carrying f (0 for k = 0).
#[inline(always)]
pub fn spring_energy(force: f64, stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        0.5 * force * force / stiffness
    } else {
        0.0
    }
}

/// What a capped shear spring dissipates: it held `old` and would now hold `trial` but holds
/// `limit` (>= 0). Over the step the force went from `old` to the cap while the spring
/// stretched by (trial - old)/k: its work, (old + cap)/2 times that stretch, minus the change
/// of its stored energy.
#[inline(always)]
pub fn sliding_loss(old: f64, trial: f64, limit: f64, stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        let cap = limit.copysign(trial);
        0.5 * (old + cap) * (trial - cap) / stiffness
    } else {
        0.0
    }
}

/// One element's share of the ledger in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElementEnergy {
    /// 1/2 m v_old.v_new, J.
    pub kinetic: f64,
    /// 1/2 I omega_old omega_new, J.
    pub rotational: f64,
    /// Strain of its anchor spring, J.
    pub anchor_strain: f64,
    /// Its flows over the half step before (force now times half the last step's
    /// displacement), J.
    pub before: ElementFlows,
    /// Its flows over the half step after, J.
    pub after: ElementFlows,
}

/// The flows an element computes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElementFlows {
    /// Work done on the model by a moving support, J.
    pub support_work: f64,
    /// Work of gravity, J.
    pub gravity_work: f64,
    /// Work done by a moving anchor, J.
    pub anchor_work: f64,
    /// Dissipated by global damping and an anchor dashpot, J.
    pub damping: f64,
}

/// The flows of one step (or their running sums).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flows {
    /// Work by moving supports, J.
    pub support_work: f64,
    /// Work by gravity, J.
    pub gravity_work: f64,
    /// Work by moving anchors, J.
    pub anchor_work: f64,
    /// Dashpots, J.
    pub dashpot: f64,
    /// Global damping and anchor dashpots, J.
    pub damping: f64,
    /// Friction, J.
    pub friction: f64,
    /// Pore springs cracking, J.
    pub released: f64,
}

impl Flows {
    fn add(&mut self, o: &Flows, w: f64) {
        self.support_work += w * o.support_work;
        self.gravity_work += w * o.gravity_work;
        self.anchor_work += w * o.anchor_work;
        self.dashpot += w * o.dashpot;
        self.damping += w * o.damping;
        self.friction += w * o.friction;
        self.released += w * o.released;
    }

    /// Work put in, J.
    pub fn work_in(&self) -> f64 {
        self.support_work + self.gravity_work + self.anchor_work
    }

    /// Energy taken out, J.
    pub fn dissipated(&self) -> f64 {
        self.dashpot + self.damping + self.friction + self.released
    }
}

/// The state of the ledger after a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyLedger {
    /// Steps counted since the ledger started.
    pub steps: u64,
    /// Translational kinetic energy, J.
    pub kinetic: f64,
    /// Rotational kinetic energy, J.
    pub rotational: f64,
    /// Strain of element springs, J.
    pub element_strain: f64,
    /// Strain of pore springs, J.
    pub pore_strain: f64,
    /// Strain of anchor springs, J.
    pub anchor_strain: f64,
    /// Stored energy when the ledger started, J.
    pub initial: f64,
    /// Flows since the ledger started, J.
    pub flows: Flows,
    /// Most |stored| or |flow| seen, J: the scale of the relative balance error.
    pub scale: f64,
    first_before: Flows,
    sum: Flows,
}

impl EnergyLedger {
    /// Stored energy now, J.
    pub fn stored(&self) -> f64 {
        self.kinetic + self.rotational + self.element_strain + self.pore_strain + self.anchor_strain
    }

    /// Stored now minus (initial + work in - dissipated), J.
    pub fn balance_error(&self) -> f64 {
        self.stored() - (self.initial + self.flows.work_in() - self.flows.dissipated())
    }

    /// The balance error over the largest energy involved (0 when nothing moved).
    pub fn relative_balance_error(&self) -> f64 {
        if self.scale > 0.0 {
            self.balance_error() / self.scale
        } else {
            0.0
        }
    }

    /// Records step n from its pair and element shares, summed in index order. The pairs'
    /// dashpot work over the half step after is taken from `after_increment(k)`, pair k's new
    /// relative increments (i's minus j's: dx, dz, and r_i dphi_i + r_j dphi_j), asked only of
    /// pairs whose dashpots pushed.
    ///
    /// A force acting at step k does work over half of the step before and half of the step
    /// after (the trapezoidal rule): between the first step n0 and the latest n, the half
    /// before n0 and the half after n are not counted. A crack and a capped friction spring
    /// change the stored energy at step k itself, so they count wholly before.
    pub fn record(
        &mut self,
        pairs: &mut [PairEnergy],
        mut after_increment: impl FnMut(usize) -> (f64, f64, f64),
        elements: &[ElementEnergy],
    ) {
        let mut stored = [0.0f64; 5];
        let (mut before, mut after) = (Flows::default(), Flows::default());
        for (k, p) in pairs.iter_mut().enumerate() {
            if p.dashpot_normal_force != 0.0 || p.dashpot_shear_force != 0.0 {
                let (ddx, ddz, rotation) = after_increment(k);
                p.close(ddx, ddz, rotation);
            }
            stored[0] += p.element_strain;
            stored[1] += p.pore_strain;
            before.dashpot += p.dashpot_before;
            after.dashpot += p.dashpot_after;
            before.friction += p.friction;
            before.released += p.released;
        }
        for e in elements {
            stored[2] += e.kinetic;
            stored[3] += e.rotational;
            stored[4] += e.anchor_strain;
            for (f, side) in [(&mut before, &e.before), (&mut after, &e.after)] {
                f.support_work += side.support_work;
                f.gravity_work += side.gravity_work;
                f.anchor_work += side.anchor_work;
                f.damping += side.damping;
            }
        }
        self.element_strain = stored[0];
        self.pore_strain = stored[1];
        self.kinetic = stored[2];
        self.rotational = stored[3];
        self.anchor_strain = stored[4];
        if self.steps == 0 {
            self.initial = self.stored();
            self.first_before = before;
        }
        self.sum.add(&before, 1.0);
        self.sum.add(&after, 1.0);
        self.steps += 1;
        let mut flows = self.sum;
        flows.add(&self.first_before, -1.0);
        flows.add(&after, -1.0);
        self.flows = flows;
        let f = &self.flows;
        self.scale = [
            self.scale,
            self.stored().abs(),
            self.initial.abs(),
            f.support_work.abs() + f.gravity_work.abs() + f.anchor_work.abs(),
            f.dissipated().abs(),
        ]
        .into_iter()
        .fold(0.0, f64::max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_half_before_the_first_step_and_after_the_last_are_not_counted() {
        let mut l = EnergyLedger::default();
        let d = |x: f64| PairEnergy {
            dashpot_before: 0.5 * x,
            dashpot_after: 0.5 * x,
            ..Default::default()
        };
        let none = || |_| (0.0, 0.0, 0.0);
        l.record(&mut [d(2.0)], none(), &[]);
        assert_eq!(l.flows.dashpot, 0.0);
        l.record(&mut [d(4.0)], none(), &[]);
        assert_eq!(l.flows.dashpot, 1.0 + 2.0);
        l.record(&mut [d(6.0)], none(), &[]);
        assert_eq!(l.flows.dashpot, 1.0 + 4.0 + 3.0);
    }

    #[test]
    fn sliding_loss_is_the_work_minus_the_stored_change() {
        // k = 2, from 4 to a trial of 10 capped at 6: stretch 3, work (4 + 6)/2*3 = 15,
        // stored 36/4 - 16/4 = 5, lost 10.
        assert_eq!(sliding_loss(4.0, 10.0, 6.0, 2.0), 10.0);
        assert_eq!(sliding_loss(-4.0, -10.0, 6.0, 2.0), 10.0);
    }

    #[test]
    fn balance_is_stored_minus_initial_plus_flows() {
        let mut l = EnergyLedger::default();
        let e = |k: f64, w: f64| ElementEnergy {
            kinetic: k,
            before: ElementFlows {
                support_work: w,
                ..Default::default()
            },
            after: ElementFlows {
                support_work: w,
                ..Default::default()
            },
            ..Default::default()
        };
        let none = || |_| (0.0, 0.0, 0.0);
        l.record(&mut [], none(), &[e(1.0, 1.0)]);
        l.record(&mut [], none(), &[e(3.0, 1.0)]);
        assert_eq!(l.initial, 1.0);
        assert_eq!(l.flows.work_in(), 2.0);
        assert_eq!(l.balance_error(), 0.0);
        assert_eq!(l.relative_balance_error(), 0.0);
    }
}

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
//! to the largest of the energies involved. The passes add their pairs and elements up in blocks
//! of [`BLOCK`], while they compute them, and the ledger adds the blocks up in order: the same
//! bits for any thread count, and nothing per pair written to memory but what the next step
//! needs ([`DashpotCarry`], and a pore spring's strains: `ledger_lanes::BondCarries`). A block of pairs is summed in four lanes, pair k in
//! lane k % 4, and its lanes added (l0 + l1) + (l2 + l3) (`ledger_lanes.rs`); a block of
//! elements in index order.

/// One pair's share of the ledger in one step, added up in the pass that computes the pair
/// (into its block's [`PairSums`]); never stored per pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairEnergy {
    /// Strain of the element contact, J.
    pub element_strain: f64,
    /// Strain of the pore spring, J.
    pub pore_strain: f64,
    /// Dissipated by its dashpots over the half step before, J: half their force times the
    /// last step's relative motion.
    pub dashpot_before: f64,
    /// Normal dashpot force, N (compression positive), for the half step after.
    pub dashpot_normal_force: f64,
    /// Shear dashpot force, N, for the half step after.
    pub dashpot_shear_force: f64,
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

    /// What the pair's dashpots need at the next step to book their work over the half step
    /// after this one, with (nx, nz) the pair's direction now.
    #[inline(always)]
    pub fn dashpot_carry(&self, nx: f64, nz: f64) -> DashpotCarry {
        let (f_n, f_s) = (self.dashpot_normal_force, self.dashpot_shear_force);
        DashpotCarry {
            x: f_n * nx - f_s * nz,
            z: f_n * nz + f_s * nx,
            shear: f_s,
        }
    }
}

/// A pair's dashpot forces of one step, kept for the next: with the next step's increments
/// (i's minus j's, and r_i dphi_i + r_j dphi_j) they give the work over the half step after,
/// 1/2 (f_n du_n + f_s du_s) = 1/2 (x ddx + z ddz + shear rotation).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DashpotCarry {
    /// f_n nx - f_s nz, N.
    pub x: f64,
    /// f_n nz + f_s nx, N.
    pub z: f64,
    /// f_s, N.
    pub shear: f64,
}

impl DashpotCarry {
    /// Half the work of these forces over the increments (`ddx`, `ddz`, `rotation`), J.
    #[inline(always)]
    pub fn half_work(&self, ddx: f64, ddz: f64, rotation: f64) -> f64 {
        0.5 * (self.x * ddx + self.z * ddz + self.shear * rotation)
    }
}

/// Pairs per block of the ledger's sums: a pass adds its pairs (elements) up block by block,
/// the pairs in four lanes and the elements in index order, and the ledger adds the blocks up
/// in order. A rayon task takes whole
/// blocks, so the sums are the same bits for any thread count.
pub const BLOCK: usize = 256;

/// The ledger's sums over one block of pairs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairSums {
    /// Element contacts' strain, J.
    pub element_strain: f64,
    /// Pore springs' strain, J.
    pub pore_strain: f64,
    /// Dashpots over the half step before, J.
    pub dashpot_before: f64,
    /// Dashpots over the half step after the last step, J (closed in this step).
    pub dashpot_after_last: f64,
    /// Friction, J.
    pub friction: f64,
    /// Released by cracks, J.
    pub released: f64,
}

/// 1/(2k), what [`spring_energy`] and [`sliding_loss`] take for a spring of stiffness k (0 for
/// k = 0: no spring, no energy). The lanes compute it once for four pairs and multiply by it,
/// in place of a division for each.
#[inline(always)]
pub fn half_compliance(stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        0.5 / stiffness
    } else {
        0.0
    }
}

/// f^2/(2k), the energy of a spring of stiffness k carrying f, from 1/(2k)
/// ([`half_compliance`]).
#[inline(always)]
pub fn spring_energy(force: f64, half_compliance: f64) -> f64 {
    force * force * half_compliance
}

/// What a capped shear spring dissipates: it held `old` and would now hold `trial` but holds
/// `limit` (>= 0). Over the step the force went from `old` to the cap while the spring
/// stretched by (trial - old)/k: its work, (old + cap)/2 times that stretch, minus the change
/// of its stored energy; from 1/(2k) ([`half_compliance`]).
#[inline(always)]
pub fn sliding_loss(old: f64, trial: f64, limit: f64, half_compliance: f64) -> f64 {
    let cap = limit.copysign(trial);
    (old + cap) * (trial - cap) * half_compliance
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

impl ElementEnergy {
    /// Adds another share (an element's to its block's sum).
    #[inline(always)]
    pub fn add(&mut self, o: &ElementEnergy) {
        self.kinetic += o.kinetic;
        self.rotational += o.rotational;
        self.anchor_strain += o.anchor_strain;
        self.before.add(&o.before);
        self.after.add(&o.after);
    }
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

impl ElementFlows {
    #[inline(always)]
    fn add(&mut self, o: &ElementFlows) {
        self.support_work += o.support_work;
        self.gravity_work += o.gravity_work;
        self.anchor_work += o.anchor_work;
        self.damping += o.damping;
    }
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
    /// The elements' flows over the half step after the last step, counted at the next.
    after_last: Flows,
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

    /// Records step n from the block sums of its pairs and elements (the blocks added in
    /// order).
    ///
    /// A force acting at step k does work over half of the step before and half of the step
    /// after (the trapezoidal rule). Between the first step n0 and the latest n the flows are
    /// therefore the halves before steps n0+1..n and the halves after steps n0..n-1: the half
    /// after step k is added at step k+1, the elements' from what they gave at step k, the
    /// pairs' dashpots from the increments of step k that the pass of step k+1 reads
    /// ([`PairSums::dashpot_after_last`]). A crack and a capped friction spring change the
    /// stored energy at step k itself, so they count wholly before.
    pub fn record(&mut self, pairs: &[PairSums], elements: &[ElementEnergy]) {
        let mut p = PairSums::default();
        for b in pairs {
            p.element_strain += b.element_strain;
            p.pore_strain += b.pore_strain;
            p.dashpot_before += b.dashpot_before;
            p.dashpot_after_last += b.dashpot_after_last;
            p.friction += b.friction;
            p.released += b.released;
        }
        let mut e = ElementEnergy::default();
        for b in elements {
            e.add(b);
        }
        self.element_strain = p.element_strain;
        self.pore_strain = p.pore_strain;
        self.kinetic = e.kinetic;
        self.rotational = e.rotational;
        self.anchor_strain = e.anchor_strain;
        if self.steps == 0 {
            self.initial = self.stored();
        } else {
            let before = Flows {
                support_work: e.before.support_work,
                gravity_work: e.before.gravity_work,
                anchor_work: e.before.anchor_work,
                dashpot: p.dashpot_before,
                damping: e.before.damping,
                friction: p.friction,
                released: p.released,
            };
            let mut after_last = self.after_last;
            after_last.dashpot += p.dashpot_after_last;
            self.flows.add(&before, 1.0);
            self.flows.add(&after_last, 1.0);
        }
        self.after_last = Flows {
            support_work: e.after.support_work,
            gravity_work: e.after.gravity_work,
            anchor_work: e.after.anchor_work,
            damping: e.after.damping,
            ..Flows::default()
        };
        self.steps += 1;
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
        // a dashpot doing x/2 before step k and x/2 after it, the after half closed at k + 1
        let d = |x: f64, last: f64| PairSums {
            dashpot_before: 0.5 * x,
            dashpot_after_last: 0.5 * last,
            ..Default::default()
        };
        l.record(&[d(2.0, 0.0)], &[]);
        assert_eq!(l.flows.dashpot, 0.0);
        l.record(&[d(4.0, 2.0)], &[]);
        assert_eq!(l.flows.dashpot, 1.0 + 2.0);
        l.record(&[d(6.0, 4.0)], &[]);
        assert_eq!(l.flows.dashpot, 1.0 + 4.0 + 3.0);
    }

    #[test]
    fn sliding_loss_is_the_work_minus_the_stored_change() {
        // k = 2, from 4 to a trial of 10 capped at 6: stretch 3, work (4 + 6)/2*3 = 15,
        // stored 36/4 - 16/4 = 5, lost 10.
        let h = half_compliance(2.0);
        assert_eq!(sliding_loss(4.0, 10.0, 6.0, h), 10.0);
        assert_eq!(sliding_loss(-4.0, -10.0, 6.0, h), 10.0);
        // 6^2/(2*2) and nothing for a spring that is not there
        assert_eq!(spring_energy(6.0, h), 9.0);
        assert_eq!(half_compliance(0.0), 0.0);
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
        l.record(&[], &[e(1.0, 1.0)]);
        l.record(&[], &[e(3.0, 1.0)]);
        assert_eq!(l.initial, 1.0);
        assert_eq!(l.flows.work_in(), 2.0);
        assert_eq!(l.balance_error(), 0.0);
        assert_eq!(l.relative_balance_error(), 0.0);
    }

    #[test]
    fn a_dashpot_carry_books_half_the_work_of_its_forces() {
        // f_n = 3 along n = (0.6, 0.8), f_s = 2 along t = (-0.8, 0.6), over an increment
        // (1, 2) with rotation 0.5
        let e = PairEnergy {
            dashpot_normal_force: 3.0,
            dashpot_shear_force: 2.0,
            ..Default::default()
        };
        let work = e.dashpot_carry(0.6, 0.8).half_work(1.0, 2.0, 0.5);
        let (du_n, du_s) = (0.6 * 1.0 + 0.8 * 2.0, -0.8 * 1.0 + 0.6 * 2.0 + 0.5);
        assert!((work - 0.5 * (3.0 * du_n + 2.0 * du_s)).abs() < 1e-15);
    }
}

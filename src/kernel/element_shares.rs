//! The energy ledger's shares of a free or anchored element's step (2.3): gravity's work, the
//! damping flows over half the last displacement and half the next, the kinetic energies.
//! Written once, generic over the number type, for one element (`element_pass::one`, f64) and
//! for four in lanes (`element_lanes::four`, `lanes::F4`), so that both get the same bits.

use std::ops::{Add, Mul, Sub};

use super::energy::ElementEnergy;

/// The pass's constants that an element's step reads.
#[derive(Clone, Copy)]
pub(super) struct StepConstants {
    /// The time step, s.
    pub(super) dt: f64,
    /// The global damping coefficient eta of (2.3), 1/s (read only with damping on).
    pub(super) global_damping: f64,
    /// Gravity's acceleration, m/s^2 (read only with gravity on).
    pub(super) gravity: f64,
}

/// An anchor dashpot's force (cx, cz), N, and its anchor's velocity (vx, vz), m/s.
type AnchorDashpot<T> = (T, T, T, T);

/// What a free or anchored element's step adds to the ledger, before it is added: one f64 for
/// one element, lanes (`lanes::F4`) for four.
pub(super) struct FreeShares<T> {
    /// Gravity's work over the half steps before and after (`GRAVITY`).
    pub(super) gravity: Option<(T, T)>,
    /// Damping over the half steps before and after, and the anchor dashpot's work over the
    /// anchor's own motion, each half step (`DAMPING` or an anchor dashpot).
    pub(super) flows: Option<(T, T, T)>,
    /// 1/2 m v_old.v_new.
    pub(super) kinetic: T,
    /// 1/2 I omega_old omega_new (`ROT`).
    pub(super) rotational: Option<T>,
}

impl FreeShares<f64> {
    /// Adds the shares to the block's sums, in the order the ledger has always taken them.
    #[inline(always)]
    pub(super) fn add_to(self, acc: &mut ElementEnergy) {
        if let Some((before, after)) = self.gravity {
            acc.before.gravity_work += before;
            acc.after.gravity_work += after;
        }
        if let Some((before, after, dashpot_work)) = self.flows {
            acc.before.damping += before;
            acc.after.damping += after;
            acc.before.anchor_work += dashpot_work;
            acc.after.anchor_work += dashpot_work;
        }
        acc.kinetic += self.kinetic;
        if let Some(r) = self.rotational {
            acc.rotational += r;
        }
    }
}

/// The ledger's shares of a free or anchored element's step: gravity's work, the damping
/// flows over half the last displacement and half the next, the kinetic energies.
/// `body` is (m, I, the anchor dashpot's (cx, cz, anchor vx, anchor vz) if any); `old` and
/// `new` are (vx, vz, omega, step dx, step dz, step dphi) before and after the step. `k` makes
/// a constant of the type; written once for one element and for lanes, so both get the bits.
#[inline(always)]
pub(super) fn free_shares<
    T,
    const PAPER: bool,
    const ROT: bool,
    const GRAVITY: bool,
    const DAMPING: bool,
>(
    input: StepConstants,
    k: impl Fn(f64) -> T + Copy,
    (m, inertia, anchor_damping): (T, T, Option<AnchorDashpot<T>>),
    (vx_old, vz_old, omega_old, sdx_old, sdz_old, sdphi_old): (T, T, T, T, T, T),
    (vx, vz, omega, sdx, sdz, sdphi): (T, T, T, T, T, T),
) -> FreeShares<T>
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T>,
{
    let (dt, eta) = (input.dt, if DAMPING { input.global_damping } else { 0.0 });
    let gravity = GRAVITY.then(|| {
        let w = k(-0.5) * m * k(input.gravity);
        (w * sdz_old, w * sdz)
    });
    // A damping force F_d now, over half the last displacement and half the next.
    let zero = k(0.0);
    let (mut dfx, mut dfz, mut dm) = (zero, zero, zero);
    if DAMPING {
        // -eta*m*v_mean (leapfrog), -eta*m*v_old (paper)
        let (dx, dz, dw) = if PAPER {
            (vx_old, vz_old, omega_old)
        } else {
            (
                k(0.5) * (vx_old + vx),
                k(0.5) * (vz_old + vz),
                k(0.5) * (omega_old + omega),
            )
        };
        let i_rot = if ROT { inertia } else { zero };
        (dfx, dfz, dm) = (k(eta) * m * dx, k(eta) * m * dz, k(eta) * i_rot * dw);
    }
    let flows = (DAMPING || anchor_damping.is_some()).then(|| {
        let (cx, cz, avx, avz) = anchor_damping.unwrap_or((zero, zero, zero, zero));
        let half = |ux: T, uz: T, uphi: T| {
            k(0.5)
                * (dfx * ux
                    + dfz * uz
                    + dm * uphi
                    + cx * (ux - avx * k(dt))
                    + cz * (uz - avz * k(dt)))
        };
        // the anchor dashpot's force -c (v - v_a) works on the element over its displacement:
        // over the part relative to the anchor it dissipates (above), over the anchor's own
        // motion it is work the moving anchor puts in, half a step each side
        (
            half(sdx_old, sdz_old, sdphi_old),
            half(sdx, sdz, sdphi),
            k(-0.5) * (cx * avx + cz * avz) * k(dt),
        )
    });
    FreeShares {
        gravity,
        flows,
        kinetic: k(0.5) * m * (vx_old * vx + vz_old * vz),
        rotational: ROT.then(|| k(0.5) * inertia * omega_old * omega),
    }
}

//! Explicit time integration of the equations of motion (paper 2.3).
//!
//! Both schemes are dispatched once per step, never per element; each element is advanced
//! independently, so the pass is parallel and deterministic.

use std::ops::{Add, Div, Mul, Sub};

/// The integrator a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// The paper's scheme (2.3.3-2.3.5): v(t) = v(t-dt) + a(t)*dt, then the displacement
    /// increment with the mean of the old and new velocity, du = (v(t-dt) + v(t))/2*dt.
    /// Not symplectic: for an undamped oscillator it multiplies the amplitude by
    /// sqrt(1 + (omega*dt)^2/2) every step, at any dt, so it gains energy unless damped.
    /// Velocities are stored at whole steps.
    Paper,
    /// Leapfrog (central difference, the usual DEM scheme, equivalent to velocity Verlet in
    /// positions): v(t+dt/2) = v(t-dt/2) + a(t)*dt, x(t+dt) = x(t) + v(t+dt/2)*dt. Symplectic
    /// and time reversible: undamped energy stays bounded for omega*dt < 2. Velocities are
    /// stored at half steps; dashpots use the relative velocity of the last step, du/dt, which
    /// is the half-step velocity v(t-dt/2) (explicit: one force evaluation per step).
    Verlet,
}

impl Integrator {
    /// The name pipelines use.
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::Paper => "paper",
            Integrator::Verlet => "verlet",
        }
    }

    /// One degree of freedom: from velocity `v` and acceleration `a` (forces over mass), with
    /// global viscous damping `eta` (1/s, 0 when off), returns (new velocity, displacement
    /// increment). `DAMPED` false ignores `eta` at no cost.
    #[inline(always)]
    pub fn advance<const DAMPED: bool>(&self, v: f64, a: f64, eta: f64, dt: f64) -> (f64, f64) {
        match self {
            Integrator::Paper => advance::<true, DAMPED>(v, a, eta, dt),
            Integrator::Verlet => advance::<false, DAMPED>(v, a, eta, dt),
        }
    }
}

/// [`Integrator::advance`] with the scheme fixed at compile time (`PAPER` true: the paper's,
/// false: leapfrog), so that a pass's inner loop reads no scheme from memory.
#[inline(always)]
pub fn advance<const PAPER: bool, const DAMPED: bool>(
    v: f64,
    a: f64,
    eta: f64,
    dt: f64,
) -> (f64, f64) {
    advance_in::<f64, PAPER, DAMPED>(v, a, eta, dt, |c| c)
}

/// [`advance`] on any value with IEEE arithmetic: one f64, or lanes of them
/// (`lanes::F4`, which gets each lane the bits of [`advance`] because the expressions are these
/// ones). `k` makes a constant of the type.
#[inline(always)]
pub fn advance_in<T, const PAPER: bool, const DAMPED: bool>(
    v: T,
    a: T,
    eta: f64,
    dt: f64,
    k: impl Fn(f64) -> T,
) -> (T, T)
where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T> + Div<Output = T>,
{
    match (PAPER, DAMPED) {
        (true, false) => {
            let v_new = v + a * k(dt);
            (v_new, k(0.5) * (v + v_new) * k(dt))
        }
        (false, false) => {
            let v_new = v + a * k(dt);
            (v_new, v_new * k(dt))
        }
        (true, true) => {
            // (2.3.3) with the damping force -eta*m*v(t-dt), then (2.3.4).
            let v_new = v + (a - k(eta) * v) * k(dt);
            (v_new, k(0.5) * (v + v_new) * k(dt))
        }
        (false, true) => {
            // Central difference with the damping term centred in time: stable for any eta.
            let h = 0.5 * eta * dt;
            let v_new = (k(1.0 - h) * v + a * k(dt)) / k(1.0 + h);
            (v_new, v_new * k(dt))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Per-step amplitude factor of each scheme on x'' = -omega^2 x, from its 2x2 matrix.
    fn growth(integrator: Integrator, h: f64) -> f64 {
        // Track two independent states; the determinant of the map is the area factor, and the
        // eigenvalues of a real 2x2 map with complex pair have modulus sqrt(det).
        let step = |x: f64, v: f64| {
            let (v2, dx) = integrator.advance::<false>(v, -x, 0.0, h);
            (x + dx, v2)
        };
        let (a, b) = step(1.0, 0.0);
        let (c, d) = step(0.0, 1.0);
        (a * d - b * c).sqrt()
    }

    #[test]
    fn paper_scheme_amplifies_by_sqrt_one_plus_half_h_squared() {
        for h in [0.01f64, 0.1, 0.5] {
            let expected = (1.0 + 0.5 * h * h).sqrt();
            assert!((growth(Integrator::Paper, h) - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn leapfrog_preserves_phase_space_area() {
        for h in [0.01f64, 0.1, 1.5] {
            assert!((growth(Integrator::Verlet, h) - 1.0).abs() < 1e-12);
        }
    }
}

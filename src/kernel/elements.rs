//! The elements: 2D discs in struct-of-arrays layout (paper 2.2, 2.3).
//!
//! Sign conventions follow the paper: x to the right, z upward, the rotation phi positive
//! counterclockwise. Velocities are those of the integrator in use: the paper's scheme stores
//! v(t), the leapfrog scheme v(t - dt/2) (see `integrators.rs`).

use super::error::KernelError;
use super::material::Material;

/// How an element moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// An inner element: moves under the forces on it (2.3.1).
    Free,
    /// A support element moved at a prescribed velocity (m/s); zero is a fixed support.
    /// It does not rotate. The forces on it are the reactions of the model.
    Prescribed { vx: f64, vz: f64 },
    /// An element held by a restoring spring (and dashpot) to an anchor point that moves at a
    /// set velocity: the paper's walls "allowed to deflect under a displacement-proportional
    /// restoring force" (4.2, 4.3). Otherwise free.
    Anchored(Anchor),
}

/// The anchor of a [`Motion::Anchored`] element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// Anchor position, m.
    pub x: f64,
    /// Anchor position, m.
    pub z: f64,
    /// Anchor velocity, m/s.
    pub vx: f64,
    /// Anchor velocity, m/s.
    pub vz: f64,
    /// Restoring spring, N/m (isotropic).
    pub stiffness: f64,
    /// Restoring dashpot on the element's velocity relative to the anchor, N s/m.
    pub damping: f64,
}

impl Motion {
    /// A support held in place.
    pub const FIXED: Motion = Motion::Prescribed { vx: 0.0, vz: 0.0 };

    /// Whether this is a support element (prescribed or anchored), not an inner element.
    pub fn is_support(&self) -> bool {
        !matches!(self, Motion::Free)
    }
}

/// All elements of a model, one array per quantity.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ElementSet {
    /// Centre x, m.
    pub x: Vec<f64>,
    /// Centre z, m.
    pub z: Vec<f64>,
    /// Rotation phi, rad, counterclockwise.
    pub phi: Vec<f64>,
    /// Velocity du/dt, m/s.
    pub vx: Vec<f64>,
    /// Velocity dw/dt, m/s.
    pub vz: Vec<f64>,
    /// Angular velocity dphi/dt, rad/s.
    pub omega: Vec<f64>,
    /// Displacement increment of the last step, Delta u_i (2.3.4a), m.
    pub step_dx: Vec<f64>,
    /// Displacement increment of the last step, Delta w_i (2.3.4b), m.
    pub step_dz: Vec<f64>,
    /// Rotation increment of the last step, Delta phi_i (2.3.4c), rad.
    pub step_dphi: Vec<f64>,
    /// Radius r_i, m.
    pub radius: Vec<f64>,
    /// Mass m_i = rho*pi*r^2 (2.3.2a), kg.
    pub mass: Vec<f64>,
    /// Moment of inertia I_i = rho*pi*r^4/2 (2.3.2b), kg m^2.
    pub inertia: Vec<f64>,
    /// Division (the paper's NTYPE), an index into the model's materials.
    pub division: Vec<u32>,
    /// How each element moves.
    pub motion: Motions,
}

/// How each element moves, with a byte per element that says whether it is free: the element
/// pass reads four elements' bytes in one load to send them through the lanes, where their
/// 56-byte `Motion`s were about an eighth of a large model's misses to memory (cachegrind,
/// case S). Read it as a slice of [`Motion`]s; change an element's through [`Motions::set`],
/// which keeps its byte.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Motions {
    all: Vec<Motion>,
    free: Vec<u8>,
}

impl Motions {
    /// Adds an element's motion.
    pub fn push(&mut self, motion: Motion) {
        self.free.push(u8::from(!motion.is_support()));
        self.all.push(motion);
    }

    /// Sets element `index`'s motion.
    pub fn set(&mut self, index: usize, motion: Motion) {
        self.free[index] = u8::from(!motion.is_support());
        self.all[index] = motion;
    }

    /// The motions to change in place, with each element's byte (1 free, 0 not), for the
    /// element pass: it moves the anchors and never changes a kind of motion.
    pub(super) fn split_mut(&mut self) -> (&mut [Motion], &[u8]) {
        (&mut self.all, &self.free)
    }
}

impl std::ops::Deref for Motions {
    type Target = [Motion];

    fn deref(&self) -> &[Motion] {
        &self.all
    }
}

impl FromIterator<Motion> for Motions {
    fn from_iter<I: IntoIterator<Item = Motion>>(iter: I) -> Motions {
        let mut m = Motions::default();
        for motion in iter {
            m.push(motion);
        }
        m
    }
}

impl ElementSet {
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Adds an element at rest with mass and inertia from its division's density (2.3.2).
    /// Returns its index.
    pub fn push(
        &mut self,
        x: f64,
        z: f64,
        radius: f64,
        division: u32,
        material: &Material,
        motion: Motion,
    ) -> u32 {
        let index = self.len() as u32;
        self.x.push(x);
        self.z.push(z);
        self.phi.push(0.0);
        self.vx.push(0.0);
        self.vz.push(0.0);
        self.omega.push(0.0);
        self.step_dx.push(0.0);
        self.step_dz.push(0.0);
        self.step_dphi.push(0.0);
        self.radius.push(radius);
        self.mass.push(material.disc_mass(radius));
        self.inertia.push(material.disc_inertia(radius));
        self.division.push(division);
        self.motion.push(motion);
        index
    }

    /// Sets the velocity of a free or prescribed element (a prescribed element's drive too).
    pub fn set_velocity(&mut self, index: usize, vx: f64, vz: f64) {
        self.vx[index] = vx;
        self.vz[index] = vz;
        if let Motion::Prescribed { .. } = self.motion[index] {
            self.motion.set(index, Motion::Prescribed { vx, vz });
        }
    }

    /// Checks lengths, finiteness and ranges; the message names the element and the quantity.
    pub fn validate(&self, divisions: usize) -> Result<(), KernelError> {
        let n = self.len();
        let lengths = [
            self.z.len(),
            self.phi.len(),
            self.vx.len(),
            self.vz.len(),
            self.omega.len(),
            self.step_dx.len(),
            self.step_dz.len(),
            self.step_dphi.len(),
            self.radius.len(),
            self.mass.len(),
            self.inertia.len(),
            self.division.len(),
            self.motion.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(KernelError::Invalid(format!(
                "element arrays differ in length: {n} and {lengths:?}"
            )));
        }
        for i in 0..n {
            let state = [
                ("x", self.x[i]),
                ("z", self.z[i]),
                ("phi", self.phi[i]),
                ("vx", self.vx[i]),
                ("vz", self.vz[i]),
                ("omega", self.omega[i]),
            ];
            for (name, value) in state {
                if !value.is_finite() {
                    return Err(KernelError::Invalid(format!(
                        "element {i}: {name} = {value} is not finite"
                    )));
                }
            }
            let positive = [
                ("radius", self.radius[i]),
                ("mass", self.mass[i]),
                ("inertia", self.inertia[i]),
            ];
            for (name, value) in positive {
                if !(value.is_finite() && value > 0.0) {
                    return Err(KernelError::Invalid(format!(
                        "element {i}: {name} = {value} must be finite and > 0"
                    )));
                }
            }
            if self.division[i] as usize >= divisions {
                return Err(KernelError::Invalid(format!(
                    "element {i}: division {} but the model has {divisions} divisions",
                    self.division[i]
                )));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_elements_byte_follows_its_motion_through_collect_push_and_set() {
        let anchored = Motion::Anchored(Anchor {
            x: 1.0,
            z: 2.0,
            vx: 0.0,
            vz: 0.0,
            stiffness: 1e9,
            damping: 0.0,
        });
        let mut m: Motions = [Motion::Free, Motion::FIXED, anchored]
            .into_iter()
            .collect();
        m.push(Motion::Free);
        assert_eq!(m.free, [1, 0, 0, 1]);
        m.set(1, Motion::Free);
        m.set(3, Motion::Prescribed { vx: 0.5, vz: 0.0 });
        assert_eq!(m.free, [1, 1, 0, 0]);
        assert_eq!(m[3], Motion::Prescribed { vx: 0.5, vz: 0.0 });
        assert_eq!(m.len(), 4);
    }
}

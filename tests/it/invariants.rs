//! Invariants over random small scenes (proptest, shrinking to the smallest failing scene):
//! with no supports and no damping, linear momentum is conserved to 1e-12 relative, and with
//! central forces only, angular momentum to 1e-10; pair forces are exactly opposite; the stored
//! energy never rises above what was there plus the work put in, pore shear included.
//!
//! Angular momentum needs forces without a net torque: the element contact's moments
//! M = r_i f_s (2.2.13c) put the tangential force's lever arm at the radius, not at the
//! contact point, so a tangential force on an overlapping pair has a net torque
//! (R - r_i - r_j) f_s, and a cracked pore spring's friction likewise. We keep the paper's
//! moments there; the angular-momentum invariant is checked with element contacts without
//! friction and intact pore springs, whose conservative shear law has no net torque.

use crate::scenes::*;
use edem_pipe::kernel::*;
use proptest::prelude::*;

/// A random scene: discs of radius 0.5-1 m in a 6 x 6 m box around the origin (overlapping
/// by chance, bonded where close), random velocities and spins.
#[derive(Clone, Debug)]
struct RandomScene {
    discs: Vec<(f64, f64, f64, f64, f64, f64)>, // x, z, r, vx, vz, omega
    supports: Vec<bool>,
    friction: bool,
    dashpots: bool,
    pore_shear: bool,
    /// Pore springs that never crack (so that their shear stays the intact law).
    unbreakable: bool,
}

fn scene(max: usize, with_supports: bool) -> impl Strategy<Value = RandomScene> {
    let disc = (
        -3.0..3.0f64,
        -3.0..3.0f64,
        0.5..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
        -1.0..1.0f64,
    );
    (
        prop::collection::vec(disc, 2..=max),
        prop::collection::vec(prop::bool::weighted(0.25), max),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(
            move |(discs, supports, friction, dashpots, pore_shear)| RandomScene {
                supports: supports
                    .into_iter()
                    .take(discs.len())
                    .map(|s| s && with_supports)
                    .collect(),
                discs,
                friction,
                dashpots,
                pore_shear,
                unbreakable: false,
            },
        )
}

impl RandomScene {
    fn material(&self) -> Material {
        let mut m = material(1000.0, 1e7, 1e7);
        m.pore_shear_stiffness = if self.pore_shear { 5e6 } else { 0.0 };
        m.critical_strain = if self.unbreakable { 100.0 } else { 1.05 };
        m.cohesion = if self.unbreakable { 1e30 } else { 1e5 };
        if self.dashpots {
            m.element_normal_damping = 2e4;
            m.element_shear_damping = 1e4;
            m.pore_normal_damping = 1e4;
            m.pore_shear_damping = 1e4;
        }
        m
    }

    /// The simulation at `fraction` of its stability bound.
    fn build(&self, fraction: f64, ledger: bool) -> Simulation {
        let m = self.material();
        let mut e = ElementSet::default();
        for (k, &(x, z, r, vx, vz, w)) in self.discs.iter().enumerate() {
            let motion = if self.supports[k] {
                Motion::Prescribed {
                    vx: 0.5 * vx,
                    vz: 0.5 * vz,
                }
            } else {
                Motion::Free
            };
            let i = e.push(x, z, r, 0, &m, motion) as usize;
            e.set_velocity(i, vx, vz);
            e.omega[i] = w;
        }
        let p = PoreSpringSet::bond(&e, &[m]);
        let effects = Effects {
            friction: self.friction,
            contact_dashpots: self.dashpots,
            pore_dashpots: self.dashpots,
            ..Effects::default()
        };
        let mut c = config(1e-9, Integrator::Verlet, effects);
        c.skin = 0.05;
        c.energy_ledger = ledger;
        let probe = Simulation::new(e.clone(), p.clone(), vec![m], c).unwrap();
        let b = probe.stability();
        c.dt = fraction * b.dt_max.min(1e-2);
        Simulation::new(e, p, vec![m], c).unwrap()
    }
}

fn momentum(s: &Simulation) -> ([f64; 2], f64) {
    let e = &s.elements;
    let mut p = [0.0, 0.0];
    let mut scale = 0.0;
    for i in 0..e.len() {
        p[0] += e.mass[i] * e.vx[i];
        p[1] += e.mass[i] * e.vz[i];
        scale += e.mass[i] * e.vx[i].hypot(e.vz[i]);
    }
    (p, scale)
}

fn angular_momentum(s: &Simulation) -> (f64, f64) {
    let e = &s.elements;
    let (mut l, mut scale) = (0.0, 0.0);
    for i in 0..e.len() {
        let orbital = e.mass[i] * (e.x[i] * e.vz[i] - e.z[i] * e.vx[i]);
        let spin = e.inertia[i] * e.omega[i];
        l += orbital + spin;
        scale += orbital.abs() + spin.abs();
    }
    (l, scale)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn free_undamped_scenes_conserve_linear_momentum(mut s in scene(10, false)) {
        s.dashpots = false;
        let mut sim = s.build(0.2, false);
        let (p0, scale) = momentum(&sim);
        for _ in 0..400 {
            sim.step();
        }
        let (p1, _) = momentum(&sim);
        for a in 0..2 {
            prop_assert!((p1[a] - p0[a]).abs() <= 1e-12 * scale, "{p0:?} -> {p1:?} (scale {scale})");
        }
    }

    #[test]
    fn forces_without_a_net_torque_conserve_angular_momentum(mut s in scene(10, false)) {
        s.dashpots = false;
        s.friction = false;
        s.unbreakable = true;
        let mut sim = s.build(0.2, false);
        let (l0, scale) = angular_momentum(&sim);
        for _ in 0..400 {
            sim.step();
        }
        let (l1, _) = angular_momentum(&sim);
        prop_assert!((l1 - l0).abs() <= 1e-10 * scale, "{l0} -> {l1} (scale {scale})");
    }

    #[test]
    fn pair_forces_are_exactly_opposite(s in scene(2, false)) {
        let mut sim = s.build(0.2, false);
        for _ in 0..50 {
            sim.step();
            let f = &sim.force;
            prop_assert_eq!(f[0][0], -f[1][0]); // exactly (0 and -0 are equal)
            prop_assert_eq!(f[0][1], -f[1][1]);
        }
    }

    #[test]
    fn the_resultants_of_a_scene_sum_to_zero(s in scene(10, false)) {
        let mut sim = s.build(0.2, false);
        for _ in 0..50 {
            sim.step();
            let (mut sum, mut scale) = ([0.0f64; 2], 0.0f64);
            for f in &sim.force {
                sum[0] += f[0];
                sum[1] += f[1];
                scale += f[0].abs() + f[1].abs();
            }
            prop_assert!(sum[0].abs() <= 1e-13 * scale && sum[1].abs() <= 1e-13 * scale,
                "{sum:?} of {scale}");
        }
    }

    #[test]
    fn stored_energy_never_rises_above_what_was_there_plus_the_work_put_in(s in scene(8, true)) {
        // dt at 0.02 of the bound: omega*dt <= 0.04
        let mut sim = s.build(0.02, true);
        let mut worst = f64::MIN;
        for _ in 0..2_000 {
            sim.step();
            let l = sim.energy().unwrap();
            let excess = (l.stored() - l.initial - l.flows.work_in()) / l.scale.max(1e-300);
            worst = worst.max(excess);
        }
        prop_assert!(worst <= 1e-3, "stored exceeded initial + work by {worst:e} of the scale");
    }
}

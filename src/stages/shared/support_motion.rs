//! How a drive moves the supports (paper 5.2, 6.2): the driven group at the drive's speed,
//! the end columns `fixed`, `follow` (scaled linearly from 1 at the driven row to 0 at the
//! opposite row: a uniform strain) or `free`, and every support element shortened towards the
//! model's middle by `lateral_strain` (7.2).

use super::drive::{DriveParams, EndColumns};
use super::scene::Scene;
use crate::kernel::Motion;

fn mean_z(scene: &Scene, members: &[u32]) -> f64 {
    members
        .iter()
        .map(|&m| scene.sim.elements.z[m as usize])
        .sum::<f64>()
        / members.len().max(1) as f64
}

/// The prescribed motion of the supports while the driven group moves.
pub struct Drive<'a> {
    p: &'a DriveParams,
    horizontal: bool,
    /// The driven group.
    pub driven: Vec<u32>,
    /// The group opposite it.
    pub opposite: Vec<u32>,
    ends: Vec<u32>,
    supports: Vec<u32>,
    x0: Vec<f64>,
    x_mid: f64,
    z_driven: f64,
    z_opposite: f64,
    lateral_rate: f64,
}

impl<'a> Drive<'a> {
    /// The drive of `p` on `scene`, lasting `duration` seconds.
    pub fn new(scene: &Scene, p: &'a DriveParams, horizontal: bool, duration: f64) -> Drive<'a> {
        let driven = scene.group(&p.driven);
        let opposite = scene.group(&p.opposite);
        let ends: Vec<u32> = p.ends.iter().flat_map(|g| scene.group(g)).collect();
        let (z_driven, z_opposite) = (mean_z(scene, &driven), mean_z(scene, &opposite));
        // a uniform horizontal shortening of every support element about the model's middle
        let supports: Vec<u32> = (0..scene.sim.elements.len() as u32)
            .filter(|&m| scene.sim.elements.motion[m as usize].is_support())
            .collect();
        let x0: Vec<f64> = scene.sim.elements.x.clone();
        let x_mid = {
            let (lo, hi) = x0
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            0.5 * (lo + hi)
        };
        Drive {
            p,
            horizontal,
            driven,
            opposite,
            ends,
            supports,
            x0,
            x_mid,
            z_driven,
            z_opposite,
            lateral_rate: p.lateral_strain / duration,
        }
    }

    fn along(&self, v: f64) -> (f64, f64) {
        if self.horizontal { (v, 0.0) } else { (0.0, v) }
    }

    /// Sets the supports' motion for the driven group moving at `v` (0: at rest).
    pub fn set(&self, scene: &mut Scene, v: f64) {
        let on = if v == 0.0 { 0.0 } else { 1.0 };
        let lateral = |m: usize| -on * self.lateral_rate * (self.x0[m] - self.x_mid);
        let motion = &mut scene.sim.elements.motion;
        for &m in &self.supports {
            let m = m as usize;
            if let Motion::Prescribed { .. } = motion[m] {
                motion.set(
                    m,
                    Motion::Prescribed {
                        vx: lateral(m),
                        vz: 0.0,
                    },
                );
            }
        }
        for &m in &self.driven {
            let (vx, vz) = self.along(v);
            let m = m as usize;
            motion.set(
                m,
                Motion::Prescribed {
                    vx: vx + lateral(m),
                    vz,
                },
            );
        }
        for &m in &self.ends {
            let m = m as usize;
            match self.p.end_columns {
                EndColumns::Fixed => {}
                EndColumns::Follow => {
                    let share = if self.opposite.is_empty() || self.z_opposite == self.z_driven {
                        1.0
                    } else {
                        ((self.z_opposite - scene.sim.elements.z[m])
                            / (self.z_opposite - self.z_driven))
                            .clamp(0.0, 1.0)
                    };
                    let (vx, vz) = self.along(v * share);
                    let drive = Motion::Prescribed {
                        vx: vx + lateral(m),
                        vz,
                    };
                    scene.sim.elements.motion.set(m, drive);
                }
                EndColumns::Free => scene.sim.elements.motion.set(m, Motion::Free),
            }
        }
    }
}

//! How a `wave-speed` stage measures (see `wave_speed.rs`): where it drives and listens, the
//! strained, unbreakable copy of the model each measurement runs on, and the run of a driven
//! copy beside an undriven one, timed at each station.

use super::wave_speed::{Supports, WaveSpeedParams};
use crate::kernel::{Material, Motion};
use crate::stages::StageError;
use crate::stages::shared::scene::{Scene, Tally};

/// One of the four measurements.
#[derive(Clone, Copy)]
pub(super) struct Case {
    /// `p_compression`, ...
    pub(super) name: &'static str,
    /// Sign of the prestrain: -1 compression, +1 tension.
    strain: f64,
    /// Drive along x (P) or z (S), with its sign.
    along_x: bool,
    sign: f64,
}

pub(super) const CASES: [Case; 4] = [
    Case {
        name: "p_compression",
        strain: -1.0,
        along_x: true,
        sign: 1.0,
    },
    Case {
        name: "p_tension",
        strain: 1.0,
        along_x: true,
        sign: -1.0,
    },
    Case {
        name: "s_compression",
        strain: -1.0,
        along_x: false,
        sign: 1.0,
    },
    Case {
        name: "s_tension",
        strain: 1.0,
        along_x: false,
        sign: 1.0,
    },
];

/// Where the measurement drives and listens.
pub(super) struct Layout {
    pub(super) source: f64,
    /// The driven column (all its elements).
    pub(super) column: Vec<u32>,
    /// Each station's distance and its inner elements.
    pub(super) stations: Vec<(f64, Vec<u32>)>,
}

pub(super) fn layout(scene: &Scene, p: &WaveSpeedParams) -> Result<Layout, StageError> {
    let e = &scene.sim.elements;
    let (x_min, x_max) = scene.x_extent();
    let spacing = scene.spacing();
    let near = |x: f64, inner: bool| -> Vec<u32> {
        (0..e.len() as u32)
            .filter(|&m| (e.x[m as usize] - x).abs() < 0.5 * spacing)
            .filter(|&m| !inner || !e.motion[m as usize].is_support())
            .collect()
    };
    let source = p.source.unwrap_or(x_min + 0.2 * (x_max - x_min));
    let column = near(source, false);
    if column.is_empty() {
        return Err(StageError::new(format!(
            "wave-speed: no element within half a spacing of source x = {source} m"
        )));
    }
    let distances: Vec<f64> = match &p.stations {
        Some(s) => s.clone(),
        None => (1..=10).map(|k| 50.0 * k as f64).collect(),
    };
    let stations: Vec<(f64, Vec<u32>)> = distances
        .iter()
        .filter(|&&d| source + d < x_max - spacing)
        .map(|&d| (d, near(source + d, true)))
        .filter(|(_, members)| !members.is_empty())
        .collect();
    if stations.len() < 3 {
        return Err(StageError::new(format!(
            "wave-speed: {} of the stations lie inside the model beyond source x = {source} m; it needs 3",
            stations.len()
        )));
    }
    Ok(Layout {
        source,
        column,
        stations,
    })
}

/// The copy of the model a measurement runs on: strained, unbreakable, undamped if asked.
pub(super) fn prepared(
    scene: &Scene,
    p: &WaveSpeedParams,
    case: Case,
    source: f64,
) -> Result<Scene, StageError> {
    let mut copy = scene.clone();
    let sim = &mut copy.sim;
    let materials: Vec<Material> = sim.materials().to_vec();
    for (d, m) in materials.into_iter().enumerate() {
        let mut m = m;
        m.critical_strain = 1e3;
        m.cohesion = 1e300;
        if !p.dashpots {
            m.element_normal_damping = 0.0;
            m.element_shear_damping = 0.0;
            m.pore_normal_damping = 0.0;
            m.pore_shear_damping = 0.0;
        }
        sim.set_material(d, m)
            .map_err(|e| StageError::new(format!("wave-speed: {e}")))?;
    }
    if !p.dashpots {
        sim.set_global_damping(0.0);
    }
    sim.set_energy_ledger(false);
    let factor = 1.0 + case.strain * p.prestrain;
    let e = &mut sim.elements;
    for m in 0..e.len() {
        e.x[m] = source + (e.x[m] - source) * factor;
        e.vx[m] = 0.0;
        e.vz[m] = 0.0;
        e.omega[m] = 0.0;
        if let Motion::Prescribed { .. } = e.motion[m] {
            let held = match p.supports {
                Supports::Free => Motion::Free,
                _ => Motion::FIXED,
            };
            e.motion.set(m, held);
        }
    }
    sim.positions_changed();
    Ok(copy)
}

/// The mean velocity along the drive (signed) of each station's inner elements.
fn station_velocities(scene: &Scene, layout: &Layout, case: Case) -> Vec<f64> {
    let e = &scene.sim.elements;
    layout
        .stations
        .iter()
        .map(|(_, members)| {
            let sum: f64 = members
                .iter()
                .map(|&m| {
                    let m = m as usize;
                    if case.along_x { e.vx[m] } else { e.vz[m] }
                })
                .sum();
            case.sign * sum / members.len() as f64
        })
        .collect()
}

/// Runs one measurement: the arrival time at each station (None where the step never got
/// there within `steps`). The driven copy runs beside an undriven one from the same state,
/// and the signal is their difference: whatever the prepared model does by itself (a
/// prestrained model that is not uniform rings) cancels.
pub(super) fn measure(
    scene: Scene,
    layout: &Layout,
    case: Case,
    p: &WaveSpeedParams,
    steps: u64,
    tally: &mut Tally,
) -> Result<Vec<Option<f64>>, StageError> {
    let mut reference = scene.clone();
    let mut driven = scene;
    let (vx, vz) = if case.along_x {
        (case.sign * p.amplitude, 0.0)
    } else {
        (0.0, case.sign * p.amplitude)
    };
    for &m in &layout.column {
        driven
            .sim
            .elements
            .motion
            .set(m as usize, Motion::Prescribed { vx, vz });
    }
    let level = p.threshold() * p.amplitude;
    let t0 = driven.sim.time;
    let dt = driven.sim.config().dt;
    let mut arrival: Vec<Option<f64>> = vec![None; layout.stations.len()];
    let mut previous = vec![0.0; layout.stations.len()];
    for _ in 0..steps {
        driven.step()?;
        reference.step()?;
        let (a, b) = (
            station_velocities(&driven, layout, case),
            station_velocities(&reference, layout, case),
        );
        for s in 0..layout.stations.len() {
            let v = a[s] - b[s];
            if arrival[s].is_none() && v >= level {
                let back = (v - level) / (v - previous[s]).max(f64::MIN_POSITIVE);
                arrival[s] = Some(driven.sim.time - t0 - back.min(1.0) * dt);
            }
            previous[s] = v;
        }
        if arrival.iter().all(Option::is_some) {
            break;
        }
    }
    tally.add(&driven);
    tally.add(&reference);
    driven.check_guards()?;
    Ok(arrival)
}

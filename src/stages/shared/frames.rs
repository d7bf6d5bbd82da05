//! Frames of a dynamic stage (`frames: {every: 0.01}`): every element's position, velocity and
//! rotation at fixed intervals of simulated time, from the state the stage starts with to the
//! last step, as the `frames` table (one row per element and frame). The pore springs' state
//! at a frame follows from their `broken_at_step` and the cracks from their `time_s`, so a
//! frame stores elements only. `edem-pipe export vtk` turns frames into a ParaView series.

use crate::kernel::Simulation;
use crate::tables::{Table, TableBuilder};

/// The kinds whose experiment is one scene, and so can record its frames.
pub const KINDS: &[&str] = &[
    "press",
    "preshear",
    "rupture",
    "crack-swarm",
    "compress",
    "shear-box",
    "fracture-by-beta",
];

/// Bytes a recorded element-frame takes while the stage runs and as it is written, about.
pub const BYTES_PER_ELEMENT_FRAME: f64 = 128.0;

/// The frames recorded so far.
#[derive(Clone, Debug, Default)]
pub struct FrameLog {
    every: f64,
    next: f64,
    frames: u32,
    frame: Vec<u32>,
    time: Vec<f64>,
    step: Vec<u64>,
    id: Vec<u32>,
    x: Vec<f64>,
    z: Vec<f64>,
    phi: Vec<f64>,
    vx: Vec<f64>,
    vz: Vec<f64>,
    omega: Vec<f64>,
}

impl FrameLog {
    /// A log of a frame every `every` simulated seconds, the first of `sim` as it is.
    pub fn new(every: f64, sim: &Simulation) -> FrameLog {
        let mut log = FrameLog {
            every,
            next: sim.time,
            ..FrameLog::default()
        };
        log.after_step(sim);
        log
    }

    /// Records a frame if `sim` has reached the next frame's time.
    pub fn after_step(&mut self, sim: &Simulation) {
        // a frame is due when the clock is within a thousandth of a step of its time
        if sim.time + 1e-3 * sim.config().dt < self.next {
            return;
        }
        let e = &sim.elements;
        let n = e.x.len();
        self.frame.extend(std::iter::repeat_n(self.frames, n));
        self.time.extend(std::iter::repeat_n(sim.time, n));
        self.step.extend(std::iter::repeat_n(sim.step, n));
        self.id.extend(0..n as u32);
        self.x.extend_from_slice(&e.x);
        self.z.extend_from_slice(&e.z);
        self.phi.extend_from_slice(&e.phi);
        self.vx.extend_from_slice(&e.vx);
        self.vz.extend_from_slice(&e.vz);
        self.omega.extend_from_slice(&e.omega);
        self.frames += 1;
        while self.next <= sim.time + 1e-3 * sim.config().dt {
            self.next += self.every;
        }
    }

    /// The `frames` table.
    pub fn table(&self) -> Table {
        TableBuilder::new("frames")
            .u32s("frame", self.frame.iter().copied())
            .unit("1")
            .f64s("time_s", self.time.iter().copied())
            .unit("s")
            .u64s("step", self.step.iter().copied())
            .unit("1")
            .u32s("id", self.id.iter().copied())
            .unit("1")
            .f64s("x", self.x.iter().copied())
            .unit("m")
            .f64s("z", self.z.iter().copied())
            .unit("m")
            .f64s("phi", self.phi.iter().copied())
            .unit("rad")
            .f64s("vx", self.vx.iter().copied())
            .unit("m/s")
            .f64s("vz", self.vz.iter().copied())
            .unit("m/s")
            .f64s("omega", self.omega.iter().copied())
            .unit("rad/s")
            .build()
    }
}

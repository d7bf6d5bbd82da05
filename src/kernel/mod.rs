//! The EDEM kernel: the physics of paper sections 2 and 3, pure computation (no files, no
//! clocks, no printing). State lives in struct-of-arrays sets; [`Simulation::step`] is the
//! cycle.

#[cfg(target_arch = "x86_64")]
pub mod bond_lanes;
pub mod bond_pass;
pub mod cell_grid;
#[cfg(target_arch = "x86_64")]
pub mod contact_lanes;
pub mod contact_law;
pub mod effects;
mod element_block;
#[cfg(target_arch = "x86_64")]
mod element_lanes;
pub mod element_pass;
mod element_shares;
pub mod elements;
pub mod energy;
pub mod error;
pub mod gather;
pub mod guards;
pub mod integrators;
pub mod isa;
pub mod kinematics_pass;
#[cfg(target_arch = "x86_64")]
pub mod lanes;
pub mod lattice;
pub mod ledger_lanes;
pub mod material;
pub mod neighbours;
pub mod packing;
pub mod pair_pass;
#[cfg(target_arch = "x86_64")]
mod pore_lanes;
pub mod pore_law;
pub mod pore_springs;
pub mod simulation;
pub mod strength;
pub mod tasks;
pub mod timestep;
pub mod wave_speeds;

pub use effects::Effects;
pub use elements::{Anchor, ElementSet, Motion, Motions};
pub use energy::EnergyLedger;
pub use guards::{Guard, GuardLimits, GuardTrip};
pub use integrators::Integrator;
pub use isa::Isa;
pub use lattice::{Lattice, LatticeSupports, square_lattice};
pub use material::{ContactConstants, Material, MaterialError, PoreShear};
pub use pore_law::{BreakCause, PoreState};
pub use pore_springs::{BreakEvent, PoreSpringSet};
pub use simulation::{
    KernelError, STANDARD_GRAVITY, SceneConfig, Simulation, Snapshot, StepReport,
};
pub use strength::StrengthScale;
pub use tasks::PoolShare;
pub use timestep::StabilityBound;
pub use wave_speeds::{Strength, WaveSpeedMaterial};

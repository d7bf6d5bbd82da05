//! Analysis of stage results: pure functions from logged events to the figures a stage
//! reports (no files, no simulation).

pub mod crust_fracture;
pub mod lattice_waves;
pub mod rupture_front;

//! edem-pipe: the Extended Distinct Element Method (EDEM) of "Computer Simulations of Dynamic
//! Fracture and Rupture Propagation", as a library and a reproducible pipeline.
//!
//! Arrows point one way: [`cli`] -> [`pipeline`] -> [`stages`] -> {[`tables`], [`analysis`]}
//! -> [`kernel`]. A module imports only from the layers below it (and [`words`], which imports
//! nothing of ours); the kernel depends on nothing of ours. `tests/it/layers.rs` checks it.

pub mod analysis;
pub mod cli;
pub mod kernel;
pub mod pipeline;
pub mod report;
pub mod stages;
pub mod tables;
pub mod words;

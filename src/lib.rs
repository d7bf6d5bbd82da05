//! edem-pipe: the Extended Distinct Element Method (EDEM) of "Computer Simulations of Dynamic
//! Fracture and Rupture Propagation", as a library and a reproducible pipeline.
//!
//! Arrows point one way: [`cli`] -> [`pipeline`] -> [`stages`] -> [`kernel`]; the kernel
//! depends on nothing of ours.

pub mod analysis;
pub mod cli;
pub mod golden;
pub mod kernel;
pub mod pipeline;
pub mod stages;

//! What people look at, made from results: the accuracy study's reference values and Pareto
//! front ([`convergence`]) and its plot ([`plot`]).

pub mod chart;
pub mod convergence;
pub mod plot;

//! The experiments of sections 6 and 7 on the fault model: the lattice of equal discs
//! (`lattice`), an incited rupture with or without a strength barrier (`rupture`), the
//! threshold distance of a second crack (`second_crack`), a swarm of isolated cracks and its
//! trigger (`crack_swarm`), the measured wave speeds (`wave_speed`, `wave_measure`); and what
//! they share: inciting cracks and running while they spread (`incite`), barriers (`barrier`),
//! the rupture front's figures and outcomes (`front`, `rupture_figures`).

pub mod barrier;
pub mod crack_swarm;
pub mod front;
pub mod incite;
pub mod lattice;
pub mod rupture;
mod rupture_figures;
pub mod second_crack;
mod wave_measure;
pub mod wave_speed;

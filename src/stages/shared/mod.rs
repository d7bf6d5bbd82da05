//! What the fault and crust experiments share: the scene a dynamic stage runs (`scene`: the
//! model loaded from upstream, its guards and energy ledger, its figures), damping to rest
//! (`rest`), setting pore springs (`bond`), pressing and pre-shearing a support group
//! (`drive`, with `support_motion`), the critical beta and C (`critical`), the fracture demand of a state at rest
//! (`demand`) and the seeded uniform numbers the random stages draw (`random`).

pub mod bond;
pub mod critical;
pub mod demand;
pub mod drive;
pub mod frames;
pub mod random;
pub mod rest;
pub mod scene;
pub mod support_motion;

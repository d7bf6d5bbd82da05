//! The experiments of sections 4 and 5 on the crust model: the log-normal assembly
//! (`packing`, placed by `placement`), its compression by a shrinking wall ring (`compress`), the simple-shear box
//! (`shear_box`) and fracture by lowering beta (`fracture_by_beta`).

pub mod compress;
pub mod fracture_by_beta;
pub mod packing;
pub mod placement;
pub mod shear_box;

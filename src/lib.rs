//! edem-pipe: the Extended Distinct Element Method (EDEM) of "Computer Simulations of Dynamic
//! Fracture and Rupture Propagation", as a library. The kernel (paper sections 2 and 3) is in
//! [`kernel`].

pub mod kernel;

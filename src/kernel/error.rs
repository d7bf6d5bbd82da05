//! Why a scene cannot be made or changed: a parameter or state out of range, or a time step
//! above the stability bound. The message names what is wrong, where, and what to do.

/// Why a scene cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KernelError {
    /// A parameter or the state is out of range; the message names it.
    #[error("{0}")]
    Invalid(String),
    /// dt is above the stability bound.
    #[error("{0}")]
    UnstableTimeStep(String),
}

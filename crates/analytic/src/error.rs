//! The one error type of the analytic crate.

use thiserror::Error;

/// Why the analytic path cannot answer.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// The (reduced) chain fits no closed-form family; the reason names what was found.
    #[error("the chain does not decompose: {reason}")]
    NotDecomposable {
        /// What the classification found and what a family needs.
        reason: String,
    },
    /// A lock names a joint index beyond the chain.
    #[error("locked joint index {index} is beyond the chain's {dof} joints")]
    LockIndex {
        /// The index given.
        index: usize,
        /// The chain's DOF.
        dof: usize,
    },
    /// The target pose has NaN or infinite entries.
    #[error("target pose is not finite")]
    NonFiniteTarget,
}

/// `Result` with this crate's [`Error`](enum@Error).
pub type Result<T> = std::result::Result<T, Error>;

//! Small dense numerics on fixed-size arrays, without allocation: Householder reflectors,
//! a full-pivoting LU, the Hessenberg reduction and the double-shift QR iteration for the
//! eigenvalues of a real matrix (after LAPACK's `dlarfg`, `dlanv2` and `dlahqr`). The
//! general-6R elimination runs them on every pose, so they work in place on arrays whose
//! size the compiler knows.

mod eigen;
mod householder;
mod lu;

pub(crate) use eigen::hessenberg_eigenvalues;
#[cfg(test)]
pub(crate) use eigen::nearest;
pub(crate) use householder::{hessenberg, reflect, reflector};
pub(crate) use lu::{FullLu, eliminate_below, full_pivot_whole_rows, null_vector_row_pivoted};

use crate::Real;

/// `max(m, |v|)` keeping a NaN, so that a NaN anywhere fails the check made with it.
pub(crate) fn max_abs(m: Real, v: Real) -> Real {
    let a = v.abs();
    if a > m || a.is_nan() { a } else { m }
}

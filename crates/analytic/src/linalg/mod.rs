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

/// [`max_abs`] of `start` and every entry of `rows`, one running maximum per column: the
/// same value as folding entry by entry (the maximum does not depend on the order, and a
/// NaN stays), without the chain of dependent comparisons that fold is.
pub(crate) fn max_abs_of_rows<const C: usize>(start: Real, rows: &[[Real; C]]) -> Real {
    let mut lanes = [start; C];
    for row in rows {
        for (m, &v) in lanes.iter_mut().zip(row) {
            *m = max_abs(*m, v);
        }
    }
    lanes.iter().fold(start, |m, &v| max_abs(m, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maximum_by_columns_is_the_maximum_entry_by_entry() {
        let fold = |start: Real, rows: &[[Real; 3]]| {
            rows.iter().flatten().fold(start, |m, &v| max_abs(m, v))
        };
        let rows = [[0.5, -2.0, 1.0], [-3.5, 0.25, 2.0], [1.0, 1.0, -0.0]];
        assert_eq!(max_abs_of_rows(0.0, &rows), 3.5);
        assert_eq!(max_abs_of_rows(0.0, &rows), fold(0.0, &rows));
        // the start counts, as the identity block's 1 does for the companion matrix
        assert_eq!(max_abs_of_rows(10.0, &rows), 10.0);
        let mut with_inf = rows;
        with_inf[1][2] = Real::NEG_INFINITY;
        assert_eq!(max_abs_of_rows(0.0, &with_inf), Real::INFINITY);
        // a NaN anywhere stays, whichever column and row it is in
        for i in 0..3 {
            for j in 0..3 {
                let mut with_nan = with_inf;
                with_nan[i][j] = Real::NAN;
                assert!(max_abs_of_rows(1.0, &with_nan).is_nan());
                assert!(fold(1.0, &with_nan).is_nan());
            }
        }
    }
}

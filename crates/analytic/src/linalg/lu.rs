//! Gaussian elimination with full pivoting.

// the loops index several small tables by the same indices the formulas use
#![allow(clippy::needless_range_loop)]

use nalgebra::{SMatrix, SVector};

use super::max_abs;
use crate::Real;

/// Full-pivoting LU `P·m·Q = L·U` of an N×N (L unit lower, stored below U's diagonal).
pub(crate) struct FullLu<const N: usize> {
    lu: [[Real; N]; N],
    /// Row `k` of `P·m` is row `rows[k]` of `m`; column `k` of `m·Q` is column `cols[k]`.
    rows: [usize; N],
    cols: [usize; N],
}

/// One Gaussian elimination step: the rows below `k` minus multiples of row `k`, the
/// multipliers left in column `k` (the L of the LU).
pub(crate) fn eliminate_below<const C: usize>(lu: &mut [[Real; C]], k: usize) {
    let (top, below) = lu.split_at_mut(k + 1);
    let pivot_row = &top[k];
    let inv = 1.0 / pivot_row[k];
    for row in below {
        let l = row[k] * inv;
        row[k] = l;
        for (x, &p) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
            *x -= l * p;
        }
    }
}

/// Position and magnitude of the largest entry of the trailing block from (k, k) of an
/// N×N matrix, by `magnitude(i, j)`: the full-pivoting step in its plain form, which the
/// tests hold the whole-row searches to.
#[cfg(test)]
fn full_pivot<const N: usize>(
    k: usize,
    magnitude: impl Fn(usize, usize) -> Real,
) -> (usize, usize, Real) {
    let (mut pi, mut pj, mut best) = (k, k, 0.0);
    for i in k..N {
        for j in k..N {
            let v = magnitude(i, j);
            if v > best {
                (pi, pj, best) = (i, j, v);
            }
        }
    }
    (pi, pj, best)
}

/// The full-pivot search by `magnitude` over rows `k..` of `a`, whose columns before `k`
/// hold zeros (the layout of [`eliminate_whole_rows`]): the same position as the scalar
/// search (the first of the largest magnitude in row-major order, NaNs never chosen,
/// `(k, k, 0)` when all are zero). Each row's largest is taken over the whole row in two
/// interleaved maxima, a loop of known length the optimiser packs into vector
/// instructions, then the entry is found in the first row that holds the largest; the
/// scalar search compared every entry with the best so far, a chain of dependent branches.
pub(crate) fn full_pivot_whole_rows<T, const N: usize>(
    a: &[[T; N]; N],
    k: usize,
    magnitude: impl Fn(&T) -> Real,
) -> (usize, usize, Real) {
    // `if v > m { v } else { m }`: a NaN `v` leaves `m`, as the scalar `>` search does
    let keep = |m: Real, v: Real| if v > m { v } else { m };
    let (mut pi, mut best) = (k, 0.0);
    for (i, row) in a.iter().enumerate().skip(k) {
        let mut m = [0.0; 2];
        for (j, v) in row.iter().enumerate() {
            m[j % 2] = keep(m[j % 2], magnitude(v));
        }
        let largest = keep(m[0], m[1]);
        if largest > best {
            (pi, best) = (i, largest);
        }
    }
    if best == 0.0 {
        return (k, k, 0.0);
    }
    let pj = a[pi].iter().position(|v| magnitude(v) == best).unwrap_or(k);
    (pi, pj, best)
}

/// The solution of `U·z = 0` with `z_N = 1` by back substitution, `U` the upper triangle of
/// `lu` whose last pivot is taken for zero (a singular matrix's LU); `None` when another
/// pivot is zero.
fn null_of_upper<const N: usize>(lu: &[[Real; N]; N]) -> Option<[Real; N]> {
    let mut z = [0.0; N];
    z[N - 1] = 1.0;
    for i in (0..N - 1).rev() {
        let mut acc = 0.0;
        for j in i + 1..N {
            acc += lu[i][j] * z[j];
        }
        let d = lu[i][i];
        if d == 0.0 {
            return None;
        }
        z[i] = -acc / d;
    }
    Some(z)
}

/// Smallest ratio of each of the first `N − 1` pivots of [`null_vector_row_pivoted`] to the
/// largest entry of the matrix.
const ROW_PIVOT_RCOND: Real = 1e-3;
/// Largest residual `‖m·v‖∞` of [`null_vector_row_pivoted`]'s unit vector, relative to the
/// largest entry of `m`.
const ROW_PIVOT_RESIDUAL: Real = 1e-9;

/// The null vector of `m` (of rank `N − 1` up to rounding) by an LU with row pivoting only:
/// a search of one column per step where [`FullLu`] searches the whole trailing block,
/// which is most of its cost. `None` unless every pivot but the last is at least
/// [`ROW_PIVOT_RCOND`] times the largest entry of `m` and the vector's residual is within
/// [`ROW_PIVOT_RESIDUAL`]: then the first `N − 1` columns are clearly independent and the
/// vector is the one [`FullLu::null_vector`] would give up to rounding; otherwise ask
/// that one.
pub(crate) fn null_vector_row_pivoted<const N: usize>(
    m: &SMatrix<Real, N, N>,
) -> Option<SVector<Real, N>> {
    let mut lu: [[Real; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
    // a NaN entry makes the residual NaN, which fails below
    let scale = m.as_slice().iter().fold(0.0, |a: Real, &b| a.max(b.abs()));
    let floor = ROW_PIVOT_RCOND * scale;
    for k in 0..N - 1 {
        let (mut pi, mut best) = (k, 0.0);
        for (i, row) in lu.iter().enumerate().skip(k) {
            if row[k].abs() > best {
                (pi, best) = (i, row[k].abs());
            }
        }
        // also false for a scale that is not a number
        if !(best >= floor && best > 0.0) {
            return None;
        }
        if pi != k {
            lu.swap(k, pi);
        }
        // U alone is needed: the multipliers are dropped
        eliminate_whole_rows(&mut lu, k);
    }
    // every pivot but the last is at least `floor`, so none is zero
    let z = null_of_upper(&lu)?;
    let norm = z.iter().map(|x| x * x).sum::<Real>().sqrt();
    let v = z.map(|x| x / norm);
    // m·v column by column (m is stored by columns)
    let mut residual = [0.0; N];
    for (column, &x) in m.as_slice().chunks_exact(N).zip(&v) {
        for (r, &c) in residual.iter_mut().zip(column) {
            *r += c * x;
        }
    }
    let residual = residual.iter().fold(0.0, |a: Real, &b| max_abs(a, b));
    (residual <= ROW_PIVOT_RESIDUAL * scale).then(|| SVector::from(v))
}

/// [`eliminate_below`] on a matrix whose eliminated columns hold zeros (the multipliers kept
/// elsewhere, or not at all): each row below `k` minus `l` times the pivot row over all `N`
/// columns, `l` returned per row. The columns before `k` are zero in both rows, so they stay
/// zero (`|l| ≤ 1` under full pivoting; with row pivoting a NaN there meets a NaN check
/// later), and column `k` is set to zero: the other entries get the same operations as in
/// [`eliminate_below`], bit for bit. A loop of known length over whole rows is a few vector
/// instructions; one over the row's varying tail was scalar set-up around them.
fn eliminate_whole_rows<const N: usize>(a: &mut [[Real; N]; N], k: usize) -> [Real; N] {
    let mut l = [0.0; N];
    let (top, below) = a.split_at_mut(k + 1);
    let pivot_row = &top[k];
    let inv = 1.0 / pivot_row[k];
    for (row, li) in below.iter_mut().zip(&mut l[k + 1..]) {
        let f = row[k] * inv;
        *li = f;
        for (x, &p) in row.iter_mut().zip(pivot_row) {
            *x -= f * p;
        }
        row[k] = 0.0;
    }
    l
}

impl<const N: usize> FullLu<N> {
    pub(crate) fn new(m: &SMatrix<Real, N, N>) -> FullLu<N> {
        FullLu::of_rows(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])))
    }

    /// The LU of the matrix whose rows are `a`.
    pub(crate) fn of_rows(mut a: [[Real; N]; N]) -> FullLu<N> {
        // U in `a` with zeros below it, the multipliers in `l` (moved with their rows)
        let mut l = [[0.0; N]; N];
        let mut rows: [usize; N] = std::array::from_fn(|i| i);
        let mut cols = rows;
        for k in 0..N {
            let (pi, pj, best) = full_pivot_whole_rows(&a, k, |v| v.abs());
            if best == 0.0 {
                // the rest is zero: U's remaining diagonal stays 0
                break;
            }
            if pi != k {
                a.swap(k, pi);
                l.swap(k, pi);
                rows.swap(k, pi);
            }
            if pj != k {
                for row in &mut a {
                    row.swap(k, pj);
                }
                cols.swap(k, pj);
            }
            let step = eliminate_whole_rows(&mut a, k);
            for i in k + 1..N {
                l[i][k] = step[i];
            }
        }
        for i in 1..N {
            a[i][..i].copy_from_slice(&l[i][..i]);
        }
        FullLu { lu: a, rows, cols }
    }

    /// Ratio of the smallest to the largest pivot: a cheap condition estimate.
    pub(crate) fn pivot_ratio(&self) -> Real {
        let d = (0..N).map(|i| self.lu[i][i].abs());
        let max = d.clone().fold(0.0, Real::max);
        let min = d.fold(Real::INFINITY, Real::min);
        if max > 0.0 { min / max } else { 0.0 }
    }

    /// `m⁻¹·b` (`m` regular), one column: the reference [`FullLu::solve_columns`] is tested
    /// against.
    #[cfg(test)]
    pub(crate) fn solve(&self, b: &SVector<Real, N>) -> SVector<Real, N> {
        let mut y: [Real; N] = std::array::from_fn(|k| b[self.rows[k]]);
        for i in 1..N {
            let mut acc = y[i];
            for j in 0..i {
                acc -= self.lu[i][j] * y[j];
            }
            y[i] = acc;
        }
        for i in (0..N).rev() {
            let mut acc = y[i];
            for j in i + 1..N {
                acc -= self.lu[i][j] * y[j];
            }
            y[i] = acc / self.lu[i][i];
        }
        let mut x = SVector::<Real, N>::zeros();
        for k in 0..N {
            x[self.cols[k]] = y[k];
        }
        x
    }

    /// [`FullLu::solve`] of `M` right-hand sides at once, given by rows (`b[i][c]`: entry `i`
    /// of column `c`), bit for bit its value for each (the same operations per column, in
    /// the same order); the columns' substitutions run interleaved, since each alone is a
    /// chain of dependent multiply-adds and divisions.
    pub(crate) fn solve_columns<const M: usize>(&self, b: &[[Real; M]; N]) -> [[Real; M]; N] {
        // each row is accumulated in a local array: rows borrowed from `y` by a split are
        // not known to the optimiser not to overlap, and their loop stayed scalar
        let mut y: [[Real; M]; N] = std::array::from_fn(|k| b[self.rows[k]]);
        for i in 1..N {
            let mut acc = y[i];
            for (j, yj) in y[..i].iter().enumerate() {
                let l = self.lu[i][j];
                for (a, &v) in acc.iter_mut().zip(yj) {
                    *a -= l * v;
                }
            }
            y[i] = acc;
        }
        for i in (0..N).rev() {
            let mut acc = y[i];
            for (j, yj) in y[i + 1..].iter().enumerate() {
                let u = self.lu[i][i + 1 + j];
                for (a, &v) in acc.iter_mut().zip(yj) {
                    *a -= u * v;
                }
            }
            let d = self.lu[i][i];
            for a in &mut acc {
                *a /= d;
            }
            y[i] = acc;
        }
        let mut x = [[0.0; M]; N];
        for k in 0..N {
            x[self.cols[k]] = y[k];
        }
        x
    }

    /// The null vector of `m` (singular up to rounding): the smallest pivot is last, so
    /// `U·z = 0` with `z_N = 1` by back substitution, and `Q·z` is the null vector.
    pub(crate) fn null_vector(&self) -> Option<SVector<Real, N>> {
        let z = null_of_upper(&self.lu)?;
        let mut x = SVector::<Real, N>::zeros();
        for k in 0..N {
            x[self.cols[k]] = z[k];
        }
        let n = x.norm();
        (n.is_finite() && n > 0.0).then(|| x / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subproblem::test_util::{angle, rng};

    #[test]
    fn the_lu_solves_a_random_system() {
        let mut r = rng(11);
        let m = SMatrix::<Real, 7, 7>::from_fn(|_, _| angle(&mut r));
        let x = SVector::<Real, 7>::from_fn(|_, _| angle(&mut r));
        let lu = FullLu::new(&m);
        assert!(lu.pivot_ratio() > 1e-6);
        let found = lu.solve(&(m * x));
        assert!(
            (found - x).norm() < 1e-12 * x.norm(),
            "{}",
            (found - x).norm()
        );
    }

    #[test]
    fn many_right_hand_sides_are_solved_as_each_alone_bit_for_bit() {
        let mut r = rng(13);
        let m = SMatrix::<Real, 12, 12>::from_fn(|_, _| angle(&mut r));
        let lu = FullLu::new(&m);
        let b: [[Real; 5]; 12] = std::array::from_fn(|_| std::array::from_fn(|_| angle(&mut r)));
        let x = lu.solve_columns(&b);
        for c in 0..5 {
            let single = lu.solve(&SVector::<Real, 12>::from_fn(|i, _| b[i][c]));
            for i in 0..12 {
                assert_eq!(
                    x[i][c].to_bits(),
                    single[i].to_bits(),
                    "column {c}, row {i}"
                );
            }
        }
    }

    #[test]
    fn the_null_vector_of_a_rank_deficient_matrix() {
        let mut r = rng(12);
        // rank 5: a 6×5 times a 5×6
        let a = SMatrix::<Real, 6, 5>::from_fn(|_, _| angle(&mut r));
        let b = SMatrix::<Real, 5, 6>::from_fn(|_, _| angle(&mut r));
        let m = a * b;
        let lu = FullLu::new(&m);
        assert!(lu.pivot_ratio() < 1e-12);
        let v = lu.null_vector().expect("a null vector");
        assert!((v.norm() - 1.0).abs() < 1e-12);
        assert!((m * v).norm() < 1e-12, "{}", (m * v).norm());
    }

    #[test]
    fn the_row_pivoted_null_vector_is_the_full_pivoted_one_or_none() {
        let mut r = rng(14);
        for _ in 0..50 {
            let a = SMatrix::<Real, 12, 11>::from_fn(|_, _| angle(&mut r));
            let b = SMatrix::<Real, 11, 12>::from_fn(|_, _| angle(&mut r));
            let m = a * b;
            let full = FullLu::new(&m).null_vector().expect("a null vector");
            let row = null_vector_row_pivoted(&m).expect("11 independent columns");
            // the same line, either sign
            assert!(row.dot(&full).abs() > 1.0 - 1e-12, "{}", row.dot(&full));
            assert!((m * row).amax() < 1e-12);
        }
        // the first two columns equal: the first 11 are dependent, so the row-pivoted LU
        // has no pivot for the second and declines (the null vector is e1 − e2)
        let mut m = SMatrix::<Real, 12, 12>::from_fn(|_, _| angle(&mut r));
        let first = m.column(0).into_owned();
        m.set_column(1, &first);
        assert!(null_vector_row_pivoted(&m).is_none());
        let v = FullLu::new(&m).null_vector().expect("a null vector");
        assert!((v[0] + v[1]).abs() < 1e-12 && (v[0].abs() - 0.5f64.sqrt()).abs() < 1e-12);
        // a regular matrix has no null vector: the residual check refuses
        let m = SMatrix::<Real, 12, 12>::from_fn(|_, _| angle(&mut r));
        assert!(null_vector_row_pivoted(&m).is_none());
        let mut nan = m;
        nan[(3, 4)] = Real::NAN;
        assert!(null_vector_row_pivoted(&nan).is_none());
    }

    #[test]
    fn the_whole_row_pivot_is_the_scalar_search_s() {
        let mut r = rng(15);
        for trial in 0..400 {
            // ties (values from a small set), zeros, NaNs and both signs
            let mut m: [[Real; 9]; 9] = std::array::from_fn(|_| {
                std::array::from_fn(|_| ((angle(&mut r) * 2.0).round() * 0.5).clamp(-1.5, 1.5))
            });
            if trial % 5 == 0 {
                m[trial % 9][(trial / 9) % 9] = Real::NAN;
            }
            if trial % 7 == 0 {
                m = [[0.0; 9]; 9];
            }
            for k in 0..9 {
                // the layout the search assumes: zeros before column k in rows k..
                for row in &mut m[k..] {
                    row[..k].fill(0.0);
                }
                let scalar = full_pivot::<9>(k, |i, j| m[i][j].abs());
                let fast = full_pivot_whole_rows(&m, k, |v: &Real| v.abs());
                assert_eq!(
                    (scalar.0, scalar.1, scalar.2.to_bits()),
                    (fast.0, fast.1, fast.2.to_bits()),
                    "trial {trial}, k {k}"
                );
            }
        }
    }

    #[test]
    fn the_lu_of_whole_rows_is_the_lu_of_row_tails_bit_for_bit() {
        // the LU as it was made before, with the multipliers in place
        fn reference<const N: usize>(m: &SMatrix<Real, N, N>) -> [[Real; N]; N] {
            let mut lu: [[Real; N]; N] =
                std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
            for k in 0..N {
                let (pi, pj, best) = full_pivot::<N>(k, |i, j| lu[i][j].abs());
                if best == 0.0 {
                    break;
                }
                lu.swap(k, pi);
                if pj != k {
                    for row in &mut lu {
                        row.swap(k, pj);
                    }
                }
                eliminate_below(&mut lu, k);
            }
            lu
        }
        let mut r = rng(16);
        for trial in 0..50 {
            let mut m = SMatrix::<Real, 12, 12>::from_fn(|_, _| angle(&mut r));
            if trial % 3 == 0 {
                // rank 10
                let a = SMatrix::<Real, 12, 10>::from_fn(|_, _| angle(&mut r));
                m = a * SMatrix::<Real, 10, 12>::from_fn(|_, _| angle(&mut r));
            }
            let fast = FullLu::new(&m);
            let slow = reference(&m);
            for i in 0..12 {
                for j in 0..12 {
                    assert_eq!(
                        fast.lu[i][j].to_bits(),
                        slow[i][j].to_bits(),
                        "{trial}: ({i}, {j})"
                    );
                }
            }
        }
    }

    #[test]
    fn a_zero_matrix_has_pivot_ratio_zero() {
        let lu = FullLu::new(&SMatrix::<Real, 3, 3>::zeros());
        assert_eq!(lu.pivot_ratio(), 0.0);
        assert!(lu.null_vector().is_none());
    }
}

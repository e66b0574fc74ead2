//! The general 6R: no family's axis relations, yet every pose has at most 16 solutions and
//! an algebraic elimination finds them all (Raghavan & Roth 1993, in the matrix form of
//! Manocha & Canny 1994).
//!
//! With `g = e1⋯e6`, `e3·e4·e5·e6 = e2⁻¹·e1⁻¹·g`. Both sides applied to a point `p6` and
//! the direction `h6` of axis 6, which `e6` leaves alone, give a point `p` (measured from
//! a point on axis 3) and a direction `l` free of q6. The 14 quantities
//! `p, l, p·p, p·l, p×l, (p·p)·l − 2(p·l)·p` are on the left combinations of the 9
//! products of `(1, cos, sin)` of q4 and q5 with coefficients in `(1, cos q3, sin q3)`,
//! and on the right of those of q1 and q2. The coefficients are read off by sampling each
//! angle at three values, which is exact for such trigonometric polynomials, so no
//! symbolic expansion per geometry is needed.
//!
//! Eliminating the 8 non-constant products of q1, q2 (the left null space of their 14×8
//! coefficient matrix) leaves 6 equations in the q4, q5 products. In half-angle tangents,
//! and once more multiplied by `x4`, they are 12 equations in the 12 monomials
//! `x4^a·x5^b` (a ≤ 3, b ≤ 2): a 12×12 matrix polynomial `M(x3)` of degree 2 whose
//! determinant has degree 24 — the up-to-16 solutions' `x3` and 8 spurious roots at ±i.
//! They are the eigenvalues of a 24×24 companion matrix; the null space of `M(i)` gives the
//! spurious ones' invariant subspace, split off by a similarity, so a 16×16 eigenproblem
//! remains (14×14 or 12×12 where special geometries such as module kits put 10 or 12
//! spurious roots there; the whole 24×24 one where the split cannot be vouched for),
//! solved for eigenvalues only by a double-shift QR iteration. Each real root
//! gives q3; the null vector of `M(x3)`, q4 and q5; least squares on the 14 equations, q1
//! and q2; SP1, q6.
//! The solver then Newton-polishes every candidate.
//!
//! Exceptional geometries (the 8 right-hand products dependent) or poses (`M` nearly
//! singular for every θ3 offset, a failed eigenvalue iteration) mark the answer
//! [incomplete](super::Candidates::incomplete), and fast mode solves such a pose
//! numerically.

// the coefficient loops index several small tables by the same (j, k) the formulas use
#![allow(clippy::needless_range_loop)]

use arrayvec::ArrayVec;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use super::{Candidates, perpendicular};
use crate::Real;
use crate::poe::{Rigid, Screw};
use crate::subproblem::rot;

type Eq14 = SVector<Real, 14>;
type M12 = SMatrix<Real, 12, 12>;
type B69 = SMatrix<Real, 6, 9>;

/// The sample angles 0, 2π/3, 4π/3.
const SAMPLE_ANGLE: [Real; 3] = [
    0.0,
    2.0 * std::f64::consts::FRAC_PI_3,
    4.0 * std::f64::consts::FRAC_PI_3,
];

/// `WEIGHT[m][k]`: coefficient `m` (of 1, cos, sin) of `f(θ) = a + b·cos θ + c·sin θ` from
/// its samples `f(θk)`.
const WEIGHT: [[Real; 3]; 3] = [
    [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
    [2.0 / 3.0, -1.0 / 3.0, -1.0 / 3.0],
    [0.0, 0.577_350_269_189_625_8, -0.577_350_269_189_625_8],
];

/// `(1, cos, sin)` of a half-angle tangent `x`, times `1 + x²`, in powers `(1, x, x²)`.
const HALF_ANGLE: [[Real; 3]; 3] = [[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]];

/// Offsets of q3 tried until the leading coefficient of `M` is well conditioned: at
/// offset δ the unknown is `tan((q3 − δ)/2)`, so a solution near q3 = δ + π does not
/// sit at infinity. Two: singular at both means `det M` vanishes identically (a numbering
/// the elimination cannot carry, common on module-kit chains, where the next renumbering
/// is tried), roots at both δ + π being a coincidence. Of five offsets, the test suites
/// took the first or found all five singular.
const OFFSETS: [Real; 2] = [0.0, 0.7];
/// Smallest acceptable ratio of the smallest to the largest pivot of the leading
/// coefficient (full pivoting).
const LEADING_RCOND: Real = 1e-9;
/// Eigenvalues with an imaginary part up to this (relative to `1 + |x|`) are tried as real
/// roots: a root pair about to become real (near a singular pose) shows as a pair with a
/// small imaginary part, and Newton polish decides.
const NEAR_REAL: Real = 1e-3;
/// Eigenvalues this close to the real axis are certainly real roots: a candidate from one
/// that the polish rejects means the elimination lost accuracy.
const SURELY_REAL: Real = 1e-9;
/// How far (1 − cosine) a null vector may be from the monomial vector of the angles read
/// from it: a clean null vector is within rounding; a mix of two is far.
const MONOMIAL_TOL: Real = 1e-6;
/// Smallest ratio of the smallest to the largest diagonal entry of R in the QR of the
/// right-hand coefficients for the 8 products to count as independent.
const RANK_TOL: Real = 1e-9;

/// The 14 quantities of a point and a direction.
#[inline]
fn quantities(p: &Vector3<Real>, l: &Vector3<Real>) -> Eq14 {
    let pp = p.dot(p);
    let pl = p.dot(l);
    let c = p.cross(l);
    let v = l * pp - p * (2.0 * pl);
    Eq14::from_column_slice(&[
        p.x, p.y, p.z, l.x, l.y, l.z, pp, pl, c.x, c.y, c.z, v.x, v.y, v.z,
    ])
}

/// The chain in coordinates scaled to its size, origin on axis 3.
struct Setup {
    h: [Vector3<Real>; 6],
    /// Points on axes 1, 2, 4, 5 (index as the joint) and `p6` on axis 6; `x[2]` = 0.
    x: [Vector3<Real>; 6],
    /// `g·p6` and `R_g·h6` in the same coordinates.
    y: Vector3<Real>,
    w: Vector3<Real>,
}

impl Setup {
    fn new(s: &[Screw], g: &Rigid) -> Setup {
        let o = s[2].point;
        let gp6 = g.apply(&s[5].point);
        let scale = s
            .iter()
            .map(|x| (x.point - o).norm())
            .fold((gp6 - o).norm(), Real::max)
            .max(1e-3);
        let h = std::array::from_fn(|i| s[i].axis);
        let x = std::array::from_fn(|i| (s[i].point - o) / scale);
        Setup {
            h,
            x,
            y: (gp6 - o) / scale,
            w: g.r * s[5].axis,
        }
    }

    /// The left side at given rotations of joints 3, 4, 5.
    #[inline]
    fn left(&self, r3: &Matrix3<Real>, r4: &Matrix3<Real>, r5: &Matrix3<Real>) -> Eq14 {
        let x = &self.x;
        let f = r4 * (r5 * (x[5] - x[4]) + x[4] - x[3]) + x[3];
        quantities(&(r3 * f), &(r3 * r4 * r5 * self.h[5]))
    }

    /// The left side with joint 3 at 0 (its rotation about the origin applies to the
    /// vector quantities alone).
    #[inline]
    fn unrotated(&self, r4: &Matrix3<Real>, r5: &Matrix3<Real>) -> Eq14 {
        let x = &self.x;
        let f = r4 * (r5 * (x[5] - x[4]) + x[4] - x[3]) + x[3];
        quantities(&f, &(r4 * r5 * self.h[5]))
    }

    /// The right side at given rotations of joints 1, 2.
    #[inline]
    fn right(&self, r1: &Matrix3<Real>, r2: &Matrix3<Real>) -> Eq14 {
        let x = &self.x;
        let z = r1.transpose() * (self.y - x[0]) + x[0];
        let p = r2.transpose() * (z - x[1]) + x[1];
        quantities(&p, &(r2.transpose() * r1.transpose() * self.w))
    }

    fn rotations(&self, joint: usize) -> [Matrix3<Real>; 3] {
        std::array::from_fn(|k| rot(&self.h[joint], SAMPLE_ANGLE[k]))
    }
}

/// Index of the product `b_j(qa)·b_k(qb)` of the bases `(1, cos, sin)`.
#[inline]
const fn pair(j: usize, k: usize) -> usize {
    j * 3 + k
}

/// The right side's coefficients: column `pair(j, k)` multiplies `b_j(q1)·b_k(q2)`.
fn right_coefficients(setup: &Setup) -> SMatrix<Real, 14, 9> {
    let (r1, r2) = (setup.rotations(0), setup.rotations(1));
    let samples: [[Eq14; 3]; 3] = std::array::from_fn(|a| {
        let r1a = &r1[a];
        std::array::from_fn(|b| setup.right(r1a, &r2[b]))
    });
    let mut out = SMatrix::<Real, 14, 9>::zeros();
    for j in 0..3 {
        for k in 0..3 {
            let mut c = Eq14::zeros();
            for (a, row) in samples.iter().enumerate() {
                for (b, v) in row.iter().enumerate() {
                    c += v * (WEIGHT[j][a] * WEIGHT[k][b]);
                }
            }
            out.set_column(pair(j, k), &c);
        }
    }
    out
}

/// The left side's coefficients: `[m]` multiplies `b_m(q3)`, column `pair(j, k)` of it
/// `b_j(q4)·b_k(q5)`. Joint 3 turns about the origin, so the 12 vector quantities are `R3`
/// times those of the unrotated point and direction and the 2 scalar ones do not depend on
/// q3: 9 samples of (q4, q5) and the coefficients `R3 = Σ b_m(q3)·B_m` give all 27.
fn left_coefficients(setup: &Setup) -> [SMatrix<Real, 14, 9>; 3] {
    let (r3, r4, r5) = (setup.rotations(2), setup.rotations(3), setup.rotations(4));
    let samples: [[Eq14; 3]; 3] = std::array::from_fn(|b| {
        let r4b = &r4[b];
        std::array::from_fn(|c| setup.unrotated(r4b, &r5[c]))
    });
    let mut unrotated = [Eq14::zeros(); 9];
    for j in 0..3 {
        for k in 0..3 {
            let acc = &mut unrotated[pair(j, k)];
            for (b, row) in samples.iter().enumerate() {
                for (c, v) in row.iter().enumerate() {
                    *acc += v * (WEIGHT[j][b] * WEIGHT[k][c]);
                }
            }
        }
    }
    std::array::from_fn(|m| {
        let rm: Matrix3<Real> = (0..3).map(|a| r3[a] * WEIGHT[m][a]).sum();
        let mut out = SMatrix::<Real, 14, 9>::zeros();
        for (col, u) in unrotated.iter().enumerate() {
            let mut c = out.column_mut(col);
            // p, l, p×l, (p·p)·l − 2(p·l)·p rotate with joint 3; p·p, p·l (6, 7) do not
            for start in [0, 3, 8, 11] {
                c.fixed_rows_mut::<3>(start)
                    .copy_from(&(rm * u.fixed_rows::<3>(start)));
            }
            if m == 0 {
                c[6] = u[6];
                c[7] = u[7];
            }
        }
        out
    })
}

/// The right side's 8 non-constant products, factored: Householder QR `Q·R` of their 14×8
/// coefficients, kept as the 8 reflectors (the 14×14 `Q` is never formed). The last 6
/// columns of `Q` span the complement of their span (the left null space).
#[derive(Clone, Copy)]
struct RightFactor {
    /// Column `k`: `R`'s column `k` on and above the diagonal, reflector `k`'s vector
    /// (first entry 1, implicit) below.
    qr: [[Real; 14]; 8],
    tau: [Real; 8],
}

impl RightFactor {
    /// `None` when the 8 products are (numerically) dependent for this geometry and pose.
    fn new(right: &SMatrix<Real, 14, 9>) -> Option<RightFactor> {
        let mut qr: [[Real; 14]; 8] = std::array::from_fn(|j| {
            let c = right.column(j + 1);
            std::array::from_fn(|i| c[i])
        });
        let mut tau = [0.0; 8];
        for k in 0..8 {
            let (head, tail) = qr.split_at_mut(k + 1);
            let col = &mut head[k];
            let (beta, t) = reflector(col[k], &mut col[k + 1..]);
            col[k] = beta;
            tau[k] = t;
            for other in tail {
                reflect(&col[k + 1..], t, &mut other[k..]);
            }
        }
        let diag = (0..8).map(|i| qr[i][i].abs());
        let max = diag.clone().fold(0.0, Real::max);
        let min = diag.fold(Real::INFINITY, Real::min);
        if !(max > 0.0 && min > RANK_TOL * max) {
            return None;
        }
        Some(RightFactor { qr, tau })
    }

    /// `Qᵀ·x`.
    fn apply_transpose(&self, x: &mut [Real; 14]) {
        for k in 0..8 {
            reflect(&self.qr[k][k + 1..], self.tau[k], &mut x[k..]);
        }
    }

    /// An orthonormal basis of the complement of the 8 products' span (the last 6 columns
    /// of `Q`, as rows): the combinations of the 14 equations free of them.
    fn complement(&self) -> SMatrix<Real, 6, 14> {
        let mut out = SMatrix::<Real, 6, 14>::zeros();
        for i in 0..6 {
            let mut x = [0.0; 14];
            x[8 + i] = 1.0;
            // Q = H1⋯H8
            for k in (0..8).rev() {
                reflect(&self.qr[k][k + 1..], self.tau[k], &mut x[k..]);
            }
            for (j, v) in x.iter().enumerate() {
                out[(i, j)] = *v;
            }
        }
        out
    }

    /// The least-squares values of the 8 products with `Q·m = rhs`.
    fn solve(&self, rhs: &Eq14) -> Option<[Real; 8]> {
        let mut y: [Real; 14] = std::array::from_fn(|i| rhs[i]);
        self.apply_transpose(&mut y);
        let mut m = [0.0; 8];
        for i in (0..8).rev() {
            let mut acc = y[i];
            for j in i + 1..8 {
                acc -= self.qr[j][i] * m[j];
            }
            let d = self.qr[i][i];
            if d == 0.0 {
                return None;
            }
            m[i] = acc / d;
        }
        Some(m)
    }
}

/// Applies `I − τ·u·uᵀ`, `u = (1, v)`, to `x` (as long as `u`).
#[inline]
fn reflect(v: &[Real], tau: Real, x: &mut [Real]) {
    if tau == 0.0 {
        return;
    }
    let (x0, rest) = x
        .split_first_mut()
        .expect("a reflector acts on at least one entry");
    let s = tau * (*x0 + v.iter().zip(rest.iter()).map(|(a, b)| a * b).sum::<Real>());
    *x0 -= s;
    for (r, a) in rest.iter_mut().zip(v) {
        *r -= s * a;
    }
}

/// `(1 + x²)·Σ(q3)` at offset δ (`q3 = δ + 2·atan x`) as coefficients of `x², x, 1`, each
/// converted to the power basis of `x4, x5` (column `pair(a, b)` multiplies `x4^a·x5^b`).
fn quadratic(sigma: &[B69; 3], delta: Real) -> [B69; 3] {
    let (sd, cd) = delta.sin_cos();
    let c = sigma[1] * cd + sigma[2] * sd;
    let s = sigma[2] * cd - sigma[1] * sd;
    let trig = [sigma[0] + c, s * 2.0, sigma[0] - c];
    trig.map(|b| {
        let mut out = B69::zeros();
        for j in 0..3 {
            for k in 0..3 {
                let col = b.column(pair(j, k));
                for a in 0..3 {
                    for e in 0..3 {
                        let f = HALF_ANGLE[j][a] * HALF_ANGLE[k][e];
                        if f != 0.0 {
                            let mut dst = out.column_mut(pair(a, e));
                            dst += col * f;
                        }
                    }
                }
            }
        }
        out
    })
}

/// The 12×12 coefficient of one power of `x3`: the 6 equations on `x4^a·x5^b` and again
/// on `x4^(a+1)·x5^b`.
fn stacked(b: &B69) -> M12 {
    let mut m = M12::zeros();
    for i in 0..6 {
        for a in 0..3 {
            for e in 0..3 {
                let v = b[(i, pair(a, e))];
                m[(i, a * 3 + e)] = v;
                m[(6 + i, (a + 1) * 3 + e)] = v;
            }
        }
    }
    m
}

/// Full-pivoting LU `P·m·Q = L·U` of a 12×12 (L unit lower, stored below U's diagonal).
struct FullLu {
    lu: [[Real; 12]; 12],
    /// Row `k` of `P·m` is row `rows[k]` of `m`; column `k` of `m·Q` is column `cols[k]`.
    rows: [usize; 12],
    cols: [usize; 12],
}

/// One Gaussian elimination step: the rows below `k` minus multiples of row `k`, the
/// multipliers left in column `k` (the L of the LU).
fn eliminate_below<const C: usize>(lu: &mut [[Real; C]], k: usize) {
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

/// Position and magnitude of the largest entry of the trailing block from (k, k) of a
/// 12×12 matrix, by `magnitude(i, j)`: the full-pivoting step of both LUs.
fn full_pivot(k: usize, magnitude: impl Fn(usize, usize) -> Real) -> (usize, usize, Real) {
    let (mut pi, mut pj, mut best) = (k, k, 0.0);
    for i in k..12 {
        for j in k..12 {
            let v = magnitude(i, j);
            if v > best {
                (pi, pj, best) = (i, j, v);
            }
        }
    }
    (pi, pj, best)
}

impl FullLu {
    fn new(m: &M12) -> FullLu {
        let mut lu: [[Real; 12]; 12] = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
        let mut rows: [usize; 12] = std::array::from_fn(|i| i);
        let mut cols = rows;
        for k in 0..12 {
            let (pi, pj, best) = full_pivot(k, |i, j| lu[i][j].abs());
            if best == 0.0 {
                // the rest is zero: U's remaining diagonal stays 0
                break;
            }
            lu.swap(k, pi);
            rows.swap(k, pi);
            if pj != k {
                for row in &mut lu {
                    row.swap(k, pj);
                }
                cols.swap(k, pj);
            }
            eliminate_below(&mut lu, k);
        }
        FullLu { lu, rows, cols }
    }

    /// Ratio of the smallest to the largest pivot: a cheap condition estimate.
    fn pivot_ratio(&self) -> Real {
        let d = (0..12).map(|i| self.lu[i][i].abs());
        let max = d.clone().fold(0.0, Real::max);
        let min = d.fold(Real::INFINITY, Real::min);
        if max > 0.0 { min / max } else { 0.0 }
    }

    /// `m⁻¹·b` (`m` regular).
    fn solve(&self, b: &SVector<Real, 12>) -> SVector<Real, 12> {
        let mut y: [Real; 12] = std::array::from_fn(|k| b[self.rows[k]]);
        for i in 1..12 {
            let mut acc = y[i];
            for j in 0..i {
                acc -= self.lu[i][j] * y[j];
            }
            y[i] = acc;
        }
        for i in (0..12).rev() {
            let mut acc = y[i];
            for j in i + 1..12 {
                acc -= self.lu[i][j] * y[j];
            }
            y[i] = acc / self.lu[i][i];
        }
        let mut x = SVector::<Real, 12>::zeros();
        for k in 0..12 {
            x[self.cols[k]] = y[k];
        }
        x
    }

    /// The null vector of `m` (singular up to rounding): the smallest pivot is last, so
    /// `U·z = 0` with `z₁₂ = 1` by back substitution, and `Q·z` is the null vector.
    fn null_vector(&self) -> Option<SVector<Real, 12>> {
        let u = &self.lu;
        let mut z = [0.0; 12];
        z[11] = 1.0;
        for i in (0..11).rev() {
            let mut acc = 0.0;
            for j in i + 1..12 {
                acc += u[i][j] * z[j];
            }
            let d = u[i][i];
            if d == 0.0 {
                return None;
            }
            z[i] = -acc / d;
        }
        let mut x = SVector::<Real, 12>::zeros();
        for k in 0..12 {
            x[self.cols[k]] = z[k];
        }
        let n = x.norm();
        (n.is_finite() && n > 0.0).then(|| x / n)
    }
}

/// Whether `v` (unit) is the monomial vector `x4^a·x5^b` (a ≤ 3, b ≤ 2) of the half-angle
/// tangents of `q4`, `q5`, up to scale: in homogeneous form `s4^a·c4^(3−a)·s5^b·c5^(2−b)`
/// with `s, c` of the half angles, finite also at q = π.
fn is_monomial_vector(v: &SVector<Real, 12>, q4: Real, q5: Real) -> bool {
    let (s4, c4) = (q4 / 2.0).sin_cos();
    let (s5, c5) = (q5 / 2.0).sin_cos();
    let mut w = SVector::<Real, 12>::zeros();
    for a in 0..4 {
        for b in 0..3 {
            w[a * 3 + b] = s4.powi(a as i32)
                * c4.powi(3 - a as i32)
                * s5.powi(b as i32)
                * c5.powi(2 - b as i32);
        }
    }
    let n = w.norm();
    n > 0.0 && (v.dot(&w) / n).abs() >= 1.0 - MONOMIAL_TOL
}

/// Angle `2·atan2(num, den)` from the monomial pair with the largest magnitude.
fn half_angle(pairs: impl Iterator<Item = (Real, Real)>) -> Real {
    let (num, den) = pairs
        .max_by(|a, b| {
            // squared magnitudes order the pairs as the magnitudes do
            let na = a.0 * a.0 + a.1 * a.1;
            let nb = b.0 * b.0 + b.1 * b.1;
            na.total_cmp(&nb)
        })
        .unwrap_or((0.0, 1.0));
    // the monomials share an arbitrary sign; flipping it keeps the angle in (−π, π]
    let (num, den) = if den < 0.0 { (-num, -den) } else { (num, den) };
    2.0 * num.atan2(den)
}

/// Whether the elimination is regular for these axes: the 8 products of joints 1 and 2
/// independent at a generic pose. Dependent they are for special geometries (e.g. axes 1
/// and 2 parallel), which the reversed chain may still solve.
pub(crate) fn fits(s: &[Screw]) -> bool {
    if s.len() != 6 || s.iter().any(|x| x.prismatic) {
        return false;
    }
    // a generic configuration: no special angle, so no accidental dependence
    let q = [0.31, -0.72, 1.13, 0.41, -1.29, 0.93];
    let mut g = Rigid {
        r: Matrix3::identity(),
        t: Vector3::zeros(),
    };
    for (x, &v) in s.iter().zip(&q) {
        g = g.mul(&x.motion(v));
    }
    RightFactor::new(&right_coefficients(&Setup::new(s, &g))).is_some()
}

/// A pose's elimination down to the quadratic eigenproblem
/// `M(x3) = A2·x3² + A1·x3 + A0` (`a = [A0, A1, A2]`, x3 = tan((q3 − delta)/2)).
struct Reduced {
    factor: RightFactor,
    /// The right side's constant, moved to the left.
    constant: Eq14,
    delta: Real,
    a: [M12; 3],
    /// Full-pivot LU of `A2`.
    lu2: FullLu,
}

/// `None` for a pose the elimination cannot carry (8 products dependent, `A2` singular at
/// every offset).
fn reduce(setup: &Setup) -> Option<Reduced> {
    let mut right = right_coefficients(setup);
    let factor = RightFactor::new(&right)?;
    let mut left = left_coefficients(setup);
    // the right side's constant joins the left side's
    let constant = right.column(0).into_owned();
    let mut c0 = left[0].column_mut(0);
    c0 -= &constant;
    right.column_mut(0).fill(0.0);
    let null = factor.complement();
    let sigma: [B69; 3] = std::array::from_fn(|m| null * left[m]);
    OFFSETS.iter().find_map(|&delta| {
        let a = quadratic(&sigma, delta).map(|b| stacked(&b));
        let lu2 = FullLu::new(&a[2]);
        (lu2.pivot_ratio() >= LEADING_RCOND).then_some(Reduced {
            factor,
            constant,
            delta,
            a,
            lu2,
        })
    })
}

/// The companion matrix `[0 I; −A2⁻¹·A0 −A2⁻¹·A1]` of the quadratic eigenproblem; `None`
/// when not finite.
fn companion(r: &Reduced) -> Option<[[Real; 24]; 24]> {
    let mut c = [[0.0; 24]; 24];
    for (i, row) in c.iter_mut().take(12).enumerate() {
        row[12 + i] = 1.0;
    }
    for (k, a) in r.a[..2].iter().enumerate() {
        for j in 0..12 {
            let x = r.lu2.solve(&a.column(j).into_owned());
            for i in 0..12 {
                c[12 + i][12 * k + j] = -x[i];
            }
        }
    }
    c.iter().flatten().all(|v| v.is_finite()).then_some(c)
}

/// The companion matrix's eigenvalues other than the spurious ±i, or all 24 when
/// splitting those off cannot be vouched for, and their count; `None` when the QR
/// iteration fails.
fn roots(r: &Reduced, mut c: [[Real; 24]; 24]) -> Option<([(Real, Real); 24], usize)> {
    let [a0, a1, a2] = &r.a;
    let mut eig = [(0.0, 0.0); 24];
    let found = spurious_null_space(a0, a1, a2).and_then(|null| match null.len() {
        4 => split_off::<8, 16>(&c, &null, &mut eig),
        5 => split_off::<10, 14>(&c, &null, &mut eig),
        6 => split_off::<12, 12>(&c, &null, &mut eig),
        _ => None,
    });
    match found {
        Some(n) => Some((eig, n)),
        None => {
            hessenberg(&mut c);
            hessenberg_eigenvalues(&mut c).map(|e| (e, 24))
        }
    }
}

pub(super) fn solve(s: &[Screw], g: &Rigid, out: &mut Candidates) {
    let setup = Setup::new(s, g);
    let Some(reduced) = reduce(&setup) else {
        out.incomplete = true;
        return;
    };
    let Some((eig, found)) = companion(&reduced).and_then(|c| roots(&reduced, c)) else {
        out.incomplete = true;
        return;
    };
    let Reduced {
        factor,
        constant,
        delta,
        a: [a0, a1, a2],
        ..
    } = reduced;
    let y = perpendicular(&s[5].axis);
    for &(re, im) in &eig[..found] {
        let scale = 1.0 + re.abs();
        if im.abs() > NEAR_REAL * scale {
            continue;
        }
        let x3 = re;
        let m = a2 * (x3 * x3) + a1 * x3 + a0;
        let Some(v) = FullLu::new(&m).null_vector() else {
            out.incomplete = true;
            continue;
        };
        let q3 = delta + 2.0 * x3.atan();
        let q4 = half_angle(
            (0..3)
                .flat_map(|a| (0..3).map(move |e| (a, e)))
                .map(|(a, e)| (v[(a + 1) * 3 + e], v[a * 3 + e])),
        );
        let q5 = half_angle(
            (0..4)
                .flat_map(|a| (0..2).map(move |e| (a, e)))
                .map(|(a, e)| (v[a * 3 + e + 1], v[a * 3 + e])),
        );
        // two solutions sharing x3 (a null space of more than one dimension, frequent on
        // module-kit geometries) give a mix of their monomial vectors, from which no q4, q5
        // can be read: the vector must be x4^a·x5^b up to scale
        if !is_monomial_vector(&v, q4, q5) {
            out.incomplete = true;
            continue;
        }
        let (r3, r4, r5) = (s[2].rotation(q3), s[3].rotation(q4), s[4].rotation(q5));
        let rhs = setup.left(&r3, &r4, &r5) - constant;
        let Some(m12) = factor.solve(&rhs) else {
            out.incomplete = true;
            continue;
        };
        // m12[pair(j, k) − 1]: c2 at pair(0, 1), s2 at (0, 2), c1 at (1, 0), s1 at (2, 0)
        let q1 = m12[pair(2, 0) - 1].atan2(m12[pair(1, 0) - 1]);
        let q2 = m12[pair(0, 2) - 1].atan2(m12[pair(0, 1) - 1]);
        let mut e = Rigid {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        };
        for (k, &q) in [q1, q2, q3, q4, q5].iter().enumerate() {
            e = e.mul(&s[k].motion(q));
        }
        let r6 = e.r.transpose() * g.r;
        let h6 = s[5].axis;
        let ry = r6 * y;
        let q6 = h6.dot(&y.cross(&ry)).atan2(y.dot(&ry));
        if im.abs() <= SURELY_REAL * scale {
            out.push_sure([q1, q2, q3, q4, q5, q6]);
        } else {
            out.push([q1, q2, q3, q4, q5, q6], false);
        }
    }
}

/// Householder reflector `I − τ·u·uᵀ`, `u = (1, v)`, mapping `(alpha, x)` onto
/// `(β, 0)` (LAPACK's `dlarfg`): returns `(β, τ)` and overwrites `x` with `v`.
#[inline]
fn reflector(alpha: Real, x: &mut [Real]) -> (Real, Real) {
    let xnorm = x.iter().map(|v| v * v).sum::<Real>().sqrt();
    if xnorm == 0.0 {
        return (alpha, 0.0);
    }
    // squares of these entries (scaled chain; companion entries ≲ 1/LEADING_RCOND) are far
    // from overflow, so no hypot
    let beta = -(alpha * alpha + xnorm * xnorm).sqrt().copysign(alpha);
    let scale = 1.0 / (alpha - beta);
    for v in x.iter_mut() {
        *v *= scale;
    }
    (beta, (beta - alpha) / beta)
}

/// Reduces `a` to upper Hessenberg form by orthogonal similarities, without keeping them
/// (only the eigenvalues are wanted).
fn hessenberg<const N: usize>(a: &mut [[Real; N]; N]) {
    let mut u = [0.0; N];
    for k in 0..N.saturating_sub(2) {
        let len = N - k - 1;
        for (i, v) in u[1..len].iter_mut().enumerate() {
            *v = a[k + 2 + i][k];
        }
        let (beta, tau) = reflector(a[k + 1][k], &mut u[1..len]);
        if tau == 0.0 {
            continue;
        }
        u[0] = 1.0;
        let u = &u[..len];
        a[k + 1][k] = beta;
        for row in &mut a[k + 2..] {
            row[k] = 0.0;
        }
        // from the left on rows k+1.., columns k+1.., a row at a time (contiguous)
        let mut w = [0.0; N];
        for (row, &ui) in a[k + 1..].iter().zip(u) {
            for (x, &y) in w[k + 1..].iter_mut().zip(&row[k + 1..]) {
                *x += ui * y;
            }
        }
        for (row, &ui) in a[k + 1..].iter_mut().zip(u) {
            let f = tau * ui;
            for (y, &x) in row[k + 1..].iter_mut().zip(&w[k + 1..]) {
                *y -= f * x;
            }
        }
        // from the right on all rows, columns k+1..
        for row in a.iter_mut() {
            let tail = &mut row[k + 1..];
            let s = tau * dot(tail, u);
            for (x, &ui) in tail.iter_mut().zip(u) {
                *x -= s * ui;
            }
        }
    }
}

/// `x·y` over the shorter length, in two interleaved sums (independent chains the compiler
/// can pack into one vector register).
#[inline]
fn dot(x: &[Real], y: &[Real]) -> Real {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let mut s = [0.0; 2];
    for (a, b) in x.chunks_exact(2).zip(y.chunks_exact(2)) {
        s[0] += a[0] * b[0];
        s[1] += a[1] * b[1];
    }
    let tail = if n % 2 == 1 { x[n - 1] * y[n - 1] } else { 0.0 };
    s[0] + s[1] + tail
}

/// Eigenvalues `(re, im)` of the real 2×2 block `[a b; c d]`, as LAPACK's `dlanv2`
/// standardises it: a complex pair only when the block is not triangularisable in real
/// arithmetic.
fn eigenvalues_2x2(a: Real, b: Real, c: Real, d: Real) -> [(Real, Real); 2] {
    if c == 0.0 {
        return [(a, 0.0), (d, 0.0)];
    }
    if b == 0.0 {
        return [(d, 0.0), (a, 0.0)];
    }
    if a - d == 0.0 && b.signum() != c.signum() {
        let im = b.abs().sqrt() * c.abs().sqrt();
        return [(a, im), (a, -im)];
    }
    let temp = a - d;
    let p = 0.5 * temp;
    let bcmax = b.abs().max(c.abs());
    let bcmis = b.abs().min(c.abs()) * b.signum() * c.signum();
    let scale = p.abs().max(bcmax);
    let z = p / scale * p + bcmax / scale * bcmis;
    if z >= 4.0 * Real::EPSILON {
        // real eigenvalues, computed without cancellation
        let z = p + (scale.sqrt() * z.sqrt()).copysign(p);
        return [(d + z, 0.0), (d - bcmax / z * bcmis, 0.0)];
    }
    // complex or nearly equal real eigenvalues: a rotation makes the diagonal equal
    let sigma = b + c;
    let tau = sigma.hypot(temp);
    let cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
    let sn = -(p / (tau * cs)) * sigma.signum();
    let (aa, bb) = (a * cs + b * sn, -a * sn + b * cs);
    let (cc, dd) = (c * cs + d * sn, -c * sn + d * cs);
    let b = bb * cs + dd * sn;
    let c = -aa * sn + cc * cs;
    let mid = 0.5 * ((aa * cs + cc * sn) + (-bb * sn + dd * cs));
    if c == 0.0 || b == 0.0 || b.signum() == c.signum() {
        let p = (b.abs().sqrt() * c.abs().sqrt()).copysign(c);
        let p = if b == 0.0 || c == 0.0 { 0.0 } else { p };
        return [(mid + p, 0.0), (mid - p, 0.0)];
    }
    let im = b.abs().sqrt() * c.abs().sqrt();
    [(mid, im), (mid, -im)]
}

/// Eigenvalues `(re, im)` of the upper Hessenberg `h` by the implicit double-shift QR
/// iteration restricted to the active block (LAPACK's `dlahqr` without the Schur form
/// or vectors, exceptional shifts included). `None` when it does not converge.
fn hessenberg_eigenvalues<const N: usize>(h: &mut [[Real; N]; N]) -> Option<[(Real, Real); N]> {
    const EXCEPTIONAL: usize = 10;
    let ulp = Real::EPSILON;
    let small = Real::MIN_POSITIVE * (N as Real / ulp);
    let max_iter = 30 * N.max(10);
    let mut out = [(0.0, 0.0); N];
    for j in 0..N.saturating_sub(3) {
        h[j + 2][j] = 0.0;
        h[j + 3][j] = 0.0;
    }
    if N >= 3 {
        h[N - 1][N - 3] = 0.0;
    }
    let mut deflations = 0;
    let mut i = N as isize - 1;
    while i >= 0 {
        let iu = i as usize;
        let mut l = 0;
        let mut converged = false;
        for _ in 0..=max_iter {
            // a negligible subdiagonal entry splits the active block
            let mut k = iu;
            while k > l {
                let sub = h[k][k - 1].abs();
                if sub <= small {
                    break;
                }
                let mut tst = h[k - 1][k - 1].abs() + h[k][k].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[k - 1][k - 2].abs();
                    }
                    if k + 1 < N {
                        tst += h[k + 1][k].abs();
                    }
                }
                if sub <= ulp * tst {
                    // the Ahues–Tisseur test
                    let ab = sub.max(h[k - 1][k].abs());
                    let ba = sub.min(h[k - 1][k].abs());
                    let diff = (h[k - 1][k - 1] - h[k][k]).abs();
                    let aa = h[k][k].abs().max(diff);
                    let bb = h[k][k].abs().min(diff);
                    let s = aa + ab;
                    if ba * (ab / s) <= small.max(ulp * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[l][l - 1] = 0.0;
            }
            if l + 1 >= iu {
                converged = true;
                break;
            }
            deflations += 1;
            let (h11, h12, h21, h22) = if deflations % (2 * EXCEPTIONAL) == 0 {
                let s = h[iu][iu - 1].abs() + h[iu - 1][iu - 2].abs();
                let d = 0.75 * s + h[iu][iu];
                (d, -0.4375 * s, s, d)
            } else if deflations % EXCEPTIONAL == 0 {
                let s = h[l + 1][l].abs() + h[l + 2][l + 1].abs();
                let d = 0.75 * s + h[l][l];
                (d, -0.4375 * s, s, d)
            } else {
                (h[iu - 1][iu - 1], h[iu - 1][iu], h[iu][iu - 1], h[iu][iu])
            };
            // the shifts: both eigenvalues of the trailing 2×2, or twice the real one
            // closer to h22
            let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
            let (rt1r, rt1i, rt2r, rt2i) = if s == 0.0 {
                (0.0, 0.0, 0.0, 0.0)
            } else {
                let (h11, h12, h21, h22) = (h11 / s, h12 / s, h21 / s, h22 / s);
                let tr = 0.5 * (h11 + h22);
                let det = (h11 - tr) * (h22 - tr) - h12 * h21;
                let rtdisc = det.abs().sqrt();
                if det >= 0.0 {
                    (tr * s, rtdisc * s, tr * s, -rtdisc * s)
                } else {
                    let (a, b) = (tr + rtdisc, tr - rtdisc);
                    let r = if (a - h22).abs() <= (b - h22).abs() {
                        a
                    } else {
                        b
                    } * s;
                    (r, 0.0, r, 0.0)
                }
            };
            // two consecutive small subdiagonal entries start the bulge lower
            let mut m = iu - 2;
            let mut v = [0.0; 3];
            loop {
                let h21s = h[m + 1][m];
                let s = (h[m][m] - rt2r).abs() + rt2i.abs() + h21s.abs();
                let h21s = h[m + 1][m] / s;
                v[0] = h21s * h[m][m + 1] + (h[m][m] - rt1r) * ((h[m][m] - rt2r) / s)
                    - rt1i * (rt2i / s);
                v[1] = h21s * (h[m][m] + h[m + 1][m + 1] - rt1r - rt2r);
                v[2] = h21s * h[m + 2][m + 1];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                for x in &mut v {
                    *x /= s;
                }
                if m == l {
                    break;
                }
                let h00 = h[m][m - 1].abs() * (v[1].abs() + v[2].abs());
                let h11 =
                    v[0].abs() * (h[m - 1][m - 1].abs() + h[m][m].abs() + h[m + 1][m + 1].abs());
                if h00 <= ulp * h11 {
                    break;
                }
                m -= 1;
            }
            // the double-shift QR sweep, chasing the bulge down the active block l..=i
            for k in m..iu {
                let nr = 3.min(iu - k + 1);
                if k > m {
                    for (r, x) in v[..nr].iter_mut().enumerate() {
                        *x = h[k + r][k - 1];
                    }
                }
                let (beta, t1) = reflector(v[0], &mut v[1..nr]);
                if k > m {
                    h[k][k - 1] = beta;
                    h[k + 1][k - 1] = 0.0;
                    if k + 2 < iu + 1 {
                        h[k + 2][k - 1] = 0.0;
                    }
                } else if m > l {
                    // not −h[k][k−1]: that fails when v[1], v[2] underflow
                    h[k][k - 1] *= 1.0 - t1;
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    let [r0, r1, r2] = h
                        .get_disjoint_mut([k, k + 1, k + 2])
                        .expect("three distinct rows");
                    for ((a, b), c) in r0[k..=iu]
                        .iter_mut()
                        .zip(&mut r1[k..=iu])
                        .zip(&mut r2[k..=iu])
                    {
                        let sum = *a + v2 * *b + v3 * *c;
                        *a -= sum * t1;
                        *b -= sum * t2;
                        *c -= sum * t3;
                    }
                    for row in &mut h[l..=(k + 3).min(iu)] {
                        let sum = row[k] + v2 * row[k + 1] + v3 * row[k + 2];
                        row[k] -= sum * t1;
                        row[k + 1] -= sum * t2;
                        row[k + 2] -= sum * t3;
                    }
                } else {
                    let [r0, r1] = h.get_disjoint_mut([k, k + 1]).expect("two distinct rows");
                    for (a, b) in r0[k..=iu].iter_mut().zip(&mut r1[k..=iu]) {
                        let sum = *a + v2 * *b;
                        *a -= sum * t1;
                        *b -= sum * t2;
                    }
                    for row in &mut h[l..=iu] {
                        let sum = row[k] + v2 * row[k + 1];
                        row[k] -= sum * t1;
                        row[k + 1] -= sum * t2;
                    }
                }
            }
        }
        if !converged {
            return None;
        }
        if l == iu {
            out[iu] = (h[iu][iu], 0.0);
        } else {
            let [a, b] =
                eigenvalues_2x2(h[iu - 1][iu - 1], h[iu - 1][iu], h[iu][iu - 1], h[iu][iu]);
            out[iu - 1] = a;
            out[iu] = b;
        }
        deflations = 0;
        i = l as isize - 1;
    }
    Some(out)
}

/// A complex entry of `M(i)`.
type C64 = nalgebra::Complex<Real>;

/// Largest ratio of the block left after `r` full-pivot LU steps on `M(i)` to the first
/// pivot for `M(i)` to count as of rank `r` (2000 random poses of the case robot, r = 8:
/// ≤ 3e-15).
const SPURIOUS_RANK: Real = 1e-10;
/// Smallest ratio of a later pivot to the first in the LUs of `M(i)` and of the invariant
/// subspace's basis for the spurious roots to count as well determined (observed ≥ 2e-3).
const SPURIOUS_PIVOT: Real = 1e-6;
/// Largest ratio of the block that must vanish for the split to be exact to the product of
/// the companion matrix's and the basis' largest entries (observed: median 1e-15, rarely
/// up to 1e-12 on the module-kit KCs, whose poses then take the 24×24 path).
const DEFLATED: Real = 1e-12;

/// The `R` eigenvalues left once the spurious ones are split off, into `out[..R]`.
fn split_off<const W: usize, const R: usize>(
    c: &[[Real; 24]; 24],
    null: &[[C64; 12]],
    out: &mut [(Real, Real); 24],
) -> Option<usize> {
    let mut t = deflate::<W, R>(c, null)?;
    hessenberg(&mut t);
    let e = hessenberg_eigenvalues(&mut t)?;
    out[..R].copy_from_slice(&e);
    Some(R)
}

/// `max(m, |v|)` keeping a NaN, so that a NaN anywhere fails the check made with it.
fn max_abs(m: Real, v: Real) -> Real {
    let a = v.abs();
    if a > m || a.is_nan() { a } else { m }
}

/// The null space of `M(i) = A0 − A2 + i·A1` as complex vectors, when its dimension is
/// clear to working precision and 4 to 6. The vector quantities' dependence on q3 is
/// `R3 = (I + K²) − cos q3·K² + sin q3·K` (K = [h3]×), and at `x3 = ±i` the half-angle
/// substitution leaves only `K² ∓ i·K`, of rank 1 per 3-vector: 4 vector quantities put
/// rank ≤ 4 into the 6 equations, so ≤ 8 into the stacked 12, and ±i are eigenvalues of
/// geometric multiplicity ≥ 4 each — the 8 spurious roots of a generic chain. Special
/// geometries (module kits: perpendicular and intersecting axes) lower the rank further.
fn spurious_null_space(a0: &M12, a1: &M12, a2: &M12) -> Option<ArrayVec<[C64; 12], 6>> {
    let mut m: [[C64; 12]; 12] = std::array::from_fn(|i| {
        std::array::from_fn(|j| C64::new(a0[(i, j)] - a2[(i, j)], a1[(i, j)]))
    });
    let mut cols: [usize; 12] = std::array::from_fn(|i| i);
    let mut first = 0.0;
    let mut rank = 12;
    for k in 0..12 {
        let (pi, pj, best) = full_pivot(k, |i, j| m[i][j].norm_sqr());
        if k == 0 {
            first = best;
        }
        // the rest negligible: the rank; merely small: no clear rank
        if best <= SPURIOUS_RANK * SPURIOUS_RANK * first {
            rank = k;
            break;
        }
        if best <= SPURIOUS_PIVOT * SPURIOUS_PIVOT * first || k == 8 {
            return None;
        }
        m.swap(k, pi);
        if pj != k {
            for row in &mut m {
                row.swap(k, pj);
            }
            cols.swap(k, pj);
        }
        let (top, below) = m.split_at_mut(k + 1);
        let pivot_row = &top[k];
        let inv = pivot_row[k].inv();
        for row in below {
            let l = row[k] * inv;
            row[k] = l;
            for (x, &p) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
                *x -= l * p;
            }
        }
    }
    if !(6..=8).contains(&rank) {
        return None;
    }
    Some(
        (rank..12)
            .map(|f| {
                // the free unknown f at 1, the other free ones at 0, then back substitution
                let mut z = [C64::new(0.0, 0.0); 12];
                z[f] = C64::new(1.0, 0.0);
                for i in (0..rank).rev() {
                    let mut acc = m[i][f];
                    for j in i + 1..rank {
                        acc += m[i][j] * z[j];
                    }
                    z[i] = -acc / m[i][i];
                }
                let mut x = [C64::new(0.0, 0.0); 12];
                for k in 0..12 {
                    x[cols[k]] = z[k];
                }
                x
            })
            .collect(),
    )
}

/// The companion matrix `C` with its `W` spurious eigenvalues ±i split off (`W` twice the
/// null space's dimension, `R = 24 − W`). The first `W` columns `V` of the similarity span
/// their real invariant subspace (the eigenvectors `[v; ±i·v]`, `v` in the null space of
/// `M(±i)`), the other `R` are the coordinate vectors of the rows a row-pivoted LU of `V`
/// did not choose: with `V = [V1; V2]` in those rows (`V1` the chosen `W`) and
/// `G = V2·V1⁻¹`, the similarity leaves `C_rr − G·C_pr` (p the chosen rows, r the others)
/// as the block whose `R` eigenvalues are the remaining ones, and `(C·V)_r − G·(C·V)_p`
/// where the block below `V`'s must vanish. Returns that `R×R`; `None` when the vanishing
/// block is not negligible or `V1` is ill-conditioned.
fn deflate<const W: usize, const R: usize>(
    c: &[[Real; 24]; 24],
    null: &[[C64; 12]],
) -> Option<[[Real; R]; R]> {
    debug_assert!(W + R == 24 && null.len() * 2 == W);
    // [v; i·v] = [a; −b] + i·[b; a] for v = a + i·b; stored by rows, 24 × W
    let mut v = [[0.0; W]; 24];
    for (f, x) in null.iter().enumerate() {
        for (i, z) in x.iter().enumerate() {
            v[i][2 * f] = z.re;
            v[12 + i][2 * f] = -z.im;
            v[i][2 * f + 1] = z.im;
            v[12 + i][2 * f + 1] = z.re;
        }
    }
    let scale_c = c.iter().flatten().copied().fold(0.0, max_abs);
    let scale_v = v.iter().flatten().copied().fold(0.0, max_abs);
    // C·V: the top half is V's bottom half (C = [0 I; X0 X1])
    let mut cv = [[0.0; W]; 24];
    cv[..12].copy_from_slice(&v[12..]);
    for (out, row) in cv[12..].iter_mut().zip(&c[12..]) {
        for (&w, vr) in row.iter().zip(&v) {
            for (o, &x) in out.iter_mut().zip(vr) {
                *o += w * x;
            }
        }
    }
    // row-pivoted LU of V: `order[..W]` the pivot rows, L's multipliers left in `lu`
    let mut order: [usize; 24] = std::array::from_fn(|i| i);
    let mut lu = v;
    let mut first = 0.0;
    for k in 0..W {
        let (mut pi, mut best) = (k, 0.0);
        for (i, row) in lu.iter().enumerate().skip(k) {
            if row[k].abs() > best {
                (pi, best) = (i, row[k].abs());
            }
        }
        if k == 0 {
            first = best;
        }
        if best <= SPURIOUS_PIVOT * first {
            return None;
        }
        lu.swap(k, pi);
        order.swap(k, pi);
        eliminate_below(&mut lu, k);
    }
    // G = L2·L1⁻¹ row by row: g·L1 = l2 with L1 unit lower triangular
    let mut g = [[0.0; W]; R];
    for (gr, lr) in g.iter_mut().zip(&lu[W..]) {
        for j in (0..W).rev() {
            let mut acc = lr[j];
            for i in j + 1..W {
                acc -= gr[i] * lu[i][j];
            }
            gr[j] = acc;
        }
    }
    let (p, r) = order.split_at(W);
    let cvp: [[Real; W]; W] = std::array::from_fn(|k| cv[p[k]]);
    let mut off: Real = 0.0;
    for (gr, &ri) in g.iter().zip(r) {
        let mut x = cv[ri];
        for (&gk, row) in gr.iter().zip(&cvp) {
            for (xj, &y) in x.iter_mut().zip(row) {
                *xj -= gk * y;
            }
        }
        off = x.iter().copied().fold(off, max_abs);
    }
    if off.is_nan() || off > DEFLATED * scale_c * scale_v {
        return None;
    }
    // C's entries in the columns r, gathered once per row
    let gather = |i: usize| -> [Real; R] {
        let row = &c[i];
        std::array::from_fn(|b| row[r[b]])
    };
    let cpr: [[Real; R]; W] = std::array::from_fn(|k| gather(p[k]));
    let mut t = [[0.0; R]; R];
    for ((tr, gr), &ri) in t.iter_mut().zip(&g).zip(r) {
        *tr = gather(ri);
        for (&gk, row) in gr.iter().zip(&cpr) {
            for (x, &y) in tr.iter_mut().zip(row) {
                *x -= gk * y;
            }
        }
    }
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poe;

    fn gen6r() -> (modik_kinematics::Chain, poe::Poe) {
        let chain = crate::test_chains::load("tests/data/cases/gen6r/robot.urdf");
        let free: Vec<usize> = (0..6).collect();
        let p = poe::poe(&chain, &[0.0; 6], &free);
        (chain, p)
    }

    fn motion(p: &poe::Poe, q: &[Real; 6]) -> Rigid {
        let mut g = Rigid {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        };
        for (s, &v) in p.screws.iter().zip(q) {
            g = g.mul(&s.motion(v));
        }
        g
    }

    #[test]
    fn the_sampled_coefficients_reproduce_both_sides() {
        let (_, p) = gen6r();
        let q = [0.4, -1.2, 2.1, 0.3, -0.8, 1.7];
        let g = motion(&p, &q);
        let setup = Setup::new(&p.screws, &g);
        let left = left_coefficients(&setup);
        let right = right_coefficients(&setup);
        let basis = |t: Real| [1.0, t.cos(), t.sin()];
        for t in [[0.3, 1.1, -2.0], [2.9, -0.4, 0.8], [-1.7, 2.2, 3.0]] {
            let direct = setup.left(
                &p.screws[2].rotation(t[0]),
                &p.screws[3].rotation(t[1]),
                &p.screws[4].rotation(t[2]),
            );
            let (b3, b4, b5) = (basis(t[0]), basis(t[1]), basis(t[2]));
            let mut fit = Eq14::zeros();
            for m in 0..3 {
                for j in 0..3 {
                    for k in 0..3 {
                        fit += left[m].column(pair(j, k)) * (b3[m] * b4[j] * b5[k]);
                    }
                }
            }
            assert!(
                (fit - direct).norm() < 1e-12,
                "left {}",
                (fit - direct).norm()
            );
            let direct = setup.right(&p.screws[0].rotation(t[1]), &p.screws[1].rotation(t[2]));
            let (b1, b2) = (basis(t[1]), basis(t[2]));
            let mut fit = Eq14::zeros();
            for j in 0..3 {
                for k in 0..3 {
                    fit += right.column(pair(j, k)) * (b1[j] * b2[k]);
                }
            }
            assert!(
                (fit - direct).norm() < 1e-12,
                "right {}",
                (fit - direct).norm()
            );
        }
    }

    /// `n` random joint vectors (seeded) and the motions `g` they give.
    fn random_motions(p: &poe::Poe, seed: u64, n: usize) -> Vec<([Real; 6], Rigid)> {
        let mut r = crate::subproblem::test_util::rng(seed);
        (0..n)
            .map(|_| {
                let q: [Real; 6] =
                    std::array::from_fn(|_| crate::subproblem::test_util::angle(&mut r));
                (q, motion(p, &q))
            })
            .collect()
    }

    #[test]
    fn the_generating_angles_are_among_the_candidates() {
        let (_, p) = gen6r();
        for (q, g) in random_motions(&p, 5, 50) {
            let mut out = Candidates::default();
            solve(&p.screws, &g, &mut out);
            assert!(!out.incomplete);
            let best = out
                .raw
                .iter()
                .map(|c| {
                    c.q.iter()
                        .zip(&q)
                        .map(|(a, b)| crate::subproblem::roots::wrap(a - b).abs())
                        .fold(0.0, Real::max)
                })
                .fold(Real::INFINITY, Real::min);
            assert!(best < 1e-6, "generating angles {q:?} missed by {best}");
        }
    }

    /// Distance from `z` to the nearest of `set`.
    fn nearest(z: (Real, Real), set: &[(Real, Real)]) -> Real {
        set.iter()
            .map(|w| (z.0 - w.0).hypot(z.1 - w.1))
            .fold(Real::INFINITY, Real::min)
    }

    #[test]
    fn the_qr_iteration_finds_known_eigenvalues() {
        use crate::subproblem::test_util::{angle, rng};
        let mut r = rng(3);
        // a block upper triangular T with 8 real eigenvalues and 4 complex pairs, moved by a
        // random orthogonal similarity
        let mut t = SMatrix::<Real, 16, 16>::zeros();
        let mut expected = Vec::new();
        for (i, &v) in [-3.0, -1.5, -0.2, 0.4, 1.0, 2.5, 4.0, 7.0]
            .iter()
            .enumerate()
        {
            t[(i, i)] = v;
            expected.push((v, 0.0));
        }
        for (k, &(a, b)) in [(0.3, 1.0), (-2.0, 0.5), (1.5, 3.0), (0.0, 0.01)]
            .iter()
            .enumerate()
        {
            let i = 8 + 2 * k;
            t[(i, i)] = a;
            t[(i + 1, i + 1)] = a;
            t[(i, i + 1)] = b;
            t[(i + 1, i)] = -b;
            expected.extend([(a, b), (a, -b)]);
        }
        for i in 0..16 {
            for j in i + 1..16 {
                if t[(j, i)] == 0.0 {
                    t[(i, j)] += angle(&mut r);
                }
            }
        }
        let q = SMatrix::<Real, 16, 16>::from_fn(|_, _| angle(&mut r))
            .qr()
            .q();
        let a = q * t * q.transpose();
        let mut h: [[Real; 16]; 16] = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
        hessenberg(&mut h);
        let found = hessenberg_eigenvalues(&mut h).expect("the iteration converges");
        for z in &expected {
            let d = nearest(*z, &found);
            assert!(d < 1e-9 * (1.0 + z.0.hypot(z.1)), "{z:?} found {d} off");
        }
        for z in &found {
            assert!(
                nearest(*z, &expected) < 1e-9 * (1.0 + z.0.hypot(z.1)),
                "{z:?} extra"
            );
        }
    }

    #[test]
    fn splitting_off_the_spurious_roots_keeps_the_others() {
        let (_, p) = gen6r();
        for (_, g) in random_motions(&p, 9, 30) {
            let reduced = reduce(&Setup::new(&p.screws, &g)).expect("a regular pose");
            let c = companion(&reduced).expect("a finite companion matrix");
            let mut full = c;
            hessenberg(&mut full);
            let full = hessenberg_eigenvalues(&mut full).expect("the iteration converges");
            let [a0, a1, a2] = &reduced.a;
            let null = spurious_null_space(a0, a1, a2).expect("M(i) of rank 8");
            assert_eq!(null.len(), 4);
            let mut split = [(0.0, 0.0); 24];
            assert_eq!(split_off::<8, 16>(&c, &null, &mut split), Some(16));
            let split = &split[..16];
            // the 16 kept are the full problem's, and what they leave of it is ±i
            for z in split {
                let d = nearest(*z, &full);
                assert!(
                    d < 1e-7 * (1.0 + z.0.hypot(z.1)),
                    "{z:?} not among all 24 ({d})"
                );
            }
            for z in &full {
                if nearest(*z, split) > 1e-7 * (1.0 + z.0.hypot(z.1)) {
                    let d = nearest(*z, &[(0.0, 1.0), (0.0, -1.0)]);
                    assert!(d < 1e-6, "{z:?} neither kept nor ±i ({d})");
                }
            }
        }
    }
}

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
//! They are the eigenvalues of a 24×24 companion matrix. Each real one gives q3; the null
//! vector of `M(x3)`, q4 and q5; least squares on the 14 equations, q1 and q2; SP1, q6.
//! The solver then Newton-polishes every candidate.
//!
//! Exceptional geometries (the 8 right-hand products dependent) or poses (`M` nearly
//! singular for every θ3 offset, a failed eigenvalue iteration) mark the answer
//! [incomplete](super::Candidates::incomplete), and fast mode solves such a pose
//! numerically.

// the coefficient loops index several small tables by the same (j, k) the formulas use
#![allow(clippy::needless_range_loop)]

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
/// sit at infinity.
const OFFSETS: [Real; 5] = [0.0, 0.7, 1.9, -1.3, 2.6];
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
/// `b_j(q4)·b_k(q5)`.
fn left_coefficients(setup: &Setup) -> [SMatrix<Real, 14, 9>; 3] {
    let (r3, r4, r5) = (setup.rotations(2), setup.rotations(3), setup.rotations(4));
    let mut samples = [[[Eq14::zeros(); 3]; 3]; 3];
    for (a, s3) in samples.iter_mut().enumerate() {
        for (b, s4) in s3.iter_mut().enumerate() {
            for (c, v) in s4.iter_mut().enumerate() {
                *v = setup.left(&r3[a], &r4[b], &r5[c]);
            }
        }
    }
    std::array::from_fn(|m| {
        let mut out = SMatrix::<Real, 14, 9>::zeros();
        for j in 0..3 {
            for k in 0..3 {
                let mut acc = Eq14::zeros();
                for (a, s3) in samples.iter().enumerate() {
                    for (b, s4) in s3.iter().enumerate() {
                        for (c, v) in s4.iter().enumerate() {
                            acc += v * (WEIGHT[m][a] * WEIGHT[j][b] * WEIGHT[k][c]);
                        }
                    }
                }
                out.set_column(pair(j, k), &acc);
            }
        }
        out
    })
}

/// The right side's 8 non-constant products, factored: an orthonormal basis of their span
/// (first 8 columns of `q`), of its complement (last 6), and the triangular factor.
struct RightFactor {
    q: SMatrix<Real, 14, 14>,
    r: SMatrix<Real, 8, 8>,
}

impl RightFactor {
    /// `None` when the 8 products are (numerically) dependent for this geometry and pose.
    fn new(right: &SMatrix<Real, 14, 9>) -> Option<RightFactor> {
        // QR of [Q | I]: its orthogonal factor is a full basis whose first 8 columns span Q
        let mut aug = SMatrix::<Real, 14, 22>::zeros();
        aug.fixed_view_mut::<14, 8>(0, 0)
            .copy_from(&right.fixed_view::<14, 8>(0, 1));
        aug.fixed_view_mut::<14, 14>(0, 8)
            .copy_from(&SMatrix::<Real, 14, 14>::identity());
        let qr = aug.qr();
        let r_full = qr.r();
        let r: SMatrix<Real, 8, 8> = r_full.fixed_view::<8, 8>(0, 0).into_owned();
        let diag: Vec<Real> = (0..8).map(|i| r[(i, i)].abs()).collect();
        let max = diag.iter().copied().fold(0.0, Real::max);
        let min = diag.iter().copied().fold(Real::INFINITY, Real::min);
        if !(max > 0.0 && min > RANK_TOL * max) {
            return None;
        }
        Some(RightFactor { q: qr.q(), r })
    }

    /// The least-squares values of the 8 products with `Q·m = rhs`.
    fn solve(&self, rhs: &Eq14) -> Option<SVector<Real, 8>> {
        let b: SVector<Real, 8> = self.q.fixed_view::<14, 8>(0, 0).transpose() * rhs;
        self.r.solve_upper_triangular(&b)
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

/// Ratio of the smallest to the largest pivot of a full-pivoting LU: a cheap condition
/// estimate.
fn pivot_ratio(m: &M12) -> Real {
    let lu = m.full_piv_lu();
    let u = lu.u();
    let d: Vec<Real> = (0..12).map(|i| u[(i, i)].abs()).collect();
    let max = d.iter().copied().fold(0.0, Real::max);
    let min = d.iter().copied().fold(Real::INFINITY, Real::min);
    if max > 0.0 { min / max } else { 0.0 }
}

/// The null vector of `m` (singular up to rounding) from its full-pivoting LU `P·m·Q = L·U`:
/// the smallest pivot is last, so `U·z = 0` with `z₁₂ = 1` by back substitution, and
/// `Q·z` is the null vector.
fn null_vector(m: &M12) -> Option<SVector<Real, 12>> {
    let lu = m.full_piv_lu();
    let u = lu.u();
    let mut z = SVector::<Real, 12>::zeros();
    z[11] = 1.0;
    for i in (0..11).rev() {
        let mut acc = 0.0;
        for j in i + 1..12 {
            acc += u[(i, j)] * z[j];
        }
        let d = u[(i, i)];
        if d == 0.0 {
            return None;
        }
        z[i] = -acc / d;
    }
    lu.q().inv_permute_rows(&mut z);
    let n = z.norm();
    (n.is_finite() && n > 0.0).then(|| z / n)
}

/// Angle `2·atan2(num, den)` from the monomial pair with the largest magnitude.
fn half_angle(pairs: impl Iterator<Item = (Real, Real)>) -> Real {
    let (num, den) = pairs
        .max_by(|a, b| {
            let na = a.0.hypot(a.1);
            let nb = b.0.hypot(b.1);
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

pub(super) fn solve(s: &[Screw], g: &Rigid, out: &mut Candidates) {
    let setup = Setup::new(s, g);
    let mut right = right_coefficients(&setup);
    let Some(factor) = RightFactor::new(&right) else {
        out.incomplete = true;
        return;
    };
    let mut left = left_coefficients(&setup);
    // the right side's constant joins the left side's
    let constant = right.column(0).into_owned();
    let mut c0 = left[0].column_mut(0);
    c0 -= &constant;
    right.column_mut(0).fill(0.0);
    let null = factor.q.fixed_view::<14, 6>(0, 8).transpose();
    let sigma: [B69; 3] = std::array::from_fn(|m| null * left[m]);

    let mut chosen = None;
    for &delta in &OFFSETS {
        let [a0, a1, a2] = quadratic(&sigma, delta).map(|b| stacked(&b));
        if pivot_ratio(&a2) >= LEADING_RCOND {
            chosen = Some((delta, a0, a1, a2));
            break;
        }
    }
    let Some((delta, a0, a1, a2)) = chosen else {
        out.incomplete = true;
        return;
    };
    let Some(inv2) = a2.try_inverse() else {
        out.incomplete = true;
        return;
    };
    let mut companion = SMatrix::<Real, 24, 24>::zeros();
    companion
        .fixed_view_mut::<12, 12>(0, 12)
        .copy_from(&M12::identity());
    companion
        .fixed_view_mut::<12, 12>(12, 0)
        .copy_from(&(-(inv2 * a0)));
    companion
        .fixed_view_mut::<12, 12>(12, 12)
        .copy_from(&(-(inv2 * a1)));
    if !companion.iter().all(|v| v.is_finite()) {
        out.incomplete = true;
        return;
    }
    let Some(schur) = nalgebra::Schur::try_new(companion, Real::EPSILON, 2_000) else {
        out.incomplete = true;
        return;
    };
    let eig = schur.complex_eigenvalues();
    let y = perpendicular(&s[5].axis);
    for z in eig.iter() {
        let scale = 1.0 + z.re.abs();
        if z.im.abs() > NEAR_REAL * scale {
            continue;
        }
        let x3 = z.re;
        let m = a2 * (x3 * x3) + a1 * x3 + a0;
        let Some(v) = null_vector(&m) else {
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
        if z.im.abs() <= SURELY_REAL * scale {
            out.push_sure([q1, q2, q3, q4, q5, q6]);
        } else {
            out.push([q1, q2, q3, q4, q5, q6], false);
        }
    }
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

    #[test]
    fn the_generating_angles_are_among_the_candidates() {
        let (_, p) = gen6r();
        let mut r = crate::subproblem::test_util::rng(5);
        for _ in 0..50 {
            let q: [Real; 6] = std::array::from_fn(|_| crate::subproblem::test_util::angle(&mut r));
            let g = motion(&p, &q);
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
}

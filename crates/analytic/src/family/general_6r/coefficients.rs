//! The elimination's coefficients: both sides of the loop equation as trigonometric
//! polynomials in the joint angles, read off by sampling; the right side's 8 non-constant
//! products factored out; the matrix polynomial `M(x3)` in half-angle tangents.

// the loops index several small tables by the same indices the formulas use
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::Real;
use crate::linalg::{reflect, reflector};
use modik_kinematics::Frame;

use crate::poe::Screw;
use crate::subproblem::rot_sin_cos;

pub(super) type Eq14 = SVector<Real, 14>;
pub(super) type M12 = SMatrix<Real, 12, 12>;
pub(super) type B69 = SMatrix<Real, 6, 9>;

/// The sample angles 0, 2π/3, 4π/3, used through their sines and cosines
/// ([`SAMPLE_SIN_COS`]).
#[cfg(test)]
const SAMPLE_ANGLE: [Real; 3] = [
    0.0,
    2.0 * std::f64::consts::FRAC_PI_3,
    4.0 * std::f64::consts::FRAC_PI_3,
];

/// `modik_kinematics::sin_cos` of the sample angles (test
/// `the_sample_sines_are_those_of_the_sample_angles`): five joints' rotations at three
/// angles each per pose need no sine of their own.
const SAMPLE_SIN_COS: [(Real, Real); 3] = [
    (0.0, 1.0),
    (0.866_025_403_784_438_6, -0.500_000_000_000_000_1),
    (-0.866_025_403_784_438_8, -0.499_999_999_999_999_67),
];

/// `WEIGHT[m][k]`: coefficient `m` (of 1, cos, sin) of `f(θ) = a + b·cos θ + c·sin θ` from
/// its samples `f(θk)`.
pub(super) const WEIGHT: [[Real; 3]; 3] = [
    [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
    [2.0 / 3.0, -1.0 / 3.0, -1.0 / 3.0],
    [0.0, 0.577_350_269_189_625_8, -0.577_350_269_189_625_8],
];

/// `(1, cos, sin)` of a half-angle tangent `x`, times `1 + x²`, in powers `(1, x, x²)`.
pub(super) const HALF_ANGLE: [[Real; 3]; 3] = [[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]];
/// Smallest ratio of the smallest to the largest diagonal entry of R in the QR of the
/// right-hand coefficients for the 8 products to count as independent.
pub(super) const RANK_TOL: Real = 1e-9;

/// The 14 quantities of a point and a direction.
#[inline]
pub(super) fn quantities(p: &Vector3<Real>, l: &Vector3<Real>) -> Eq14 {
    let pp = p.dot(p);
    let pl = p.dot(l);
    let c = p.cross(l);
    let v = l * pp - p * (2.0 * pl);
    Eq14::from_column_slice(&[
        p.x, p.y, p.z, l.x, l.y, l.z, pp, pl, c.x, c.y, c.z, v.x, v.y, v.z,
    ])
}

/// The chain in coordinates scaled to its size, origin on axis 3.
pub(super) struct Setup {
    h: [Vector3<Real>; 6],
    /// Points on axes 1, 2, 4, 5 (index as the joint) and `p6` on axis 6; `x[2]` = 0.
    x: [Vector3<Real>; 6],
    /// `g·p6` and `R_g·h6` in the same coordinates.
    y: Vector3<Real>,
    w: Vector3<Real>,
}

impl Setup {
    pub(super) fn new(s: &[Screw], g: &Frame) -> Setup {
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
    pub(super) fn left(&self, r3: &Matrix3<Real>, r4: &Matrix3<Real>, r5: &Matrix3<Real>) -> Eq14 {
        let x = &self.x;
        let f = r4 * (r5 * (x[5] - x[4]) + x[4] - x[3]) + x[3];
        quantities(&(r3 * f), &(r3 * r4 * r5 * self.h[5]))
    }

    /// The left side with joint 3 at 0 (its rotation about the origin applies to the
    /// vector quantities alone).
    #[inline]
    pub(super) fn unrotated(&self, r4: &Matrix3<Real>, r5: &Matrix3<Real>) -> Eq14 {
        let x = &self.x;
        let f = r4 * (r5 * (x[5] - x[4]) + x[4] - x[3]) + x[3];
        quantities(&f, &(r4 * r5 * self.h[5]))
    }

    /// The right side at given rotations of joints 1, 2.
    #[inline]
    pub(super) fn right(&self, r1: &Matrix3<Real>, r2: &Matrix3<Real>) -> Eq14 {
        let x = &self.x;
        let z = r1.transpose() * (self.y - x[0]) + x[0];
        let p = r2.transpose() * (z - x[1]) + x[1];
        quantities(&p, &(r2.transpose() * r1.transpose() * self.w))
    }

    pub(super) fn rotations(&self, joint: usize) -> [Matrix3<Real>; 3] {
        std::array::from_fn(|k| {
            let (s, c) = SAMPLE_SIN_COS[k];
            rot_sin_cos(&self.h[joint], s, c)
        })
    }
}

/// Index of the product `b_j(qa)·b_k(qb)` of the bases `(1, cos, sin)`.
#[inline]
pub(super) const fn pair(j: usize, k: usize) -> usize {
    j * 3 + k
}

/// The right side's coefficients: column `pair(j, k)` multiplies `b_j(q1)·b_k(q2)`.
pub(super) fn right_coefficients(setup: &Setup) -> SMatrix<Real, 14, 9> {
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
pub(super) fn left_coefficients(setup: &Setup) -> [SMatrix<Real, 14, 9>; 3] {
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
    // filled in place: an array of them built by value was copied twice over
    let mut out = [SMatrix::<Real, 14, 9>::zeros(); 3];
    for (m, out) in out.iter_mut().enumerate() {
        let rm: Matrix3<Real> = (0..3).map(|a| r3[a] * WEIGHT[m][a]).sum();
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
    }
    out
}

/// The right side's 8 non-constant products, factored: Householder QR `Q·R` of their 14×8
/// coefficients, kept as the 8 reflectors (the 14×14 `Q` is never formed). The last 6
/// columns of `Q` span the complement of their span (the left null space).
#[derive(Clone, Copy)]
pub(super) struct RightFactor {
    /// Column `k`: `R`'s column `k` on and above the diagonal, reflector `k`'s vector
    /// (first entry 1, implicit) below.
    qr: [[Real; 14]; 8],
    tau: [Real; 8],
}

impl RightFactor {
    /// `None` when the 8 products are (numerically) dependent for this geometry and pose.
    pub(super) fn new(right: &SMatrix<Real, 14, 9>) -> Option<RightFactor> {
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
    pub(super) fn apply_transpose(&self, x: &mut [Real; 14]) {
        for k in 0..8 {
            reflect(&self.qr[k][k + 1..], self.tau[k], &mut x[k..]);
        }
    }

    /// An orthonormal basis of the complement of the 8 products' span (the last 6 columns
    /// of `Q`, as rows): the combinations of the 14 equations free of them.
    pub(super) fn complement(&self) -> SMatrix<Real, 6, 14> {
        // Q = H1⋯H8 applied to the 6 unit vectors together, reflector by reflector: each
        // gets the same operations as alone, and the 6 are independent chains of dot
        // products the processor overlaps (one vector at a time, each waited on the last)
        let mut x = [[0.0; 14]; 6];
        for (i, xi) in x.iter_mut().enumerate() {
            xi[8 + i] = 1.0;
        }
        for k in (0..8).rev() {
            for xi in &mut x {
                reflect(&self.qr[k][k + 1..], self.tau[k], &mut xi[k..]);
            }
        }
        SMatrix::from_fn(|i, j| x[i][j])
    }

    /// The least-squares values of the 8 products with `Q·m = rhs`.
    pub(super) fn solve(&self, rhs: &Eq14) -> Option<[Real; 8]> {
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

/// The 12×12 coefficients `[A0, A1, A2]` of `M(x3) = A2·x3² + A1·x3 + A0`: `(1 + x²)·Σ(q3)`
/// at offset δ (`q3 = δ + 2·atan x`) as coefficients of `1, x, x²`, each converted to the
/// power basis of `x4, x5` (column `pair(a, b)` multiplies `x4^a·x5^b`), and stacked: the 6
/// equations on `x4^a·x5^b` and again on `x4^(a+1)·x5^b`. Made row by row in place (the
/// arrays of matrices built by value were copied several times over).
pub(super) fn matrix_polynomial(sigma: &[B69; 3], delta: Real) -> [M12; 3] {
    let (sd, cd) = modik_kinematics::sin_cos(delta);
    let mut out = [M12::zeros(); 3];
    for i in 0..6 {
        // the row's coefficients of x², x, 1 in the trigonometric basis of q4, q5
        let mut trig = [[0.0; 9]; 3];
        for col in 0..9 {
            let (s0, s1, s2) = (sigma[0][(i, col)], sigma[1][(i, col)], sigma[2][(i, col)]);
            let c = s1 * cd + s2 * sd;
            let s = s2 * cd - s1 * sd;
            trig[0][col] = s0 + c;
            trig[1][col] = s * 2.0;
            trig[2][col] = s0 - c;
        }
        for (m, t) in out.iter_mut().zip(&trig) {
            let mut power = [0.0; 9];
            for j in 0..3 {
                for k in 0..3 {
                    let v = t[pair(j, k)];
                    for a in 0..3 {
                        for e in 0..3 {
                            let f = HALF_ANGLE[j][a] * HALF_ANGLE[k][e];
                            if f != 0.0 {
                                power[pair(a, e)] += v * f;
                            }
                        }
                    }
                }
            }
            for a in 0..3 {
                for e in 0..3 {
                    let v = power[pair(a, e)];
                    m[(i, a * 3 + e)] = v;
                    m[(6 + i, (a + 1) * 3 + e)] = v;
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::family::general_6r::tests::{gen6r, motion};

    #[test]
    fn the_sample_sines_are_those_of_the_sample_angles() {
        for (&angle, &(s, c)) in SAMPLE_ANGLE.iter().zip(&SAMPLE_SIN_COS) {
            let (ss, cc) = modik_kinematics::sin_cos(angle);
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ss.to_bits(), cc.to_bits()),
                "{angle}"
            );
        }
    }

    #[test]
    fn the_matrix_polynomial_is_sigma_in_half_angle_tangents() {
        // M(x)·v, v the monomials x4^a·x5^b, is (1 + x²)(1 + x4²)(1 + x5²) times Σ(q3) on
        // the products of (1, cos, sin) of q4 and q5 (the top 6 rows; x4 times that below)
        let sigma: [B69; 3] = std::array::from_fn(|m| {
            B69::from_fn(|i, j| ((i * 7 + j * 3 + m * 5) as Real * 0.37).sin())
        });
        let delta = 0.7;
        let a = matrix_polynomial(&sigma, delta);
        for (x, q4, q5) in [(0.3, 1.1, -2.0), (-1.7, 0.4, 2.9), (2.5, -0.8, 0.2)] {
            let (x, q4, q5): (Real, Real, Real) = (x, q4, q5);
            let q3: Real = delta + 2.0 * Real::atan(x);
            let (t4, t5) = ((q4 / 2.0).tan(), (q5 / 2.0).tan());
            let v = SVector::<Real, 12>::from_fn(|n, _| {
                t4.powi((n / 3) as i32) * t5.powi((n % 3) as i32)
            });
            let mv = (a[2] * (x * x) + a[1] * x + a[0]) * v;
            let b = |t: Real| [1.0, t.cos(), t.sin()];
            let (b3, b4, b5) = (b(q3), b(q4), b(q5));
            let scale = (1.0 + x * x) * (1.0 + t4 * t4) * (1.0 + t5 * t5);
            for i in 0..6 {
                let mut expected = 0.0;
                for m in 0..3 {
                    for j in 0..3 {
                        for k in 0..3 {
                            expected += sigma[m][(i, pair(j, k))] * b3[m] * b4[j] * b5[k];
                        }
                    }
                }
                expected *= scale;
                assert!(
                    (mv[i] - expected).abs() < 1e-9 * (1.0 + expected.abs()),
                    "{i}"
                );
                assert!(
                    (mv[6 + i] - t4 * expected).abs() < 1e-9 * (1.0 + expected.abs()),
                    "{i}"
                );
            }
        }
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
}

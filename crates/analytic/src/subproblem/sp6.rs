//! Subproblem 6: two scalar equations in two angles — four circles.
//!
//! Both equations are linear in `u1 = (sin θ1, cos θ1)` and `u2 = (sin θ2, cos θ2)`:
//! `A·[u1; u2] = b` with `A` 2×4. Where one 2×2 block of `A` is invertible, `u2` is an
//! affine function of `u1` and `‖u2‖ = 1` is a degree-2 trigonometric polynomial in θ1
//! (≤ 4 roots). Where neither is, `A` has a left null vector that leaves a scalar equation
//! in one angle, and the other angle follows from the remaining row.

use nalgebra::{Matrix2, Matrix2x4, Vector2, Vector3};

use super::roots::trig2_roots;
use super::{DEGENERATE, Kind, Solutions, linear_form, trig1};
use crate::Real;

/// (θ1, θ2) with
/// `h1ᵀ·R(k1, θ1)·p1 + h2ᵀ·R(k2, θ2)·p2 = d1` and `h3ᵀ·R(k3, θ1)·p3 + h4ᵀ·R(k4, θ2)·p4 = d2`.
#[must_use]
#[allow(clippy::too_many_arguments)]
pub fn sp6(
    h: [&Vector3<Real>; 4],
    k: [&Vector3<Real>; 4],
    p: [&Vector3<Real>; 4],
    d1: Real,
    d2: Real,
) -> Solutions<[Real; 2], 4> {
    let f: [[Real; 3]; 4] = std::array::from_fn(|i| linear_form(h[i], k[i], p[i]));
    let a = Matrix2x4::new(
        f[0][0], f[0][1], f[1][0], f[1][1], f[2][0], f[2][1], f[3][0], f[3][1],
    );
    let b = Vector2::new(d1 - f[0][2] - f[1][2], d2 - f[2][2] - f[3][2]);
    sp6_linear(&a, &b)
}

/// (θ1, θ2) with `A·[sin θ1, cos θ1, sin θ2, cos θ2]ᵀ = b`: the core of subproblems 5 and 6.
#[must_use]
pub fn sp6_linear(a: &Matrix2x4<Real>, b: &Vector2<Real>) -> Solutions<[Real; 2], 4> {
    // rows of different units (lengths, squared lengths) are scaled to unit size first
    let mut a = *a;
    let mut b = *b;
    for r in 0..2 {
        let n = a.row(r).norm().max(b[r].abs());
        if n > 0.0 {
            a.row_mut(r).scale_mut(1.0 / n);
            b[r] /= n;
        }
    }
    let a1: Matrix2<Real> = a.fixed_columns::<2>(0).into_owned();
    let a2: Matrix2<Real> = a.fixed_columns::<2>(2).into_owned();
    // a row in one angle only (UR5: the position row without joint 5) decouples the system;
    // solving it directly keeps a near-double root of that angle exact instead of squaring
    // it into a near-double root of the quartic
    const ABSENT: Real = 1e-13;
    for r in 0..2 {
        if a2.row(r).norm() <= ABSENT && a1.row(r).norm() > ABSENT {
            return decoupled(&a1, &a2, &b, r, false);
        }
        if a1.row(r).norm() <= ABSENT && a2.row(r).norm() > ABSENT {
            return decoupled(&a2, &a1, &b, r, true);
        }
    }
    let d1 = a1.determinant().abs();
    let d2 = a2.determinant().abs();
    const WELL_POSED: Real = 1e-8;
    if d2 >= d1 && d2 > WELL_POSED {
        eliminate(&a1, &a2, &b, false)
    } else if d1 > WELL_POSED {
        eliminate(&a2, &a1, &b, true)
    } else {
        rank_deficient(&a1, &a2, &b)
    }
}

/// `u2 = M·u1 + v` from the invertible `a2`, then `‖u2‖ = 1` in θ1. With `swapped` the roles
/// of the two angles are exchanged (and the output put back in order).
fn eliminate(
    a1: &Matrix2<Real>,
    a2: &Matrix2<Real>,
    b: &Vector2<Real>,
    swapped: bool,
) -> Solutions<[Real; 2], 4> {
    let Some(inv) = a2.try_inverse() else {
        return Solutions::new(Kind::LeastSquares);
    };
    let m = -inv * a1;
    let v = inv * b;
    let q = m.transpose() * m;
    let w = m.transpose() * v;
    let f = [
        0.5 * (q[(0, 0)] + q[(1, 1)]) + v.norm_squared() - 1.0,
        2.0 * w[1],
        2.0 * w[0],
        0.5 * (q[(1, 1)] - q[(0, 0)]),
        q[(0, 1)],
    ];
    let zero = DEGENERATE * (1.0 + q.norm() + v.norm_squared());
    let order = |t1: Real, t2: Real| if swapped { [t2, t1] } else { [t1, t2] };
    let second = |t1: Real| {
        let u1 = Vector2::new(t1.sin(), t1.cos());
        let u2 = m * u1 + v;
        u2[0].atan2(u2[1])
    };
    let Some(roots) = trig2_roots(f, zero) else {
        let free = u8::from(swapped);
        return Solutions::one(order(0.0, second(0.0)), Kind::Infinite { free });
    };
    let mut out = Solutions::new(Kind::Exact);
    for r in roots {
        if r.tangent {
            out.kind = Kind::LeastSquares;
        }
        out.values.push(order(r.x, second(r.x)));
    }
    if out.values.is_empty() {
        out.kind = Kind::LeastSquares;
    }
    out
}

/// Row `r` involves the angle of `one` only: trig1 for it, then the other row for the other
/// angle (`swapped`: `one` belongs to θ2).
fn decoupled(
    one: &Matrix2<Real>,
    other: &Matrix2<Real>,
    b: &Vector2<Real>,
    r: usize,
    swapped: bool,
) -> Solutions<[Real; 2], 4> {
    let k = 1 - r;
    let order = |x: Real, y: Real| if swapped { [y, x] } else { [x, y] };
    let first = trig1(one[(r, 0)], one[(r, 1)], b[r], 1.0);
    let mut out = Solutions::new(Kind::Exact);
    let free_first = matches!(first.kind, Kind::Infinite { .. });
    if first.kind == Kind::LeastSquares {
        out.kind = Kind::LeastSquares;
    }
    if free_first {
        out.kind = Kind::Infinite {
            free: u8::from(swapped),
        };
    }
    for &t in &first.values {
        let rhs = b[k] - one[(k, 0)] * t.sin() - one[(k, 1)] * t.cos();
        let s = trig1(other[(k, 0)], other[(k, 1)], rhs, 1.0);
        match s.kind {
            Kind::LeastSquares if !free_first => out.kind = Kind::LeastSquares,
            Kind::Infinite { .. } if !free_first => {
                out.kind = Kind::Infinite {
                    free: u8::from(!swapped),
                };
            }
            _ => {}
        }
        for &t2 in &s.values {
            if !out.values.is_full() {
                out.values.push(order(t, t2));
            }
        }
    }
    out
}

/// Neither block invertible: a combination of the rows involves one angle only.
fn rank_deficient(
    a1: &Matrix2<Real>,
    a2: &Matrix2<Real>,
    b: &Vector2<Real>,
) -> Solutions<[Real; 2], 4> {
    let zero = 1e3 * DEGENERATE;
    let dominant = |m: &Matrix2<Real>| {
        let (c0, c1) = (m.column(0).into_owned(), m.column(1).into_owned());
        if c0.norm() >= c1.norm() { c0 } else { c1 }
    };
    let (one, other, flip) = if a2.norm() >= a1.norm() {
        (a1, a2, false)
    } else {
        (a2, a1, true)
    };
    // `other` has rank 1 (or 0): e spans its columns, n annihilates them
    let c = dominant(other);
    let mut out = Solutions::new(Kind::Exact);
    let order = |x: Real, y: Real| if flip { [y, x] } else { [x, y] };
    if c.norm() <= zero {
        // the other angle appears nowhere: it is free; `one` has rank ≤ 1 too
        let e = dominant(one);
        if e.norm() <= zero {
            if b.norm() <= zero {
                out.values.push([0.0, 0.0]);
                out.kind = Kind::Infinite { free: 0 };
            } else {
                out.kind = Kind::LeastSquares;
            }
            return out;
        }
        let e = e.normalize();
        let row = e.transpose() * one;
        let s = trig1(row[0], row[1], e.dot(b), 1.0);
        out.kind = Kind::Infinite {
            free: if flip { 0 } else { 1 },
        };
        for &t in &s.values {
            out.values.push(order(t, 0.0));
        }
        return out;
    }
    let e = c.normalize();
    let n = Vector2::new(-e[1], e[0]);
    let row = n.transpose() * one;
    let first = trig1(row[0], row[1], n.dot(b), 1.0);
    let free_first = matches!(first.kind, Kind::Infinite { .. });
    if first.kind == Kind::LeastSquares {
        out.kind = Kind::LeastSquares;
    }
    if free_first {
        out.kind = Kind::Infinite {
            free: if flip { 1 } else { 0 },
        };
    }
    for &t in &first.values {
        let u = Vector2::new(t.sin(), t.cos());
        let rhs = e.dot(&(b - one * u));
        let row2 = e.transpose() * other;
        let s = trig1(row2[0], row2[1], rhs, 1.0);
        if s.kind == Kind::LeastSquares && !free_first {
            out.kind = Kind::LeastSquares;
        }
        for &t2 in &s.values {
            if !out.values.is_full() {
                out.values.push(order(t, t2));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::rot;
    use super::super::test_util::*;
    use super::*;

    #[test]
    fn random_four_circle_problems() {
        let mut r = rng(61);
        for _ in 0..300 {
            let h: [Vector3<Real>; 4] = std::array::from_fn(|_| vec3(&mut r));
            let k: [Vector3<Real>; 4] = std::array::from_fn(|_| unit(&mut r));
            let p: [Vector3<Real>; 4] = std::array::from_fn(|_| vec3(&mut r));
            let (t1, t2) = (angle(&mut r), angle(&mut r));
            let lhs = |t1: Real, t2: Real| {
                (
                    h[0].dot(&(rot(&k[0], t1) * p[0])) + h[1].dot(&(rot(&k[1], t2) * p[1])),
                    h[2].dot(&(rot(&k[2], t1) * p[2])) + h[3].dot(&(rot(&k[3], t2) * p[3])),
                )
            };
            let (d1, d2) = lhs(t1, t2);
            let s = sp6(
                [&h[0], &h[1], &h[2], &h[3]],
                [&k[0], &k[1], &k[2], &k[3]],
                [&p[0], &p[1], &p[2], &p[3]],
                d1,
                d2,
            );
            assert!(
                s.values
                    .iter()
                    .any(|v| dist(v[0], t1) < 1e-5 && dist(v[1], t2) < 1e-5),
                "({t1}, {t2}) not in {s:?}"
            );
            for v in &s.values {
                let (e1, e2) = lhs(v[0], v[1]);
                assert!((e1 - d1).abs() < 1e-7 && (e2 - d2).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn decoupled_equations_use_the_rank_deficient_path() {
        // sin θ1 = 0.5 and cos θ2 = 0.2, each alone
        let a = Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let b = Vector2::new(0.5, 0.2);
        let s = sp6_linear(&a, &b);
        assert_eq!(s.values.len(), 4, "{s:?}");
        for v in &s.values {
            assert!((v[0].sin() - 0.5).abs() < 1e-12 && (v[1].cos() - 0.2).abs() < 1e-12);
        }
    }

    #[test]
    fn an_angle_that_appears_nowhere_is_free() {
        // sin θ1 = 0.5 twice (scaled), θ2 absent
        let a = Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0);
        let b = Vector2::new(0.5, 1.0);
        let s = sp6_linear(&a, &b);
        assert_eq!(s.kind, Kind::Infinite { free: 1 });
        assert_eq!(s.values.len(), 2);
    }
}

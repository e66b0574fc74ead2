//! Real roots of polynomials of degree ≤ 4 and of degree-2 trigonometric polynomials.
//!
//! The roots of `p` are bracketed between consecutive real roots of `p'` (found the same
//! way, down to degree 1), so every simple root is found by a safeguarded Newton iteration
//! on an interval with a sign change: no eigenvalue problem, no complex arithmetic, no
//! allocation. A critical point where `|p|` is tiny is a double root, or the least-squares
//! answer of a tangency that rounding pushed apart; it is reported as such.

use arrayvec::ArrayVec;

use crate::Real;
use modik_kinematics::wrap_pi;

/// A critical point `c` where the polynomial just misses zero counts as a least-squares
/// root when `|p(c)| ≤ TANGENT·Σ|aᵢ|·|c|ⁱ` (its neighbours have the same sign: a tangency
/// rounding pushed off). Where `p(c)` has the other sign, the two nearby roots are real and
/// both are bracketed.
const TANGENT: Real = 1e-9;
/// Below this share of the terms' size `p(c)` is rounding noise: a double root, reported
/// once, whatever its sign.
const ROUNDING: Real = 1e-14;

/// One real root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// Where.
    pub x: Real,
    /// True for a critical point accepted by the tangency test (a double root, or a
    /// near-miss that only a least-squares reading makes a root).
    pub tangent: bool,
}

/// Evaluates `Σ aᵢ·xⁱ` and its derivative (Horner).
#[inline]
fn eval(a: &[Real], x: Real) -> (Real, Real) {
    let mut p = 0.0;
    let mut d = 0.0;
    for &c in a.iter().rev() {
        d = d * x + p;
        p = p * x + c;
    }
    (p, d)
}

/// `Σ |aᵢ|·|x|ⁱ`: the size of the terms whose sum is `p(x)`.
fn magnitude(a: &[Real], x: Real) -> Real {
    a.iter().rev().fold(0.0, |m, c| m * x.abs() + c.abs())
}

/// The root of `a` in `[lo, hi]`, where `a` changes sign.
fn bracketed(a: &[Real], mut lo: Real, mut hi: Real) -> Real {
    let (flo, _) = eval(a, lo);
    let rising = flo < 0.0;
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (f, d) = eval(a, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == rising {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - f / d;
        let next = if d != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 4.0 * Real::EPSILON * x.abs().max(1e-300) || hi - lo <= 0.0 {
            return next;
        }
        x = next;
    }
    x
}

/// Real roots of `Σ aᵢ·xⁱ` (ascending coefficients, degree ≤ 4), sorted ascending. Leading
/// coefficients below `1e-14·max|aᵢ|` are dropped (roots that far out are at infinity).
#[must_use]
pub fn poly_roots(a: &[Real]) -> ArrayVec<Root, 4> {
    debug_assert!(a.len() <= 5);
    let scale = a.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
    let mut out = ArrayVec::new();
    if scale == 0.0 || !scale.is_finite() {
        return out;
    }
    let mut n = a.len();
    while n > 0 && a[n - 1].abs() <= 1e-14 * scale {
        n -= 1;
    }
    if n <= 1 {
        return out;
    }
    let a = &a[..n];
    if n == 2 {
        out.push(Root {
            x: -a[0] / a[1],
            tangent: false,
        });
        return out;
    }
    // roots of the derivative split the line into monotone pieces
    let mut da = [0.0; 4];
    for i in 1..n {
        da[i - 1] = a[i] * i as Real;
    }
    let crit = poly_roots(&da[..n - 1]);
    // Cauchy bound: every root lies in [-bound, bound]
    let lead = a[n - 1];
    let bound = 1.0
        + a[..n - 1]
            .iter()
            .fold(0.0_f64, |m, c| m.max((c / lead).abs()));
    let mut points: ArrayVec<Real, 6> = ArrayVec::new();
    points.push(-bound);
    for c in &crit {
        if c.x > -bound && c.x < bound {
            points.push(c.x);
        }
    }
    points.push(bound);
    // values at the points; a critical point at a double root counts as 0, so rounding on
    // either side of it cannot add two more roots beside it
    let mut values: ArrayVec<Real, 6> = ArrayVec::new();
    let last = points.len() - 1;
    for &x in points.iter() {
        values.push(eval(a, x).0);
    }
    for i in 1..last {
        let (f, x) = (values[i], points[i]);
        let size = magnitude(a, x);
        let (before, after) = (values[i - 1], values[i + 1]);
        let near_miss =
            (f > 0.0 && before > 0.0 && after > 0.0) || (f < 0.0 && before < 0.0 && after < 0.0);
        if f.abs() <= ROUNDING * size || (near_miss && f.abs() <= TANGENT * size) {
            push_distinct(&mut out, x, true);
            values[i] = 0.0;
        }
    }
    for i in 0..last {
        let (fa, fb) = (values[i], values[i + 1]);
        if fa != 0.0 && fb != 0.0 && (fa < 0.0) != (fb < 0.0) {
            push_distinct(&mut out, bracketed(a, points[i], points[i + 1]), false);
        }
    }
    out.sort_by(|p, q| p.x.total_cmp(&q.x));
    out
}

/// Adds `x` unless it repeats the last root (a tangency found both as critical point and
/// as the end of a bracket).
fn push_distinct(out: &mut ArrayVec<Root, 4>, x: Real, tangent: bool) {
    if let Some(last) = out.last()
        && (last.x - x).abs() <= 1e-12 * x.abs().max(1.0)
    {
        return;
    }
    if !out.is_full() {
        out.push(Root { x, tangent });
    }
}

/// Roots θ ∈ (−π, π] of `f(θ) = c0 + c1·cos θ + s1·sin θ + c2·cos 2θ + s2·sin 2θ`, given as
/// `[c0, c1, s1, c2, s2]`. `None` when every coefficient is below `zero` (f ≡ 0: every θ
/// is a root).
#[must_use]
pub fn trig2_roots(f: [Real; 5], zero: Real) -> Option<ArrayVec<Root, 4>> {
    let [c0, c1, s1, c2, s2] = f;
    if f.iter().all(|v| v.abs() <= zero) {
        return None;
    }
    let at =
        |t: Real| c0 + c1 * t.cos() + s1 * t.sin() + c2 * (2.0 * t).cos() + s2 * (2.0 * t).sin();
    // θ = θ0 + 2·atan(t): the point θ0 + π maps to t = ∞, so put it where |f| is large
    let mut theta0 = 0.0;
    let mut best = -1.0;
    for k in 0..6 {
        let t0 = k as Real * std::f64::consts::PI / 6.0;
        let v = at(t0 + std::f64::consts::PI).abs();
        if v > best {
            best = v;
            theta0 = t0;
        }
    }
    let (sn, cs) = modik_kinematics::sin_cos(theta0);
    let (sn2, cs2) = modik_kinematics::sin_cos(2.0 * theta0);
    let cc1 = c1 * cs + s1 * sn;
    let ss1 = s1 * cs - c1 * sn;
    let cc2 = c2 * cs2 + s2 * sn2;
    let ss2 = s2 * cs2 - c2 * sn2;
    // (1 + t²)²·f with cos φ = (1−t²)/(1+t²), sin φ = 2t/(1+t²)
    let poly = [
        c0 + cc1 + cc2,
        2.0 * ss1 + 4.0 * ss2,
        2.0 * c0 - 6.0 * cc2,
        2.0 * ss1 - 4.0 * ss2,
        c0 - cc1 + cc2,
    ];
    let mut out = ArrayVec::new();
    for r in poly_roots(&poly) {
        out.push(Root {
            x: wrap_pi(theta0 + 2.0 * r.x.atan()),
            tangent: r.tangent,
        });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(r: &[Real]) -> Vec<Real> {
        // ascending coefficients of Π (x − rᵢ)
        let mut c = vec![1.0];
        for &x in r {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &a) in c.iter().enumerate() {
                n[i + 1] += a;
                n[i] -= a * x;
            }
            c = n;
        }
        c
    }

    #[test]
    fn quartic_with_four_real_roots() {
        let want = [-2.5, -0.1, 0.3, 7.0];
        let got = poly_roots(&from_roots(&want));
        assert_eq!(got.len(), 4);
        for (g, w) in got.iter().zip(want) {
            assert!((g.x - w).abs() < 1e-12, "{got:?}");
            assert!(!g.tangent);
        }
    }

    #[test]
    fn double_root_is_one_tangent_root() {
        let got = poly_roots(&from_roots(&[1.0, 1.0, -3.0]));
        assert_eq!(got.len(), 2, "{got:?}");
        assert!((got[0].x + 3.0).abs() < 1e-12);
        assert!((got[1].x - 1.0).abs() < 1e-7 && got[1].tangent);
    }

    #[test]
    fn no_real_roots() {
        // (x² + 1)(x² + 4)
        assert!(poly_roots(&[4.0, 0.0, 5.0, 0.0, 1.0]).is_empty());
    }

    #[test]
    fn vanishing_leading_coefficient_lowers_the_degree() {
        let got = poly_roots(&[-6.0, 1.0, 1.0, 0.0, 1e-20]);
        assert_eq!(got.len(), 2);
        assert!((got[0].x + 3.0).abs() < 1e-12 && (got[1].x - 2.0).abs() < 1e-12);
    }

    #[test]
    fn trig_roots_include_pi() {
        // f = cos θ + 1 − ... : (cos θ − cos a)(cos θ − cos b) with a = π exactly
        // = cos²θ − (ca + cb) cos θ + ca·cb, cos²θ = (1 + cos 2θ)/2
        let (ca, cb) = (-1.0_f64, 0.3_f64);
        let f = [0.5 + ca * cb, -(ca + cb), 0.0, 0.5, 0.0];
        let got = trig2_roots(f, 1e-15).unwrap();
        let want = [std::f64::consts::PI, cb.acos(), -cb.acos()];
        for w in want {
            assert!(
                got.iter().any(|r| wrap_pi(r.x - w).abs() < 1e-7),
                "{w} missing in {got:?}"
            );
        }
    }

    #[test]
    fn identically_zero_trig_polynomial() {
        assert!(trig2_roots([1e-18, 0.0, -1e-17, 0.0, 0.0], 1e-15).is_none());
    }
}

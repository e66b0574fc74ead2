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
//!
//! The entry point is [`solve`]: it tries the loop's numberings (cyclic shifts, both
//! directions) until one carries the elimination. Per numbering, `coefficients` builds the
//! two sides and `M(x3)`, `spurious` splits the roots at ±i off, and the generic numerics
//! (LU, Householder, Hessenberg QR) live in `crate::linalg`.

// the loops index several small tables by the same indices the formulas use
#![allow(clippy::needless_range_loop)]

mod coefficients;
mod spurious;

use arrayvec::ArrayVec;
use nalgebra::{Matrix3, SVector, Vector3};

use super::{Candidates, Raw};
use crate::Real;
use crate::axes::{perpendicular, special_pair};
use crate::linalg::{
    FullLu, hessenberg, hessenberg_eigenvalues, max_abs_of_rows, null_vector_row_pivoted,
};
use modik_kinematics::Frame;

use crate::poe::Screw;
use coefficients::{
    B69, Eq14, M12, RightFactor, Setup, left_coefficients, matrix_polynomial, pair,
    right_coefficients,
};
use spurious::{split_off, spurious_null_space};

/// Numberings of the loop the elimination may use (6 cyclic shifts, both directions).
pub(crate) const NUMBERINGS: usize = 12;

/// The loop read backwards: `e6⁻¹⋯e1⁻¹ = g⁻¹`, each joint turning about its reversed axis
/// by the same angle.
pub(crate) fn backwards(s: &[Screw]) -> [Screw; 6] {
    std::array::from_fn(|i| Screw {
        axis: -s[5 - i].axis,
        ..s[5 - i]
    })
}

/// The loop `e1⋯e6 = g` numbered from joint `k` (0-based): `e(k+1)⋯e6·e1'⋯ek' = g` with
/// `ej' = g⁻¹·ej·g`, the rotation about axis j moved by g⁻¹, by the same angle.
fn shifted(chain: &[Screw], g: &Frame, k: usize) -> [Screw; 6] {
    let g_inv = g.inverse();
    std::array::from_fn(|i| {
        let j = (i + k) % 6;
        if j >= k {
            chain[j]
        } else {
            Screw {
                axis: g_inv.r * chain[j].axis,
                point: g_inv.apply(&chain[j].point),
                prismatic: false,
            }
        }
    })
}

/// The general-6R elimination on the first numbering of the loop, from position `from` of
/// the order they are tried in, that it can carry out; returns the position used (`None`:
/// none from `from` on, `out` incomplete). It needs the products of the first two joints
/// independent and a regular leading coefficient in the third; a module kit's
/// perpendicular and intersecting axes defeat that for some numberings but not others, and
/// a numbering may lose accuracy at a pose another one solves cleanly (the caller then
/// asks for the next); see [`shifted`] and [`backwards`].
pub(super) fn solve(s: &[Screw], g: &Frame, from: usize, out: &mut Candidates) -> Option<usize> {
    let backwards = backwards(s);
    let g_back = g.inverse();
    // numberings whose first two joints are a parallel or intersecting pair (module kits:
    // most neighbours) cannot work, so they go last; the pair closing the loop through the
    // target (k = 5) is generic
    let special: Vec<bool> = (0..5).map(|i| special_pair(&s[i], &s[i + 1])).collect();
    let mut order: ArrayVec<(bool, usize), NUMBERINGS> = [false, true]
        .into_iter()
        .flat_map(|r| (0..6).map(move |k| (r, k)))
        .collect();
    order.sort_by_key(|&(reversed, k)| match (reversed, k) {
        (_, 5) => false,
        (false, k) => special[k],
        (true, k) => special[4 - k],
    });
    for (at, &(reversed, k)) in order.iter().enumerate().skip(from) {
        let (chain, g) = if reversed {
            (&backwards[..], &g_back)
        } else {
            (s, g)
        };
        let shifted = shifted(chain, g, k);
        let mut c = Candidates::default();
        solve_numbering(&shifted, g, &mut c);
        if c.incomplete {
            out.why = out.why.or(c.why);
            continue;
        }
        let position = |i: usize| {
            let j = (i + k) % 6;
            if reversed { 5 - j } else { j }
        };
        for raw in c.raw {
            let mut q = [0.0; 6];
            for (i, v) in raw.q.iter().enumerate() {
                q[position(i)] = *v;
            }
            out.raw.push(Raw {
                q,
                eliminated: raw.eliminated.map(position),
                ..raw
            });
        }
        return Some(at);
    }
    out.fail("no numbering of the loop carries the elimination");
    None
}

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
/// Near-real eigenvalues up to this far off the axis (relative to `1 + |x|`) may be a real
/// double root that rounding split into a complex pair (an eigenvalue of multiplicity 2
/// moves by about √ε ≈ 1.5e-8): when no solution can be read from one, the answer is
/// incomplete. Farther off (up to [`NEAR_REAL`]) it is a complex pair: its candidates are
/// tried, and a failure to read one is no missing solution (a module-kit pose had a pair at
/// 2.1e-3 whose null space holds no monomial vector).
const SPLIT_DOUBLE: Real = 1e-6;
/// Real roots this close (relative to `1 + |x3|`) are taken for one double root split by
/// rounding (an eigenvalue of multiplicity 2 is accurate to about √ε): two solutions
/// sharing the eliminated angle, read from the null plane of `M` there.
const TWIN_ROOTS: Real = 1e-6;
/// How far (1 − cosine) a null vector may be from the monomial vector of the angles read
/// from it: a clean null vector is within rounding; a mix of two is far.
const MONOMIAL_TOL: Real = 1e-6;

/// Whether `v` (unit) is the monomial vector `x4^a·x5^b` (a ≤ 3, b ≤ 2) of the half-angle
/// tangents of `q4`, `q5`, up to scale: in homogeneous form `s4^a·c4^(3−a)·s5^b·c5^(2−b)`
/// with `s, c` of the half angles, finite also at q = π.
fn is_monomial_vector(v: &SVector<Real, 12>, q4: Real, q5: Real) -> bool {
    let (s4, c4) = modik_kinematics::sin_cos(q4 / 2.0);
    let (s5, c5) = modik_kinematics::sin_cos(q5 / 2.0);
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
    let mut g = Frame {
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
    lu2: FullLu<12>,
}

/// `None` for a pose the elimination cannot carry (8 products dependent, `A2` singular at
/// every offset).
fn reduce(setup: &Setup) -> Option<Reduced> {
    let (factor, constant, sigma) = right_eliminated(setup)?;
    OFFSETS.iter().find_map(|&delta| {
        let a = matrix_polynomial(&sigma, delta);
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

/// The right side's products eliminated: its factor, its constant (moved to the left) and
/// the 6 equations left in the q3–q5 products; `None` when the products are dependent.
fn right_eliminated(setup: &Setup) -> Option<(RightFactor, Eq14, [B69; 3])> {
    let mut right = right_coefficients(setup);
    let factor = RightFactor::new(&right)?;
    let mut left = left_coefficients(setup);
    // the right side's constant joins the left side's
    let constant = right.column(0).into_owned();
    let mut c0 = left[0].column_mut(0);
    c0 -= &constant;
    right.column_mut(0).fill(0.0);
    let null = factor.complement();
    let mut sigma = [B69::zeros(); 3];
    for (s, l) in sigma.iter_mut().zip(&left) {
        null.mul_to(l, s);
    }
    Some((factor, constant, sigma))
}

/// Whether no solution of the 6R `s` at `g` has joint `at`'s angle within `half_width`
/// of 0, proved without the eigenproblem ([`Band::Empty`]); else whether a solution is
/// likely there ([`Band::Singular`]) or the formulation cannot say ([`Band::Unknown`]).
///
/// A 5R completed to a 6R by one virtual joint reaches a pose only where that joint's
/// angle is 0, and a generic pose is out of its reach (its reachable poses are a
/// 5-dimensional set). Numbered from joint `at − 2`, so that joint `at` is the eliminated
/// third one, its `x3` lies in a known interval `I`, and every solution makes `M(x3)`
/// singular there. With `x* ∈ I`, `M(x* + t) = M(x*)·(1 + M(x*)⁻¹·(t·M'(x*) + t²·A2))`,
/// so `M` is regular on all of `I` when `r·‖M(x*)⁻¹·M'(x*)‖ + r²·‖M(x*)⁻¹·A2‖ < 1` for
/// the half-width `r` of `I` (Frobenius norms bound the spectral ones; asked below ½,
/// which leaves room for the rounding of the solve).
pub(crate) fn no_solution_near_zero(s: &[Screw], g: &Frame, at: usize, half_width: Real) -> Band {
    regular_near_zero(&shifted(s, g, (at + 4) % 6), g, half_width)
}

/// What [`no_solution_near_zero`] can say about a band of a joint's angles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Band {
    /// No solution has the joint's angle in the band.
    Empty,
    /// `M` is singular, or nearly, somewhere in the band: a solution is likely there.
    Singular,
    /// Neither: the bound is too loose, or the formulation cannot be carried out.
    Unknown,
}

/// Pivot ratio of `M(x*)` below which [`no_solution_near_zero`] does not trust its solve.
const CERTIFY_RCOND: Real = 1e-10;

/// Whether `M(x3)` of the loop `s` at `g` is provably regular wherever q3 is within
/// `half_width` of 0 ([`no_solution_near_zero`]). An interval whose bound falls short by
/// less than 4× is split into pieces, each proved on its own.
fn regular_near_zero(s: &[Screw; 6], g: &Frame, half_width: Real) -> Band {
    let Some((_, _, sigma)) = right_eliminated(&Setup::new(s, g)) else {
        return Band::Unknown;
    };
    // x3 = tan(q3/2): no offset, since x3 = ±∞ (q3 = π) is far from the band, and no
    // regular leading coefficient is needed
    let a = matrix_polynomial(&sigma, 0.0);
    let hi = (half_width / 2.0).tan();
    let Some(whole) = regularity_bound(&a, 0.0, hi) else {
        return Band::Singular;
    };
    if whole < 0.5 {
        return Band::Empty;
    }
    if whole >= 2.0 {
        return Band::Unknown;
    }
    let pieces = (2.0 * whole).ceil() + 1.0;
    let width = 2.0 * hi / pieces;
    let mut band = Band::Empty;
    for i in 0..pieces as usize {
        let x = -hi + width * (i as Real + 0.5);
        match regularity_bound(&a, x, width / 2.0) {
            None => return Band::Singular,
            Some(b) if b >= 0.5 => band = Band::Unknown,
            Some(_) => {}
        }
    }
    band
}

/// `r·‖M(x)⁻¹·M'(x)‖_F + r²·‖M(x)⁻¹·A2‖_F` ([`no_solution_near_zero`]): below 1, `M` is
/// regular within `r` of `x`; `None` where `M(x)` is too near singular to trust.
fn regularity_bound(a: &[M12; 3], x: Real, radius: Real) -> Option<Real> {
    let [a0, a1, a2] = a;
    // M(x), and the right-hand sides M'(x) = A1 + 2x·A2 and A2, in one pass by rows
    let (xx, x2) = (x * x, 2.0 * x);
    let mut m = [[0.0; 12]; 12];
    let mut rhs = [[0.0; 24]; 12];
    for i in 0..12 {
        for j in 0..12 {
            let (c0, c1, c2) = (a0[(i, j)], a1[(i, j)], a2[(i, j)]);
            m[i][j] = c2 * xx + c1 * x + c0;
            rhs[i][j] = c1 + c2 * x2;
            rhs[i][12 + j] = c2;
        }
    }
    let lu = FullLu::of_rows(m);
    // also false for a ratio that is not a number
    let trusted = lu.pivot_ratio() >= CERTIFY_RCOND;
    if !trusted {
        return None;
    }
    let y = lu.solve_columns(&rhs);
    let (mut slope_sq, mut a2_sq) = (0.0, 0.0);
    for row in &y {
        for (j, &v) in row.iter().enumerate() {
            if j < 12 {
                slope_sq += v * v;
            } else {
                a2_sq += v * v;
            }
        }
    }
    let bound = radius * slope_sq.sqrt() + radius * radius * a2_sq.sqrt();
    (!bound.is_nan()).then_some(bound)
}

/// The companion matrix `[0 I; −A2⁻¹·A0 −A2⁻¹·A1]` of the quadratic eigenproblem, into
/// `c` (made in place: it is 4.6 kB); returns its largest magnitude, `None` when not finite.
fn companion(r: &Reduced, c: &mut [[Real; 24]; 24]) -> Option<Real> {
    *c = [[0.0; 24]; 24];
    for (i, row) in c.iter_mut().take(12).enumerate() {
        row[12 + i] = 1.0;
    }
    // A2⁻¹·[A0 A1], its 24 columns solved at once
    let b: [[Real; 24]; 12] =
        std::array::from_fn(|i| std::array::from_fn(|j| r.a[j / 12][(i, j % 12)]));
    let x = r.lu2.solve_columns(&b);
    for (row, xr) in c[12..].iter_mut().zip(&x) {
        for (e, &v) in row.iter_mut().zip(xr) {
            *e = -v;
        }
    }
    // the identity block's 1, and the largest of the rest
    let largest = max_abs_of_rows(1.0, &x);
    largest.is_finite().then_some(largest)
}

/// The eigenvalues of the companion matrix `c` (largest magnitude `scale`, overwritten)
/// other than the spurious ±i, or all 24 when splitting those off cannot be vouched for,
/// into `eig`, and their count; `None` when the QR iteration fails.
fn roots(
    r: &Reduced,
    c: &mut [[Real; 24]; 24],
    scale: Real,
    eig: &mut [(Real, Real); 24],
) -> Option<usize> {
    let [a0, a1, a2] = &r.a;
    let found = spurious_null_space(a0, a1, a2).and_then(|null| match null.len() {
        4 => split_off::<8, 16>(c, scale, &null, eig),
        5 => split_off::<10, 14>(c, scale, &null, eig),
        6 => split_off::<12, 12>(c, scale, &null, eig),
        _ => None,
    });
    found.or_else(|| {
        hessenberg(c);
        *eig = hessenberg_eigenvalues(c)?;
        Some(24)
    })
}

/// The elimination on one numbering of the loop: `incomplete` when it cannot carry it.
fn solve_numbering(s: &[Screw], g: &Frame, out: &mut Candidates) {
    let setup = Setup::new(s, g);
    let Some(reduced) = reduce(&setup) else {
        out.fail(
            "the first two joints' products are dependent or the leading coefficient is singular",
        );
        return;
    };
    let mut c = [[0.0; 24]; 24];
    let mut eig = [(0.0, 0.0); 24];
    let found =
        companion(&reduced, &mut c).and_then(|scale| roots(&reduced, &mut c, scale, &mut eig));
    let Some(found) = found else {
        out.fail("the eigenvalue iteration did not converge");
        return;
    };
    let Reduced {
        factor,
        constant,
        delta,
        ref a,
        ..
    } = reduced;
    let y = perpendicular(&s[5].axis);
    // the real roots, and the near-real ones a singular pose is about to make real
    let real: ArrayVec<(Real, Real), 24> = eig[..found]
        .iter()
        .copied()
        .filter(|&(re, im)| im.abs() <= NEAR_REAL * (1.0 + re.abs()))
        .collect();
    let mut consumed = [false; 24];
    for (n, &(re, im)) in real.iter().enumerate() {
        if consumed[n] {
            continue;
        }
        let x3 = re;
        let m = at(a, x3);
        let sure = im.abs() <= SURELY_REAL * (1.0 + re.abs());
        // a root that may be a real one (a double root rounding split off the axis) must
        // give its solutions; one farther off is a complex pair, and no solution read from
        // it says nothing about the set
        let real_enough = im.abs() <= SPLIT_DOUBLE * (1.0 + re.abs());
        let fail = |out: &mut Candidates, why: &'static str| {
            if real_enough {
                out.fail(why);
            }
        };
        let Some(v) = null_vector_row_pivoted(&m).or_else(|| FullLu::new(&m).null_vector()) else {
            fail(out, "no null vector at a root");
            continue;
        };
        let q3 = delta + 2.0 * x3.atan();
        let mut vectors: ArrayVec<SVector<Real, 12>, 2> = ArrayVec::new();
        // a root with a near twin (a double root split by rounding, whose two null vectors
        // need not differ) takes the null-plane path below for both
        let twin = (0..real.len()).any(|k| {
            k != n && !consumed[k] && (real[k].0 - x3).abs() <= TWIN_ROOTS * (1.0 + x3.abs())
        });
        let plane = if twin { null_plane_monomials(&m) } else { None };
        if let Some(pair) = plane.filter(|p| p.iter().all(|v| monomial_angles(v).is_some())) {
            vectors.extend(pair);
            consume_nearest(&real, n, &mut consumed);
        } else if monomial_angles(&v).is_some() {
            vectors.push(v);
        } else {
            // two solutions sharing x3 (or nearly: two close roots) make the null space a
            // plane, and the vector found a mix of their monomial vectors, from which no
            // q4, q5 can be read: the two monomial vectors in that plane, and the nearer
            // root stands for the other solution
            let Some(pair) = null_plane_monomials(&m) else {
                fail(out, "two solutions share the eliminated joint's angle");
                continue;
            };
            vectors.extend(pair);
            consume_nearest(&real, n, &mut consumed);
        }
        for v in vectors {
            let Some((q4, q5)) = monomial_angles(&v) else {
                fail(out, "two solutions share the eliminated joint's angle");
                continue;
            };
            let (r3, r4, r5) = (s[2].rotation(q3), s[3].rotation(q4), s[4].rotation(q5));
            let rhs = setup.left(&r3, &r4, &r5) - constant;
            let Some(m12) = factor.solve(&rhs) else {
                fail(
                    out,
                    "the first two joints' products are dependent at a root",
                );
                continue;
            };
            // m12[pair(j, k) − 1]: c2 at pair(0, 1), s2 at (0, 2), c1 at (1, 0), s1 at (2, 0)
            let q1 = m12[pair(2, 0) - 1].atan2(m12[pair(1, 0) - 1]);
            let q2 = m12[pair(0, 2) - 1].atan2(m12[pair(0, 1) - 1]);
            // q6 needs the orientation after joint 5 alone, and q3–q5's rotations are made
            let r15 = s[0].rotation(q1) * s[1].rotation(q2) * r3 * r4 * r5;
            let r6 = r15.transpose() * g.r;
            let h6 = s[5].axis;
            let ry = r6 * y;
            let q6 = h6.dot(&y.cross(&ry)).atan2(y.dot(&ry));
            if sure {
                out.push_root([q1, q2, q3, q4, q5, q6], 2);
            } else {
                out.push([q1, q2, q3, q4, q5, q6], false);
            }
        }
    }
}

/// `M(x) = A2·x² + A1·x + A0`, entry by entry in one pass (the same operations as the
/// matrix expression, without its three temporaries).
fn at(a: &[M12; 3], x: Real) -> M12 {
    let [a0, a1, a2] = a;
    let xx = x * x;
    M12::from_fn(|i, j| a2[(i, j)] * xx + a1[(i, j)] * x + a0[(i, j)])
}

/// Marks the root nearest to root `n` (not yet consumed) as consumed: its solution came
/// with root `n`'s from their common null plane.
fn consume_nearest(real: &[(Real, Real)], n: usize, consumed: &mut [bool; 24]) {
    let x3 = real[n].0;
    if let Some(partner) = (0..real.len())
        .filter(|&k| k != n && !consumed[k])
        .min_by(|&a, &b| (real[a].0 - x3).abs().total_cmp(&(real[b].0 - x3).abs()))
    {
        consumed[partner] = true;
    }
}

/// `(q4, q5)` read from a null vector of `M(x3)` when it is a monomial vector.
fn monomial_angles(v: &SVector<Real, 12>) -> Option<(Real, Real)> {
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
    is_monomial_vector(v, q4, q5).then_some((q4, q5))
}

/// The two monomial vectors in the null plane of `m` (two solutions sharing `x3`): with
/// `a`, `b` the right singular vectors of the two smallest singular values, the monomial
/// vectors `a·α + b·β` are those whose `x4`-shifted entries are `x4` times the unshifted
/// ones — a 2×2 generalized eigenproblem (in the least-squares sense over the 9 pairs).
fn null_plane_monomials(m: &M12) -> Option<[SVector<Real, 12>; 2]> {
    let svd = m.svd(false, true);
    let v_t = svd.v_t?;
    let sv = &svd.singular_values;
    // the two smallest (nalgebra does not sort them)
    let mut idx: [usize; 12] = std::array::from_fn(|i| i);
    idx.sort_by(|&i, &j| sv[i].total_cmp(&sv[j]));
    let (a, b) = (v_t.row(idx[0]).transpose(), v_t.row(idx[1]).transpose());
    // the 9 pairs (low, high) of entries x4^a·x5^e and x4^(a+1)·x5^e
    let lo = |v: &SVector<Real, 12>, k: usize| v[(k / 3) * 3 + k % 3];
    let hi = |v: &SVector<Real, 12>, k: usize| v[(k / 3 + 1) * 3 + k % 3];
    // P = Loᵀ·Hi, Q = Loᵀ·Lo with Lo = [lo(a) lo(b)], Hi = [hi(a) hi(b)]
    let mut p = [[0.0; 2]; 2];
    let mut q = [[0.0; 2]; 2];
    for k in 0..9 {
        let l = [lo(&a, k), lo(&b, k)];
        let h = [hi(&a, k), hi(&b, k)];
        for r in 0..2 {
            for c in 0..2 {
                p[r][c] += l[r] * h[c];
                q[r][c] += l[r] * l[c];
            }
        }
    }
    // det(P − x·Q) = det Q·x² − (p00·q11 + p11·q00 − p01·q10 − p10·q01)·x + det P
    let qa = q[0][0] * q[1][1] - q[0][1] * q[1][0];
    let qb = -(p[0][0] * q[1][1] + p[1][1] * q[0][0] - p[0][1] * q[1][0] - p[1][0] * q[0][1]);
    let qc = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let disc = qb * qb - 4.0 * qa * qc;
    if !(qa != 0.0 && disc >= 0.0) {
        return None;
    }
    let root = -0.5 * (qb + disc.sqrt().copysign(qb));
    let xs = [root / qa, if root != 0.0 { qc / root } else { 0.0 }];
    let vector = |x: Real| {
        // (P − x·Q)·c = 0: c from the row of larger magnitude
        let r0 = [p[0][0] - x * q[0][0], p[0][1] - x * q[0][1]];
        let r1 = [p[1][0] - x * q[1][0], p[1][1] - x * q[1][1]];
        let r = if r0[0].hypot(r0[1]) >= r1[0].hypot(r1[1]) {
            r0
        } else {
            r1
        };
        let v = a * r[1] - b * r[0];
        let n = v.norm();
        v / n
    };
    Some([vector(xs[0]), vector(xs[1])])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poe;

    pub(super) fn gen6r() -> (modik_kinematics::Chain, poe::Poe) {
        let chain = crate::test_chains::load("tests/data/cases/gen6r/robot.urdf");
        let free: Vec<usize> = (0..6).collect();
        let p = poe::poe(&chain, &[0.0; 6], &free);
        (chain, p)
    }

    pub(super) fn motion(p: &poe::Poe, q: &[Real; 6]) -> Frame {
        let mut g = Frame {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        };
        for (s, &v) in p.screws.iter().zip(q) {
            g = g.mul(&s.motion(v));
        }
        g
    }

    /// `n` random joint vectors (seeded) and the motions `g` they give.
    pub(super) fn random_motions(p: &poe::Poe, seed: u64, n: usize) -> Vec<([Real; 6], Frame)> {
        let mut r = crate::subproblem::test_util::rng(seed);
        (0..n)
            .map(|_| {
                let q: [Real; 6] =
                    std::array::from_fn(|_| crate::subproblem::test_util::angle(&mut r));
                (q, motion(p, &q))
            })
            .collect()
    }

    /// The certificate that no solution has joint `at` near 0 holds only where none has,
    /// and is given for most poses where none has (else it would save nothing).
    #[test]
    fn no_solution_near_zero_is_claimed_only_where_there_is_none() {
        let (_, p) = gen6r();
        let h = 2e-3;
        for at in 0..6 {
            let mut certified = 0;
            let poses = random_motions(&p, 11 + at as u64, 60);
            for (n, (mut q, g)) in poses.into_iter().enumerate() {
                // every third pose one the joint reaches at 0 (or just inside the band)
                let g = if n % 3 == 0 {
                    q[at] = [0.0, 0.9 * h, -0.5 * h][n % 9 / 3];
                    motion(&p, &q)
                } else {
                    g
                };
                let claimed = no_solution_near_zero(&p.screws, &g, at, h) == Band::Empty;
                let mut all = Candidates::default();
                assert!(solve(&p.screws, &g, 0, &mut all).is_some());
                let near = all
                    .raw
                    .iter()
                    .any(|c| modik_kinematics::wrap_pi(c.q[at]).abs() <= h);
                assert!(
                    !(claimed && near),
                    "joint {at}, pose {n}: a solution near 0"
                );
                certified += usize::from(claimed);
                if n % 3 == 0 {
                    assert!(!claimed, "joint {at}, pose {n}: q = {q:?} reaches it");
                }
            }
            // 40 poses with the joint at a random angle
            assert!(certified >= 24, "joint {at}: {certified} of 40 certified");
        }
    }

    #[test]
    fn the_generating_angles_are_among_the_candidates() {
        let (_, p) = gen6r();
        for (q, g) in random_motions(&p, 5, 50) {
            let mut out = Candidates::default();
            solve_numbering(&p.screws, &g, &mut out);
            assert!(!out.incomplete);
            let best = out
                .raw
                .iter()
                .map(|c| {
                    c.q.iter()
                        .zip(&q)
                        .map(|(a, b)| modik_kinematics::wrap_pi(a - b).abs())
                        .fold(0.0, Real::max)
                })
                .fold(Real::INFINITY, Real::min);
            assert!(best < 1e-6, "generating angles {q:?} missed by {best}");
        }
    }
}

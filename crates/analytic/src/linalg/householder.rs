//! Householder reflectors and the reduction to upper Hessenberg form.

// the loops index several small tables by the same indices the formulas use
#![allow(clippy::needless_range_loop)]

use crate::Real;

/// Householder reflector `I − τ·u·uᵀ`, `u = (1, v)`, mapping `(alpha, x)` onto
/// `(β, 0)` (LAPACK's `dlarfg`): returns `(β, τ)` and overwrites `x` with `v`.
#[inline]
pub(crate) fn reflector(alpha: Real, x: &mut [Real]) -> (Real, Real) {
    let xnorm2 = x.iter().map(|v| v * v).sum::<Real>();
    if xnorm2 == 0.0 {
        return (alpha, 0.0);
    }
    // squares of these entries (scaled chain; companion entries ≲ 1/LEADING_RCOND) are far
    // from overflow, so no hypot; and one square root, not ‖x‖'s and then β's: the QR
    // iteration's bulge steps wait on this chain
    let beta = -(alpha * alpha + xnorm2).sqrt().copysign(alpha);
    let scale = 1.0 / (alpha - beta);
    for v in x.iter_mut() {
        *v *= scale;
    }
    (beta, (beta - alpha) / beta)
}

/// Applies `I − τ·u·uᵀ`, `u = (1, v)`, to `x` (as long as `u`).
#[inline]
pub(crate) fn reflect(v: &[Real], tau: Real, x: &mut [Real]) {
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

/// Reduces `a` to upper Hessenberg form by orthogonal similarities, without keeping them
/// (only the eigenvalues are wanted).
pub(crate) fn hessenberg<const N: usize>(a: &mut [[Real; N]; N]) {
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
        // from the left on rows k+1.., a whole row at a time: columns before k are zero in
        // these rows and stay so, column k is set below, and the columns after get the same
        // operations as over the rows' tails (a loop of known length, packed into vectors)
        let mut w = [0.0; N];
        for (row, &ui) in a[k + 1..].iter().zip(u) {
            for (x, &y) in w.iter_mut().zip(row) {
                *x += ui * y;
            }
        }
        for (row, &ui) in a[k + 1..].iter_mut().zip(u) {
            let f = tau * ui;
            for (y, &x) in row.iter_mut().zip(&w) {
                *y -= f * x;
            }
        }
        a[k + 1][k] = beta;
        for row in &mut a[k + 2..] {
            row[k] = 0.0;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::subproblem::test_util::{angle, rng};

    #[test]
    fn a_reflector_maps_onto_the_first_axis() {
        let x0 = [0.3, -1.2, 0.7, 2.0];
        let mut v = [x0[1], x0[2], x0[3]];
        let (beta, tau) = reflector(x0[0], &mut v);
        let norm = x0.iter().map(|a| a * a).sum::<Real>().sqrt();
        assert!((beta.abs() - norm).abs() < 1e-14);
        let mut y = x0;
        reflect(&v, tau, &mut y);
        assert!((y[0] - beta).abs() < 1e-14, "{y:?}");
        for e in &y[1..] {
            assert!(e.abs() < 1e-14, "{y:?}");
        }
        // a reflector is its own inverse
        reflect(&v, tau, &mut y);
        for (a, b) in y.iter().zip(&x0) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    #[test]
    fn the_hessenberg_form_keeps_trace_and_norm() {
        let mut r = rng(13);
        let a: [[Real; 9]; 9] = std::array::from_fn(|_| std::array::from_fn(|_| angle(&mut r)));
        let mut h = a;
        hessenberg(&mut h);
        for (i, row) in h.iter().enumerate() {
            for v in &row[..i.saturating_sub(1)] {
                assert_eq!(*v, 0.0);
            }
        }
        let trace = |m: &[[Real; 9]; 9]| (0..9).map(|i| m[i][i]).sum::<Real>();
        let frobenius = |m: &[[Real; 9]; 9]| m.iter().flatten().map(|v| v * v).sum::<Real>();
        assert!((trace(&a) - trace(&h)).abs() < 1e-12);
        assert!((frobenius(&a) - frobenius(&h)).abs() < 1e-11);
    }

    #[test]
    fn the_dot_product_of_odd_and_even_lengths() {
        assert_eq!(dot(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]), 32.0);
        assert_eq!(dot(&[1.0, 2.0], &[4.0, 5.0, 6.0]), 14.0);
    }
}

//! Eigenvalues of a real upper Hessenberg matrix.

// the loops index several small tables by the same indices the formulas use
#![allow(clippy::needless_range_loop)]

use super::reflector;
use crate::Real;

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
pub(crate) fn hessenberg_eigenvalues<const N: usize>(
    h: &mut [[Real; N]; N],
) -> Option<[(Real, Real); N]> {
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
            // the first column of (H − s1)(H − s2) from row m, scaled to a sum of magnitudes
            // of 1
            let first_column = |h: &[[Real; N]; N], m: usize| {
                let h21s = h[m + 1][m];
                let s = (h[m][m] - rt2r).abs() + rt2i.abs() + h21s.abs();
                let h21s = h[m + 1][m] / s;
                let mut v = [
                    h21s * h[m][m + 1] + (h[m][m] - rt1r) * ((h[m][m] - rt2r) / s)
                        - rt1i * (rt2i / s),
                    h21s * (h[m][m] + h[m + 1][m + 1] - rt1r - rt2r),
                    h21s * h[m + 2][m + 1],
                ];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                for x in &mut v {
                    *x /= s;
                }
                v
            };
            // two consecutive small subdiagonal entries start the bulge lower; the test
            // compares ratios, so it takes the column unscaled (no divisions: it runs at
            // every row of the active block in every sweep), and only the chosen row's is
            // scaled
            let mut m = iu - 2;
            while m > l {
                let h21 = h[m + 1][m];
                let w0 = h21 * h[m][m + 1] + (h[m][m] - rt1r) * (h[m][m] - rt2r) - rt1i * rt2i;
                let w1 = h21 * (h[m][m] + h[m + 1][m + 1] - rt1r - rt2r);
                let w2 = h21 * h[m + 2][m + 1];
                let h00 = h[m][m - 1].abs() * (w1.abs() + w2.abs());
                let h11 =
                    w0.abs() * (h[m - 1][m - 1].abs() + h[m][m].abs() + h[m + 1][m + 1].abs());
                if h00 <= ulp * h11 {
                    break;
                }
                m -= 1;
            }
            let mut v = first_column(h, m);
            // the double-shift QR sweep, chasing the bulge down the active block l..=i: steps
            // on three rows up to the last, which has two
            for k in m..iu - 1 {
                if k > m {
                    v = [h[k][k - 1], h[k + 1][k - 1], h[k + 2][k - 1]];
                }
                let (beta, t1) = reflector(v[0], &mut v[1..3]);
                if k > m {
                    h[k][k - 1] = beta;
                    h[k + 1][k - 1] = 0.0;
                    h[k + 2][k - 1] = 0.0;
                } else if m > l {
                    // not −h[k][k−1]: that fails when v[1], v[2] underflow
                    h[k][k - 1] *= 1.0 - t1;
                }
                let (v2, v3) = (v[1], v[2]);
                let (t2, t3) = (t1 * v2, t1 * v3);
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
            }
            // the last step (m ≤ iu − 2, so the bulge came down to it)
            let k = iu - 1;
            let mut x = [h[k + 1][k - 1]];
            let (beta, t1) = reflector(h[k][k - 1], &mut x);
            h[k][k - 1] = beta;
            h[k + 1][k - 1] = 0.0;
            let v2 = x[0];
            let t2 = t1 * v2;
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

/// Distance from `z` to the nearest of `set`.
#[cfg(test)]
pub(crate) fn nearest(z: (Real, Real), set: &[(Real, Real)]) -> Real {
    set.iter()
        .map(|w| (z.0 - w.0).hypot(z.1 - w.1))
        .fold(Real::INFINITY, Real::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::hessenberg;
    use nalgebra::SMatrix;

    #[test]
    fn two_by_two_blocks() {
        let close = |a: [(Real, Real); 2], b: [(Real, Real); 2]| {
            a.iter()
                .zip(&b)
                .all(|(x, y)| (x.0 - y.0).abs() < 1e-14 && (x.1 - y.1).abs() < 1e-14)
        };
        // triangular, a rotation-like complex pair, two real distinct
        assert!(close(
            eigenvalues_2x2(1.0, 5.0, 0.0, 2.0),
            [(1.0, 0.0), (2.0, 0.0)]
        ));
        assert!(close(
            eigenvalues_2x2(0.5, -2.0, 2.0, 0.5),
            [(0.5, 2.0), (0.5, -2.0)]
        ));
        let [a, b] = eigenvalues_2x2(2.0, 1.0, 1.0, 2.0);
        let mut re = [a.0, b.0];
        re.sort_by(Real::total_cmp);
        assert!((re[0] - 1.0).abs() < 1e-14 && (re[1] - 3.0).abs() < 1e-14);
        assert!(a.1 == 0.0 && b.1 == 0.0);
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
}

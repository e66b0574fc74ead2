//! The 8 (10, 12 on special geometries) spurious roots ±i of `det M(x3)`: the null space
//! of `M(i)` gives their invariant subspace, split off the companion matrix by a
//! similarity so that a smaller eigenproblem remains.

// the loops index several small tables by the same indices the formulas use
#![allow(clippy::needless_range_loop)]

use arrayvec::ArrayVec;

use super::coefficients::M12;
use crate::Real;
use crate::linalg::{
    eliminate_below, full_pivot_whole_rows, hessenberg, hessenberg_eigenvalues, max_abs,
    max_abs_of_rows,
};

/// A complex entry of `M(i)`.
pub(super) type C64 = nalgebra::Complex<Real>;

/// Largest ratio of the block left after `r` full-pivot LU steps on `M(i)` to the first
/// pivot for `M(i)` to count as of rank `r` (2000 random poses of the case robot, r = 8:
/// ≤ 3e-15).
pub(super) const SPURIOUS_RANK: Real = 1e-10;
/// Smallest ratio of a later pivot to the first in the LUs of `M(i)` and of the invariant
/// subspace's basis for the spurious roots to count as well determined (observed ≥ 2e-3).
pub(super) const SPURIOUS_PIVOT: Real = 1e-6;
/// Largest ratio of the block that must vanish for the split to be exact to the product of
/// the companion matrix's and the basis' largest entries (observed: median 1e-15, rarely
/// up to 1e-12 on the module-kit KCs, whose poses then take the 24×24 path).
pub(super) const DEFLATED: Real = 1e-12;

/// The `R` eigenvalues left once the spurious ones are split off, into `out[..R]` (`scale`:
/// the largest magnitude in `c`).
pub(super) fn split_off<const W: usize, const R: usize>(
    c: &[[Real; 24]; 24],
    scale: Real,
    null: &[[C64; 12]],
    out: &mut [(Real, Real); 24],
) -> Option<usize> {
    let mut t = deflate::<W, R>(c, scale, null)?;
    hessenberg(&mut t);
    let e = hessenberg_eigenvalues(&mut t)?;
    out[..R].copy_from_slice(&e);
    Some(R)
}

/// The null space of `M(i) = A0 − A2 + i·A1` as complex vectors, when its dimension is
/// clear to working precision and 4 to 6. The vector quantities' dependence on q3 is
/// `R3 = (I + K²) − cos q3·K² + sin q3·K` (K = [h3]×), and at `x3 = ±i` the half-angle
/// substitution leaves only `K² ∓ i·K`, of rank 1 per 3-vector: 4 vector quantities put
/// rank ≤ 4 into the 6 equations, so ≤ 8 into the stacked 12, and ±i are eigenvalues of
/// geometric multiplicity ≥ 4 each — the 8 spurious roots of a generic chain. Special
/// geometries (module kits: perpendicular and intersecting axes) lower the rank further.
pub(super) fn spurious_null_space(a0: &M12, a1: &M12, a2: &M12) -> Option<ArrayVec<[C64; 12], 6>> {
    let mut m: [[C64; 12]; 12] = std::array::from_fn(|i| {
        std::array::from_fn(|j| C64::new(a0[(i, j)] - a2[(i, j)], a1[(i, j)]))
    });
    let mut cols: [usize; 12] = std::array::from_fn(|i| i);
    let mut first = 0.0;
    let mut rank = 12;
    for k in 0..12 {
        // the eliminated columns hold zeros (the multipliers are not needed), so the
        // search and the elimination run over whole rows: loops of known length
        let (pi, pj, best) = full_pivot_whole_rows(&m, k, C64::norm_sqr);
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
            for (x, &p) in row.iter_mut().zip(pivot_row) {
                *x -= l * p;
            }
            row[k] = C64::new(0.0, 0.0);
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
pub(super) fn deflate<const W: usize, const R: usize>(
    c: &[[Real; 24]; 24],
    scale_c: Real,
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
    let scale_v = max_abs_of_rows(0.0, &v);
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
    let mut off = [0.0; W];
    for (gr, &ri) in g.iter().zip(r) {
        let mut x = cv[ri];
        for (&gk, row) in gr.iter().zip(&cvp) {
            for (xj, &y) in x.iter_mut().zip(row) {
                *xj -= gk * y;
            }
        }
        for (m, &v) in off.iter_mut().zip(&x) {
            *m = max_abs(*m, v);
        }
    }
    let off = max_abs_of_rows(0.0, &[off]);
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
    use crate::family::general_6r::coefficients::Setup;
    use crate::family::general_6r::tests::{gen6r, random_motions};
    use crate::family::general_6r::{companion, reduce};
    use crate::linalg::nearest;

    #[test]
    fn splitting_off_the_spurious_roots_keeps_the_others() {
        let (_, p) = gen6r();
        for (_, g) in random_motions(&p, 9, 30) {
            let reduced = reduce(&Setup::new(&p.screws, &g)).expect("a regular pose");
            let mut c = [[0.0; 24]; 24];
            let scale = companion(&reduced, &mut c).expect("a finite companion matrix");
            let mut full = c;
            hessenberg(&mut full);
            let full = hessenberg_eigenvalues(&mut full).expect("the iteration converges");
            let [a0, a1, a2] = &reduced.a;
            let null = spurious_null_space(a0, a1, a2).expect("M(i) of rank 8");
            assert_eq!(null.len(), 4);
            let mut split = [(0.0, 0.0); 24];
            assert_eq!(split_off::<8, 16>(&c, scale, &null, &mut split), Some(16));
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

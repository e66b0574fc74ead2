//! σ_min of a free Jacobian without an SVD: the smallest eigenvalue of the Gram matrix by
//! Laguerre's method on its tridiagonal form, with the SVD where that is not accurate enough.
//!
//! Every solution gets its σ_min, and a 6×6 SVD (nalgebra, Golub–Kahan) costs ≈ 2 µs,
//! more than the closed-form solve of a whole pose. Here `G = JᵀJ` (or `JJᵀ` when `J` is
//! wide) is reduced to tridiagonal `T` by Householder reflections, and Laguerre's method on
//! det(T − xI) (the three-term recurrence of the leading minors) started at x = 0 climbs
//! monotonically to the smallest eigenvalue λ₁ (all roots are real and ≥ 0, so no step
//! passes λ₁) in 2–3 steps: ≈ 0.2 µs. The time is latency (square roots and divisions in a
//! chain), not instructions: Newton's method, or the division-per-entry Sturm recurrence,
//! took fewer instructions and 0.6 and 0.7 µs more per PUMA solve.
//!
//! Accuracy: the reduction and the recurrence are backward stable, so λ₁ carries an
//! absolute error of a few ε‖G‖ and σ_min = √λ₁ a relative one of a few ε‖G‖/(2λ₁), of
//! the order of ε·κ²; the iteration stops within 1e-8 relative of λ₁. The fast value is
//! used only when λ₁ ≥ [`FAST_RATIO`]·trace(G) (κ ≤ 10³, so the relative error is ≤ 1e-8;
//! measured ≤ 2e-11 on random matrices, `tests` below, and ≤ 3e-11 on the solutions of the
//! case robots, examples/analytic_cases.rs)
//! and σ_min ≥ [`FAST_FLOOR`] (2e-3); otherwise the SVD gives the value as before. Every
//! decision the solver takes on σ_min (thresholds 1e-3 and below: `KNOWN_EXIT_SIGMA`,
//! `FOLD_SIGMA`, `SINGULAR_SIGMA`, `FAMILY_SIGMA`, valley.rs's σ_min/σ_max < 1e-5) is
//! therefore taken on the SVD's value, exactly as before.

use nalgebra::{DMatrix, Matrix6xX};

use crate::Real;

/// The fast value needs λ₁ ≥ this × trace(G) (σ_min/‖J‖_F ≥ 1e-3).
const FAST_RATIO: Real = 1e-6;
/// … and σ_min ≥ this: twice the largest threshold the solver compares σ_min with, far
/// beyond the 1e-8 relative error.
const FAST_FLOOR: Real = 2e-3;
/// Laguerre steps at most (a near-double λ₁ converges linearly at first; typical: 2–3).
const MAX_STEPS: usize = 60;

/// σ_min of the columns `cols` of the first `rows` rows of `jac` (the min(rows, cols)-th
/// singular value): the conditioning every IK solution reports, from the geometric Jacobian
/// ([`Chain::jacobian_unchecked`](crate::Chain::jacobian_unchecked)).
#[must_use]
pub fn sigma_min(jac: &Matrix6xX<Real>, rows: usize, cols: &[usize]) -> Real {
    fast_sigma(jac, rows, cols).unwrap_or_else(|| {
        svd_sigma(&DMatrix::from_fn(rows, cols.len(), |r, c| {
            jac[(r, cols[c])]
        }))
    })
}

/// The Laguerre value where it is accurate to 1e-8 relative and no threshold is near.
fn fast_sigma(jac: &Matrix6xX<Real>, rows: usize, cols: &[usize]) -> Option<Real> {
    let (g, k) = gram_matrix(jac, rows, cols);
    fast_value(&g, k)
}

/// The Gram matrix whose smallest eigenvalue is σ_min² of the columns `cols` of the first
/// `rows` rows of `jac` — JᵀJ, or JJᵀ when there are more columns than rows — and its size
/// (the leading block of the array): what [`sigma_min_of_grams`] takes.
#[must_use]
pub fn gram_matrix(jac: &Matrix6xX<Real>, rows: usize, cols: &[usize]) -> ([[Real; 6]; 6], usize) {
    let m = cols.len();
    if m <= rows {
        return (gram(&free_columns(jac, rows, cols), m), m);
    }
    // a wide Jacobian (more free joints than task rows): the Gram matrix JJᵀ
    let mut g = [[0.0; 6]; 6];
    for a in 0..rows {
        for b in 0..=a {
            let v: Real = cols.iter().map(|&c| jac[(a, c)] * jac[(b, c)]).sum();
            g[a][b] = v;
            g[b][a] = v;
        }
    }
    (g, rows)
}

/// [`sigma_min`] of many Gram matrices of one size `k` ([`gram_matrix`]) at once, bit for
/// bit, with the eigenvalue iterations interleaved as in [`sigma_min_of_columns`]; `None`
/// where the value is the SVD's (ill-conditioned or below 2e-3), which needs the Jacobian.
#[must_use]
pub fn sigma_min_of_grams(grams: &[[[Real; 6]; 6]], k: usize) -> Vec<Option<Real>> {
    let mut out = Vec::with_capacity(grams.len());
    for chunk in grams.chunks(LANES) {
        let mut lanes = [[[0.0; 6]; 6]; LANES];
        lanes[..chunk.len()].copy_from_slice(chunk);
        let eig = eigenvalues_of_lanes(&lanes, k);
        for l in 0..chunk.len() {
            out.push(eig[l].and_then(|e| accept(&lanes[l], k, e)));
        }
    }
    out
}

/// The smallest eigenvalue of the leading `k × k` block of each lane, one instance per size
/// (so the loops have constant bounds and unroll).
fn eigenvalues_of_lanes(lanes: &[[[Real; 6]; 6]; LANES], k: usize) -> [Option<Real>; LANES] {
    match k {
        0 => [None; LANES],
        1 => std::array::from_fn(|l| Some(lanes[l][0][0])),
        2 => smallest_eigenvalues::<2>(lanes),
        3 => smallest_eigenvalues::<3>(lanes),
        4 => smallest_eigenvalues::<4>(lanes),
        5 => smallest_eigenvalues::<5>(lanes),
        _ => smallest_eigenvalues::<6>(lanes),
    }
}

/// The columns `cols` (at most 6, at most `rows`) of the first `rows` rows of `jac`, in the
/// fixed layout [`sigma_min_of_columns`] takes (rows beyond `rows` zero).
#[must_use]
pub fn free_columns(jac: &Matrix6xX<Real>, rows: usize, cols: &[usize]) -> [[Real; 6]; 6] {
    let mut col = [[0.0; 6]; 6];
    let all = jac.as_slice();
    for (a, &c) in cols.iter().enumerate() {
        // a whole column as one fixed-size copy (a copy of `rows` entries is a memmove
        // call), then the rows beyond `rows` back to zero
        let column: &[Real; 6] = all[6 * c..6 * c + 6].try_into().expect("6 rows");
        col[a] = *column;
        col[a][rows..].fill(0.0);
    }
    col
}

/// [`sigma_min`] of many Jacobians at once, each given by its first `m ≤ rows` columns
/// ([`free_columns`]), bit for bit the value `sigma_min` gives each: the eigenvalue
/// iterations of eight (a closed-form answer's solutions at once) run interleaved, since each
/// alone is a chain of square roots and divisions whose latency, not its instruction count,
/// sets its time.
#[must_use]
pub fn sigma_min_of_columns(columns: &[[[Real; 6]; 6]], rows: usize, m: usize) -> Vec<Real> {
    let mut out = Vec::with_capacity(columns.len());
    sigma_min_of_columns_into(columns, rows, m, &mut out);
    out
}

/// [`sigma_min_of_columns`] into `out` (cleared first), for a caller that keeps the buffer.
pub fn sigma_min_of_columns_into(
    columns: &[[[Real; 6]; 6]],
    rows: usize,
    m: usize,
    out: &mut Vec<Real>,
) {
    assert!(m <= rows && rows <= 6, "{m} columns of {rows} rows");
    out.clear();
    for cols in columns.chunks(LANES) {
        let mut lanes = [[[0.0; 6]; 6]; LANES];
        for (g, c) in lanes.iter_mut().zip(cols) {
            gram_into(c, m, g);
        }
        let eig = eigenvalues_of_lanes(&lanes, m);
        for (l, c) in cols.iter().enumerate() {
            let fast = eig[l].and_then(|e| accept(&lanes[l], m, e));
            out.push(fast.unwrap_or_else(|| svd_sigma(&DMatrix::from_fn(rows, m, |r, a| c[a][r]))));
        }
    }
}

/// Configurations whose σ_min iterations run interleaved.
const LANES: usize = 8;

/// JᵀJ of the first `m` columns.
fn gram(col: &[[Real; 6]; 6], m: usize) -> [[Real; 6]; 6] {
    let mut g = [[0.0; 6]; 6];
    gram_into(col, m, &mut g);
    g
}

/// [`gram`] into `g` (whose entries beyond `m` stay as they are).
fn gram_into(col: &[[Real; 6]; 6], m: usize, g: &mut [[Real; 6]; 6]) {
    for a in 0..m {
        for b in 0..=a {
            let v: Real = (0..6).map(|r| col[a][r] * col[b][r]).sum();
            g[a][b] = v;
            g[b][a] = v;
        }
    }
}

/// The Laguerre value of the leading `k × k` block of `g` where it is accurate to 1e-8
/// relative and no threshold is near.
fn fast_value(g: &[[Real; 6]; 6], k: usize) -> Option<Real> {
    let l = match k {
        0 => None,
        1 => Some(g[0][0]),
        2 => smallest_eigenvalue::<2>(block(g)),
        3 => smallest_eigenvalue::<3>(block(g)),
        4 => smallest_eigenvalue::<4>(block(g)),
        5 => smallest_eigenvalue::<5>(block(g)),
        _ => smallest_eigenvalue::<6>(block(g)),
    };
    l.and_then(|l| accept(g, k, l))
}

/// σ_min = √λ₁ when λ₁ is accurate enough ([`FAST_RATIO`], [`FAST_FLOOR`]).
fn accept(g: &[[Real; 6]; 6], k: usize, l: Real) -> Option<Real> {
    let trace: Real = (0..k).map(|a| g[a][a]).sum();
    (l >= FAST_RATIO * trace && l.sqrt() >= FAST_FLOOR).then(|| l.sqrt())
}

/// The leading `K × K` block.
fn block<const K: usize>(g: &[[Real; 6]; 6]) -> [[Real; K]; K] {
    std::array::from_fn(|i| std::array::from_fn(|j| g[i][j]))
}

/// The reference: an SVD of the free Jacobian.
fn svd_sigma(j: &DMatrix<Real>) -> Real {
    j.singular_values()
        .iter()
        .copied()
        .fold(Real::INFINITY, Real::min)
}

/// The smallest eigenvalue of the symmetric positive semi-definite `g`; `None` when it is
/// singular to rounding or the iteration did not settle.
fn smallest_eigenvalue<const K: usize>(mut g: [[Real; K]; K]) -> Option<Real> {
    let (d, e) = tridiagonalise(&mut g);
    let e2: [Real; K] = std::array::from_fn(|i| e[i] * e[i]);
    let n = K as Real;
    // Laguerre on p(x) = det(T − xI) by the three-term recurrence of the leading minors,
    // p_i = (d_i − x)·p_{i−1} − e²_{i−1}·p_{i−2}, and its first two derivatives (no division
    // in the loop): s1 = Σ 1/(λ − x) = −p'/p, s2 = Σ 1/(λ − x)² = s1² − p''/p. Below λ₁
    // p > 0, and for a polynomial with real roots only the step climbs monotonically to λ₁,
    // cubically once near it (2–3 steps; Newton took 5–6). Gram entries stay below 1e13
    // (links ≤ 1e6 m, modik-kinematics), so a product of K ≤ 6 factors cannot overflow.
    let mut x: Real = 0.0;
    let mut last = Real::INFINITY;
    for _ in 0..MAX_STEPS {
        // (p, p', p'') of the minors i − 1 and i − 2
        let (mut p1, mut dp1, mut ddp1) = (1.0, 0.0, 0.0);
        let (mut p2, mut dp2, mut ddp2) = (0.0, 0.0, 0.0);
        for i in 0..K {
            let a = d[i] - x;
            let b = if i > 0 { e2[i - 1] } else { 0.0 };
            let p = a * p1 - b * p2;
            let dp = a * dp1 - p1 - b * dp2;
            let ddp = a * ddp1 - 2.0 * dp1 - b * ddp2;
            (p2, dp2, ddp2) = (p1, dp1, ddp1);
            (p1, dp1, ddp1) = (p, dp, ddp);
        }
        if p1 <= 0.0 {
            // at λ₁ to rounding (x cannot pass it in exact arithmetic)
            return (x > 0.0).then_some(x);
        }
        let inv = 1.0 / p1;
        let s1 = -dp1 * inv;
        let s2 = s1 * s1 - ddp1 * inv;
        let spread = ((n - 1.0) * (n * s2 - s1 * s1)).max(0.0);
        let step = n / (s1 + spread.sqrt());
        x += step;
        // converged to rounding; or a small step that is tiny beside the one before: the
        // convergence is superlinear (cubic), so what remains is below step·(step/last)
        // ≤ 1e-8·x, and the pass that would confirm it is saved
        if step <= 1e-15 * x || (step <= 1e-4 * x && step <= 1e-4 * last) {
            return Some(x);
        }
        last = step;
    }
    None
}

/// Householder reduction of the symmetric `a` to tridiagonal form: the diagonal and the
/// sub-diagonal (eigenvalues only, the reflections are not kept).
fn tridiagonalise<const K: usize>(a: &mut [[Real; K]; K]) -> ([Real; K], [Real; K]) {
    let k = K;
    let (mut d, mut e) = ([0.0; K], [0.0; K]);
    for c in 0..k.saturating_sub(2) {
        // reflect a[c+1.., c] onto its first entry: v = x − α·e₁, α = −sign(x₀)‖x‖
        let mut v = [0.0; K];
        let mut norm2 = 0.0;
        for i in c + 1..k {
            v[i] = a[i][c];
            norm2 += v[i] * v[i];
        }
        let norm = norm2.sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if v[c + 1] >= 0.0 { -norm } else { norm };
        v[c + 1] -= alpha;
        let vv = norm2 - 2.0 * alpha * a[c + 1][c] + alpha * alpha;
        e[c] = alpha;
        // A₂₂ ← H·A₂₂·H with H = I − 2vvᵀ/vᵀv: p = 2A₂₂v/vᵀv, w = p − (vᵀp/vᵀv)·v,
        // A₂₂ −= v·wᵀ + w·vᵀ
        let mut p = [0.0; K];
        let mut vp = 0.0;
        let two_over_vv = 2.0 / vv;
        for i in c + 1..k {
            let mut s = 0.0;
            for j in c + 1..k {
                s += a[i][j] * v[j];
            }
            p[i] = s * two_over_vv;
            vp += v[i] * p[i];
        }
        let kf = 0.5 * vp * two_over_vv;
        for i in c + 1..k {
            p[i] -= kf * v[i];
        }
        for i in c + 1..k {
            for j in c + 1..k {
                a[i][j] -= v[i] * p[j] + p[i] * v[j];
            }
        }
    }
    for i in 0..k {
        d[i] = a[i][i];
    }
    if k >= 2 {
        e[k - 2] = a[k - 1][k - 2];
    }
    (d, e)
}

/// [`smallest_eigenvalue`] of the leading `K × K` blocks of [`LANES`] matrices, the same
/// operations in the same order per lane (so bit for bit its values), interleaved.
fn smallest_eigenvalues<const K: usize>(g: &[[[Real; 6]; 6]; LANES]) -> [Option<Real>; LANES] {
    // element by element: building the blocks with `array::from_fn` went through memcpy
    let mut a = [[[0.0; K]; K]; LANES];
    for l in 0..LANES {
        for i in 0..K {
            for j in 0..K {
                a[l][i][j] = g[l][i][j];
            }
        }
    }
    let (d, e) = tridiagonalise_lanes(&mut a);
    let e2: [[Real; K]; LANES] =
        std::array::from_fn(|l| std::array::from_fn(|i| e[l][i] * e[l][i]));
    let n = K as Real;
    let mut x = [0.0; LANES];
    let mut last = [Real::INFINITY; LANES];
    let mut out = [None; LANES];
    let mut open = [true; LANES];
    for _ in 0..MAX_STEPS {
        let (mut p1, mut dp1, mut ddp1) = ([1.0; LANES], [0.0; LANES], [0.0; LANES]);
        let (mut p2, mut dp2, mut ddp2) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for i in 0..K {
            for l in 0..LANES {
                let a = d[l][i] - x[l];
                let b = if i > 0 { e2[l][i - 1] } else { 0.0 };
                let p = a * p1[l] - b * p2[l];
                let dp = a * dp1[l] - p1[l] - b * dp2[l];
                let ddp = a * ddp1[l] - 2.0 * dp1[l] - b * ddp2[l];
                (p2[l], dp2[l], ddp2[l]) = (p1[l], dp1[l], ddp1[l]);
                (p1[l], dp1[l], ddp1[l]) = (p, dp, ddp);
            }
        }
        for l in 0..LANES {
            if !open[l] {
                continue;
            }
            if p1[l] <= 0.0 {
                out[l] = (x[l] > 0.0).then_some(x[l]);
                open[l] = false;
                continue;
            }
            let inv = 1.0 / p1[l];
            let s1 = -dp1[l] * inv;
            let s2 = s1 * s1 - ddp1[l] * inv;
            let spread = ((n - 1.0) * (n * s2 - s1 * s1)).max(0.0);
            let step = n / (s1 + spread.sqrt());
            x[l] += step;
            if step <= 1e-15 * x[l] || (step <= 1e-4 * x[l] && step <= 1e-4 * last[l]) {
                out[l] = Some(x[l]);
                open[l] = false;
                continue;
            }
            last[l] = step;
        }
        if !open.iter().any(|&o| o) {
            break;
        }
    }
    out
}

/// [`tridiagonalise`] of [`LANES`] matrices, the same operations per lane.
fn tridiagonalise_lanes<const K: usize>(
    a: &mut [[[Real; K]; K]; LANES],
) -> ([[Real; K]; LANES], [[Real; K]; LANES]) {
    let k = K;
    let (mut d, mut e) = ([[0.0; K]; LANES], [[0.0; K]; LANES]);
    for c in 0..k.saturating_sub(2) {
        let mut v = [[0.0; K]; LANES];
        let mut norm2 = [0.0; LANES];
        for l in 0..LANES {
            for i in c + 1..k {
                v[l][i] = a[l][i][c];
                norm2[l] += v[l][i] * v[l][i];
            }
        }
        let mut p = [[0.0; K]; LANES];
        for l in 0..LANES {
            let norm = norm2[l].sqrt();
            // a column already reduced (the lane skips the reflection, as `tridiagonalise`)
            if norm == 0.0 {
                continue;
            }
            let alpha = if v[l][c + 1] >= 0.0 { -norm } else { norm };
            v[l][c + 1] -= alpha;
            let vv = norm2[l] - 2.0 * alpha * a[l][c + 1][c] + alpha * alpha;
            e[l][c] = alpha;
            let mut vp = 0.0;
            let two_over_vv = 2.0 / vv;
            for i in c + 1..k {
                let mut s = 0.0;
                for j in c + 1..k {
                    s += a[l][i][j] * v[l][j];
                }
                p[l][i] = s * two_over_vv;
                vp += v[l][i] * p[l][i];
            }
            let kf = 0.5 * vp * two_over_vv;
            for i in c + 1..k {
                p[l][i] -= kf * v[l][i];
            }
        }
        // a skipped lane has v = p = 0 but for v[c+1]: p = 0 leaves its block as it is
        for l in 0..LANES {
            for i in c + 1..k {
                for j in c + 1..k {
                    a[l][i][j] -= v[l][i] * p[l][j] + p[l][i] * v[l][j];
                }
            }
        }
    }
    for l in 0..LANES {
        for i in 0..k {
            d[l][i] = a[l][i][i];
        }
        if k >= 2 {
            e[l][k - 2] = a[l][k - 1][k - 2];
        }
    }
    (d, e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn svd_of(jac: &Matrix6xX<Real>, rows: usize, cols: &[usize]) -> Real {
        svd_sigma(&DMatrix::from_fn(rows, cols.len(), |r, c| {
            jac[(r, cols[c])]
        }))
    }

    fn random_jacobian(rng: &mut ChaCha8Rng, cols: usize) -> Matrix6xX<Real> {
        Matrix6xX::from_fn(cols, |_, _| rng.random_range(-1.0..1.0))
    }

    #[test]
    fn matches_the_svd_to_1e_9_on_random_matrices_of_every_shape() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut fast = 0;
        let mut worst: Real = 0.0;
        for cols in 1..=7 {
            let all: Vec<usize> = (0..cols).collect();
            for rows in [3, 6] {
                for _ in 0..500 {
                    let jac = random_jacobian(&mut rng, cols);
                    let reference = svd_of(&jac, rows, &all);
                    if let Some(s) = fast_sigma(&jac, rows, &all) {
                        worst = worst.max((s - reference).abs() / reference);
                        fast += 1;
                    }
                }
            }
        }
        eprintln!("{fast} of 7000 fast, worst relative error {worst:e}");
        assert!(worst <= 1e-9, "relative error {worst:e}");
        // most of them took the fast path (those that did not are ill-conditioned)
        assert!(fast > 5000, "{fast} of 7000 fast");
    }

    #[test]
    fn ill_conditioned_and_singular_matrices_get_the_svd_value() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let all: Vec<usize> = (0..6).collect();
        for scale in [1e-3, 1e-4, 1e-8, 0.0] {
            let mut jac = random_jacobian(&mut rng, 6);
            // column 5 almost a combination of 0 and 1
            for r in 0..6 {
                jac[(r, 5)] = 0.3 * jac[(r, 0)] - 0.7 * jac[(r, 1)] + scale * jac[(r, 5)];
            }
            assert_eq!(fast_sigma(&jac, 6, &all), None, "{scale}");
            assert_eq!(sigma_min(&jac, 6, &all), svd_of(&jac, 6, &all), "{scale}");
        }
    }

    #[test]
    fn the_interleaved_values_are_the_single_ones_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for m in 1..=6 {
            let all: Vec<usize> = (0..m).collect();
            for count in [1, 3, 4, 9] {
                let jacs: Vec<Matrix6xX<Real>> = (0..count)
                    .map(|i| {
                        let mut j = random_jacobian(&mut rng, m);
                        // ill-conditioned, singular and already tridiagonal lanes beside
                        // regular ones
                        if m >= 2 && i % 3 == 1 {
                            let c0 = j.column(0).into_owned();
                            j.set_column(m - 1, &(c0 * 0.5));
                        }
                        if m >= 3 && i % 4 == 2 {
                            j = Matrix6xX::from_fn(
                                m,
                                |r, c| if r == c { 1.0 + c as Real } else { 0.0 },
                            );
                        }
                        j
                    })
                    .collect();
                let columns: Vec<_> = jacs.iter().map(|j| free_columns(j, 6, &all)).collect();
                let batch = sigma_min_of_columns(&columns, 6, m);
                for (j, b) in jacs.iter().zip(&batch) {
                    assert_eq!(b.to_bits(), sigma_min(j, 6, &all).to_bits(), "m {m}");
                }
            }
        }
    }

    #[test]
    fn the_interleaved_gram_values_are_the_single_ones_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        for (rows, m) in [(6, 7), (6, 9), (3, 7), (6, 6), (3, 3), (6, 4)] {
            let all: Vec<usize> = (0..m).collect();
            let jacs: Vec<Matrix6xX<Real>> = (0..9)
                .map(|i| {
                    let mut j = random_jacobian(&mut rng, m);
                    if i % 3 == 1 {
                        // nearly rank deficient: the SVD's value
                        let r0 = j.row(0).into_owned();
                        j.set_row(rows - 1, &(r0 * 0.5));
                    }
                    j
                })
                .collect();
            let grams: Vec<_> = jacs.iter().map(|j| gram_matrix(j, rows, &all)).collect();
            let k = grams[0].1;
            let g: Vec<_> = grams.iter().map(|(g, _)| *g).collect();
            for (j, fast) in jacs.iter().zip(sigma_min_of_grams(&g, k)) {
                assert_eq!(
                    fast.map(Real::to_bits),
                    fast_sigma(j, rows, &all).map(Real::to_bits)
                );
            }
        }
    }

    #[test]
    fn a_double_smallest_singular_value_converges() {
        // diag(0.5, 0.5, 1, 2, 3, 4) rotated: a double root, where convergence starts slowly
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let q = random_jacobian(&mut rng, 6).qr().q();
        let s = [0.5, 0.5, 1.0, 2.0, 3.0, 4.0];
        let jac = Matrix6xX::from_fn(6, |r, c| q[(r, c)] * s[c]);
        let all: Vec<usize> = (0..6).collect();
        let s = fast_sigma(&jac, 6, &all).expect("well-conditioned");
        assert!((s - 0.5).abs() <= 1e-12, "{s}");
    }
}

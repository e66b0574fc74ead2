//! Roots in the valley of a near-singular pose (issue 9).
//!
//! Near a fold of the IK map (the PUMA elbow 1e-4 rad from straight: two branches about to
//! meet, σ_min ≈ 1e-7), the residual has a long, curved, flat valley whose floor holds the
//! roots. Gauss–Newton from a point of that floor proposes the right move along the valley
//! (≈ (uᵀr)/σ_min along the weak direction v) but in a straight line, which leaves the curved
//! floor and is rejected; damped steps then crawl and stall at E_P ≈ 1e-9 … 1e-6, a near-miss.
//!
//! The reduction of Lyapunov–Schmidt fixes that: parametrise the valley by t along v, solve
//! the well-conditioned directions for each t (Gauss–Newton restricted to v's orthogonal
//! complement), which leaves one scalar equation s(t) = uᵀr = 0, solved by the secant
//! method. Its roots are roots of the full system; the point found is then polished by the
//! caller's acceptance test like any other.

use modik_kinematics::nalgebra::{DMatrix, DVector};

use crate::Real;
use crate::problem::Problem;
use crate::refine::Refiner;

/// Gauss–Newton steps solving the well-conditioned directions at one t.
const INNER_ITERS: usize = 12;
/// Secant steps on s(t).
const SECANT_ITERS: usize = 40;
/// Farthest move along the valley (rad or m): a near-miss lies within a few 1e-2 of its root.
const MAX_T: Real = 0.3;

/// A point the valley search reached and the FK evaluations it took.
#[derive(Debug, Clone)]
pub(crate) struct ValleyPoint {
    /// Free joint values.
    pub(crate) x: Vec<Real>,
    pub(crate) fk_evals: u64,
}

/// Residual and free Jacobian at free values `x`.
fn linearise(
    problem: &Problem<'_>,
    x: &[Real],
    full: &mut [Real],
) -> (DVector<Real>, DMatrix<Real>) {
    problem.scatter(x, full);
    let pose = problem.chain().fk_unchecked(full);
    let r = Refiner::residual(problem, &pose);
    let rows = if problem.is_position_only() { 3 } else { 6 };
    (
        DVector::from_column_slice(&r[..rows]),
        problem.free_jacobian(full),
    )
}

/// Searches the valley through the near-miss `x0` (free values) for a root: `None` when
/// the Jacobian there is not rank-deficient by one (no fold to follow) or the secant
/// method does not converge.
pub(crate) fn descend(problem: &Problem<'_>, x0: &[Real]) -> Option<ValleyPoint> {
    let m = x0.len();
    let mut full = problem.full_buffer();
    let (r0, j0) = linearise(problem, x0, &mut full);
    if j0.nrows() != m {
        // redundant or under-actuated problems have no isolated roots to find this way
        return None;
    }
    let svd = j0.svd(true, true);
    let (u_all, v_t) = (svd.u?, svd.v_t?);
    let k = (0..m).min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))?;
    let sigma = svd.singular_values[k];
    let largest = svd.singular_values.max();
    if !(sigma > 0.0 && sigma < 1e-3 * largest) {
        return None;
    }
    let u = u_all.column(k).into_owned();
    let v = v_t.row(k).transpose();
    let mut evals = 1;

    // s(t): uᵀr once the directions orthogonal to v are solved at x0 + t·v (+ a correction
    // orthogonal to v)
    let mut reduced = |t: Real, evals: &mut u64| -> (Vec<Real>, Real) {
        let mut x: Vec<Real> = x0.iter().zip(v.iter()).map(|(a, b)| a + t * b).collect();
        for _ in 0..INNER_ITERS {
            let (r, ji) = linearise(problem, &x, &mut full);
            *evals += 1;
            // the Jacobian on v's complement: J·(I − vvᵀ), whose pseudo-inverse moves only
            // across the valley; its tiny singular value (along v) is dropped
            let proj = &ji - (&ji * &v) * v.transpose();
            let Some(step) = proj.svd(true, true).solve(&r, 1e-9 * largest).ok() else {
                break;
            };
            if step.norm() < 1e-15 {
                break;
            }
            for (xi, si) in x.iter_mut().zip(step.iter()) {
                *xi += si;
            }
        }
        let (r, _) = linearise(problem, &x, &mut full);
        *evals += 1;
        (x, u.dot(&r))
    };

    let (x_start, mut s_prev) = reduced(0.0, &mut evals);
    let mut t_prev = 0.0;
    // the Gauss–Newton estimate of the move along the valley
    let mut t = (u.dot(&r0) / sigma).clamp(-MAX_T, MAX_T);
    let mut best = (s_prev.abs(), x_start);
    for _ in 0..SECANT_ITERS {
        let (x, s) = reduced(t, &mut evals);
        if s.abs() < best.0 {
            best = (s.abs(), x.clone());
        }
        if s == 0.0 || s == s_prev {
            break;
        }
        let next = t - s * (t - t_prev) / (s - s_prev);
        if !next.is_finite() || (next - t).abs() < 1e-15 {
            break;
        }
        (t_prev, s_prev) = (t, s);
        t = next.clamp(-MAX_T, MAX_T);
    }
    Some(ValleyPoint {
        x: best.1,
        fk_evals: evals,
    })
}

//! Numerical refinement of niche centres (paper section 6.3).
//!
//! The paper uses a quasi-Newton method on the objective. The 6-D pose residual has an
//! exact Jacobian (the geometric one), so a damped Gauss–Newton (Levenberg–Marquardt) on
//! that residual converges quadratically where a quasi-Newton method on the scalar
//! objective must first learn the curvature. It runs thousands of times per pose, so it
//! works in buffers sized once per start: no allocation per iteration, where the
//! `levenberg-marquardt` crate builds dynamic nalgebra matrices every iteration, and a
//! quasi-Newton method on the scalar objective (argmin's L-BFGS) would have to learn
//! curvature the Jacobian gives for free.

use modik_kinematics::PoseError;
use modik_kinematics::nalgebra::allocator::Allocator;
use modik_kinematics::nalgebra::{
    Const, DMatrix, DVector, DefaultAllocator, Dim, Dyn, Isometry3, Matrix6, Matrix6xX, OMatrix,
    OVector, Vector3, Vector6,
};

use crate::Real;
use crate::params::{RefineMethod, RefineParams};
use crate::problem::Problem;
use crate::quasi_newton;
use crate::solution::same_configuration;

/// Accepted steps over which the cost must at least halve (times [`STALL_RATIO`]). 3
/// instead of 4: 10 % fewer FK evaluations on the general 6R; over 10 seeds the
/// near-singular cases keep recall 1.0, the general 6R misses one solution in 1360 (a 2 %
/// basin), the same as with a window of 4.
const STALL_WINDOW: usize = 3;
/// See [`STALL_WINDOW`].
const STALL_RATIO: Real = 0.5;
/// Below this squared residual (≈ 3 mm / 3 mrad) a start is in its solution's quadratic
/// basin and is never abandoned.
pub(crate) const STALL_FLOOR: Real = 1e-5;

/// A start that ends at a local optimum of the residual below [`STALL_FLOOR`] (the general
/// 6R has such optima at squared residuals 4e-7 … 7e-6) creeps into it for ~60 FK
/// evaluations; later starts below the floor within this distance (rad, or m, per joint)
/// of such an optimum are given up instead (−8 % FK evaluations on the general 6R, recall
/// unchanged over 100 seeds; 0.02 and 0.1 save the same).
const OPTIMUM_RADIUS: Real = 0.05;
/// … for optima above this squared residual only: the stationary points on the floor of a
/// near-singular valley lie below 1e-12 and next to roots (see collect.rs, `UNPOLISHED`).
pub(crate) const OPTIMUM_FLOOR: Real = 1e-9;

/// Damping factor after a rejected trial step (÷4 after an accepted one). 8 rather than
/// 4 takes fewer trials per accepted step (FK evaluations: −11 % on the general 6R,
/// −5 … −10 % on PUMA and UR5; over 100 seeds 6 roots missed instead of 8); 16 and 32
/// missed UR5 pairs within 10 seeds, 6 within 40.
const LAMBDA_UP: Real = 8.0;

/// Polishing stops after this many Gauss–Newton steps at most (a near-double root
/// converges linearly, halving its distance per step, until within the roots' separation).
const POLISH_ITERS: usize = 40;
/// A polishing step makes progress when it lowers the squared residual at least this much
/// (a linearly converging step at an exact double root divides it by 16); two steps
/// without progress end polishing: the residual is at rounding level.
const POLISH_PROGRESS: Real = 0.5;
/// Polishing steps drop singular values below this times σ_max: a Gauss–Newton step, the
/// minimum-norm one at an exactly singular root; a rejected step truncates 10× more.
const POLISH_DAMPING: Real = 1e-14;

/// Polishing ends once E_P (per metre of reach) and E_O are below this, rounding level,
/// at a root whose σ_min exceeds [`POLISH_SIGMA`]: the root is then within 1e-12 of the
/// iterate, and more steps only repeat the rounding.
const POLISH_FLOOR: Real = 4.0 * Real::EPSILON;
/// See [`POLISH_FLOOR`]; near-double roots (smaller σ_min) keep the progress rule, which
/// follows their linear convergence down to the roots' separation.
const POLISH_SIGMA: Real = 1e-3;

/// Squared residual (≈ 0.1 mm / 0.1 mrad) below which an iterate is compared with the
/// known solutions at the identity tolerance ([`Refiner::refine_avoiding`]).
const KNOWN_CHECK: Real = 1e-8;
/// Squared residual (≈ 0.1 m / 0.1 rad) below which an iterate is compared with the known
/// solutions at their basin radii ([`Refiner::refine_near`]).
const BASIN_CHECK: Real = 1e-2;

/// The solutions a refinement stops short of: full joint vectors, and per solution the
/// radius (rad, or m, per joint) within which an iterate counts as in its basin, or
/// `None` for the identity tolerance.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avoid<'k> {
    pub(crate) known: &'k [Vec<Real>],
    pub(crate) radius: Option<&'k [Real]>,
    /// Local optima that starts reached, full joint vectors (see [`OPTIMUM_RADIUS`]).
    pub(crate) optima: &'k [Vec<Real>],
}

/// Result of one refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Refined {
    /// Free joint values reached.
    pub x: Vec<Real>,
    /// Pose error there.
    pub error: PoseError,
    /// Whether both tolerances are met.
    pub converged: bool,
    /// Abandoned because it was converging to this one of the known solutions.
    pub duplicate_of: Option<usize>,
    /// Given up by the stall rule before reaching a stationary point.
    pub abandoned: bool,
    /// FK (+Jacobian) evaluations spent.
    pub fk_evals: u64,
}

/// Reusable buffers for [`Refiner::refine`].
#[derive(Debug)]
pub struct Refiner {
    full: Vec<Real>,
    jac: Matrix6xX<Real>,
    jac_trial: Matrix6xX<Real>,
    /// The free columns of `jac`, six rows each (angular rows zero for a position-only
    /// target): the inner products of the normal equations then run over a fixed length.
    cols: Vec<[Real; 6]>,
    /// σ_min of the free Jacobian at the last polishing step.
    polish_sigma: Real,
    /// The chain's reach (sum of link lengths, at least 1 m): the scale of position rounding.
    reach: Real,
    a: Vec<Real>,
    g: Vec<Real>,
    step: Vec<Real>,
    x: Vec<Real>,
    trial: Vec<Real>,
}

impl Refiner {
    /// Buffers for `problem`.
    #[must_use]
    pub fn new(problem: &Problem<'_>) -> Refiner {
        let m = problem.dim();
        Refiner {
            full: problem.full_buffer(),
            jac: Matrix6xX::zeros(problem.chain().dof()),
            jac_trial: Matrix6xX::zeros(problem.chain().dof()),
            cols: vec![[0.0; 6]; m],
            polish_sigma: 0.0,
            reach: problem.chain().link_lengths().iter().sum::<Real>().max(1.0),
            // a long redundant chain keeps the diagonal only (see `WIDE`)
            a: vec![0.0; if m > WIDE { m } else { m * m }],
            g: vec![0.0; m],
            step: vec![0.0; m],
            x: vec![0.0; m],
            trial: vec![0.0; m],
        }
    }

    /// Residual [ΔP; rotation vector of R_t·Rᵀ] (3 or 6 rows) at the current FK pose; for
    /// an axis target the rotation is the smallest one turning the tool axis onto the target
    /// axis, so the rate about the axis is held at zero and the fixed points are the axis
    /// target's.
    pub(crate) fn residual(problem: &Problem<'_>, pose: &Isometry3<Real>) -> [Real; 6] {
        let t = problem.target();
        let dp: Vector3<Real> = t.translation.vector - pose.translation.vector;
        if problem.is_position_only() {
            return [dp.x, dp.y, dp.z, 0.0, 0.0, 0.0];
        }
        let w = problem.orientation_residual(pose);
        [dp.x, dp.y, dp.z, w.x, w.y, w.z]
    }

    /// Levenberg–Marquardt from `x0` (free joint values) to the tolerances in `params`.
    ///
    /// Once the tolerances are 1000× undercut (or the start is in a solution's basin and the
    /// iterations ran out), it keeps taking Gauss–Newton steps until the residual stops
    /// decreasing: the point returned is the root to the precision the arithmetic allows.
    pub fn refine(&mut self, problem: &Problem<'_>, x0: &[Real], params: &RefineParams) -> Refined {
        self.refine_avoiding(problem, x0, params, &[])
    }

    /// [`Refiner::refine`] that gives up early (returning `converged: false`,
    /// `duplicate_of: Some(i)`) once the iterate is inside the quadratic basin of one of `known`
    /// (full joint vectors): the rest of the iterations would only rediscover it.
    pub fn refine_avoiding(
        &mut self,
        problem: &Problem<'_>,
        x0: &[Real],
        params: &RefineParams,
        known: &[Vec<Real>],
    ) -> Refined {
        let avoid = Avoid {
            known,
            radius: None,
            optima: &[],
        };
        self.run(problem, x0, params, avoid, params.max_iters, true)
    }

    /// [`Refiner::refine_avoiding`] with a basin radius per known solution: the iterate is
    /// given up as soon as it is within `avoid.radius[i]` of solution `i` (per joint), a
    /// radius the caller keeps below that solution's distance to any other root.
    pub(crate) fn refine_near(
        &mut self,
        problem: &Problem<'_>,
        x0: &[Real],
        params: &RefineParams,
        avoid: Avoid<'_>,
    ) -> Refined {
        self.run(problem, x0, params, avoid, params.max_iters, true)
    }

    /// Refinement without the stall abort and with 4× the iterations: drives an abandoned
    /// start down to the local optimum it was creeping towards, so the reported local
    /// optima of an unreachable target are stationary points, not arbitrary iterates.
    pub fn polish(&mut self, problem: &Problem<'_>, x0: &[Real], params: &RefineParams) -> Refined {
        let avoid = Avoid {
            known: &[],
            radius: None,
            optima: &[],
        };
        self.run(problem, x0, params, avoid, 4 * params.max_iters, false)
    }

    /// One polishing step into `self.step`: the least-squares step J⁺r by SVD of the free
    /// columns (singular values below `truncate`·σ_max dropped), not the normal equations,
    /// whose squared condition number would swamp the near-null direction of a
    /// near-singular root. Runs a few times per distinct solution only.
    fn polish_step(&mut self, free: &[usize], rows: usize, r: &[Real; 6], truncate: Real) -> bool {
        let j = DMatrix::from_fn(rows, free.len(), |i, c| self.jac[(i, free[c])]);
        let svd = j.svd(true, true);
        let eps = truncate * svd.singular_values.max();
        self.polish_sigma = svd.singular_values.min();
        match svd.solve(&DVector::from_column_slice(&r[..rows]), eps) {
            Ok(step) if step.iter().all(|v| v.is_finite()) => {
                self.step.copy_from_slice(step.as_slice());
                true
            }
            _ => false,
        }
    }

    /// The trial point x + step (left in `trial`): its pose, residual and squared residual,
    /// with the Jacobian there in `jac_trial`, which costs little more than FK and is what
    /// the next iteration needs when the step is accepted, as it mostly is.
    fn evaluate_step(
        &mut self,
        problem: &Problem<'_>,
        rows: usize,
    ) -> (Isometry3<Real>, [Real; 6], Real) {
        for ((t, x), s) in self.trial.iter_mut().zip(&self.x).zip(&self.step) {
            *t = x + s;
        }
        problem.scatter(&self.trial, &mut self.full);
        let pose = problem
            .chain()
            .jacobian_unchecked(&self.full, &mut self.jac_trial);
        let r = Self::residual(problem, &pose);
        (pose, r, sq(&r[..rows]))
    }

    /// Moves the iterate to the trial point of the last [`Refiner::evaluate_step`].
    fn accept(&mut self) {
        self.x.copy_from_slice(&self.trial);
        std::mem::swap(&mut self.jac, &mut self.jac_trial);
    }

    /// Normal equations on the free columns: A = JᵀJ, g = Jᵀr (above [`WIDE`] free joints
    /// only the diagonal of A, which the damping needs).
    fn normal_equations(&mut self, free: &[usize], rows: usize, r: &[Real; 6]) {
        let m = free.len();
        for (c, &j) in self.cols.iter_mut().zip(free) {
            let col = self.jac.column(j);
            for k in 0..6 {
                c[k] = if k < rows { col[k] } else { 0.0 };
            }
        }
        if m > WIDE {
            for (a, c) in self.cols.iter().enumerate() {
                self.g[a] = dot6(c, r);
                self.a[a] = dot6(c, c);
            }
            return;
        }
        for a in 0..m {
            let ca = &self.cols[a];
            self.g[a] = dot6(ca, r);
            for b in 0..=a {
                let v = dot6(ca, &self.cols[b]);
                self.a[a * m + b] = v;
                self.a[b * m + a] = v;
            }
        }
    }

    fn run(
        &mut self,
        problem: &Problem<'_>,
        x0: &[Real],
        params: &RefineParams,
        avoid: Avoid<'_>,
        max_iters: usize,
        may_abandon: bool,
    ) -> Refined {
        let m = problem.dim();
        let chain = problem.chain();
        let free = problem.free_joints();
        let rows = if problem.is_position_only() { 3 } else { 6 };
        let tight_p = params.position_tol * 1e-3;
        let tight_o = params.orientation_tol * 1e-3;
        let mut evals = 0u64;
        let mut max_iters = max_iters;
        if params.method == RefineMethod::QuasiNewton {
            // eq. 8 by L-BFGS instead of the damped Gauss–Newton loop below; the polish
            // after that loop is the same
            let (x, spent) = quasi_newton::lbfgs(problem, x0, max_iters);
            self.x.copy_from_slice(&x);
            evals += spent;
            max_iters = 0;
        } else {
            self.x.copy_from_slice(x0);
        }
        // Marquardt-scaled: 1e-2 of the diagonal takes fewer trials from a random start
        // than 1e-3 (measured: 11 % fewer FK evaluations on the general 6R, same recall)
        let mut lambda = 1e-2;

        problem.scatter(&self.x, &mut self.full);
        let mut pose = chain.jacobian_unchecked(&self.full, &mut self.jac);
        evals += 1;
        let mut r = Self::residual(problem, &pose);
        let mut cost = sq(&r[..rows]);
        let mut history = [Real::INFINITY; STALL_WINDOW];
        let mut abandoned = false;
        for iter in 0..max_iters {
            // the residual's parts are ΔP and the rotation vector, whose norms are E_P, E_O
            let (e_p, e_o) = (sq(&r[..3]).sqrt(), sq(&r[3..]).sqrt());
            if e_p <= tight_p && e_o <= tight_o {
                break;
            }
            // a start that creeps towards a local minimum (or a singular region) would use
            // all its iterations: give up once the cost has not halved in STALL_WINDOW
            // accepted steps while still far from any solution
            let slot = iter % STALL_WINDOW;
            let stalled =
                iter >= STALL_WINDOW && cost > STALL_RATIO * history[slot] && cost > STALL_FLOOR;
            if may_abandon && stalled {
                abandoned = true;
                break;
            }
            history[slot] = cost;
            let check = if avoid.radius.is_some() {
                BASIN_CHECK
            } else {
                KNOWN_CHECK
            };
            if cost < check && !avoid.known.is_empty() {
                problem.scatter(&self.x, &mut self.full);
                let joints = chain.joints();
                let near = |(i, k): (usize, &Vec<Real>)| match avoid.radius {
                    Some(radius) => same_configuration(joints, k, &self.full, radius[i], radius[i]),
                    None => same_configuration(
                        joints,
                        k,
                        &self.full,
                        params.same_angle,
                        params.same_distance,
                    ),
                };
                if let Some(i) = avoid.known.iter().enumerate().position(near) {
                    return Refined {
                        x: self.x.clone(),
                        error: problem.error_of_pose(&pose),
                        converged: false,
                        duplicate_of: Some(i),
                        abandoned: false,
                        fk_evals: evals,
                    };
                }
            }
            // below the stall floor but near a local optimum a start reached before: it
            // would creep into the same optimum for tens of FK evaluations
            if may_abandon && cost < STALL_FLOOR && cost > OPTIMUM_FLOOR && !avoid.optima.is_empty()
            {
                problem.scatter(&self.x, &mut self.full);
                let joints = chain.joints();
                let rad = OPTIMUM_RADIUS;
                if avoid
                    .optima
                    .iter()
                    .any(|k| same_configuration(joints, k, &self.full, rad, rad))
                {
                    return Refined {
                        x: self.x.clone(),
                        error: problem.error_of_pose(&pose),
                        converged: false,
                        duplicate_of: None,
                        abandoned: true,
                        fk_evals: evals,
                    };
                }
            }
            self.normal_equations(free, rows, &r);
            let mut improved = false;
            for _ in 0..12 {
                let solved = if m > WIDE {
                    solve_wide(&self.cols, &self.a, &r, rows, lambda, &mut self.step)
                } else {
                    solve_damped(&self.a, &self.g, lambda, m, &mut self.step)
                };
                if !solved {
                    lambda *= 4.0;
                    continue;
                }
                let (p_trial, r_trial, c_trial) = self.evaluate_step(problem, rows);
                evals += 1;
                if c_trial < cost {
                    self.accept();
                    (pose, r, cost) = (p_trial, r_trial, c_trial);
                    lambda = (lambda * 0.25).max(1e-12);
                    improved = true;
                    break;
                }
                lambda *= LAMBDA_UP;
            }
            if !improved {
                break; // stalled: a local optimum of the residual
            }
        }
        // in a solution's basin: Gauss–Newton steps to the precision the arithmetic allows,
        // so that acceptance and deduplication judge the root itself, not a point of the
        // flat valley around a near-singular one
        if !abandoned && cost < STALL_FLOOR {
            let mut no_progress = 0;
            let mut damping = POLISH_DAMPING;
            self.polish_sigma = 0.0;
            for _ in 0..POLISH_ITERS {
                let rounding = sq(&r[..3]).sqrt() <= POLISH_FLOOR * self.reach
                    && sq(&r[3..]).sqrt() <= POLISH_FLOOR
                    && self.polish_sigma > POLISH_SIGMA;
                if cost == 0.0 || no_progress >= 2 || rounding {
                    break;
                }
                if !self.polish_step(free, rows, &r, damping) {
                    break;
                }
                let (p_trial, r_trial, c_trial) = self.evaluate_step(problem, rows);
                evals += 1;
                if c_trial < cost {
                    no_progress = if c_trial <= POLISH_PROGRESS * cost {
                        0
                    } else {
                        no_progress + 1
                    };
                    self.accept();
                    (pose, r, cost) = (p_trial, r_trial, c_trial);
                } else {
                    no_progress += 1;
                    damping *= 10.0;
                }
            }
        }
        let error = problem.error_of_pose(&pose);
        Refined {
            x: self.x.clone(),
            converged: error.position <= params.position_tol
                && error.orientation <= params.orientation_tol,
            error,
            duplicate_of: None,
            abandoned,
            fk_evals: evals,
        }
    }
}

fn sq(v: &[Real]) -> Real {
    v.iter().map(|x| x * x).sum()
}

#[inline(always)]
fn dot6(a: &[Real; 6], b: &[Real; 6]) -> Real {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// Above this many free joints the damped step is solved in the task's six dimensions
/// ([`solve_wide`]): O(m) per step instead of the O(m³) Cholesky of the m×m normal
/// equations, which made a 450-joint solve take minutes. Arms up to this size keep the
/// normal equations, and their results, bit for bit.
const WIDE: usize = 12;

/// The step of [`solve_damped`] for a wide Jacobian J (six rows, m ≫ 6 columns `cols`,
/// `diag` = diag(JᵀJ)): with Λ = λ·(diag + 1e-9), (JᵀJ + Λ) s = Jᵀr is
/// s = Λ⁻¹Jᵀ (JΛ⁻¹Jᵀ + I)⁻¹ r (push-through identity), a 6×6 Cholesky. False if the result
/// is not finite.
fn solve_wide(
    cols: &[[Real; 6]],
    diag: &[Real],
    r: &[Real; 6],
    rows: usize,
    lambda: Real,
    s: &mut [Real],
) -> bool {
    let mut mat = Matrix6::<Real>::identity();
    for (c, d) in cols.iter().zip(diag) {
        let w = 1.0 / (lambda * (d + 1e-9));
        for i in 0..rows {
            for j in 0..=i {
                mat[(i, j)] += w * c[i] * c[j];
            }
        }
    }
    for i in 0..6 {
        for j in 0..i {
            mat[(j, i)] = mat[(i, j)];
        }
    }
    let Some(chol) = mat.cholesky() else {
        return false;
    };
    let mut rv = Vector6::from_column_slice(r);
    for v in rv.iter_mut().skip(rows) {
        *v = 0.0;
    }
    let y = chol.solve(&rv);
    let y: [Real; 6] = y.into();
    for ((si, c), d) in s.iter_mut().zip(cols).zip(diag) {
        *si = dot6(c, &y) / (lambda * (d + 1e-9));
    }
    s[..cols.len()].iter().all(|v| v.is_finite())
}

/// Solves (A + λ·(diag(A) + 1e-9)) s = g by Cholesky, in place in `s`; false if not SPD.
/// Marquardt's diagonal scaling keeps the step invariant to joint units (rad vs m).
fn solve_damped(a: &[Real], g: &[Real], lambda: Real, m: usize, s: &mut [Real]) -> bool {
    // it runs once per trial step, as often as FK: stack matrices of a size known at compile
    // time for the usual arms, so that nalgebra's elimination unrolls
    match m {
        6 => cholesky_solve(Const::<6>, a, g, lambda, s),
        7 => cholesky_solve(Const::<7>, a, g, lambda, s),
        5 => cholesky_solve(Const::<5>, a, g, lambda, s),
        4 => cholesky_solve(Const::<4>, a, g, lambda, s),
        3 => cholesky_solve(Const::<3>, a, g, lambda, s),
        _ => cholesky_solve(Dyn(m), a, g, lambda, s),
    }
}

#[inline(always)]
fn cholesky_solve<D: Dim>(d: D, a: &[Real], g: &[Real], lambda: Real, s: &mut [Real]) -> bool
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let m = d.value();
    let mut mat = OMatrix::<Real, D, D>::from_row_slice_generic(d, d, &a[..m * m]);
    for i in 0..m {
        mat[(i, i)] += lambda * (a[i * m + i] + 1e-9);
    }
    let Some(chol) = mat.cholesky() else {
        return false;
    };
    let x = chol.solve(&OVector::<Real, D>::from_column_slice_generic(
        d,
        Const::<1>,
        &g[..m],
    ));
    if !x.iter().all(|v| v.is_finite()) {
        return false;
    }
    s[..m].copy_from_slice(x.as_slice());
    true
}

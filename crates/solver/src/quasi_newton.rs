//! The paper's refinement (section 6.3): a quasi-Newton method on the scalar objective of
//! eq. 8, here argmin's L-BFGS with a Moré–Thuente line search. Offered beside
//! Levenberg–Marquardt as `refine: (method: quasi_newton)`; the same machine-precision
//! polish follows it (see `refine.rs`).

use std::cell::Cell;

use argmin::core::{CostFunction, Error as ArgminError, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use modik_kinematics::nalgebra::{DVector, Matrix6xX};

use crate::Real;
use crate::problem::Problem;

/// L-BFGS history length (argmin's examples and the usual 5–10).
const HISTORY: usize = 7;

/// f = w_p·E_P + w_o·E_O over the free joints, counting FK evaluations.
struct Eq8<'p, 'c> {
    problem: &'p Problem<'c>,
    evals: Cell<u64>,
}

impl CostFunction for Eq8<'_, '_> {
    type Param = DVector<Real>;
    type Output = Real;

    fn cost(&self, x: &Self::Param) -> Result<Real, ArgminError> {
        self.evals.set(self.evals.get() + 1);
        let mut full = self.problem.full_buffer();
        Ok(self.problem.fitness_at(x.as_slice(), &mut full))
    }
}

impl Gradient for Eq8<'_, '_> {
    type Param = DVector<Real>;
    type Gradient = DVector<Real>;

    /// ∇f = −w_p·J_vᵀ·ΔP/‖ΔP‖ − w_o·J_ωᵀ·ω/‖ω‖ with ω the rotation vector of R_t·Rᵀ
    /// (a subgradient where an error is exactly 0).
    fn gradient(&self, x: &Self::Param) -> Result<Self::Gradient, ArgminError> {
        self.evals.set(self.evals.get() + 1);
        let p = self.problem;
        let mut full = p.full_buffer();
        p.scatter(x.as_slice(), &mut full);
        let mut jac = Matrix6xX::zeros(p.chain().dof());
        let pose = p.chain().jacobian_unchecked(&full, &mut jac);
        let t = p.target();
        let dp = t.translation.vector - pose.translation.vector;
        let w = p.orientation_residual(&pose);
        let o = p.objective();
        let up = if dp.norm() > 0.0 {
            dp / dp.norm() * o.w_p
        } else {
            dp
        };
        let uo = if p.is_position_only() || w.norm() == 0.0 {
            w * 0.0
        } else {
            w / w.norm() * o.w_o
        };
        Ok(DVector::from_iterator(
            p.dim(),
            p.free_joints().iter().map(|&i| {
                let c = jac.column(i);
                -(c.rows(0, 3).dot(&up) + c.rows(3, 3).dot(&uo))
            }),
        ))
    }
}

/// At most `max_iters` L-BFGS iterations on eq. 8 from `x0`; the best point and the FK
/// evaluations spent. A line-search failure returns the best point reached so far.
pub(crate) fn lbfgs(problem: &Problem<'_>, x0: &[Real], max_iters: usize) -> (Vec<Real>, u64) {
    let cost = Eq8 {
        problem,
        evals: Cell::new(0),
    };
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), HISTORY);
    let solver = match solver.with_tolerance_grad(1e-14) {
        Ok(s) => s,
        Err(_) => return (x0.to_vec(), 0),
    };
    let run = Executor::new(cost, solver)
        .configure(|s| {
            s.param(DVector::from_column_slice(x0))
                .max_iters(max_iters as u64)
        })
        .run();
    match run {
        Ok(res) => {
            let evals = res.problem.problem.as_ref().map_or(0, |c| c.evals.get());
            let best = res
                .state
                .best_param
                .as_ref()
                .map_or_else(|| x0.to_vec(), |b| b.as_slice().to_vec());
            (best, evals)
        }
        Err(_) => (x0.to_vec(), 0),
    }
}

//! The analytic path inside a solve: [`Mode::Fast`](crate::Mode::Fast) takes it when the
//! (reduced) chain decomposes into closed-form subproblems (`modik-analytic`),
//! [`Mode::Analytic`](crate::Mode::Analytic) always. Its solutions go through the same
//! collector as refinement results: limits mapping, FK acceptance, deduplication. When it
//! finds none (an unreachable target) or a continuum (an exactly singular pose), fast mode
//! runs the numeric search instead, which reports the closest local optima or traces and
//! names the singular family; analytic mode reports what the closed form found:
//! nothing, or samples of the continuum with the degenerate joints named.

use modik_analytic::{Analytic, AnalyticSet, Options};

use crate::collect::Collector;
use crate::error::{Error, Result};
use crate::params::SolveOptions;
use crate::problem::Problem;
use crate::refine::Refined;

/// The closed-form answer of one pose, before it enters the collector.
pub(crate) struct Answer {
    /// `"analytic:<family>"`.
    pub(crate) method: String,
    /// Why the solution set is a continuum, when a subproblem was degenerate.
    pub(crate) continuum: Option<String>,
    /// Polished, FK-checked, distinct solutions (not yet mapped into the limits).
    pub(crate) set: AnalyticSet,
}

/// What the analytic path contributed to a solve.
pub(crate) struct Outcome {
    /// `"analytic:<family>"`.
    pub(crate) method: String,
    /// Whether a degenerate subproblem made the set a continuum (the reason is a note).
    pub(crate) continuum: bool,
    /// Whether the closed form could not vouch for the set being complete (a note says why).
    pub(crate) incomplete: bool,
}

/// Solves `problem` in closed form; `Ok(None)` when the chain does not decompose and the
/// caller may fall back to a numeric mode, an error naming the reason when `forced`.
pub(crate) fn run(
    problem: &Problem<'_>,
    opts: &SolveOptions,
    forced: bool,
) -> Result<Option<Answer>> {
    let not = |reason: String| {
        if forced {
            Err(Error::NotDecomposable { reason })
        } else {
            Ok(None)
        }
    };
    if problem.is_position_only() {
        return not("position-only targets are solved numerically".into());
    }
    let locks = problem.locks();
    let analytic = if forced {
        match Analytic::new(problem.chain(), &locks) {
            Ok(a) => a,
            Err(e) => return not(e.to_string()),
        }
    } else {
        match Analytic::try_new(problem.chain(), &locks) {
            Some(a) => a,
            None => return Ok(None),
        }
    };
    let options = Options {
        position_tol: opts.refine.position_tol,
        orientation_tol: opts.refine.orientation_tol,
        same_angle: opts.refine.same_angle,
    };
    let mut set =
        analytic
            .solve(problem.target(), &options)
            .map_err(|e| Error::NotDecomposable {
                reason: e.to_string(),
            })?;
    Ok(Some(Answer {
        method: analytic.method(),
        continuum: set.continuum.take(),
        set,
    }))
}

impl Answer {
    /// Whether the answer is one fast mode keeps: solutions, no continuum (singular
    /// families are traced and sampled by the numeric path), and an elimination
    /// that vouches for having found them all.
    pub(crate) fn is_regular(&self) -> bool {
        !self.set.solutions.is_empty() && self.continuum.is_none() && !self.set.incomplete
    }

    /// Whether the closed form vouches that the pose has no solution at all (no candidate
    /// survived, no continuum, nothing incomplete).
    pub(crate) fn is_surely_empty(&self) -> bool {
        self.set.solutions.is_empty() && self.continuum.is_none() && !self.set.incomplete
    }

    /// Puts the solutions into the collector like refinement results.
    pub(crate) fn collect(mut self, problem: &Problem<'_>, out: &mut Collector<'_, '_>) -> Outcome {
        out.closed_form(self.set.solutions.len());
        // one buffer for the free values of every solution
        let mut r = Refined {
            x: Vec::with_capacity(problem.dim()),
            error: Default::default(),
            converged: true,
            duplicate_of: None,
            abandoned: false,
            fk_evals: 0,
        };
        for s in std::mem::take(&mut self.set.solutions) {
            r.x.clear();
            r.x.extend(problem.free_joints().iter().map(|&i| s.q[i]));
            r.error = s.error;
            r.fk_evals = 1 + s.polish_steps as u64;
            out.add_closed_form(&r, s.q, s.sigma_min);
        }
        // rejected least-squares candidates cost one FK check each
        out.stats.fk_evaluations += self.set.rejected as u64;
        let continuum = self.continuum.is_some();
        out.notes.extend(self.continuum);
        if self.set.incomplete {
            out.notes.push(format!(
                "{}: the closed form could not vouch for this answer ({}), so the set may be \
                 incomplete; fast mode (`--mode fast`) solves such poses numerically",
                self.method,
                self.set
                    .incomplete_reason
                    .as_deref()
                    .unwrap_or("the elimination lost accuracy")
            ));
        }
        Outcome {
            method: self.method,
            continuum,
            incomplete: self.set.incomplete,
        }
    }
}

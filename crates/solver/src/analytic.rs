//! The analytic path inside a solve: [`Mode::Fast`](crate::Mode::Fast) takes it when the
//! (reduced) chain decomposes into closed-form subproblems (`modik-analytic`),
//! [`Mode::Analytic`](crate::Mode::Analytic) always. Its solutions go through the same
//! collector as refinement results: limits mapping, FK acceptance, deduplication. When it
//! finds none (an unreachable target), fast mode runs the numeric search, which reports the
//! closest local optima; analytic mode reports none.

use modik_analytic::{Analytic, Options};

use crate::collect::Collector;
use crate::error::{Error, Result};
use crate::params::SolveOptions;
use crate::problem::Problem;
use crate::refine::Refined;

/// What the analytic path did.
pub(crate) struct Outcome {
    /// `"analytic:<family>"`.
    pub(crate) method: String,
    /// Whether a degenerate subproblem made the solution set a continuum (the reason is
    /// in the collector's notes).
    pub(crate) continuum: bool,
    /// Solutions found (before limits mapping).
    pub(crate) solutions: usize,
}

/// Solves `problem` in closed form into `out`; `Ok(None)` when the chain does not decompose
/// and the caller may fall back to a numeric mode, an error naming the reason when `forced`.
pub(crate) fn run(
    problem: &Problem<'_>,
    opts: &SolveOptions,
    out: &mut Collector<'_, '_>,
    forced: bool,
) -> Result<Option<Outcome>> {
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
    let set = analytic
        .solve(problem.target(), &options)
        .map_err(|e| Error::NotDecomposable {
            reason: e.to_string(),
        })?;
    for s in &set.solutions {
        out.add(&Refined {
            x: problem.gather(&s.q),
            error: s.error,
            converged: true,
            duplicate_of: None,
            abandoned: false,
            fk_evals: 1 + s.polish_steps as u64,
        });
    }
    // rejected least-squares candidates cost one FK check each
    out.stats.fk_evaluations += set.rejected as u64;
    let continuum = set.continuum.is_some();
    out.notes.extend(set.continuum);
    Ok(Some(Outcome {
        method: format!("analytic:{}", analytic.family().name()),
        continuum,
        solutions: set.solutions.len(),
    }))
}

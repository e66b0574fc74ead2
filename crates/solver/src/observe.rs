//! Watching a solve as it runs, as argmin's `Observe`: progress displays and the tests of
//! the GA's invariants see the generations and refinements of the very run [`crate::solve`]
//! makes.

use crate::niching::Niching;
use crate::refine::Refined;

/// Called by [`crate::solve_with`] after every GA generation and every refinement. Both
/// methods do nothing by default; `()` observes nothing.
///
/// Calls come from the solving thread in a fixed order (refinements that ran in parallel
/// are reported in start order), so an observer sees the same sequence for any thread count.
pub trait Observe {
    /// After GA step 1–2 (generation 0) and after every [`Niching::next_iter`].
    fn on_generation(&mut self, _ga: &Niching<'_, '_>) {}
    /// After every refinement start (including starts abandoned as duplicates).
    fn on_refined(&mut self, _refined: &Refined) {}
}

impl Observe for () {}

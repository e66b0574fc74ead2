//! Gathering refinement results: limits mapping, acceptance, deduplication, the
//! completion statistics and the local optima of unreachable targets.

use modik_kinematics::PoseError;
use modik_kinematics::nalgebra::Matrix6xX;
use rayon::prelude::*;

use crate::Real;
use crate::cluster::wrap_pi;
use crate::observe::Observe;
use crate::params::RefineParams;
use crate::problem::Problem;
use crate::refine::{Avoid, OPTIMUM_FLOOR, Refined, Refiner, STALL_FLOOR};
use crate::singular_family::{self, FAMILY_SIGMA, Family};
use crate::solution::{
    RunStats, SINGULAR_SIGMA, Solution, SolutionKind, SolutionSet, map_free_into_limits,
    map_into_limits, same_configuration,
};
use crate::valley;

const MAX_LOCAL_OPTIMA: usize = 8;
/// Known solutions with σ_min above this end other refinements that come within the
/// identity tolerance early (see [`Collector::add`]).
const KNOWN_EXIT_SIGMA: Real = 1e-3;
/// Two polished points of one root differ by rounding only; farther apart (but within the
/// identity tolerance) they are two roots, a near-double root.
const POLISH_NOISE: Real = 1e-9;
/// A point whose polished E_P (m, per metre of reach) or E_O (rad) stays above this is no
/// root but a near-miss: Gauss–Newton reaches every root, however ill-conditioned, to
/// 1e-15 … 1e-13 (measured on both case sets), while the valley of a near-singular pose
/// has stationary points of the residual at 1e-9 … 1e-6 that pass the user's tolerance.
const UNPOLISHED: Real = 1e-10;
/// Errors at or below this (per metre of reach) are rounding: a root whatever the
/// conditioning.
const MACHINE_FLOOR: Real = 1e-14;
/// Largest remaining Gauss–Newton step (rad or m) of a polished point that is a root; the
/// identity tolerance is 1e-4, true roots polish to ≈ 1e-9 even at σ_min ≈ 1e-7.
const ROOT_STEP: Real = 1e-6;
/// Solutions with σ_min above this have no fold partner to search for (valley.rs checks
/// σ_min/σ_max < 1e-5 itself; σ_max of an arm is of the order of its reach in m).
const FOLD_SIGMA: Real = 1e-4;
/// Valley searches per solve: on a singular family every refined point is a near-miss,
/// and a few dozen searches already find what the family tracing does not.
const MAX_VALLEY_SEARCHES: usize = 64;
/// Local optima closer than this (rad or m per joint) are one optimum: refinement stalls
/// short of the exact stationary point.
const SAME_LOCAL: Real = 1e-2;

/// See [`Collector::parity`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Parity {
    /// Odd, and no solution singular (σ_min ≤ [`SINGULAR_SIGMA`]) or merged with a twin.
    Odd,
    /// Even and non-zero, every solution well-conditioned.
    Even,
    /// Neither.
    Unknown,
}

/// Gathers refined results into deduplicated, in-limit solution lists.
pub(crate) struct Collector<'a, 'o> {
    problem: &'a Problem<'a>,
    params: &'a RefineParams,
    pub(crate) observer: &'o mut dyn Observe,
    solutions: Vec<Solution>,
    local: Vec<Solution>,
    /// Per entry of `local`: reached by abandoned starts only (not a stationary point).
    local_abandoned: Vec<bool>,
    /// Well-conditioned global solutions (full joint vectors) for the known-basin exit of
    /// refinement, and the index in `solutions` of each.
    known: Vec<Vec<Real>>,
    known_index: Vec<usize>,
    /// Per entry of `known`: its basin radius (see [`basin_radius`]).
    known_radius: Vec<Real>,
    /// Whether new solutions go into `known` (not when no refinement follows).
    basin_exit: bool,
    /// Per solution, what the search knows of it.
    found: Vec<Found>,
    /// Stationary local optima with a small residual that starts reached (full vectors).
    optima: Vec<Vec<Real>>,
    pub(crate) stats: RunStats,
    /// Polished points within the tolerances that are no roots (see [`UNPOLISHED`]), and
    /// the largest E_P among them.
    near_misses: usize,
    worst_near_miss: Real,
    /// Near-misses the valley search turned into roots, and the searches made.
    valley_roots: usize,
    valley_searches: usize,
    /// [`UNPOLISHED`] scaled by the chain's reach (rounding grows with the lengths).
    polish_floor: Real,
    /// Sentences for [`SolutionSet::notes`].
    pub(crate) notes: Vec<String>,
    /// Sum and count of E^J over converged centres.
    correction: (Real, usize),
    /// Objective of the best niche centre so far (its errors are E_GA).
    best_centre: Real,
    /// Full joint-vector buffer (the locked values set), made on first use.
    full: Vec<Real>,
    /// Jacobian buffer for σ_min.
    jac: JacobianBuffer,
}

/// What the search knows of one of its solutions.
#[derive(Debug, Clone, Copy)]
struct Found {
    /// How many starts reached it.
    hits: usize,
    /// Two distinct polished roots fell within the identity tolerance.
    merged_roots: bool,
    /// σ_min measured when it was added.
    sigma_at_add: Real,
}

/// A Jacobian buffer made on first use: a closed-form answer, whose checking walks are
/// done, needs none.
struct JacobianBuffer {
    dof: usize,
    jac: Option<Matrix6xX<Real>>,
}

impl JacobianBuffer {
    fn get(&mut self) -> &mut Matrix6xX<Real> {
        let dof = self.dof;
        self.jac.get_or_insert_with(|| Matrix6xX::zeros(dof))
    }
}

impl<'a, 'o> Collector<'a, 'o> {
    pub(crate) fn new(
        problem: &'a Problem<'a>,
        params: &'a RefineParams,
        observer: &'o mut dyn Observe,
    ) -> Collector<'a, 'o> {
        Collector {
            problem,
            params,
            observer,
            solutions: Vec::new(),
            local: Vec::new(),
            local_abandoned: Vec::new(),
            known: Vec::new(),
            known_index: Vec::new(),
            known_radius: Vec::new(),
            basin_exit: true,
            found: Vec::new(),
            optima: Vec::new(),
            stats: RunStats::default(),
            notes: Vec::new(),
            near_misses: 0,
            worst_near_miss: 0.0,
            valley_roots: 0,
            valley_searches: 0,
            polish_floor: UNPOLISHED * problem.chain().lambda_kc().max(1.0),
            correction: (0.0, 0),
            best_centre: Real::INFINITY,
            full: Vec::new(),
            jac: JacobianBuffer {
                dof: problem.chain().dof(),
                jac: None,
            },
        }
    }

    /// Refines every centre (in parallel, results in centre order) and records the
    /// paper's before/after columns.
    pub(crate) fn refine_centres(
        &mut self,
        problem: &Problem<'_>,
        centres: &[Real],
        params: &RefineParams,
    ) {
        let m = problem.dim();
        let results: Vec<(PoseError, Refined)> = centres
            .par_chunks(m)
            .with_min_len(8)
            .map_init(
                || (Refiner::new(problem), problem.full_buffer()),
                |(refiner, full), x| {
                    (
                        problem.error_at(x, full),
                        refiner.refine(problem, x, params),
                    )
                },
            )
            .collect();
        self.stats.niches_ga = results.len();
        for ((before, r), x) in results.iter().zip(centres.chunks(m)) {
            self.stats.fk_evaluations += 1;
            self.add_centre(x, *before, r);
        }
    }

    /// [`Collector::add`] for a start at a GA niche centre: also records the paper's
    /// before-refinement errors E_GA and the joint correction E^J.
    pub(crate) fn add_centre(&mut self, x0: &[Real], before: PoseError, r: &Refined) -> bool {
        // E_GA is the error pair of the single best centre by the objective, not two minima
        let f = self.problem.objective().eval(&before);
        if f < self.best_centre {
            self.best_centre = f;
            self.stats.ga_position_error = Some(before.position);
            self.stats.ga_orientation_error = Some(before.orientation);
        }
        if r.converged {
            let joints = self.problem.chain().joints();
            let d: Real = self
                .problem
                .free_joints()
                .iter()
                .zip(r.x.iter().zip(x0))
                .map(|(&i, (a, b))| {
                    if joints[i].kind.is_rotational() {
                        wrap_pi(a - b).abs()
                    } else {
                        (a - b).abs()
                    }
                })
                .sum();
            self.correction.0 += d / x0.len() as Real;
            self.correction.1 += 1;
        }
        self.add(r)
    }

    /// Good–Turing estimate of the chance that one more start finds a new solution: the
    /// share of starts whose solution no other start has reached.
    /// How many distinct global solutions are known so far.
    pub(crate) fn found(&self) -> usize {
        self.solutions.len()
    }

    pub(crate) fn unseen_mass(&self, starts: usize) -> Real {
        let singletons = self.found.iter().filter(|f| f.hits == 1).count();
        singletons as Real / starts.max(1) as Real
    }

    /// What the parity of the solution count so far can tell (see `even_root_count` in
    /// fast.rs). Odd means a root is missing unless two roots merged into one, so it needs
    /// every solution above the singular threshold and none merged; even stops the search
    /// sooner, so it needs them all well-conditioned (σ_min > [`KNOWN_EXIT_SIGMA`]): near a
    /// singular pose the two roots of a fold are one rare pair, found or missed together.
    /// Nothing found tells nothing: an unreachable target and one whose basins are all rare
    /// look alike.
    pub(crate) fn parity(&self) -> Parity {
        let n = self.solutions.len();
        let lowest = self
            .found
            .iter()
            .map(|f| f.sigma_at_add)
            .fold(Real::INFINITY, Real::min);
        if n == 0 || self.found.iter().any(|f| f.merged_roots) {
            Parity::Unknown
        } else if !n.is_multiple_of(2) && lowest > SINGULAR_SIGMA {
            Parity::Odd
        } else if n.is_multiple_of(2) && lowest > KNOWN_EXIT_SIGMA {
            Parity::Even
        } else {
            Parity::Unknown
        }
    }

    /// The global solutions so far (full joint vectors).
    pub(crate) fn known(&self) -> Avoid<'_> {
        Avoid {
            known: &self.known,
            radius: Some(&self.known_radius),
            optima: &self.optima,
        }
    }

    /// Whether the polished point `q` with pose error `e` is a root: its error is at the
    /// arithmetic's floor, or below [`UNPOLISHED`] with the Gauss–Newton step it would still
    /// take, ‖r‖/σ_min, below [`ROOT_STEP`]: near a fold a point 1e-3 rad from the root can
    /// have E_P 1e-10 (σ_min ≈ 1e-7), and only the step size tells it from the root.
    /// `sigma` is σ_min at `q` when known.
    fn is_root(&self, q: &[Real], e: &PoseError, sigma: Option<Real>) -> bool {
        if e.position > self.polish_floor || e.orientation > UNPOLISHED {
            return false;
        }
        // both ≤ 1e-4 here: no overflow, and what underflows is below the floor anyway
        let r = (e.position * e.position + e.orientation * e.orientation).sqrt();
        r <= MACHINE_FLOOR * self.polish_floor / UNPOLISHED
            || r <= ROOT_STEP * sigma.unwrap_or_else(|| self.problem.sigma_min(q))
    }

    /// Near a fold the two branches of a root pair share one flat valley, and the starts
    /// may have found only one: search each ill-conditioned solution's valley for the
    /// others (see valley.rs).
    fn add_fold_partners(&mut self) {
        // σ_min was measured when each solution was added: well-conditioned roots (all of a
        // regular pose) cost nothing here
        let roots: Vec<Vec<Real>> = self
            .solutions
            .iter()
            .filter(|s| s.sigma_min.is_nan() || s.sigma_min <= FOLD_SIGMA)
            .map(|s| s.q.clone())
            .collect();
        for q in roots {
            let (found, evals) = valley::partners(self.problem, &self.problem.gather(&q));
            self.stats.fk_evaluations += evals;
            if self.full.is_empty() {
                self.full = self.problem.full_buffer();
            }
            for x in found {
                self.problem.scatter(&x, &mut self.full);
                let pose = self.problem.chain().fk_unchecked(&self.full);
                let error = self.problem.error_of_pose(&pose);
                let r = Refined {
                    converged: error.position <= self.params.position_tol
                        && error.orientation <= self.params.orientation_tol,
                    x,
                    error,
                    duplicate_of: None,
                    abandoned: false,
                    fk_evals: 0,
                };
                if r.converged && self.add(&r) {
                    self.valley_roots += 1;
                }
            }
        }
    }

    /// The root in the valley through the near-miss `q` (full, in limits), its error and
    /// the FK evaluations spent; `None` when there is no fold to follow or the root falls
    /// outside the limits.
    fn follow_valley(&self, q: &[Real]) -> Option<(Vec<Real>, PoseError, u64)> {
        let found = valley::descend(self.problem, &self.problem.gather(q))?;
        let mut full = q.to_vec();
        self.problem.scatter(&found.x, &mut full);
        let mut root = map_into_limits(self.problem, &full)?;
        for (i, v) in self.problem.locked() {
            root[i] = v;
        }
        let error = self
            .problem
            .error_of_pose(&self.problem.chain().fk_unchecked(&root));
        Some((root, error, found.fk_evals + 1))
    }

    /// The closed form brings `n` solutions and no refinement follows: room for them, and
    /// no known-basin bookkeeping (it only serves later refinement starts).
    pub(crate) fn closed_form(&mut self, n: usize) {
        self.solutions.reserve(n);
        self.found.reserve(n);
        self.basin_exit = false;
    }

    /// Adds one refinement; true when it is a new global solution.
    pub(crate) fn add(&mut self, r: &Refined) -> bool {
        self.add_checked(r, None)
    }

    /// Adds a closed-form solution `q` (full, locked joints at their values, free ones `r.x`)
    /// whose error `r.error` and σ_min `sigma` were measured at `q` by the walk that checked
    /// it: `q` is mapped into the limits in place, and when that leaves it as it is no walk
    /// is repeated.
    pub(crate) fn add_closed_form(&mut self, r: &Refined, q: Vec<Real>, sigma: Real) -> bool {
        self.add_checked(r, Some((q, sigma)))
    }

    /// [`Collector::add`], with the closed form's full vector and σ_min at it when known.
    fn add_checked(&mut self, r: &Refined, closed: Option<(Vec<Real>, Real)>) -> bool {
        self.observer.on_refined(r);
        self.stats.refinements += 1;
        self.stats.fk_evaluations += r.fk_evals;
        if let Some(i) = r.duplicate_of {
            self.found[self.known_index[i]].hits += 1;
            return false;
        }
        let mapped = match closed {
            Some((mut q, sigma)) => map_free_into_limits(self.problem, &mut q)
                // a closed-form solution the limits left alone was measured where it is
                // reported
                .map(|moved| (q, (!moved).then_some(sigma))),
            None => {
                if self.full.is_empty() {
                    self.full = self.problem.full_buffer();
                }
                self.problem.scatter(&r.x, &mut self.full);
                // a stationary local optimum with a small residual: later starts creeping
                // into it stop early (refine.rs, OPTIMUM_RADIUS)
                let cost = r.error.position.powi(2) + r.error.orientation.powi(2);
                if !r.converged && !r.abandoned && cost < STALL_FLOOR && cost > OPTIMUM_FLOOR {
                    self.optima.push(self.full.clone());
                }
                map_into_limits(self.problem, &self.full).map(|mut q| {
                    // locked joints keep the value the user gave, not a wrapped equivalent
                    for (i, v) in self.problem.locked() {
                        q[i] = v;
                    }
                    (q, None)
                })
            }
        };
        let Some((mut q, mut sigma)) = mapped else {
            if r.converged {
                self.stats.out_of_limits += 1;
            }
            return false;
        };
        // a converged point is likely a new solution, whose σ_min needs the Jacobian: the
        // same walk gives the pose (bit-identical to FK), and one walk is saved
        let chain = self.problem.chain();
        let mut jac_at_q = r.converged && sigma.is_none();
        let mut error = if sigma.is_some() {
            r.error
        } else if jac_at_q {
            self.problem
                .error_of_pose(&chain.jacobian_unchecked(&q, self.jac.get()))
        } else {
            self.problem.error_of_pose(&chain.fk_unchecked(&q))
        };
        let within = error.position <= self.params.position_tol
            && error.orientation <= self.params.orientation_tol;
        let mut polished = self.is_root(&q, &error, sigma);
        if within && !polished && self.valley_searches < MAX_VALLEY_SEARCHES {
            // a near-miss on the floor of a near-singular valley: follow the valley to its
            // root rather than report the point (see valley.rs)
            self.valley_searches += 1;
            if let Some((root, root_error, evals)) = self.follow_valley(&q) {
                self.stats.fk_evaluations += evals;
                if self.is_root(&root, &root_error, None) {
                    (q, error, polished) = (root, root_error, true);
                    (jac_at_q, sigma) = (false, None);
                    self.valley_roots += 1;
                }
            }
        }
        let converged = within && polished;
        if within && !polished {
            self.near_misses += 1;
            self.worst_near_miss = self.worst_near_miss.max(error.position);
        }
        let kind = if converged {
            SolutionKind::Global
        } else {
            SolutionKind::LocalOptimum
        };
        // conditioning: a new global solution's here, the rest by `finish` for those kept
        let sol = Solution {
            q,
            error,
            kind,
            sigma_min: Real::NAN,
            singular: false,
            family: None,
        };
        if converged {
            let (ang, dist) = (self.params.same_angle, self.params.same_distance);
            match insert_distinct(self.problem, &mut self.solutions, sol, ang, dist) {
                None => {
                    // near a singular configuration a second root may lie just beyond the
                    // identity tolerance, inside what the known-basin exit would call this
                    // one's basin: only well-conditioned solutions stop other starts early
                    let index = self.solutions.len() - 1;
                    let s = &mut self.solutions[index];
                    s.sigma_min = if let Some(known) = sigma {
                        known
                    } else if jac_at_q {
                        self.problem.sigma_min_of(self.jac.get())
                    } else {
                        self.problem.sigma_min_with(&s.q, self.jac.get())
                    };
                    if self.basin_exit && s.sigma_min > KNOWN_EXIT_SIGMA {
                        self.known_radius.push(basin_radius(s.sigma_min));
                        self.known.push(s.q.clone());
                        self.known_index.push(index);
                    }
                    self.found.push(Found {
                        hits: 1,
                        merged_roots: false,
                        sigma_at_add: self.solutions[index].sigma_min,
                    });
                    true
                }
                Some((i, other)) => {
                    self.found[i].hits += 1;
                    let joints = self.problem.chain().joints();
                    let noise = POLISH_NOISE;
                    if !same_configuration(joints, &other.q, &self.solutions[i].q, noise, noise) {
                        self.found[i].merged_roots = true;
                    }
                    false
                }
            }
        } else {
            match insert_distinct(self.problem, &mut self.local, sol, SAME_LOCAL, SAME_LOCAL) {
                None => self.local_abandoned.push(r.abandoned),
                Some((i, _)) => self.local_abandoned[i] &= r.abandoned,
            }
            false
        }
    }

    /// The singular families through the solutions (none for a redundant problem, whose
    /// solutions are a continuum anyway).
    fn singular_families(&self) -> Vec<Family> {
        let problem = self.problem;
        let mut families: Vec<Family> = Vec::new();
        if problem.is_redundant() {
            return families;
        }
        for s in &self.solutions {
            if s.sigma_min > FAMILY_SIGMA || families.iter().any(|f| f.contains(problem, &s.q)) {
                continue;
            }
            if let Some(f) = singular_family::trace(problem, self.params, s) {
                families.push(f);
            }
        }
        families
    }

    /// The solution set, its method named `method` (`"numeric"`, `"analytic:<family>"`).
    pub(crate) fn finish(mut self, method: String) -> SolutionSet {
        let objective = *self.problem.objective();
        let score = |s: &Solution| objective.eval(&s.error);
        if self.solutions.is_empty() {
            // nothing reached the target: polish the best candidates into true local optima
            let mut order: Vec<usize> = (0..self.local.len()).collect();
            order.sort_by(|&a, &b| score(&self.local[a]).total_cmp(&score(&self.local[b])));
            let candidates: Vec<Vec<Real>> = order
                .iter()
                .take(2 * MAX_LOCAL_OPTIMA)
                .map(|&i| self.problem.gather(&self.local[i].q))
                .collect();
            self.local.clear();
            self.local_abandoned.clear();
            let mut refiner = Refiner::new(self.problem);
            for x in candidates {
                let r = refiner.polish(self.problem, &x, self.params);
                self.add(&r);
            }
        } else {
            // beside real solutions, only stationary points count as local optima
            let keep = std::mem::take(&mut self.local_abandoned);
            let mut k = keep.iter();
            self.local.retain(|_| !*k.next().unwrap_or(&true));
        }
        self.add_fold_partners();
        let problem = self.problem;
        for (s, found) in self.solutions.iter_mut().zip(&self.found) {
            // NaN: replaced by a more accurate equal after `add` measured it
            if s.sigma_min.is_nan() {
                s.sigma_min = problem.sigma_min(&s.q);
            }
            s.singular = s.sigma_min <= SINGULAR_SIGMA || found.merged_roots;
        }
        // the points found on a singular family give way to spread samples of it
        let families = self.singular_families();
        let mut found = self.found.iter();
        let mut twins = 0usize;
        self.solutions.retain(|s| {
            let merged = found.next().is_some_and(|f| f.merged_roots);
            let keep = !families.iter().any(|f| f.contains(problem, &s.q));
            twins += usize::from(keep && merged);
            keep
        });
        for f in &families {
            let samples = f.samples(singular_family::SAMPLES);
            self.notes.push(format!(
                "{}; the {} solutions listed for it are samples of the family",
                f.cause,
                samples.len()
            ));
            for q in samples {
                let error = problem.error_of_pose(&problem.chain().fk_unchecked(&q));
                self.solutions.push(Solution {
                    sigma_min: problem.sigma_min(&q),
                    q,
                    error,
                    kind: SolutionKind::Global,
                    singular: true,
                    family: None,
                });
            }
        }
        for s in &mut self.local {
            s.sigma_min = problem.sigma_min(&s.q);
            s.singular = s.sigma_min <= SINGULAR_SIGMA;
        }
        if twins > 0 {
            self.notes.push(format!(
                "{} double root(s): two branches closer than the identity tolerance ({} rad) \
                 reported once, marked singular",
                twins, self.params.same_angle
            ));
        }
        if self.valley_roots > 0 {
            self.notes.push(format!(
                "near-singular pose: {} refined point(s) stalled in the flat valley of the \
                 residual and were followed along it to a root",
                self.valley_roots
            ));
        }
        if self.near_misses > 0 {
            self.notes.push(format!(
                "{} refined point(s) met the tolerances but stalled at E_P up to {:.1e} m when \
                 polished: near-misses in the valley of a near-singular pose, not solutions \
                 (the best are listed as local optima)",
                self.near_misses, self.worst_near_miss
            ));
        }
        // sort on values rounded to 1e-6: equal joints that differ by refinement noise
        // must not decide the order
        sort_by_rounded_joints(&mut self.solutions);
        self.local.sort_by(|a, b| score(a).total_cmp(&score(b)));
        self.local.truncate(MAX_LOCAL_OPTIMA);
        self.stats.niches_nm = self.solutions.len();
        self.stats.near_misses = self.near_misses;
        if self.correction.1 > 0 {
            self.stats.joint_correction = Some(self.correction.0 / self.correction.1 as Real);
        }
        SolutionSet {
            continuum: self.problem.is_redundant() || !families.is_empty(),
            method,
            incomplete: false,
            families: Vec::new(),
            solutions: self.solutions,
            local_optima: self.local,
            notes: self.notes,
            stats: self.stats,
        }
    }
}

/// Sorts `list` (full joint vectors, one length) by the joint values rounded to 1e-6
/// (lexicographic, stable), each key computed once into one buffer.
pub(crate) fn sort_by_rounded_joints(list: &mut [Solution]) {
    let Some(n) = list.first().map(|s| s.q.len()) else {
        return;
    };
    debug_assert!(list.iter().all(|s| s.q.len() == n));
    // the nearest integer by the 1.5·2⁵² shift (|v|·1e6 stays far below 2⁵¹: joint values
    // are bounded by 1e6); `round` is a libm call on the baseline x86-64 target
    const SHIFT: Real = 6_755_399_441_055_744.0;
    let key = |v: &Real| ((v * 1e6 + SHIFT) - SHIFT) as i64;
    if list.len() <= SMALL_SORT {
        // a closed-form answer's few solutions: keys made per comparison cost less than
        // the two buffers (the standard library sorts this few without allocating)
        list.sort_by(|a, b| a.q.iter().map(key).cmp(b.q.iter().map(key)));
        return;
    }
    let mut keys = Vec::with_capacity(list.len() * n);
    for s in list.iter() {
        keys.extend(s.q.iter().map(key));
    }
    let mut order: Vec<usize> = (0..list.len()).collect();
    order.sort_by(|&a, &b| keys[a * n..(a + 1) * n].cmp(&keys[b * n..(b + 1) * n]));
    // apply the permutation in place: position k takes the element at order[k]
    for k in 0..order.len() {
        let mut from = order[k];
        while from < k {
            from = order[from];
        }
        list.swap(k, from);
    }
}

/// Lists up to this long are sorted without key buffers.
const SMALL_SORT: usize = 16;

/// Basin radii are this times σ_min …
const BASIN_KAPPA: Real = 1.0;
/// … and at most this (rad, or m, per joint).
const BASIN_MAX: Real = 0.2;

/// The radius around a known solution with smallest singular value `sigma` within which a
/// refinement iterate is taken to converge to it. Any other root lies at least 2σ_min/L
/// away (L: Lipschitz constant of the Jacobian), so κ = 1 assumes L ≤ 2 within
/// [`BASIN_MAX`]; recall on the ground-truth and near-singular cases (10 seeds) is what
/// checks it.
fn basin_radius(sigma: Real) -> Real {
    (BASIN_KAPPA * sigma).min(BASIN_MAX)
}

/// Inserts `sol` unless an equal one ([`same_configuration`]) is there; keeps the more
/// accurate of two equals. Returns the index of the equal entry and the one of the two not
/// kept, `None` when `sol` was new.
pub(crate) fn insert_distinct(
    problem: &Problem<'_>,
    list: &mut Vec<Solution>,
    sol: Solution,
    same_angle: Real,
    same_distance: Real,
) -> Option<(usize, Solution)> {
    let joints = problem.chain().joints();
    let same = |a: &[Real], b: &[Real]| same_configuration(joints, a, b, same_angle, same_distance);
    match list.iter().position(|s| same(&s.q, &sol.q)) {
        Some(i) => {
            let score = |e: &PoseError| e.position + e.orientation;
            if score(&sol.error) < score(&list[i].error) {
                Some((i, std::mem::replace(&mut list[i], sol)))
            } else {
                Some((i, sol))
            }
        }
        None => {
            list.push(sol);
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn sorting_by_rounded_joints_matches_a_stable_sort_by_the_key_vectors() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        // both sides of SMALL_SORT
        for len in 0..40 {
            for _ in 0..50 {
                // few distinct values, so equal keys (stability) and ties on the first joints
                let list: Vec<Solution> = (0..len)
                    .map(|i| Solution {
                        q: (0..3)
                            .map(|_| rng.random_range(0..3) as Real * 0.5)
                            .collect(),
                        error: PoseError::default(),
                        kind: SolutionKind::Global,
                        sigma_min: i as Real,
                        singular: false,
                        family: None,
                    })
                    .collect();
                let mut expected = list.clone();
                expected.sort_by_cached_key(|s| {
                    s.q.iter()
                        .map(|v| (v * 1e6).round() as i64)
                        .collect::<Vec<_>>()
                });
                let mut sorted = list;
                sort_by_rounded_joints(&mut sorted);
                assert_eq!(sorted, expected);
            }
        }
    }
}

//! [`Analytic`]: classify once, then answer poses: closed-form candidates, Newton polish,
//! FK check, deduplication.

use modik_kinematics::nalgebra::{Isometry3, Matrix6, Matrix6xX, Vector6};
use modik_kinematics::{
    Chain, Frame, PoseError, free_columns, pose_error, sigma_min_of_columns_into,
};

use std::cell::{Cell, RefCell};
use std::sync::Arc;

use crate::Real;
use crate::axes::Tolerance;
use crate::classify;
use crate::error::{Error, Result};
use crate::family::general_6r::Band;
use crate::family::{self, Candidates, Degeneracy, Raw, SAMPLES};
use crate::plan::{Family, Plan};
use crate::poe::{self, Screw};

/// Newton polish stops once both residuals are below this (m, rad): the precision f64
/// arithmetic allows for robot-sized chains. Closed-form answers usually start there.
const POLISHED: Real = 1e-12;
/// σ_min (rad or m per unit of the pose error) below which a solution counts as near a
/// double root for the parity of the general 6R's count (the Piper-like pose of
/// `tests/data/closed_form_fallbacks` has one at 8.2e-4).
const NEAR_DOUBLE: Real = 5e-3;
/// Newton steps per candidate at most (quadratic convergence needs 2–3 from 1e-6).
const MAX_POLISH: usize = 12;
/// A virtual joint's angle (rad) up to which a 6R candidate is polished as one of the
/// chain's: exactly 0 at a pose the chain reaches, small for a target within the
/// tolerances of its reachable set; the polish on the real joints decides.
const VIRTUAL_ZERO: Real = 1e-3;
/// How far (rad) from 0 a 5R's virtual joint is proved to have no solution before a pose
/// is called out of reach without the elimination: a quarter more than [`VIRTUAL_ZERO`],
/// so that no candidate the elimination would have kept is lost to the rounding of its
/// angles (≤ 1e-6 rad even at near-double roots).
const CERTIFIED_VIRTUAL: Real = 1.25 * VIRTUAL_ZERO;
/// Classifications each thread keeps (the oldest gives way): a solve of many poses, a
/// sweep's KC after KC, classify each chain once.
const CACHED: usize = 8;

/// What identifies a classification: the chain ([`Chain::id`]), the locks and the
/// tolerances.
#[derive(Debug, PartialEq)]
struct Key {
    chain: u64,
    locks: Vec<(usize, u64)>,
    tol: Tolerance,
}

thread_local! {
    /// Recent classifications; `None`: the chain does not decompose.
    static CLASSIFIED: RefCell<Vec<(Key, Option<Arc<Classified>>)>> =
        const { RefCell::new(Vec::new()) };
    /// The buffers of the last solve on this thread: a pose's answer takes a few
    /// microseconds, of which fresh buffers would be a tenth.
    static SCRATCH: Cell<Option<Scratch>> = const { Cell::new(None) };
}

/// Buffers one solve uses and returns ([`SCRATCH`]).
#[derive(Default)]
struct Scratch {
    /// The closed form's candidates.
    raw: Vec<Raw>,
    /// Per solution, the free Jacobian its σ_min is read from.
    columns: Vec<[[Real; 6]; 6]>,
    /// Per solution: whether a certain root of an elimination gave it.
    from_sure_root: Vec<bool>,
    /// Per solution, σ_min.
    sigma: Vec<Real>,
    polish: Option<Polish>,
}

/// Acceptance and identity tolerances of [`Analytic::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// A candidate is a solution when its polished E_P ≤ this, m (default: 1e-6).
    pub position_tol: Real,
    /// ... and its polished E_O ≤ this, rad (default: 1e-6).
    pub orientation_tol: Real,
    /// Two solutions are one when every joint differs by ≤ this modulo 2π, rad
    /// (default: 1e-4, `docs/architecture.md#units-and-conventions`).
    pub same_angle: Real,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            position_tol: 1e-6,
            orientation_tol: 1e-6,
            same_angle: 1e-4,
        }
    }
}

/// One analytic solution.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticSolution {
    /// Full joint vector in chain order (locked joints at their values; rotational angles
    /// in [−π, π) up to the polish's small steps, not mapped into the limits).
    pub q: Vec<Real>,
    /// E_P and E_O by FK after polishing.
    pub error: PoseError,
    /// Some subproblem answered in the least-squares sense (a tangency: two branches meet,
    /// or a near miss the polish turned into a solution).
    pub least_squares: bool,
    /// Newton steps the polish took (0: the closed form was already below 1e-12 m and rad).
    pub polish_steps: usize,
    /// Smallest singular value of the Jacobian of the free joints at `q`
    /// ([`modik_kinematics::sigma_min`]), from the walk that checked the pose.
    pub sigma_min: Real,
}

/// Everything one pose gave.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnalyticSet {
    /// Distinct solutions within the tolerances.
    pub solutions: Vec<AnalyticSolution>,
    /// `Some(note)` when the solution set is a continuum (a subproblem had infinitely many
    /// solutions): the solutions are then samples of each family, and the note names the
    /// joints involved.
    pub continuum: Option<String>,
    /// Closed-form candidates before polishing and deduplication.
    pub candidates: usize,
    /// Candidates the polish could not bring within the tolerances (least-squares answers
    /// of unreachable sub-steps).
    pub rejected: usize,
    /// The family's elimination cannot vouch that `solutions` is every solution at this
    /// pose (the general 6R near an exceptional pose: a certain root the polish rejected, an
    /// odd count where regular roots come in pairs, an ill-conditioned eigenproblem).
    /// Fast mode then solves the pose numerically.
    pub incomplete: bool,
    /// Why the answer is [`incomplete`](AnalyticSet::incomplete): which formulations were
    /// tried and what failed.
    pub incomplete_reason: Option<String>,
}

/// A chain (with locks) classified into a closed-form [`Family`], ready to answer poses.
///
/// Borrows the chain, which stays shared and read-only; `solve` takes `&self`, so one
/// `Analytic` serves any number of threads.
#[derive(Debug, Clone)]
pub struct Analytic<'a> {
    chain: &'a Chain,
    /// Shared with the per-thread cache of classifications.
    c: Arc<Classified>,
}

/// What classifying a chain with its locks gives: everything [`Analytic`] holds but the
/// chain itself.
#[derive(Debug)]
struct Classified {
    free: Vec<usize>,
    template: Vec<Real>,
    plan: Plan,
    /// The screws in solving order (reversed when the plan is), virtual ones included.
    screws: Vec<Screw>,
    /// Per screw in chain order, the index into `free` of its joint; `None` for the virtual
    /// joints that complete a 4- or 5-joint chain to a 6R (a 6R solution with them at 0 is
    /// one of the chain).
    layout: Vec<Option<usize>>,
    home_inv: Frame,
    /// For a 5R solved as a general 6R: the 5R completed with its virtual joint second, in
    /// chain order, and completed with it fifth, read backwards (second again); each to be
    /// solved for `g` or for `g⁻¹` ([`Analytic::out_of_reach`]).
    reach_proof: Vec<([Screw; 6], bool)>,
}

impl<'a> Analytic<'a> {
    /// Classifies `chain` with `locks` (joint index, value) held, with the default
    /// [`Tolerance`].
    pub fn new(chain: &'a Chain, locks: &[(usize, Real)]) -> Result<Analytic<'a>> {
        Analytic::with_tolerance(chain, locks, &Tolerance::default())
    }

    /// [`Analytic::new`] that only says whether the chain decomposes: no reason text is
    /// built, so the cheap check for callers that fall back to a numeric solver.
    #[must_use]
    pub fn try_new(chain: &'a Chain, locks: &[(usize, Real)]) -> Option<Analytic<'a>> {
        Analytic::build(chain, locks, &Tolerance::default(), false).ok()
    }

    /// [`Analytic::new`] with explicit classification tolerances.
    pub fn with_tolerance(
        chain: &'a Chain,
        locks: &[(usize, Real)],
        tol: &Tolerance,
    ) -> Result<Analytic<'a>> {
        Analytic::build(chain, locks, tol, true)
    }

    /// The cached classification of `chain` with `locks` and `tol`, else a new one (cached
    /// when it succeeds or when `explain` is off, so a chain that does not decompose is not
    /// classified again for each pose either).
    fn build(
        chain: &'a Chain,
        locks: &[(usize, Real)],
        tol: &Tolerance,
        explain: bool,
    ) -> Result<Analytic<'a>> {
        let key = Key {
            chain: chain.id(),
            locks: locks.iter().map(|&(i, v)| (i, v.to_bits())).collect(),
            tol: *tol,
        };
        let cached = CLASSIFIED.with_borrow(|cache| {
            cache
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, c)| c.clone())
        });
        let c = match cached {
            Some(Some(c)) => c,
            Some(None) if !explain => {
                return Err(Error::NotDecomposable {
                    reason: String::new(),
                });
            }
            _ => {
                let built = Analytic::classify(chain, locks, tol, explain).map(Arc::new);
                if built.is_ok() || !explain {
                    let value = built.as_ref().ok().cloned();
                    CLASSIFIED.with_borrow_mut(|cache| {
                        if cache.len() == CACHED {
                            cache.remove(0);
                        }
                        cache.push((key, value));
                    });
                }
                built?
            }
        };
        Ok(Analytic { chain, c })
    }

    fn classify(
        chain: &Chain,
        locks: &[(usize, Real)],
        tol: &Tolerance,
        explain: bool,
    ) -> Result<Classified> {
        let dof = chain.dof();
        let mut template = vec![0.0; dof];
        for &(index, value) in locks {
            if index >= dof {
                return Err(Error::LockIndex { index, dof });
            }
            template[index] = value;
        }
        let free: Vec<usize> = (0..dof)
            .filter(|i| !locks.iter().any(|(j, _)| j == i))
            .collect();
        let poe = poe::poe(chain, &template, &free);
        let name = |k: usize| chain.joints()[free[k]].name.as_str();
        if let Some(i) = classify::collinear_pair(&poe.screws, tol) {
            return Err(Error::NotDecomposable {
                reason: format!(
                    "joints `{}` and `{}` turn about one line (the chain loses a degree of \
                     freedom)",
                    name(i),
                    name(i + 1)
                ),
            });
        }
        let direct = classify::classify(&poe.screws, tol)
            .map(|p| (p, poe.screws.clone(), (0..free.len()).map(Some).collect()));
        let completed = || {
            classify::first_completion(&poe.screws, tol, |c| {
                classify::classify(&c.screws, tol).map(|p| (p, c.screws, c.layout))
            })
        };
        let Some((mut plan, mut screws, layout)) = direct.or_else(completed) else {
            return Err(Error::NotDecomposable {
                reason: if explain {
                    classify::explain(&poe.screws, tol)
                } else {
                    String::new()
                },
            });
        };
        if let Some(k) = poe.screws.iter().position(|x| x.prismatic) {
            let j = &chain.joints()[free[k]];
            // the reversed chain runs each joint backwards
            plan.travel = if plan.reversed {
                (-j.upper, -j.lower)
            } else {
                (j.lower, j.upper)
            };
        }
        if plan.reversed {
            screws.reverse();
        }
        let virtual_joints = layout.iter().filter(|x| x.is_none()).count();
        let reach_proof = if plan.family == Family::General6R && virtual_joints == 1 {
            let fifth = classify::virtual_fifth(&poe.screws, tol);
            vec![
                (classify::virtual_second(&poe.screws, tol), false),
                (family::general_6r::backwards(&fifth), true),
            ]
        } else {
            Vec::new()
        };
        Ok(Classified {
            free,
            template,
            plan,
            screws,
            layout,
            home_inv: poe.home.inverse(),
            reach_proof,
        })
    }

    /// The family.
    #[must_use]
    pub fn family(&self) -> Family {
        self.c.plan.family
    }

    /// Virtual joints that complete the chain to a 6R (1 for a 5R, 2 for a 4R that no
    /// 4-joint family fits, else 0): the chain is solved as that 6R, keeping the solutions
    /// with them at 0.
    #[must_use]
    pub fn virtual_joints(&self) -> usize {
        self.c.layout.iter().filter(|x| x.is_none()).count()
    }

    /// The family's name, with `+N-virtual` when virtual joints complete the chain:
    /// `"method": "analytic:<name>"`.
    #[must_use]
    pub fn name(&self) -> String {
        let mut name = String::new();
        self.name_into(&mut name);
        name
    }

    /// `"analytic:<name>"` ([`Analytic::name`]): the solver's `method`, in one allocation.
    #[must_use]
    pub fn method(&self) -> String {
        let mut method = String::with_capacity(48);
        method.push_str("analytic:");
        self.name_into(&mut method);
        method
    }

    fn name_into(&self, out: &mut String) {
        out.push_str(self.c.plan.family.name());
        match self.virtual_joints() {
            0 => {}
            n => {
                use std::fmt::Write;
                let _ = write!(out, "+{n}-virtual");
            }
        }
    }

    /// Whether the family's structure sits at the base, so the chain is solved reversed
    /// (e.g. a spherical "wrist" at joints 1–3).
    #[must_use]
    pub fn reversed(&self) -> bool {
        self.c.plan.reversed
    }

    /// The chain.
    #[must_use]
    pub fn chain(&self) -> &'a Chain {
        self.chain
    }

    /// One line for humans: family, joints, subproblems.
    #[must_use]
    pub fn describe(&self) -> String {
        let names: Vec<&str> = (0..self.c.screws.len())
            .map(|k| self.joint_name(k))
            .collect();
        let completed = match self.virtual_joints() {
            0 => String::new(),
            n => format!(
                ", the {} free joints completed to a 6R by {n} virtual joint{} (solutions \
                 with {} at 0)",
                self.c.free.len(),
                if n == 1 { "" } else { "s" },
                if n == 1 { "it" } else { "them" }
            ),
        };
        format!(
            "{}{}{completed} (joints in solving order: {}; {})",
            self.c.plan.family.name(),
            if self.c.plan.reversed {
                ", structure at the base: solved from the tip"
            } else {
                ""
            },
            names.join(", "),
            self.c.plan.family.subproblems()
        )
    }

    /// Name of the joint at solve-order position `k` (`virtual` for a virtual joint).
    fn joint_name(&self, k: usize) -> &str {
        match self.chain_index(k) {
            Some(i) => &self.chain.joints()[i].name,
            None => "virtual",
        }
    }

    /// Chain index of solve-order position `k`; `None` for a virtual joint.
    fn chain_index(&self, k: usize) -> Option<usize> {
        let m = self.c.screws.len();
        let i = if self.c.plan.reversed { m - 1 - k } else { k };
        self.c.layout[i].map(|f| self.c.free[f])
    }

    /// Every solution of the tip pose `target`.
    pub fn solve(&self, target: &Isometry3<Real>, opts: &Options) -> Result<AnalyticSet> {
        let finite = target.translation.vector.iter().all(|v| v.is_finite())
            && target.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(Error::NonFiniteTarget);
        }
        let g = Frame::from_isometry(target).mul(&self.c.home_inv);
        if self.out_of_reach(&g) {
            return Ok(AnalyticSet {
                solutions: Vec::new(),
                candidates: 0,
                continuum: None,
                rejected: 0,
                incomplete: false,
                incomplete_reason: None,
            });
        }
        let g = if self.c.plan.reversed { g.inverse() } else { g };
        self.eliminate(target, &g, opts)
    }

    /// Whether a 5R solved as a general 6R provably has no solution at `g` (the motion
    /// `e1⋯e5` asked for, in chain order): no solution of its completion with the virtual
    /// joint second has that joint within [`CERTIFIED_VIRTUAL`] of 0. Most poses are out
    /// of a 5R's reach, and this proof (its coefficients and one 12×12 LU, ~4 µs) costs a
    /// seventh of the elimination's eigenproblem. The virtual joint goes second whatever
    /// completion the solve uses: numbered with it third, the elimination starts with the
    /// 5R's last and first joints, a pair the target moves apart, never a module kit's
    /// parallel or intersecting neighbours that defeat it. Where its bound is too loose, the
    /// completion with the virtual joint fifth, read backwards, tries the same (it starts
    /// with the first and last joints); where `M` is singular in the band, a solution is
    /// likely there and neither is tried further.
    fn out_of_reach(&self, g: &Frame) -> bool {
        for (s, inverse) in &self.c.reach_proof {
            let g = if *inverse { g.inverse() } else { *g };
            match family::general_6r::no_solution_near_zero(s, &g, 1, CERTIFIED_VIRTUAL) {
                Band::Empty => return true,
                // a solution is likely there, which no other completion can rule out
                Band::Singular => return false,
                Band::Unknown => {}
            }
        }
        false
    }

    /// [`Analytic::solve`] by the family's formulations (`g`: the target in solve order).
    fn eliminate(
        &self,
        target: &Isometry3<Real>,
        g: &Frame,
        opts: &Options,
    ) -> Result<AnalyticSet> {
        // a formulation whose answer the checks below cannot vouch for gives way to the next
        // (the general 6R's other numberings of the loop); if none can, the first answer
        let mut from = 0;
        let mut first: Option<AnalyticSet> = None;
        // taken, not borrowed, so that a solve nested in this one would get fresh buffers
        let mut scratch = SCRATCH.take().unwrap_or_default();
        loop {
            let mut raw = std::mem::take(&mut scratch.raw);
            raw.clear();
            let mut cands = Candidates {
                raw,
                degeneracy: None,
                incomplete: false,
                why: None,
            };
            let used = family::solve(&self.c.plan, &self.c.screws, g, from, &mut cands);
            let set = self.accept(target, opts, &cands, &mut scratch);
            scratch.raw = cands.raw;
            let Some(at) = used.filter(|_| set.incomplete) else {
                SCRATCH.set(Some(scratch));
                return Ok(match first {
                    Some(mut f) if set.incomplete => {
                        f.incomplete_reason = Some(format!(
                            "none of the {} numberings of the loop gave an answer the \
                             elimination can vouch for (the first: {})",
                            family::general_6r::NUMBERINGS,
                            f.incomplete_reason.as_deref().unwrap_or("unknown")
                        ));
                        f
                    }
                    _ => set,
                });
            };
            first.get_or_insert(set);
            from = at + 1;
        }
    }

    /// Polishes, FK-checks and deduplicates the candidates of one formulation, and decides
    /// whether the answer can be vouched for.
    fn accept(
        &self,
        target: &Isometry3<Real>,
        opts: &Options,
        cands: &Candidates,
        scratch: &mut Scratch,
    ) -> AnalyticSet {
        let mut out = AnalyticSet {
            solutions: Vec::with_capacity(cands.raw.len()),
            candidates: cands.raw.len(),
            continuum: cands.degeneracy.map(|d| self.note(d)),
            rejected: 0,
            incomplete: cands.incomplete,
            incomplete_reason: cands.why.filter(|_| cands.incomplete).map(String::from),
        };
        let polish = scratch
            .polish
            .get_or_insert_with(|| Polish::new(self.chain.dof()));
        polish.reset(self.chain.dof());
        // per solution, the free Jacobian its σ_min is read from (all at once, at the end)
        let columns = &mut scratch.columns;
        columns.clear();
        // per solution: whether a certain root of an elimination gave it
        let from_sure_root = &mut scratch.from_sure_root;
        from_sure_root.clear();
        // a certain root told apart as spurious (see `own_solution`)
        let mut spurious_twin = false;
        for raw in &cands.raw {
            // a 6R solution with a virtual joint off 0 is none of the chain's
            let Some(mut q) = self.chain_vector(raw) else {
                continue;
            };
            if q.iter().any(|v| !v.is_finite()) {
                out.rejected += 1;
                if raw.sure {
                    unvouched(&mut out, "a certain root gave no finite joint vector");
                }
                continue;
            }
            let (error, steps) = polish.run(self.chain, &self.c.free, target, &mut q);
            if error.position > opts.position_tol || error.orientation > opts.orientation_tol {
                out.rejected += 1;
                if raw.sure {
                    unvouched(&mut out, "the polish rejected a certain root");
                }
                continue;
            }
            let cols = polish.columns(self.chain, &self.c.free, &q);
            let sol = AnalyticSolution {
                sigma_min: Real::NAN,
                q,
                error,
                least_squares: raw.least_squares,
                polish_steps: steps,
            };
            let (at, new) =
                self.insert_distinct(&mut out.solutions, columns, sol, cols, opts.same_angle);
            if new {
                from_sure_root.push(raw.sure);
            } else if raw.sure && from_sure_root[at] {
                // two distinct real roots of an elimination polished into one solution: one
                // of them stood for a solution that is now missing, unless no solution has
                // its eliminated angle at all (a spurious root near a true one, which close
                // to a singular pose the deflation can leave)
                match self.own_solution(raw, target, opts, polish) {
                    Some(Own::Spurious) => spurious_twin = true,
                    Some(Own::Solution(sol, cols)) => {
                        let (_, new) = self.insert_distinct(
                            &mut out.solutions,
                            columns,
                            sol,
                            cols,
                            opts.same_angle,
                        );
                        if new {
                            from_sure_root.push(true);
                        } else {
                            unvouched(&mut out, "two certain roots polished into one solution");
                        }
                    }
                    None => unvouched(&mut out, "two certain roots polished into one solution"),
                }
            } else {
                from_sure_root[at] |= raw.sure;
            }
        }
        sigma_min_of_columns_into(columns, 6, self.c.free.len(), &mut scratch.sigma);
        for (s, &v) in out.solutions.iter_mut().zip(&scratch.sigma) {
            s.sigma_min = v;
        }
        // a full-turn 6R's map onto poses has even mod-2 degree: regular roots come in
        // pairs, so an odd count means a missed or a double root; a double root is a
        // solution at a singular configuration, so with one that near singular (where a
        // spurious twin was just told apart) the count may be odd
        if self.c.plan.family == Family::General6R
            && self.virtual_joints() == 0
            && out.solutions.len() % 2 == 1
            && !(spurious_twin && self.any_near_singular(&out.solutions))
        {
            unvouched(
                &mut out,
                "an odd number of solutions, where regular roots pair up",
            );
        }
        out
    }

    /// The chain's joint vector of a candidate in solve order (reversed: joint k of the
    /// solve order is chain joint m−1−k, angle negated), rotational angles in [−π, π) as
    /// the solver reports them; `None` when a virtual joint is off 0 (a 6R solution that is
    /// none of the chain's).
    fn chain_vector(&self, raw: &Raw) -> Option<Vec<Real>> {
        let mut q = self.c.template.clone();
        let joints = self.chain.joints();
        for k in 0..self.c.screws.len() {
            let v = if self.c.plan.reversed {
                -raw.q[k]
            } else {
                raw.q[k]
            };
            match self.chain_index(k) {
                Some(i) if joints[i].kind.is_rotational() => q[i] = modik_kinematics::wrap_pi(v),
                Some(i) => q[i] = v,
                None if modik_kinematics::wrap_pi(v).abs() > VIRTUAL_ZERO => return None,
                None => {}
            }
        }
        Some(q)
    }

    /// For a root of an elimination whose polish went to another root's solution: the
    /// solution at the root's own eliminated angle (the other joints polished with that one
    /// held), or `Spurious` when no configuration with that angle reaches the target;
    /// `None` when the root is not one of an elimination or its joint is not the chain's.
    fn own_solution(
        &self,
        raw: &Raw,
        target: &Isometry3<Real>,
        opts: &Options,
        polish: &mut Polish,
    ) -> Option<Own> {
        let held = self.chain_index(raw.eliminated?)?;
        let mut q = self.chain_vector(raw)?;
        let others: Vec<usize> = self.c.free.iter().copied().filter(|&i| i != held).collect();
        let (error, _) = polish.run(self.chain, &others, target, &mut q);
        if error.position > opts.position_tol || error.orientation > opts.orientation_tol {
            return Some(Own::Spurious);
        }
        let (error, steps) = polish.run(self.chain, &self.c.free, target, &mut q);
        let cols = polish.columns(self.chain, &self.c.free, &q);
        let sol = AnalyticSolution {
            sigma_min: Real::NAN,
            q,
            error,
            least_squares: false,
            polish_steps: steps,
        };
        Some(Own::Solution(sol, cols))
    }

    /// Whether a solution's Jacobian (free joints) has σ_min below [`NEAR_DOUBLE`]: where
    /// two solutions meet in a double root.
    fn any_near_singular(&self, solutions: &[AnalyticSolution]) -> bool {
        solutions.iter().any(|s| s.sigma_min < NEAR_DOUBLE)
    }

    fn note(&self, d: Degeneracy) -> String {
        match d {
            Degeneracy::Aligned(a, b) => format!(
                "singular: the axes of joints `{}` and `{}` are aligned, so only a combination \
                 of their angles is fixed; the solutions are {SAMPLES} samples of each family",
                self.joint_name(a),
                self.joint_name(b)
            ),
            Degeneracy::OnAxis(a) => format!(
                "singular: the point the joints after `{}` must reach lies on its axis, so its \
                 angle is free; the solutions are {SAMPLES} samples of each family",
                self.joint_name(a)
            ),
        }
    }

    /// Adds `sol` (free Jacobian `cols`) unless it is one already in `list` (then keeps
    /// the better polished of the two); returns the index it went to, and whether it was
    /// new. `columns` holds the free Jacobian of each of `list`.
    fn insert_distinct(
        &self,
        list: &mut Vec<AnalyticSolution>,
        columns: &mut Vec<[[Real; 6]; 6]>,
        sol: AnalyticSolution,
        cols: [[Real; 6]; 6],
        tol: Real,
    ) -> (usize, bool) {
        let joints = self.chain.joints();
        let same = |a: &[Real], b: &[Real]| {
            a.iter().zip(b).zip(joints).all(|((x, y), j)| {
                let d = x - y;
                if j.kind.is_rotational() {
                    // the remainder only matters beyond ±π
                    (d.abs() <= std::f64::consts::PI && d.abs() <= tol)
                        || modik_kinematics::wrap_pi(d).abs() <= tol
                } else {
                    d.abs() <= tol
                }
            })
        };
        let score = |e: &PoseError| e.position + e.orientation;
        match list.iter().position(|s| same(&s.q, &sol.q)) {
            Some(i) => {
                if score(&sol.error) < score(&list[i].error) {
                    list[i] = sol;
                    columns[i] = cols;
                }
                (i, false)
            }
            None => {
                list.push(sol);
                columns.push(cols);
                (list.len() - 1, true)
            }
        }
    }
}

/// What a root's own eliminated angle gives (see `Analytic::own_solution`).
// a return value, moved once and never stored: boxing would cost an allocation
#[allow(clippy::large_enum_variant)]
enum Own {
    /// No configuration with that angle reaches the target.
    Spurious,
    /// A solution with that angle, and its free Jacobian.
    Solution(AnalyticSolution, [[Real; 6]; 6]),
}

/// Marks `set` incomplete for `why` (the first reason stays).
fn unvouched(set: &mut AnalyticSet, why: &str) {
    set.incomplete = true;
    set.incomplete_reason.get_or_insert_with(|| why.to_string());
}

/// Buffers for the Newton polish.
struct Polish {
    /// The geometric Jacobian of every joint: its walk also gives the pose (bit-identical
    /// to FK), so the check of a candidate leaves what its σ_min needs.
    jac: Matrix6xX<Real>,
    /// Whether `jac` is the Jacobian at the configuration the last `run` ended at.
    current: bool,
}

impl Polish {
    fn new(dof: usize) -> Polish {
        Polish {
            jac: Matrix6xX::zeros(dof),
            current: false,
        }
    }

    /// Ready for a chain of `dof` joints, with no Jacobian current.
    fn reset(&mut self, dof: usize) {
        if self.jac.ncols() != dof {
            self.jac = Matrix6xX::zeros(dof);
        }
        self.current = false;
    }

    /// The Jacobian of the `free` joints at `q`, the configuration the last `run` ended at
    /// ([`free_columns`]).
    fn columns(&mut self, chain: &Chain, free: &[usize], q: &[Real]) -> [[Real; 6]; 6] {
        if !self.current {
            chain.jacobian_unchecked(q, &mut self.jac);
            self.current = true;
        }
        free_columns(&self.jac, 6, free)
    }

    /// Newton (Gauss–Newton for fewer than 6 free joints) on the 6-D pose residual until
    /// it is below [`POLISHED`] or stops decreasing. Returns the final error and steps.
    fn run(
        &mut self,
        chain: &Chain,
        free: &[usize],
        target: &Isometry3<Real>,
        q: &mut [Real],
    ) -> (PoseError, usize) {
        let mut pose = chain.jacobian_unchecked(q, &mut self.jac);
        self.current = true;
        let mut err = pose_error(target, &pose);
        let mut steps = 0;
        while steps < MAX_POLISH && (err.position > POLISHED || err.orientation > POLISHED) {
            let r = residual(target, &pose);
            if !self.current {
                chain.jacobian_unchecked(q, &mut self.jac);
                self.current = true;
            }
            let mut j = Matrix6::zeros();
            for (c, &i) in free.iter().enumerate() {
                j.set_column(c, &self.jac.column(i));
            }
            // Newton where the Jacobian is regular; near a singularity (or with fewer than 6
            // free joints) a truncated-SVD Gauss–Newton step, which does not overshoot
            // along the near-null direction
            let newton = if free.len() == 6 {
                j.lu().solve(&r)
            } else {
                None
            };
            let svd = || {
                let svd = j.svd(true, true);
                let cut = 1e-10 * svd.singular_values.max();
                svd.solve(&r, cut).ok()
            };
            let mut improved = None;
            for step in [newton, None] {
                let Some(step) = step.or_else(svd) else { break };
                let mut trial_q = [0.0; 6];
                for (c, &i) in free.iter().enumerate() {
                    trial_q[c] = q[i] + step[c];
                }
                let mut saved = [0.0; 6];
                for (c, &i) in free.iter().enumerate() {
                    saved[c] = q[i];
                    q[i] = trial_q[c];
                }
                let trial = chain.fk_unchecked(q);
                let e = pose_error(target, &trial);
                if e.position + e.orientation < err.position + err.orientation {
                    improved = Some((trial, e));
                    break;
                }
                for (&i, &v) in free.iter().zip(&saved) {
                    q[i] = v;
                }
                if newton.is_none() {
                    break;
                }
            }
            let Some((trial, e)) = improved else { break };
            self.current = false;
            pose = trial;
            err = e;
            steps += 1;
        }
        (err, steps)
    }
}

/// `[ΔP; rotation vector of R_t·Rᵀ]`, the residual the geometric Jacobian linearises.
fn residual(target: &Isometry3<Real>, pose: &Isometry3<Real>) -> Vector6<Real> {
    let dp = target.translation.vector - pose.translation.vector;
    let w = (target.rotation * pose.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_chains::load;

    /// A 5R solved as a general 6R, at poses of the 6R it comes from (out of the 5R's
    /// reach but for a 5-dimensional set) and at its own FK poses: where the proof says
    /// "out of reach", the elimination finds no solution either, and at the 5R's own poses
    /// it never says so. It must also say so for most poses, or it saves nothing.
    #[test]
    fn a_pose_proved_out_of_a_5r_s_reach_has_no_solution_by_the_elimination() {
        use rand::{RngExt, SeedableRng};
        let mut tried = 0;
        for rel in [
            "tests/data/cases/gen6r/robot.urdf",
            "tests/data/robots/wmrr_kc144000013.urdf",
            "tests/data/robots/wmrr_kc608000001.urdf",
        ] {
            let chain = load(rel);
            for lock in 0..6 {
                let locks = [(lock, 0.7)];
                let a = Analytic::new(&chain, &locks).unwrap();
                if a.c.reach_proof.is_empty() {
                    continue;
                }
                tried += 1;
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(lock as u64);
                let mut proved = 0;
                for n in 0..60 {
                    let mut q: Vec<Real> = (0..6)
                        .map(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
                        .collect();
                    let own = n % 4 == 0;
                    if own {
                        q[lock] = 0.7;
                    }
                    let target = chain.fk(&q).unwrap();
                    let g = Frame::from_isometry(&target).mul(&a.c.home_inv);
                    let out = a.out_of_reach(&g);
                    let g_solve = if a.c.plan.reversed { g.inverse() } else { g };
                    let set = a.eliminate(&target, &g_solve, &Options::default()).unwrap();
                    if own {
                        assert!(!out, "{rel} lock {lock}, pose {n}: its own FK pose");
                        assert!(!set.solutions.is_empty() || set.incomplete);
                    } else if out {
                        proved += 1;
                        assert!(
                            set.solutions.is_empty(),
                            "{rel} lock {lock}, pose {n}: proved out of reach, yet {:?}",
                            set.solutions
                        );
                    }
                }
                eprintln!("{rel} lock {lock}: {proved} of 45 proved out of reach");
                assert!(proved >= 30, "{rel} lock {lock}: {proved} of 45 proved");
            }
        }
        assert!(tried >= 6, "{tried} locked chains solved as a general 6R");
    }
}

//! The filter chain of one KC: reach bound → IK (through the cache) → FK check on the KC's
//! own chain → collision-free count → (optional) static torque within the effort limits.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use modik_collision::{CollisionChecker, CollisionOptions, Obstacles};
use modik_dynamics::{Dynamics, DynamicsData, ModelOptions, gravity_torques};
use modik_kinematics::nalgebra::Vector3;
use modik_kinematics::{Chain, JointKind};
use modik_solver::{SelfMotionFamily, SolveOptions, solve};

use crate::Real;
use crate::candidates::Built;
use crate::error::Result;
use crate::key::{ChainKey, point_seed};
use crate::table::{KcRow, PointRow};
use crate::task::{Target, Task};
use crate::{CollisionSettings, SweepOptions};

/// Slack of the reach bound (m) on top of the solver's position tolerance: the bound is
/// computed from rounded URDF numbers.
const REACH_SLACK: Real = 1e-9;

/// How far (m) a joint origin may lie from an earlier joint's axis line and still count as
/// on it (the slack of the bound grows by twice the distances).
const ON_AXIS: Real = 1e-9;

/// The reach bound of one KC, computed once per KC.
///
/// Every test is a necessary condition for a solution within the solver's tolerances, so
/// a rejected point has none (exact: no reachable point is dropped). The centre is the
/// *fixed origin*: the origin of the deepest joint that no joint before it moves (every
/// joint before it rotational, the origin on each of their axis lines: the first joint's
/// origin, or further out when the first joints are coaxial or their axes meet there, as
/// in `base rot rot pivot`, whose pivot origin stays put):
/// - the tip is within the link lengths after the fixed origin (λ-style, the tool offset
///   included) plus the travel of prismatic joints, of the fixed origin;
/// - for a pose target and a revolute last joint, the last joint's origin — fixed by the
///   target pose alone, since the joint turns about an axis through it — is within the link
///   lengths between the fixed origin and the last joint (the tool offset does not count),
///   and no nearer than the longest of them minus the others (reverse triangle inequality);
/// - for a pose target and a chain of revolute joints, the last two joints seen from the
///   tip ([`Wrist`]): the origin of the joint two before the last can only be on the torus
///   those two joints sweep about the fixed last joint's origin, and its distance from the
///   fixed origin is bounded by the joints between (exactly when there are at most two).
#[derive(Debug)]
pub(crate) struct Reach {
    centre: Vector3<Real>,
    reach: Real,
    /// Origin of the last joint's frame in the tip frame; `None` when the last joint is
    /// prismatic (its origin then moves with it).
    wrist_in_tip: Option<Vector3<Real>>,
    /// Most and fewest distance between the fixed and the last joint's origin.
    wrist_max: Real,
    wrist_min: Real,
    /// How far the fixed origin may move after all (m): twice its distances to the axes.
    drift: Real,
    /// The last joints seen from a pose target; `None` with a prismatic joint.
    wrist: Option<Wrist>,
}

/// Where the last joints of a revolute chain can put the points of the *meeting* joint's
/// axis — the joint two before the last, or the fixed origin's joint when that is later —
/// for a pose target, against how far from the fixed origin the joints before can put them.
///
/// A pose target fixes the tip frame, so the last joint's origin and axis; the joint before
/// turns with it about that axis, and a point of the meeting joint's axis (which no turn of
/// the meeting joint moves) turns about the joint before's axis. So each such point lies on
/// a torus fixed by the target (a circle or a point with fewer joints after it), while the
/// fixed origin sees it at a distance in a range the joints between allow: some point of
/// the torus must be at such a distance. The meeting origin and points of its axis on
/// either side are tested, each a necessary condition; points apart on the axis see the
/// axis's direction, which the origin alone does not.
#[derive(Debug, Clone)]
struct Wrist {
    /// The last joint's origin and axis in the tip frame.
    last: (Vector3<Real>, Vector3<Real>),
    probes: [Probe; PROBES.len()],
}

/// Where the points of the meeting axis are tested: their offsets (m) from its origin.
const PROBES: [Real; 3] = [0.0, 0.3, -0.3];

/// One point of the meeting axis, as [`Wrist`] tests it.
#[derive(Debug, Clone, Copy)]
struct Probe {
    /// Where the last joints can put it, in the tip frame at the last joint's zero.
    set: ProbeSet,
    /// Fewest and most distance from the fixed origin at any angles of the joints between.
    lo: Real,
    hi: Real,
    /// Farthest any point of the set lies from the last joint's origin (m).
    spread: Real,
}

#[derive(Debug, Clone, Copy)]
enum ProbeSet {
    /// On the last axis: fixed.
    Point(Vector3<Real>),
    /// Turned about the last axis only: centre, axis, radius.
    Circle(Vector3<Real>, Vector3<Real>, Real),
    /// A circle about the joint before the last, turned about the last axis.
    Torus(Vector3<Real>, Vector3<Real>, Real),
}

/// Fewest and most distance from point `x` to the circle of centre `c`, unit axis `n` and
/// radius `r`.
fn circle_distances(
    x: &Vector3<Real>,
    c: &Vector3<Real>,
    n: &Vector3<Real>,
    r: Real,
) -> (Real, Real) {
    let v = x - c;
    let h = n.dot(&v);
    let rho = (v - n * h).norm();
    (
        (h * h + (rho - r).powi(2)).sqrt(),
        (h * h + (rho + r).powi(2)).sqrt(),
    )
}

/// Arcs the search of [`somewhere_at_most`] starts from.
const ARCS: usize = 16;

/// Per depth of the arc search: an arc's half width, and the cosine and sine of half of it
/// (how far its halves' centres lie from its own).
static HALVES: std::sync::LazyLock<[(Real, Real, Real); 48]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|d| {
        let h = std::f64::consts::PI / ARCS as Real * (0.5 as Real).powi(d as i32);
        let (sin, cos) = (h / 2.0).sin_cos();
        (h, cos, sin)
    })
});

/// Cosine and sine of the centres of the first arcs.
static STARTS: std::sync::LazyLock<[(Real, Real); ARCS]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|i| {
        let (sin, cos) = ((2 * i + 1) as Real * std::f64::consts::PI / ARCS as Real).sin_cos();
        (cos, sin)
    })
});

/// Whether `g(cos θ, sin θ) ≤ level` for some angle θ, where `g` changes by at most `lip`
/// per radian: `false` only when every angle is shown above the level (branch and bound
/// over arcs, depth first, the centres turned by the angle-sum formulas rather than
/// evaluated anew); undecided after a fixed budget of evaluations counts as `true`.
fn somewhere_at_most(g: impl Fn(Real, Real) -> Real, lip: Real, level: Real) -> bool {
    const BUDGET: usize = 2048;
    /// `Some(true)`: a point at most the level; `None`: the budget ran out
    fn arc(
        g: &impl Fn(Real, Real) -> Real,
        (lip, level): (Real, Real),
        (c, s, depth): (Real, Real, usize),
        evaluations: &mut usize,
    ) -> Option<bool> {
        let v = g(c, s);
        *evaluations += 1;
        if v <= level {
            return Some(true);
        }
        let halves = &*HALVES;
        let (h, ch, sh) = halves[depth];
        if v - lip * h > level {
            return Some(false);
        }
        if *evaluations >= BUDGET || depth + 1 >= halves.len() {
            return None;
        }
        for (c, s) in [
            (c * ch + s * sh, s * ch - c * sh),
            (c * ch - s * sh, s * ch + c * sh),
        ] {
            if arc(g, (lip, level), (c, s, depth + 1), evaluations) != Some(false) {
                return Some(true);
            }
        }
        Some(false)
    }
    let mut evaluations = 0;
    STARTS
        .iter()
        .any(|&(c, s)| arc(&g, (lip, level), (c, s, 0), &mut evaluations) != Some(false))
}

/// The circle point `x` makes about the line through `o` along unit `a`: centre, radius.
fn circle_about(o: &Vector3<Real>, a: &Vector3<Real>, x: &Vector3<Real>) -> (Vector3<Real>, Real) {
    let c = o + a * a.dot(&(x - o));
    (c, (x - c).norm())
}

impl Wrist {
    /// The wrist of revolute `joints` (at rest, base frame) with tip frame `tip`, whose
    /// fixed origin is joint `k`'s.
    fn of(
        joints: &[RestJoint],
        tip: &modik_kinematics::nalgebra::Isometry3<Real>,
        k: usize,
    ) -> Option<Wrist> {
        let n = joints.len();
        if n == 0 || joints.iter().any(|j| !j.rotational) {
            return None;
        }
        let m = k.max(n.saturating_sub(3));
        let origin = |i: usize| joints[i].origin;
        let seg = |i: usize| (origin(i + 1) - origin(i)).norm();
        let in_tip = |x: &Vector3<Real>| tip.inverse_transform_point(&(*x).into()).coords;
        let w = in_tip(&origin(n - 1));
        let a = tip.inverse_transform_vector(&joints[n - 1].axis);
        let probe = |offset: Real| {
            let x = origin(m) + joints[m].axis * offset;
            // the joints between the fixed origin and the point: exact through the first that
            // moves it (one turn about an axis), then the link lengths
            let (lo, hi) = if m <= k + 1 {
                let d = (x - origin(k)).norm();
                (d, d)
            } else {
                let j = &joints[k + 1];
                let y = if m == k + 2 { x } else { origin(k + 2) };
                let (c, r) = circle_about(&j.origin, &j.axis, &y);
                let (mut lo, mut hi) = circle_distances(&origin(k), &c, &j.axis, r);
                let rest = (k + 2..m)
                    .map(seg)
                    .chain((m > k + 2).then(|| (x - origin(m - 1)).norm()));
                for l in rest {
                    lo = (lo - l).max(l - hi).max(0.0);
                    hi += l;
                }
                (lo, hi)
            };
            let xt = in_tip(&x);
            let (set, spread) = if m == n - 1 {
                (ProbeSet::Point(xt), 0.0)
            } else if m == n - 2 {
                let (c, r) = circle_about(&w, &a, &xt);
                (ProbeSet::Circle(c, a, r), (xt - w).norm())
            } else {
                let p = in_tip(&origin(n - 2));
                let b = tip.inverse_transform_vector(&joints[n - 2].axis);
                let (c, r) = circle_about(&p, &b, &xt);
                (ProbeSet::Torus(c, b, r), (p - w).norm() + (xt - p).norm())
            };
            Probe {
                set,
                lo,
                hi,
                spread,
            }
        };
        Some(Wrist {
            last: (w, a),
            probes: PROBES.map(probe),
        })
    }

    /// Whether every probe's set, for a target whose tip frame puts the fixed origin at `f`
    /// (tip frame), has a point at a distance in its `[lo − slack, hi + slack]` from it;
    /// `slack(spread, hi)` is the slack of a probe.
    fn admits(&self, f: &Vector3<Real>, slack: impl Fn(Real, Real) -> Real) -> bool {
        self.probes.iter().all(|probe| {
            let s = slack(probe.spread, probe.hi);
            probe.admits(&self.last, f, probe.lo - s, probe.hi + s)
        })
    }
}

impl Probe {
    fn admits(
        &self,
        (w, a): &(Vector3<Real>, Vector3<Real>),
        f: &Vector3<Real>,
        low: Real,
        high: Real,
    ) -> bool {
        match self.set {
            ProbeSet::Point(x) => {
                let d = (f - x).norm();
                d >= low && d <= high
            }
            ProbeSet::Circle(c, n, r) => {
                let (near, far) = circle_distances(f, &c, &n, r);
                near <= high && far >= low
            }
            ProbeSet::Torus(c, n, r) => {
                // the torus turns about the last axis: turn the fixed origin the other way,
                // to w + u∥ + u⊥ cos θ − (a × u) sin θ, whose offset v from the circle's
                // centre has |v|² and its height along the circle's axis linear in cos θ
                // and sin θ
                let u = f - w;
                let along = a * a.dot(&u);
                let (across, side) = (u - along, a.cross(&u));
                let e = w + along - c;
                let (q0, q1, q2) = (
                    e.norm_squared() + across.norm_squared(),
                    2.0 * e.dot(&across),
                    2.0 * e.dot(&side),
                );
                let (h0, h1, h2) = (n.dot(&e), n.dot(&across), n.dot(&side));
                let distances = |cos: Real, sin: Real| {
                    let v2 = q0 + q1 * cos - q2 * sin;
                    let h = h0 + h1 * cos - h2 * sin;
                    let rho = (v2 - h * h).max(0.0).sqrt();
                    (
                        (v2 + r * r - 2.0 * r * rho).max(0.0).sqrt(),
                        (v2 + r * r + 2.0 * r * rho).max(0.0).sqrt(),
                    )
                };
                // a turn by δ moves the torus's points, or the turned origin, by at most
                // their distance from the axis times δ
                let lip = self.spread.min(across.norm());
                somewhere_at_most(|c, s| distances(c, s).0, lip, high)
                    && (low <= 0.0 || somewhere_at_most(|c, s| -distances(c, s).1, lip, -low))
            }
        }
    }
}

/// The slack of a reach test: the solver's position (m) and orientation (rad) tolerances,
/// and the rounding slack (m per m of the radius) of the numbers the bound comes from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Within {
    pub(crate) position: Real,
    pub(crate) orientation: Real,
    pub(crate) relative: Real,
}

impl Within {
    pub(crate) fn new(position: Real, orientation: Real, relative: Real) -> Within {
        Within {
            position,
            orientation,
            relative,
        }
    }
}

/// A joint at rest (q = 0) in the base frame, as [`Reach`] sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RestJoint {
    /// The joint frame's origin (on the axis).
    pub(crate) origin: Vector3<Real>,
    /// The axis direction (unit).
    pub(crate) axis: Vector3<Real>,
    /// Revolute or continuous (else prismatic).
    pub(crate) rotational: bool,
    /// The largest travel of a prismatic joint (m), 0 for a rotational one.
    pub(crate) travel: Real,
}

impl Reach {
    pub(crate) fn of(chain: &Chain) -> Reach {
        // origins and axis directions in the base frame at q = 0
        let mut frame = modik_kinematics::nalgebra::Isometry3::identity();
        let joints: Vec<RestJoint> = chain
            .joints()
            .iter()
            .map(|j| {
                frame *= j.origin;
                let prismatic = j.kind == JointKind::Prismatic;
                RestJoint {
                    origin: frame.translation.vector,
                    axis: frame.rotation * j.axis.into_inner(),
                    rotational: j.kind.is_rotational(),
                    travel: if prismatic {
                        j.lower.abs().max(j.upper.abs())
                    } else {
                        0.0
                    },
                }
            })
            .collect();
        Reach::of_rest(&joints, &(frame * chain.tip_offset()))
    }

    /// The bound of a chain given by its joints at rest and its tip frame at rest (base
    /// frame): what [`Reach::of`] computes from a [`Chain`], for a chain not built yet.
    pub(crate) fn of_rest(
        joints: &[RestJoint],
        tip: &modik_kinematics::nalgebra::Isometry3<Real>,
    ) -> Reach {
        // a rotation leaves the points of its axis line where they are, and an origin on
        // the lines of every earlier joint stays on them as they turn
        let (mut fixed, mut drift): (usize, Real) = (0, 0.0);
        for k in 1..joints.len() {
            if !joints[k - 1].rotational {
                break;
            }
            let mut on_axes = true;
            let mut sum = 0.0;
            for i in 0..k {
                let v = joints[k].origin - joints[i].origin;
                let d = (v - joints[i].axis * joints[i].axis.dot(&v)).norm();
                on_axes &= d <= ON_AXIS;
                sum += d;
            }
            if on_axes {
                fixed = k;
                drift = 2.0 * sum;
            }
        }
        // the link lengths after the fixed origin: consecutive joint origins' distances
        let (mut sum, mut longest): (Real, Real) = (0.0, 0.0);
        for w in joints.get(fixed..).unwrap_or_default().windows(2) {
            let l = (w[1].origin - w[0].origin).norm();
            sum += l;
            longest = longest.max(l);
        }
        let travel: Real = joints.iter().skip(fixed).map(|j| j.travel).sum();
        let last = joints.last();
        // from the last joint's origin, or from the base without joints
        let tip_length =
            (tip.translation.vector - last.map_or_else(Vector3::zeros, |j| j.origin)).norm();
        Reach {
            centre: joints.get(fixed).map(|j| j.origin).unwrap_or_default(),
            reach: sum + tip_length + travel,
            wrist_in_tip: last
                .filter(|j| j.rotational)
                .map(|j| tip.inverse_transform_point(&j.origin.into()).coords),
            wrist_max: sum + travel,
            wrist_min: (2.0 * longest - sum - travel).max(0.0),
            drift,
            wrist: Wrist::of(joints, tip, fixed),
        }
    }

    /// Whether `target` passes the bound, with the solver's tolerances `tol_p` (m) and
    /// `tol_o` (rad): a tip pose within them moves the wrist point by at most
    /// `tol_p + tol_o·|wrist offset|`.
    pub(crate) fn admits(&self, target: &Target, tol_p: Real, tol_o: Real) -> bool {
        self.admits_within(target, Within::new(tol_p, tol_o, REACH_SLACK))
    }

    /// [`Reach::admits`] with the slack `relative` (m per m of the radius) in place of the
    /// rounding slack of URDF numbers: a bound computed from other numbers for the same
    /// geometry needs its own.
    pub(crate) fn admits_within(&self, target: &Target, tol: Within) -> bool {
        self.admits_coarse_within(target, tol) && self.admits_wrist_within(target, tol)
    }

    /// The tests of [`Reach::admits_within`] but the wrist's: a few operations each.
    pub(crate) fn admits_coarse_within(&self, target: &Target, tol: Within) -> bool {
        let (tol_p, tol_o, relative) = (tol.position, tol.orientation, tol.relative);
        let slack = |r: Real| tol_p + relative * (1.0 + r) + self.drift;
        if (target.position() - self.centre).norm() > self.reach + slack(self.reach) {
            return false;
        }
        if let (Target::Pose(t), Some(w)) = (target, &self.wrist_in_tip) {
            let wrist = t.rotation * w + t.translation.vector;
            let d = (wrist - self.centre).norm();
            let s = slack(self.wrist_max) + tol_o * w.norm();
            return d <= self.wrist_max + s && d + s >= self.wrist_min;
        }
        true
    }

    /// The wrist's test of [`Reach::admits_within`] ([`Wrist`]): a search over the last
    /// joint's angle.
    pub(crate) fn admits_wrist_within(&self, target: &Target, tol: Within) -> bool {
        let (tol_p, tol_o, relative) = (tol.position, tol.orientation, tol.relative);
        let (Target::Pose(t), Some(wrist)) = (target, &self.wrist) else {
            return true;
        };
        // a tip within the tolerances moves each point x of the set (tip frame) by at most
        // tol_p + tol_o·|x|
        let f = t.inverse_transform_point(&self.centre.into()).coords;
        let farthest = wrist.last.0.norm();
        wrist.admits(&f, |spread, hi| {
            tol_p + tol_o * (farthest + spread) + relative * (1.0 + hi) + self.drift
        })
    }
}

/// One solved (key, point): joint vectors in chain order.
#[derive(Debug)]
pub(crate) struct Solved {
    solutions: Vec<Solution>,
    continuum: bool,
    /// The self-motion families the solutions are samples of (a redundant KC).
    families: Vec<SelfMotionFamily>,
}

/// A point's IK on one KC: the key's solutions, them on the KC's chain, and which of those
/// pass the FK check.
type Found = (Arc<Solved>, Vec<Solution>, Vec<bool>);

#[derive(Debug)]
struct Solution {
    q: Vec<Real>,
    sigma_min: Option<Real>,
}

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) struct SolveKey {
    chain: Arc<ChainKey>,
    point: u32,
    /// Locked joints (index, value bits).
    locks: Vec<(u32, u64)>,
}

/// Counters of one process's run (not part of the tables: they depend on the schedule).
#[derive(Debug, Default)]
pub(crate) struct Counters {
    pub(crate) lookups: AtomicU64,
    pub(crate) misses: AtomicU64,
    pub(crate) fk_rejected: AtomicU64,
    pub(crate) kcs: AtomicU64,
}

pub(crate) struct Evaluator<'a> {
    task: &'a Task,
    targets: Vec<Target>,
    obstacles: Obstacles,
    seed: u64,
    solve: SolveOptions,
    collision: &'a CollisionSettings,
    deterministic: bool,
    /// Gravity in the base frame and the missing-inertials rule, with the static-torque stage.
    torque: Option<ModelOptions>,
    cache: quick_cache::sync::Cache<SolveKey, Arc<Solved>>,
    pub(crate) counters: Counters,
}

impl std::fmt::Debug for Evaluator<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Evaluator")
            .field("points", &self.targets.len())
            .finish_non_exhaustive()
    }
}

impl<'a> Evaluator<'a> {
    pub(crate) fn new(task: &'a Task, options: &'a SweepOptions) -> Evaluator<'a> {
        Evaluator {
            task,
            targets: (0..task.points.len())
                .map(|i| task.target_in_base(i))
                .collect(),
            obstacles: task.obstacles_in_base(),
            seed: options.seed,
            solve: options.solve.clone(),
            collision: &options.collision,
            deterministic: options.deterministic_timings,
            torque: options.static_torque.as_ref().map(|t| ModelOptions {
                gravity: (task.base.rotation.inverse() * Vector3::from(t.gravity)).into(),
                ..t.clone()
            }),
            cache: quick_cache::sync::Cache::new(options.cache_entries.max(1)),
            counters: Counters::default(),
        }
    }

    /// Whether the static-torque stage runs.
    pub(crate) fn torque_checked(&self) -> bool {
        self.torque.is_some()
    }

    /// The task's targets in the base frame.
    pub(crate) fn targets(&self) -> &[Target] {
        &self.targets
    }

    /// The solver's position (m) and orientation (rad) tolerances.
    pub(crate) fn tolerances(&self) -> (Real, Real) {
        (
            self.solve.refine.position_tol,
            self.solve.refine.orientation_tol,
        )
    }

    /// How many task points pass this chain's reach bound (the first stage of the chain).
    pub(crate) fn points_within_reach(&self, chain: &Chain) -> u32 {
        let reach = Reach::of(chain);
        let (tol_p, tol_o) = self.tolerances();
        self.targets
            .iter()
            .filter(|t| reach.admits(t, tol_p, tol_o))
            .count() as u32
    }

    /// The IK of a key's canonical chain `chain` (key identity `key_id`) at a task point.
    fn solve_key(
        &self,
        (chain, key_id): &(Chain, u64),
        point: u32,
        locks: &[(usize, Real)],
        target: &Target,
    ) -> Result<Solved> {
        let mut problem = target.problem(chain)?;
        for &(i, v) in locks {
            problem = match problem.with_lock(&format!("q{}", i + 1), v) {
                Ok(p) => p,
                // a lock outside this KC's limits, or one that locks every joint: this KC
                // cannot do the point as asked
                Err(_) => {
                    return Ok(Solved {
                        solutions: Vec::new(),
                        continuum: false,
                        families: Vec::new(),
                    });
                }
            };
        }
        let options = SolveOptions {
            seed: point_seed(self.seed, *key_id, point),
            ..self.solve.clone()
        };
        let set = solve(&problem, &options)?;
        Ok(Solved {
            continuum: set.continuum,
            families: set.families,
            solutions: set
                .solutions
                .iter()
                .map(|s| Solution {
                    q: s.q.clone(),
                    sigma_min: sigma_min_of(s),
                })
                .collect(),
        })
    }

    fn checker(&self, built: &Built) -> Result<CollisionChecker> {
        let options = CollisionOptions {
            mesh: self.collision.mesh,
            package_paths: self.collision.package_paths.clone(),
            urdf_dir: built.urdf_dir.clone(),
            safety_margin: self.collision.safety_margin,
            acm_samples: self.collision.acm_samples,
            acm_seed: self.collision.acm_seed,
            disable_never_colliding: self.collision.disable_never_colliding,
            allowed: None,
            obstacles: self.obstacles.clone(),
        };
        Ok(CollisionChecker::new_for_checking(
            built.urdf(),
            &built.chain,
            &options,
        )?)
    }

    /// Whether the gravity torque at `q` is within every joint's effort limit (a joint
    /// without a limit, effort 0 in the URDF, never fails).
    fn within_effort(
        model: &Dynamics,
        data: &mut DynamicsData,
        q: &[Real],
        tau: &mut [Real],
    ) -> Result<bool> {
        gravity_torques(model, data, q, tau)?;
        Ok(model
            .joints()
            .iter()
            .zip(tau.iter())
            .all(|(j, t)| j.effort <= 0.0 || t.abs() <= j.effort))
    }

    /// The rows of one KC.
    pub(crate) fn evaluate(&self, kc: u64, built: &Built) -> Result<(KcRow, Vec<PointRow>)> {
        let never = |_: &[PointRow], _: &[bool]| false;
        Ok(self
            .evaluate_until(kc, built, &never)?
            .expect("an evaluation that never stops returns its rows"))
    }

    /// [`Evaluator::evaluate`], point by point in order, that gives up (`None`) as soon as
    /// `stop(rows so far, reach flags of every point)` says so: the top-K search stops a KC
    /// once the points evaluated show it cannot enter.
    pub(crate) fn evaluate_until(
        &self,
        kc: u64,
        built: &Built,
        stop: &dyn Fn(&[PointRow], &[bool]) -> bool,
    ) -> Result<Option<(KcRow, Vec<PointRow>)>> {
        let chain = &built.chain;
        // a lock on the last joint is a value in this KC's own coordinates: no turned key
        let last = chain.joints().last().map(|j| j.name.as_str());
        let (key, turn) = if self
            .task
            .points
            .iter()
            .any(|p| p.locks.iter().any(|(name, _)| Some(name.as_str()) == last))
        {
            (ChainKey::of(chain), 0.0)
        } else {
            ChainKey::of_tip_turned(chain)
        };
        let key = Arc::new(key);
        let reach = Reach::of(chain);
        let tol_p = self.solve.refine.position_tol;
        let tol_o = self.solve.refine.orientation_tol;
        let admits: Vec<bool> = self
            .targets
            .iter()
            .map(|t| reach.admits(t, tol_p, tol_o))
            .collect();
        let mut checker: Option<CollisionChecker> = None;
        // the dynamics model (per KC: masses differ between kinematically equal KCs), built
        // when the first collision-free solution needs it
        let mut dynamics: Option<(Dynamics, DynamicsData, Vec<Real>)> = None;
        let canonical = std::cell::OnceCell::new();
        // first every point's IK and FK check, then the collision checks: a KC that misses
        // a point is dropped before any collision check (the allowed-collision matrix, its
        // costliest part, is sampled for it), its solutions so far bounding the
        // collision-free counts from above
        let mut rows = Vec::with_capacity(self.targets.len());
        let mut bounds = Vec::with_capacity(self.targets.len());
        let mut found: Vec<Option<Found>> = Vec::with_capacity(self.targets.len());
        for (i, target) in self.targets.iter().enumerate() {
            let start = Instant::now();
            let point = i as u32;
            let mut row = PointRow {
                kc,
                point,
                reach_ok: admits[i],
                solutions: 0,
                collision_free: 0,
                continuum: false,
                best_sigma_min: None,
                seconds: 0.0,
                torque_ok: self.torque.as_ref().map(|_| 0),
                families: None,
                free_length: None,
            };
            let mut here = None;
            if row.reach_ok {
                let locks: Vec<(usize, Real)> = self.task.points[i]
                    .locks
                    .iter()
                    .filter_map(|(name, v)| chain.joint_index(name).map(|j| (j, *v)))
                    .collect();
                let skey = SolveKey {
                    chain: Arc::clone(&key),
                    point,
                    locks: locks
                        .iter()
                        .map(|&(j, v)| (j as u32, v.to_bits()))
                        .collect(),
                };
                self.counters.lookups.fetch_add(1, Ordering::Relaxed);
                let solved = self.cache.get_or_insert_with(&skey, || {
                    self.counters.misses.fetch_add(1, Ordering::Relaxed);
                    // one canonical chain and key identity (a SHA-256) for all of this KC's
                    // points, made at the first point solved
                    let canonical = canonical.get_or_init(|| (key.canonical_chain(), key.id()));
                    self.solve_key(canonical, point, &locks, target)
                        .map(Arc::new)
                })?;
                row.continuum = solved.continuum;
                // the cache solved the canonical chain: check every solution on this KC
                // (one flag per solution: a family's samples keep their places)
                let candidates: Vec<Solution> = solved
                    .solutions
                    .iter()
                    .map(|s| Solution {
                        q: turned(&s.q, turn, chain),
                        sigma_min: s.sigma_min,
                    })
                    .collect();
                let verified: Vec<bool> = candidates
                    .iter()
                    .map(|s| {
                        let ok = chain.fk(&s.q).is_ok_and(|pose| {
                            let e = target.error(&pose);
                            e.position <= tol_p && e.orientation <= tol_o
                        });
                        if !ok {
                            self.counters.fk_rejected.fetch_add(1, Ordering::Relaxed);
                        }
                        ok
                    })
                    .collect();
                row.solutions = verified.iter().filter(|&&ok| ok).count() as u32;
                here = Some((solved, candidates, verified));
            }
            if !self.deterministic {
                row.seconds = start.elapsed().as_secs_f64();
            }
            // at most every solution collision-free (and holding)
            bounds.push(PointRow {
                collision_free: row.solutions,
                torque_ok: row.torque_ok.map(|_| row.solutions),
                ..row.clone()
            });
            rows.push(row);
            found.push(here);
            if stop(&bounds, &admits) {
                return Ok(None);
            }
        }
        for (i, here) in found.into_iter().enumerate() {
            let Some((solved, candidates, verified)) = here else {
                continue;
            };
            let start = Instant::now();
            let row = &mut rows[i];
            let mut free = vec![false; candidates.len()];
            if row.solutions > 0 {
                if checker.is_none() {
                    checker = Some(self.checker(built)?);
                }
                let c = checker.as_ref().expect("just built");
                for ((s, _), free) in candidates
                    .iter()
                    .zip(&verified)
                    .zip(&mut free)
                    .filter(|((_, ok), _)| **ok)
                {
                    if c.is_collision_free(&s.q)? {
                        *free = true;
                        row.collision_free += 1;
                        if let Some(model_options) = &self.torque {
                            if dynamics.is_none() {
                                let model =
                                    Dynamics::from_urdf(built.urdf(), chain, model_options)?;
                                let data = model.data();
                                let tau = vec![0.0; model.dof()];
                                dynamics = Some((model, data, tau));
                            }
                            let (model, data, tau) = dynamics.as_mut().expect("just built");
                            if Self::within_effort(model, data, &s.q, tau)? {
                                *row.torque_ok.get_or_insert(0) += 1;
                            }
                        }
                        if let Some(x) = s.sigma_min {
                            row.best_sigma_min =
                                Some(row.best_sigma_min.map_or(x, |b: Real| b.max(x)));
                        }
                    }
                }
            }
            if !solved.families.is_empty() {
                row.families = Some(solved.families.len() as u32);
                row.free_length = Some(free_length(&solved.families, &free));
            }
            if !self.deterministic {
                row.seconds += start.elapsed().as_secs_f64();
            }
            if i + 1 < self.targets.len() && stop(&rows[..=i], &admits) {
                return Ok(None);
            }
        }
        self.counters.kcs.fetch_add(1, Ordering::Relaxed);
        let labels = built.labels()?;
        let kc_row = KcRow {
            kc,
            modules: labels.modules,
            clockings: labels.clockings,
            dof: u8::try_from(chain.dof()).unwrap_or(u8::MAX),
            class: labels.class,
            points_reached: rows.iter().filter(|r| r.collision_free > 0).count() as u32,
            min_collision_free: rows.iter().map(|r| r.collision_free).min().unwrap_or(0),
            total_collision_free: rows.iter().map(|r| u64::from(r.collision_free)).sum(),
            mass: built.mass,
            min_torque_ok: rows.iter().filter_map(|r| r.torque_ok).min(),
            rank: 0,
        };
        Ok(Some((kc_row, rows)))
    }
}

/// A solution of the key's chain as one of `chain`, whose tip is the key's turned by
/// `turn` about the last joint's axis ([`ChainKey::of_tip_turned`]): the last angle plus
/// the turn, within that joint's full turn of range.
fn turned(q: &[Real], turn: Real, chain: &Chain) -> Vec<Real> {
    let mut q = q.to_vec();
    if let (Some(x), Some(j)) = (q.last_mut(), chain.joints().last())
        && turn != 0.0
    {
        let v = *x + turn;
        *x = if j.kind == JointKind::Continuous {
            modik_solver::wrap_pi(v)
        } else {
            v - std::f64::consts::TAU * ((v - j.lower) / std::f64::consts::TAU).floor()
        };
    }
    q
}

/// σ_min of a solution: the smallest singular value of the free-joint Jacobian there.
fn sigma_min_of(s: &modik_solver::Solution) -> Option<Real> {
    s.sigma_min.is_finite().then_some(s.sigma_min)
}

/// The joint-space length of the collision-free parts of `families`, summed (`free`: one
/// flag per sample, in the solutions' order).
fn free_length(families: &[SelfMotionFamily], free: &[bool]) -> Real {
    families
        .iter()
        .map(|f| {
            let mut f = f.clone();
            f.set_collision_free(&free[f.first..f.first + f.samples]);
            f.collision_free.iter().map(|[a, b]| b - a).sum::<Real>()
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use modik_kinematics::nalgebra::{Isometry3, Translation3, UnitQuaternion};

    use super::*;
    use crate::candidates::{Stream, build, shipped};

    /// Catalog KCs of the shipped inventory: the first `n` (6 DOF) and the first `n` of 3.
    fn kcs(n: usize) -> Vec<Chain> {
        let mut out = Vec::new();
        for max_dof in [6, 3] {
            let source = shipped(max_dof, n as u64);
            for (kc, item) in Stream::new(&source).unwrap() {
                out.push(build(&source, kc, &item).unwrap().chain);
            }
        }
        out
    }

    /// A pseudo-random number in [0, 1) from a counter.
    fn unit(state: &mut u64) -> Real {
        *state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (*state >> 11) as Real / (1u64 << 53) as Real
    }

    /// A revolute chain at rest: joint `i + 1`'s origin sometimes on joint `i`'s axis, or
    /// the axes the same, so the fixed origin lies at several depths.
    fn random_chain(n: usize, state: &mut u64) -> (Vec<RestJoint>, Isometry3<Real>) {
        let vector = |s: &mut u64, scale: Real| {
            Vector3::new(unit(s) - 0.5, unit(s) - 0.5, unit(s) - 0.5) * scale
        };
        let mut joints: Vec<RestJoint> = Vec::new();
        for i in 0..n {
            let (origin, axis) = match (i, unit(state)) {
                (0, _) => (vector(state, 0.2), vector(state, 2.0).normalize()),
                (_, u) if u < 0.25 => {
                    // on the axis before
                    let p = &joints[i - 1];
                    (
                        p.origin + p.axis * (unit(state) - 0.5),
                        vector(state, 2.0).normalize(),
                    )
                }
                (_, u) if u < 0.35 => {
                    let p = &joints[i - 1];
                    (p.origin + p.axis * (unit(state) - 0.5), p.axis)
                }
                _ => (
                    joints[i - 1].origin + vector(state, 0.6),
                    vector(state, 2.0).normalize(),
                ),
            };
            joints.push(RestJoint {
                origin,
                axis,
                rotational: true,
                travel: 0.0,
            });
        }
        let tip = Isometry3::from_parts(
            Translation3::from(joints[n - 1].origin + vector(state, 0.4)),
            UnitQuaternion::from_scaled_axis(vector(state, 6.0)),
        );
        (joints, tip)
    }

    /// The tip pose of `joints` at angles `q`: each joint turns everything after it about
    /// its axis at rest, the last first.
    fn fk_at_rest(joints: &[RestJoint], tip: &Isometry3<Real>, q: &[Real]) -> Isometry3<Real> {
        let mut pose = *tip;
        for (j, &angle) in joints.iter().zip(q).rev() {
            let about = Translation3::from(j.origin);
            let turn = UnitQuaternion::from_axis_angle(
                &modik_kinematics::nalgebra::Unit::new_unchecked(j.axis),
                angle,
            );
            pose = about * turn * about.inverse() * pose;
        }
        pose
    }

    #[test]
    fn the_wrist_bound_admits_every_pose_a_revolute_chain_reaches() {
        let (tol_p, tol_o) = (1e-6, 1e-6);
        let mut state = 7;
        let (mut tried, mut coarse_only) = (0, 0);
        for c in 0..400 {
            let n = 1 + c % 7;
            let (joints, tip) = random_chain(n, &mut state);
            let reach = Reach::of_rest(&joints, &tip);
            for _ in 0..20 {
                let q: Vec<Real> = (0..n).map(|_| (unit(&mut state) - 0.5) * TAU).collect();
                let pose = fk_at_rest(&joints, &tip, &q);
                // moved by 0.9 of each tolerance: the orientation turned on either side
                let turn = UnitQuaternion::from_euler_angles(0.9 * tol_o, 0.0, 0.0);
                let shift = Translation3::new(0.0, 0.9 * tol_p, 0.0).vector;
                let moved = |rotation| {
                    Isometry3::from_parts(
                        Translation3::from(pose.translation.vector + shift),
                        rotation,
                    )
                };
                for target in [
                    pose,
                    moved(pose.rotation * turn),
                    moved(turn * pose.rotation),
                ] {
                    assert!(
                        reach.admits(&Target::Pose(target), tol_p, tol_o),
                        "chain {c} ({n} joints) q {q:?}"
                    );
                }
                // a pose the coarse tests admit (the same position, turned): the wrist's
                // test must find some of them out of reach
                let turned = Isometry3::from_parts(
                    pose.translation,
                    UnitQuaternion::from_scaled_axis(
                        Vector3::new(unit(&mut state), unit(&mut state), unit(&mut state)) * 3.0,
                    ),
                );
                let t = Target::Pose(turned);
                if reach.admits_coarse_within(&t, Within::new(tol_p, tol_o, REACH_SLACK)) {
                    tried += 1;
                    coarse_only += usize::from(!reach.admits(&t, tol_p, tol_o));
                }
            }
        }
        assert!(
            coarse_only * 5 > tried,
            "the wrist's test rejected {coarse_only} of {tried} poses the coarse tests admit"
        );
    }

    #[test]
    fn the_arc_search_finds_a_low_point_and_proves_none_below_the_minimum() {
        // cos(θ − 1) from cos θ and sin θ
        let (s1, c1) = (1.0 as Real).sin_cos();
        let g = |c: Real, s: Real| c * c1 + s * s1;
        assert!(somewhere_at_most(g, 1.0, -0.999_999));
        assert!(!somewhere_at_most(g, 1.0, -1.000_1));
        // a minimum of 0 between the first arcs' centres: the proof refines down to it
        let h = |c: Real, s: Real| g(c, s) + 1.0;
        assert!(!somewhere_at_most(h, 1.0, -1e-3));
        assert!(somewhere_at_most(h, 1.0, 1e-3));
    }

    #[test]
    fn the_reach_bound_never_drops_a_reachable_pose_and_rejects_far_ones() {
        let (tol_p, tol_o) = (1e-6, 1e-6);
        let mut rejected = 0;
        let mut tried = 0;
        let mut deeper = 0;
        for (c, chain) in kcs(40).iter().enumerate() {
            let reach = Reach::of(chain);
            deeper += usize::from(reach.centre != chain.joints()[0].origin.translation.vector);
            for s in 0..25 {
                // joint vectors spread over the limits, FK poses: reachable by construction,
                // also when moved by the tolerances
                let q: Vec<Real> = chain
                    .joints()
                    .iter()
                    .enumerate()
                    .map(|(j, joint)| {
                        let u = (((c * 31 + s * 17 + j * 7) as Real) * 0.618).fract();
                        joint.lower + u * (joint.upper - joint.lower)
                    })
                    .collect();
                let pose = chain.fk(&q).unwrap();
                let nudge = Isometry3::from_parts(
                    Translation3::new(0.9 * tol_p, 0.0, 0.0),
                    UnitQuaternion::from_euler_angles(0.0, 0.0, 0.9 * tol_o),
                );
                for target in [pose, pose * nudge, nudge * pose] {
                    assert!(
                        reach.admits(&Target::Pose(target), tol_p, tol_o),
                        "KC {c} q {q:?}"
                    );
                    assert!(reach.admits(
                        &Target::Position(target.translation.vector),
                        tol_p,
                        tol_o
                    ));
                }
                // the same orientation 2 m further out: beyond the wrist's reach
                let far = Isometry3::from_parts(
                    Translation3::from(
                        pose.translation.vector
                            * (1.0 + 2.0 / pose.translation.vector.norm().max(0.1)),
                    ),
                    pose.rotation,
                );
                tried += 1;
                rejected += usize::from(!reach.admits(&Target::Pose(far), tol_p, tol_o));
            }
        }
        assert!(
            rejected * 2 > tried,
            "far poses rejected: {rejected} of {tried}"
        );
        // the prefix's `base rot rot pivot`: the pivot's origin is on both rot axes
        assert!(
            deeper >= 40,
            "{deeper} KCs with a fixed origin beyond the first joint"
        );
    }
}

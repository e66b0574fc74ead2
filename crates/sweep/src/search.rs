//! The exact top K by branch and bound over the assembly tree the enumerator walks.
//!
//! A partial assembly (a root and the parts mounted so far) stands for every assembly that
//! continues it. For each one the search bounds, from above, what any of them can score
//! under the ranking in use, and leaves out the whole subtree when that bound does not beat
//! the K-th best KC found so far (a tie does not beat it either: every KC below comes later
//! in the stream, and ties go to the smaller id). Every bound is a necessary condition, so
//! the answer is exactly the exhaustive sweep's top K, ranks and rows included.
//!
//! **Prefix bound.** No joint moves the first joint's origin (the *anchor*); the distance
//! between two consecutive joint origins, and between a joint origin and any point of the
//! bodies next to it, is the same at every revolute angle (prismatic joints add their
//! travel). So the tip of every completion is within `len + |J − c| + R` of the anchor,
//! where `len` runs through the joint origins placed so far, `c` is a free connector of the
//! last part, and `R` sums the longest path through each module still in stock (the DOF
//! cap taken into account) plus the longest tip. For a pose target, the tool's input
//! connector sits at a point the pose fixes (clocking turns about it): the modules between
//! must reach that point. A task point beyond every completion's reach has no solution, so
//! the points within reach bound `reached` (and `min-free` is 0 unless all are), the DOF,
//! module count and mass of the parts so far bound `dof`, `modules` and `mass` from below.
//!
//! **KC bound.** A complete assembly's own reach bound ([`crate::evaluate::Reach`], the
//! last joint's origin and the torus of the last two joints for a pose target included)
//! bounds `reached` with its exact DOF, modules and mass, from the joints the walk placed
//! at rest, before it is built: the coarse tests in the walk, the wrist's torus search in
//! the batch's threads. What passes is built and evaluated, point by point, until its
//! points so far show it cannot enter.
//!
//! The walk collects the KCs that pass into batches of [`BATCH`], evaluated in parallel;
//! the K-th best is updated between batches, so what is pruned, and the manifest's counts,
//! do not depend on the number of threads.

use std::f64::consts::TAU;

use modik_catalog::nalgebra::{Isometry3, Vector3};
use modik_catalog::{Catalog, Enumeration, JointType, Role, Rules, SerialPart, mating_transform};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::candidates::{self, CandidateSource, Item};
use crate::error::{Error, Result};
use crate::evaluate::{Evaluator, Reach, RestJoint, Within};
use crate::rank::{Ranked, Ranking};
use crate::table::{KcRow, PointRow};
use crate::task::Target;

/// KCs evaluated together between two updates of the K-th best.
pub const BATCH: usize = 128;

/// What a top-K search pruned and evaluated (`manifest.json`, `search`).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SearchStats {
    /// K: how many KCs the search ranks exactly.
    pub k: u64,
    /// Partial assemblies the walk visited.
    pub nodes: u64,
    /// Subtrees left out by the prefix bound.
    pub prefix_pruned_subtrees: u64,
    /// KCs in them.
    pub prefix_pruned_kcs: u64,
    /// KCs built but left out by their own reach bound (no IK).
    pub kc_pruned: u64,
    /// KCs evaluated through the whole filter chain.
    pub evaluated: u64,
    /// KCs whose evaluation stopped at a task point, where the points evaluated showed that
    /// the KC cannot enter (the rest not solved).
    #[serde(default)]
    pub stopped_early: u64,
    /// KCs of the sample evaluated before the walk (which meets them again and counts them
    /// above as it treats them).
    #[serde(default)]
    pub sampled: u64,
}

/// One KC's rows, with what the ranking compares.
pub(crate) type Scored = (Ranked, KcRow, Vec<PointRow>);

/// The best K so far, in rank order.
pub(crate) struct Best<'r> {
    ranking: &'r Ranking,
    k: usize,
    rows: Vec<Scored>,
}

impl<'r> Best<'r> {
    pub(crate) fn new(ranking: &'r Ranking, k: usize) -> Best<'r> {
        Best {
            ranking,
            k,
            rows: Vec::new(),
        }
    }

    /// Whether a KC whose keys are at best `bound`, and whose id is at least `bound.kc`, can
    /// still enter. Ties go to the smaller id, so a tie with the K-th best enters only from
    /// before it in the stream (which only the sampled KCs evaluated first can be).
    pub(crate) fn may_enter(&self, bound: &Ranked) -> bool {
        if self.rows.len() < self.k {
            return true;
        }
        let Some(last) = self.rows.last() else {
            return false;
        };
        self.ranking.compare(bound, &last.0).is_lt()
    }

    /// Takes a KC's rows into the best K if they rank there (once: a KC offered again, when
    /// the walk meets a sampled KC, is the same rows).
    pub(crate) fn offer(&mut self, s: Scored) {
        if self.rows.iter().any(|r| r.0.kc == s.0.kc) {
            return;
        }
        let at = self
            .rows
            .partition_point(|r| self.ranking.compare(&r.0, &s.0).is_lt());
        if at < self.k {
            self.rows.insert(at, s);
            self.rows.truncate(self.k);
        }
    }

    /// The rows, ranked from 1.
    pub(crate) fn into_rows(self) -> Vec<(KcRow, Vec<PointRow>)> {
        self.rows
            .into_iter()
            .enumerate()
            .map(|(i, (_, mut k, p))| {
                k.rank = i as u64 + 1;
                (k, p)
            })
            .collect()
    }
}

/// The longest paths through one module (at rest, in its frame).
#[derive(Debug, Clone)]
struct ModuleReach {
    role: Role,
    joint: bool,
    mass: Real,
    /// Longest path from one connector through the joint origin to another.
    through: Real,
    /// Longest path from a connector through the joint origin to the tip it gives as the
    /// last part.
    tip: Real,
    /// Per connector it is mounted through: that connector's position in the tip frame (a
    /// pose target fixes it).
    via_in_tip: Vec<Option<Vector3<Real>>>,
}

fn travel(catalog: &Catalog, m: usize) -> Real {
    catalog.modules()[m].joint.as_ref().map_or(0.0, |j| {
        if j.kind == JointType::Prismatic {
            j.lower.abs().max(j.upper.abs())
        } else {
            0.0
        }
    })
}

impl ModuleReach {
    fn of(catalog: &Catalog, m: usize) -> ModuleReach {
        let module = &catalog.modules()[m];
        let n = module.connectors.len();
        let joint = catalog.joint_at_rest(m).map(|j| j.translation.vector);
        let t = travel(catalog, m);
        let conn = |c: usize| catalog.connector_at_rest(m, c).translation.vector;
        // a path from connector a to point x of the module
        let path = |a: Vector3<Real>, x: Vector3<Real>| match joint {
            Some(j) => (a - j).norm() + (j - x).norm() + t,
            None => (a - x).norm(),
        };
        let mut through: Real = 0.0;
        let mut tip: Real = 0.0;
        let mut via_in_tip = Vec::with_capacity(n);
        for v in 0..n {
            for a in (0..n).filter(|&a| a != v) {
                through = through.max(path(conn(v), conn(a)));
            }
            let tip_frame = catalog.tip_at_rest(m, Some(v));
            if let Some(f) = tip_frame {
                tip = tip.max(path(conn(v), f.translation.vector));
            }
            via_in_tip.push(
                tip_frame
                    .filter(|_| joint.is_none())
                    .map(|f| f.inverse_transform_point(&conn(v).into()).coords),
            );
        }
        ModuleReach {
            role: module.role,
            joint: module.joint.is_some(),
            mass: module.bodies.iter().map(|b| b.mass).sum(),
            through,
            tip,
            via_in_tip,
        }
    }
}

/// A partial assembly's place: what the bound of its subtree needs.
#[derive(Debug, Clone)]
struct Place {
    /// Frame of the last part's module at rest.
    frame: Isometry3<Real>,
    /// The first joint's origin, once there is a joint.
    anchor: Option<Vector3<Real>>,
    /// The last joint's origin at rest.
    last_joint: Vector3<Real>,
    /// Its travel (prismatic), which moves the points after it.
    last_travel: Real,
    /// Path bound from the anchor to the last joint's origin.
    len: Real,
    /// Mass of the parts.
    mass: Real,
    /// How many of the tree's joints at rest are this place's (from the root).
    joints: usize,
}

impl Place {
    /// Centre and radius of a ball that holds point `x` (at rest, base frame) of the last
    /// part at every joint value.
    fn ball(&self, x: &Vector3<Real>) -> (Vector3<Real>, Real) {
        match self.anchor {
            Some(a) => (
                a,
                self.len + self.last_travel + (self.last_joint - x).norm(),
            ),
            None => (*x, 0.0),
        }
    }
}

/// The targets as the bound sees them.
struct Points {
    positions: Vec<Vector3<Real>>,
    poses: Vec<Option<Isometry3<Real>>>,
    tol_p: Real,
    tol_o: Real,
}

/// Slack of the prefix bound (m), relative to the radius: the lengths are sums of rounded
/// numbers; a larger slack only weakens the bound.
const SLACK: Real = 1e-7;

/// The prefix bound over a catalog's assembly tree.
struct Tree<'c> {
    catalog: &'c Catalog,
    rules: &'c Rules,
    modules: Vec<ModuleReach>,
    points: Points,
    places: Vec<Place>,
    /// The joints at rest of the current state, root first: a complete assembly's reach
    /// bound before it is built.
    joints: Vec<RestJoint>,
    targets: Vec<Target>,
}

impl<'c> Tree<'c> {
    fn new(catalog: &'c Catalog, rules: &'c Rules, evaluator: &Evaluator<'_>) -> Tree<'c> {
        let targets = evaluator.targets();
        let (tol_p, tol_o) = evaluator.tolerances();
        Tree {
            catalog,
            rules,
            modules: (0..catalog.modules().len())
                .map(|m| ModuleReach::of(catalog, m))
                .collect(),
            points: Points {
                positions: targets.iter().map(Target::position).collect(),
                poses: targets
                    .iter()
                    .map(|t| match t {
                        Target::Pose(p) => Some(*p),
                        Target::Position(_) | Target::Axis { .. } => None,
                    })
                    .collect(),
                tol_p,
                tol_o,
            },
            places: Vec::new(),
            joints: Vec::new(),
            targets: targets.to_vec(),
        }
    }

    /// The joint of module `m` placed at `frame`, at rest.
    fn rest_joint(&self, m: usize, frame: &Isometry3<Real>) -> Option<RestJoint> {
        let j = self.catalog.modules()[m].joint.as_ref()?;
        let at = frame * self.catalog.joint_at_rest(m)?;
        Some(RestJoint {
            origin: at.translation.vector,
            axis: at.rotation * Vector3::from(j.axis),
            rotational: j.kind != JointType::Prismatic,
            travel: travel(self.catalog, m),
        })
    }

    /// The reach bound of the current state's own assembly (`part` its tip module), from
    /// the joints and the tip at rest; `None` when the module gives no tip.
    fn own_reach(&self, part: &SerialPart) -> Option<Reach> {
        let place = self.places.last().expect("a place");
        let tip = self.catalog.tip_at_rest(part.module, part.via)?;
        Some(Reach::of_rest(
            &self.joints[..place.joints],
            &(place.frame * tip),
        ))
    }

    /// The reach bound of the current state's own assembly (complete: `part` is its tip
    /// module) as its built chain gets it ([`Reach::of_rest`] on the joints and the tip at
    /// rest), before it is built, with how many points pass its coarse tests; `None` when
    /// the assembly gives no tip.
    fn own_coarse(&self, part: &SerialPart) -> Option<(Reach, u32)> {
        let reach = self.own_reach(part)?;
        let pts = &self.points;
        let reached = self
            .targets
            .iter()
            .filter(|t| reach.admits_coarse_within(t, Within::new(pts.tol_p, pts.tol_o, SLACK)))
            .count() as u32;
        Some((reach, reached))
    }

    /// Moves the place stack to the walk's new state (its last part `part` at `depth`).
    fn push(&mut self, depth: usize, part: &SerialPart, parent: Option<&SerialPart>) {
        self.places.truncate(depth - 1);
        let m = part.module;
        let info = &self.modules[m];
        let place = match (self.places.last(), parent, part.at, part.via) {
            (Some(p), Some(pp), Some(at), Some(via)) => {
                let angle = TAU * Real::from(part.step) / Real::from(part.steps);
                let frame = p.frame
                    * self.catalog.connector_at_rest(pp.module, at)
                    * mating_transform(angle)
                    * self.catalog.connector_at_rest(m, via).inverse();
                let mut next = Place {
                    frame,
                    mass: p.mass + info.mass,
                    ..p.clone()
                };
                if let Some(j) = self.catalog.joint_at_rest(m) {
                    let origin = (frame * j).translation.vector;
                    match next.anchor {
                        None => {
                            next.anchor = Some(origin);
                            next.len = 0.0;
                        }
                        Some(_) => {
                            next.len = p.len + p.last_travel + (p.last_joint - origin).norm();
                        }
                    }
                    next.last_joint = origin;
                    next.last_travel = travel(self.catalog, m);
                }
                next.joints = p.joints;
                next
            }
            _ => {
                let frame = Isometry3::identity();
                let joint = self.catalog.joint_at_rest(m).map(|j| j.translation.vector);
                Place {
                    frame,
                    anchor: joint,
                    last_joint: joint.unwrap_or_default(),
                    last_travel: travel(self.catalog, m),
                    len: 0.0,
                    mass: info.mass,
                    joints: 0,
                }
            }
        };
        let mut place = place;
        self.joints.truncate(place.joints);
        if let Some(j) = self.rest_joint(m, &place.frame) {
            self.joints.push(j);
            place.joints += 1;
        }
        self.places.push(place);
    }

    /// Longest path through the modules in `stock` between a free connector and the tool's
    /// input (`through`), and the longest tip among them (`tip`), `joints` joint modules at
    /// most.
    fn rest(&self, stock: &[u32], joints: usize) -> (Real, Real) {
        let mut links = 0.0;
        let mut joint_lengths: Vec<Real> = Vec::new();
        let mut tip: Real = 0.0;
        for (m, &n) in stock.iter().enumerate() {
            let info = &self.modules[m];
            if n == 0 || info.role == Role::Base {
                continue;
            }
            if !info.joint || joints > 0 {
                tip = tip.max(info.tip);
            }
            if info.role == Role::Tool {
                continue;
            }
            if info.joint {
                joint_lengths.extend(std::iter::repeat_n(info.through, n as usize));
            } else {
                links += info.through * Real::from(n);
            }
        }
        joint_lengths.sort_by(|a, b| b.total_cmp(a));
        let through = links + joint_lengths.iter().take(joints).sum::<Real>();
        (through, tip)
    }

    /// How many task points some assembly of the current subtree (itself included when it
    /// is one, `own`) can reach.
    fn points_within_reach(&self, part: &SerialPart, stock: &[u32], dof: usize, own: bool) -> u32 {
        let place = self.places.last().expect("a place");
        let m = part.module;
        let joints_left = self
            .rules
            .max_dof
            .map_or(usize::MAX, |x| x.saturating_sub(dof));
        let (through, tip) = self.rest(stock, joints_left);
        let tip_ball = own
            .then(|| self.catalog.tip_at_rest(m, part.via))
            .flatten()
            .map(|t| place.ball(&(place.frame * t).translation.vector));
        let free: Vec<(Vector3<Real>, Real)> = (0..self.catalog.modules()[m].connectors.len())
            .filter(|&c| Some(c) != part.via)
            .map(|c| {
                let x = (place.frame * self.catalog.connector_at_rest(m, c))
                    .translation
                    .vector;
                place.ball(&x)
            })
            .collect();
        // where the tool's input can be in the tip frame: known when every tool in stock is
        // rigid (a tool with a joint moves it)
        let tools: Option<Vec<Vector3<Real>>> = if self.rules.require_tool {
            stock
                .iter()
                .enumerate()
                .filter(|&(t, &n)| n > 0 && self.modules[t].role == Role::Tool)
                .flat_map(|(t, _)| self.modules[t].via_in_tip.iter().copied())
                .collect()
        } else {
            None
        };
        let pts = &self.points;
        let within = |centre: &Vector3<Real>, r: Real, x: &Vector3<Real>, extra: Real| {
            (x - centre).norm() <= r + pts.tol_p + extra + SLACK * (1.0 + r)
        };
        let mut n = 0;
        for (i, p) in pts.positions.iter().enumerate() {
            let mine = tip_ball
                .as_ref()
                .is_some_and(|(c, r)| within(c, *r, p, 0.0));
            let below = || {
                free.iter().any(|(c, r0)| match (&pts.poses[i], &tools) {
                    // a tip within the tolerances moves the tool's input by at most
                    // tol_p + tol_o·|v|
                    (Some(pose), Some(tools)) => tools.iter().any(|v| {
                        let x = pose * modik_catalog::nalgebra::Point3::from(*v);
                        within(c, r0 + through, &x.coords, pts.tol_o * v.norm())
                    }),
                    _ => within(c, r0 + through + tip, p, 0.0),
                })
            };
            n += u32::from(mine || below());
        }
        n
    }
}

/// A KC of the walk that passed its own bound's coarse tests, queued for the rest.
struct Own {
    reach: Reach,
    /// Points through the coarse tests.
    reached: u32,
    /// The bound's other keys: [`optimistic`]'s arguments.
    kc: u64,
    dof: usize,
    modules: usize,
    mass: Real,
}

impl Own {
    /// Whether the KC may still enter after the wrist's tests of the points through the
    /// coarse ones (the costly test, run in the batch's threads and only while the answer
    /// is open): each point it rejects lowers the points it may reach.
    fn may_enter(&self, targets: &[Target], (tol_p, tol_o): (Real, Real), best: &Best<'_>) -> bool {
        let mut reached = self.reached;
        for t in targets.iter().filter(|t| {
            self.reach
                .admits_coarse_within(t, Within::new(tol_p, tol_o, SLACK))
        }) {
            if !self
                .reach
                .admits_wrist_within(t, Within::new(tol_p, tol_o, SLACK))
            {
                reached -= 1;
                let bound = optimistic(
                    self.kc,
                    reached,
                    targets.len() as u32,
                    self.dof,
                    self.modules,
                    self.mass,
                );
                if !best.may_enter(&bound) {
                    return false;
                }
            }
        }
        true
    }
}

/// The automatic sample: this share of the stream…
const SAMPLE_SHARE: u64 = 1000;
/// … and at most this many KCs (on two cores, 20 s of a search that takes an hour, where
/// 2^17 left the K-th best a point short and the walk a quarter slower).
const SAMPLE_MAX: u64 = 1 << 20;

/// The automatic sample size for a stream of `total` KCs
/// ([`SweepOptions::search_sample`](crate::SweepOptions::search_sample)).
pub(crate) fn default_sample(total: u64) -> u64 {
    (total / SAMPLE_SHARE).min(SAMPLE_MAX)
}

/// The ids of a sample of `n` KCs spread evenly over a stream of `total` (all of them when
/// `n ≥ total`), in stream order.
fn sample_ids(total: u64, n: u64) -> impl Iterator<Item = u64> {
    let n = n.min(total);
    (0..n).map(move |i| (u128::from(i) * u128::from(total) / u128::from(n)) as u64 + 1)
}

/// The best keys a KC with id at least `first`, `reached_at_most` reachable points, and
/// these DOF, modules and mass (lower bounds), can have.
fn optimistic(
    first: u64,
    reached_at_most: u32,
    points: u32,
    dof: usize,
    modules: usize,
    mass: Real,
) -> Ranked {
    let all = reached_at_most >= points;
    Ranked {
        kc: first,
        total_free: if reached_at_most == 0 { 0 } else { u64::MAX },
        // the rounding of the URDF masses and of the sum: a lower bound, not the value
        mass: mass * (1.0 - 1e-9) - 1e-9,
        points_reached: reached_at_most,
        min_free: if all { u32::MAX } else { 0 },
        min_torque_ok: if all { u32::MAX } else { 0 },
        dof: u8::try_from(dof).unwrap_or(u8::MAX),
        modules: u16::try_from(modules).unwrap_or(u16::MAX),
    }
}

/// The best keys of a KC whose first points gave `rows` (the others' reach flags in
/// `admits`) and whose KC-level bound is `kc` (its exact DOF, modules and mass): a point
/// evaluated is reached or not, and its collision-free (and torque-holding, when checked)
/// count is final; the points still to come may reach with any count.
fn partial(rows: &[PointRow], admits: &[bool], torque: bool, kc: &Ranked) -> Ranked {
    let points = admits.len() as u32;
    let reached = rows.iter().filter(|r| r.collision_free > 0).count() as u32
        + admits[rows.len()..].iter().filter(|&&a| a).count() as u32;
    let all = reached >= points;
    let min_free = rows
        .iter()
        .map(|r| r.collision_free)
        .min()
        .unwrap_or(u32::MAX);
    let min_torque = rows
        .iter()
        .filter_map(|r| r.torque_ok)
        .min()
        .unwrap_or(u32::MAX);
    Ranked {
        total_free: if reached == 0 { 0 } else { u64::MAX },
        points_reached: reached,
        min_free: if all { min_free } else { 0 },
        min_torque_ok: match (all, torque) {
            (false, _) => 0,
            (true, true) => min_torque,
            (true, false) => u32::MAX,
        },
        ..*kc
    }
}

/// The outcome of a search.
pub(crate) struct Found {
    pub(crate) rows: Vec<(KcRow, Vec<PointRow>)>,
    pub(crate) stats: SearchStats,
    /// Every evaluated KC's point rows' stage counts.
    pub(crate) counts: crate::StageCounts,
    /// Length of the whole stream.
    pub(crate) total: u64,
    /// The id ranges (first, last) left out unevaluated, recorded in tests only.
    #[cfg(test)]
    pub(crate) pruned: Vec<(u64, u64)>,
}

/// Runs the search for the best `k` KCs of `source`.
pub(crate) fn search(
    source: &CandidateSource,
    evaluator: &Evaluator<'_>,
    ranking: &Ranking,
    k: usize,
    sample: Option<u64>,
    progress: &dyn crate::Progress,
) -> Result<Found> {
    let n_points = evaluator.targets().len() as u32;
    let mut best = Best::new(ranking, k.max(1));
    let mut stats = SearchStats {
        k: k as u64,
        ..SearchStats::default()
    };
    let mut counts = crate::StageCounts::default();
    let mut batch: Vec<(u64, Item, Option<Own>)> = Vec::with_capacity(BATCH);
    let mut pruned: Vec<(u64, u64)> = Vec::new();
    let mut stream = candidates::Stream::new(source)?;
    let total = stream.total();
    progress.total(Some(total));
    let sample = sample.unwrap_or_else(|| default_sample(total));

    // `sampling`: KCs evaluated ahead of the walk for a good K-th best from the start,
    // counted apart (the walk meets them again)
    let run_batch = |batch: &mut Vec<(u64, Item, Option<Own>)>,
                     best: &mut Best<'_>,
                     stats: &mut SearchStats,
                     counts: &mut crate::StageCounts,
                     pruned: &mut Vec<(u64, u64)>,
                     sampling: bool|
     -> Result<()> {
        let results = batch
            .par_iter()
            // `Some(Err(()))`: stopped early
            .map(
                |(kc, item, own)| -> Result<Option<std::result::Result<Scored, ()>>> {
                    if let Some(own) = own
                        && !own.may_enter(evaluator.targets(), evaluator.tolerances(), best)
                    {
                        if !sampling {
                            progress.advance(1);
                        }
                        return Ok(None);
                    }
                    let wrap = |e: Error| Error::Candidate {
                        kc: *kc,
                        name: candidates::candidate_name(source, item),
                        source: Box::new(e),
                    };
                    let built = candidates::build(source, *kc, item).map_err(wrap)?;
                    let reach = evaluator.points_within_reach(&built.chain);
                    let bound = optimistic(
                        *kc,
                        reach,
                        n_points,
                        built.chain.dof(),
                        built.module_count,
                        built.mass,
                    );
                    if !sampling {
                        progress.advance(1);
                    }
                    if !best.may_enter(&bound) {
                        return Ok(None);
                    }
                    // the points so far bound the KC's keys: stop once they cannot enter
                    let stop = |rows: &[PointRow], admits: &[bool]| {
                        !best.may_enter(&partial(rows, admits, evaluator.torque_checked(), &bound))
                    };
                    let evaluated = evaluator.evaluate_until(*kc, &built, &stop).map_err(wrap)?;
                    Ok(Some(
                        evaluated
                            .map(|(row, points)| (Ranked::of(&row), row, points))
                            .ok_or(()),
                    ))
                },
            )
            .collect::<Result<Vec<_>>>()?;
        for ((kc, _, _), r) in batch.iter().zip(results) {
            if sampling {
                stats.sampled += 1;
                if let Some(Ok(s)) = r {
                    best.offer(s);
                }
                continue;
            }
            match r {
                None => {
                    stats.kc_pruned += 1;
                    if cfg!(test) {
                        pruned.push((*kc, *kc));
                    }
                }
                Some(Err(())) => {
                    stats.stopped_early += 1;
                    if cfg!(test) {
                        pruned.push((*kc, *kc));
                    }
                }
                Some(Ok(s)) => {
                    stats.evaluated += 1;
                    counts.kcs += 1;
                    counts.kcs_reaching_all += u64::from(s.1.points_reached == n_points);
                    for p in &s.2 {
                        crate::run::count_point(counts, p);
                    }
                    best.offer(s);
                }
            }
        }
        batch.clear();
        Ok(())
    };
    // evaluates the queued KCs (`true`: the sample's) and updates the best K
    macro_rules! flush {
        ($sampling:expr) => {
            run_batch(
                &mut batch,
                &mut best,
                &mut stats,
                &mut counts,
                &mut pruned,
                $sampling,
            )?
        };
    }

    match source {
        CandidateSource::Robots(_) => {
            for (kc, item) in stream {
                batch.push((kc, item, None));
                if batch.len() == BATCH {
                    flush!(false);
                }
            }
        }
        CandidateSource::Catalog {
            catalog,
            inventory,
            rules,
            limit,
            ..
        } => {
            // a sample spread over the stream first: its best K bound the walk from the
            // start, where the walk's own first KCs may all be poor
            for id in sample_ids(total, sample) {
                stream.seek(id - 1);
                batch.extend(stream.next().map(|(kc, item)| (kc, item, None)));
                if batch.len() == BATCH {
                    flush!(true);
                }
            }
            flush!(true);
            let limit = limit.unwrap_or(u64::MAX);
            let mut walk = Enumeration::new(catalog, inventory, rules.clone())?;
            let mut tree = Tree::new(catalog, rules, evaluator);
            // the parts of the walk's current state, root first
            let mut parts: Vec<SerialPart> = Vec::new();
            // ids passed so far (evaluated, pruned or queued)
            let mut passed: u64 = 0;
            while let Some(part) = walk.next_node() {
                let depth = walk.node_depth();
                parts.truncate(depth - 1);
                tree.push(depth, &part, parts.last());
                parts.push(part);
                stats.nodes += 1;
                let candidate = walk.node_candidate();
                if let Some(c) = &candidate
                    && c.id > limit
                {
                    break;
                }
                let own = candidate.is_some();
                let reach = tree.points_within_reach(&part, walk.stock(), walk.node_dof(), own);
                let place = tree.places.last().expect("a place");
                // the subtree's ids follow those passed
                let bound = optimistic(
                    passed + 1,
                    reach,
                    n_points,
                    walk.node_dof().max(rules.min_dof),
                    depth + usize::from(!own),
                    place.mass,
                );
                if !best.may_enter(&bound) {
                    let below = walk.skip_below();
                    let here = u64::from(own);
                    let pruned_kcs = (here + below).min(limit.saturating_sub(passed));
                    stats.prefix_pruned_subtrees += 1;
                    stats.prefix_pruned_kcs += pruned_kcs;
                    if cfg!(test) && pruned_kcs > 0 {
                        pruned.push((passed + 1, passed + pruned_kcs));
                    }
                    passed += pruned_kcs;
                    progress.advance(pruned_kcs);
                    continue;
                }
                if let Some(c) = candidate {
                    passed += 1;
                    // the bound the KC's own chain gives, from the tree: a KC it rules out
                    // is not built (its coarse tests here, the wrist's in the batch)
                    let dof = walk.node_dof().max(rules.min_dof);
                    let coarse = tree.own_coarse(&part);
                    let reached = coarse.as_ref().map_or(n_points, |(_, n)| *n);
                    let own_bound = optimistic(c.id, reached, n_points, dof, depth, place.mass);
                    if best.may_enter(&own_bound) {
                        let own = coarse.map(|(reach, reached)| Own {
                            reach,
                            reached,
                            kc: c.id,
                            dof,
                            modules: depth,
                            mass: place.mass,
                        });
                        batch.push((c.id, Item::Catalog(c), own));
                    } else {
                        stats.kc_pruned += 1;
                        if cfg!(test) {
                            pruned.push((c.id, c.id));
                        }
                        progress.advance(1);
                    }
                    if batch.len() == BATCH {
                        flush!(false);
                    }
                }
                if passed >= limit {
                    break;
                }
            }
        }
    }
    flush!(false);
    Ok(Found {
        rows: best.into_rows(),
        stats,
        counts,
        total,
        #[cfg(test)]
        pruned,
    })
}

#[cfg(test)]
mod tests {
    use modik_kinematics::Chain;

    use super::*;
    use crate::SweepOptions;
    use crate::candidates::{Stream, build, shipped};
    use crate::task::{Task, TaskPoint};

    /// FK poses of a few KCs of `source`, and positions: reachable by some KCs, not others.
    fn task(source: &CandidateSource, picks: &[usize]) -> Task {
        let mut points = Vec::new();
        for (i, (kc, item)) in Stream::new(source).unwrap().enumerate() {
            if !picks.contains(&i) {
                continue;
            }
            let chain: Chain = build(source, kc, &item).unwrap().chain;
            let q: Vec<Real> = (0..chain.dof())
                .map(|j| ((i * 5 + j * 3) as Real * 0.618).fract() * 3.0 - 1.5)
                .collect();
            let pose = chain.fk(&q).unwrap();
            points.push(TaskPoint {
                target: Target::Pose(pose),
                locks: vec![],
            });
            points.push(TaskPoint {
                target: Target::Position(pose.translation.vector * 1.3),
                locks: vec![],
            });
        }
        Task::new(points)
    }

    /// Bounds are necessary conditions: at every prefix of every KC (the KC itself
    /// included), the points within reach are at least the points the KC solves, and the
    /// optimistic keys are at least as good as the KC's under every ranking.
    #[test]
    fn no_bound_cuts_off_what_a_kc_below_achieves() {
        let rankings: Vec<Ranking> = [
            "reached,min-free,dof,modules,mass",
            "mass",
            "dof,modules",
            "total-free",
            "min-torque-ok,reached",
        ]
        .iter()
        .map(|r| r.parse().unwrap())
        .collect();
        let mut checked = 0;
        let mut cut = 0;
        let mut own_cut = 0;
        for (max_dof, limit, picks) in [(6, 600, [3, 300, 550]), (3, 2000, [10, 900, 1900])] {
            let source = shipped(max_dof, limit);
            let task = task(&source, &picks);
            let options = SweepOptions {
                collision: crate::CollisionSettings {
                    acm_samples: 200,
                    ..Default::default()
                },
                ..SweepOptions::default()
            };
            let evaluator = Evaluator::new(&task, &options);
            let CandidateSource::Catalog {
                catalog,
                inventory,
                rules,
                ..
            } = &source
            else {
                unreachable!()
            };
            let mut walk = Enumeration::new(catalog, inventory, rules.clone()).unwrap();
            let mut tree = Tree::new(catalog, rules, &evaluator);
            let n = evaluator.targets().len() as u32;
            let mut parts: Vec<SerialPart> = Vec::new();
            let mut bounds: Vec<Ranked> = Vec::new();
            while let Some(part) = walk.next_node() {
                let depth = walk.node_depth();
                parts.truncate(depth - 1);
                bounds.truncate(depth - 1);
                tree.push(depth, &part, parts.last());
                parts.push(part);
                let candidate = walk.node_candidate();
                if candidate.as_ref().is_some_and(|c| c.id > limit) {
                    break;
                }
                let own = candidate.is_some();
                let reach = tree.points_within_reach(&part, walk.stock(), walk.node_dof(), own);
                bounds.push(optimistic(
                    u64::MAX,
                    reach,
                    n,
                    walk.node_dof().max(rules.min_dof),
                    depth + usize::from(!own),
                    tree.places.last().unwrap().mass,
                ));
                let Some(c) = candidate else { continue };
                let item = Item::Catalog(c.clone());
                let built = build(&source, c.id, &item).unwrap();
                // the tree's bound of a complete assembly admits what its chain's admits
                let from_tree = tree.own_reach(&part).expect("a tip");
                let from_chain = crate::evaluate::Reach::of(&built.chain);
                let (tol_p, tol_o) = evaluator.tolerances();
                for (i, t) in evaluator.targets().iter().enumerate() {
                    let chain_admits = from_chain.admits(t, tol_p, tol_o);
                    assert!(
                        !chain_admits
                            || from_tree.admits_within(t, Within::new(tol_p, tol_o, SLACK)),
                        "kc {}: point {i} admitted by the chain's reach bound, not the tree's",
                        c.id
                    );
                    own_cut += usize::from(!chain_admits);
                }
                // every 4th KC through the whole filter chain (collision, IK)
                if c.id % 4 != 0 {
                    continue;
                }
                let (row, points) = evaluator.evaluate(c.id, &built).unwrap();
                let solved = points.iter().filter(|p| p.solutions > 0).count() as u32;
                let kc_reach = evaluator.points_within_reach(&built.chain);
                assert!(kc_reach >= solved, "kc {}", c.id);
                let mut actual = Ranked::of(&row);
                actual.kc = 0;
                for (d, b) in bounds.iter().enumerate() {
                    assert!(
                        b.points_reached >= solved,
                        "kc {} ({}): prefix of {} parts bounds {} points, {solved} solved",
                        c.id,
                        row.modules,
                        d + 1,
                        b.points_reached
                    );
                    cut += usize::from(b.points_reached < n);
                    for r in &rankings {
                        assert!(
                            r.compare(&Ranked { kc: 0, ..*b }, &actual).is_le(),
                            "kc {} ({}), ranking {r}: the prefix of {} parts bounds {b:?}, the KC has {actual:?}",
                            c.id,
                            row.modules,
                            d + 1
                        );
                    }
                }
                checked += 1;
            }
        }
        assert!(checked > 500, "{checked} KCs checked");
        assert!(cut > 500, "the prefix bound never excluded a point ({cut})");
        assert!(
            own_cut > 500,
            "the KCs' reach bound never excluded a point ({own_cut})"
        );
    }

    #[test]
    fn the_sample_spreads_over_the_stream_in_order() {
        let ids: Vec<u64> = sample_ids(10, 4).collect();
        assert_eq!(ids, [1, 3, 6, 8]);
        assert_eq!(sample_ids(5, 9).collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
        assert_eq!(sample_ids(7, 0).count(), 0);
        // no overflow at the ends of the id range
        let far: Vec<u64> = sample_ids(u64::MAX, 3).collect();
        assert_eq!(far[0], 1);
        assert!(far.windows(2).all(|w| w[0] < w[1]) && far[2] < u64::MAX);
        assert_eq!(default_sample(1_174_181_460), 1 << 20);
        assert_eq!(default_sample(50_000), 50);
        assert_eq!(default_sample(999), 0);
    }

    /// Bounds are necessary conditions, seen from the answer: no subtree or KC the search
    /// leaves out holds a KC that the exhaustive sweep ranks among the best K.
    #[test]
    fn no_pruned_id_is_in_the_exhaustive_top_k() {
        let source = shipped(6, 200);
        let task = task(&source, &[20, 100, 180]);
        let options = SweepOptions {
            collision: crate::CollisionSettings {
                acm_samples: 50,
                ..Default::default()
            },
            chunk_size: 100,
            ..SweepOptions::default()
        };
        let sweep = crate::Sweep::new(task, source, options).unwrap();
        let out = tempfile::tempdir().unwrap();
        sweep.run(out.path(), false, &()).unwrap();
        let mut all = crate::read_kcs(&out.path().join("kcs.parquet"), true).unwrap();
        all.sort_by_key(|k| k.rank);
        let evaluator = Evaluator::new(&sweep.task, &sweep.options);
        let mut pruned_somewhere = 0;
        for (k, sample) in [
            (1, None),
            (10, None),
            (50, None),
            (10, Some(40)),
            (50, Some(200)),
        ] {
            let found = search(
                &sweep.candidates,
                &evaluator,
                &sweep.options.ranking,
                k,
                sample,
                &(),
            )
            .unwrap();
            assert_eq!(found.stats.sampled, sample.unwrap_or(0));
            pruned_somewhere += found.pruned.len();
            let left_out: u64 = found.pruned.iter().map(|(a, b)| b - a + 1).sum();
            assert_eq!(
                left_out,
                found.stats.prefix_pruned_kcs + found.stats.kc_pruned + found.stats.stopped_early,
                "K {k}"
            );
            // a sampled KC is in the best K before the walk meets it, which may then leave
            // it out (its bound ties with itself)
            let sampled: Vec<u64> = sample_ids(found.total, sample.unwrap_or(0)).collect();
            for row in all[..k].iter().filter(|r| !sampled.contains(&r.kc)) {
                assert!(
                    !found
                        .pruned
                        .iter()
                        .any(|(a, b)| (*a..=*b).contains(&row.kc)),
                    "K {k}: kc {} (rank {}) was pruned",
                    row.kc,
                    row.rank
                );
            }
        }
        assert!(pruned_somewhere > 0, "nothing pruned: a weak test");
    }
}

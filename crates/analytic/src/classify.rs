//! Which closed-form family a chain belongs to, from its joint axes at home.
//!
//! Only relations between *consecutive* axes are used (a parallel run, a concurrent
//! triple, an intersecting pair): joint motions between them move them together, so the
//! relations hold in every configuration, not only at home.

use arrayvec::ArrayVec;
use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::axes::{Tolerance, concurrent, distance_to_line, meet, parallel, perpendicular};
use crate::plan::{Anchor, Family, Plan, Position};
use crate::poe::Screw;

const UNBOUNDED: (Real, Real) = (Real::NEG_INFINITY, Real::INFINITY);

/// Revolute axes `i` and `i + 1` on one line: the chain has lost a degree of freedom. (A
/// prismatic joint along a revolute axis is a cylindrical pair and loses none.)
pub(crate) fn collinear_pair(s: &[Screw], tol: &Tolerance) -> Option<usize> {
    (0..s.len().saturating_sub(1)).find(|&i| {
        !s[i].prismatic
            && !s[i + 1].prismatic
            && parallel(&s[i], &s[i + 1], tol)
            && distance_to_line(&s[i], &s[i + 1].point) <= tol.distance
    })
}

/// The centre of a spherical wrist at revolute joints 4–6 of `s` (6 screws).
fn wrist_centre(s: &[Screw], tol: &Tolerance) -> Option<Vector3<Real>> {
    let wrist = [&s[3], &s[4], &s[5]];
    if parallel(wrist[0], wrist[1], tol) || parallel(wrist[1], wrist[2], tol) {
        return None;
    }
    concurrent(&wrist, tol)
}

/// The Stanford arm: revolute joints 1 and 2 meeting, joint 3 prismatic, a spherical
/// wrist at 4–6.
fn stanford(s: &[Screw], tol: &Tolerance) -> Option<Anchor> {
    let kinds_fit = s.iter().enumerate().all(|(i, x)| x.prismatic == (i == 2));
    if !kinds_fit {
        return None;
    }
    let centre = wrist_centre(s, tol)?;
    let shoulder = meet(&s[0], &s[1], tol)?;
    Some(Anchor::Wrist { centre, shoulder })
}

/// Spherical wrist at joints 4–6 of `s` (6 screws), with the position variant.
fn spherical_wrist(s: &[Screw], tol: &Tolerance) -> Option<(Position, Anchor)> {
    let centre = wrist_centre(s, tol)?;
    let anchor = |shoulder| Anchor::Wrist { centre, shoulder };
    if parallel(&s[1], &s[2], tol) {
        return Some((Position::Parallel23, anchor(centre)));
    }
    if parallel(&s[0], &s[1], tol) {
        return Some((Position::Parallel12, anchor(centre)));
    }
    if let Some(o) = meet(&s[0], &s[1], tol) {
        return Some((Position::Intersecting12, anchor(o)));
    }
    if let Some(o) = meet(&s[1], &s[2], tol) {
        return Some((Position::Intersecting23, anchor(o)));
    }
    Some((Position::General, anchor(centre)))
}

/// Axes 2–4 of `s` (6 screws) parallel.
fn three_parallel(s: &[Screw], tol: &Tolerance) -> Option<(bool, Anchor)> {
    if !(parallel(&s[1], &s[2], tol) && parallel(&s[2], &s[3], tol)) {
        return None;
    }
    // the parallel run must not swallow a neighbour (a planar 4R), and SP6 needs joints
    // 1 and 5 to leave the plane
    if parallel(&s[0], &s[1], tol) || parallel(&s[3], &s[4], tol) {
        return None;
    }
    let n = s[1].axis;
    match meet(&s[4], &s[5], tol) {
        Some(c) => Some((true, Anchor::Parallel { n, x: c })),
        None => Some((false, Anchor::Parallel { n, x: s[5].point })),
    }
}

/// The first family that fits `s` (the free screws in chain order), trying the chain as
/// it is and reversed; `None` when none does.
pub(crate) fn classify(s: &[Screw], tol: &Tolerance) -> Option<Plan> {
    let rev: Vec<Screw> = s.iter().rev().copied().collect();
    if s.iter().any(|x| x.prismatic) {
        // the one family with a prismatic joint; the revolute families' tests look at lines
        // and would take a prismatic direction for an axis
        if s.len() != 6 {
            return None;
        }
        let plan = |anchor, reversed| Plan {
            family: Family::SphericalWrist(Position::IntersectingPrismatic),
            reversed,
            anchor,
            travel: UNBOUNDED,
        };
        return stanford(s, tol)
            .map(|a| plan(a, false))
            .or_else(|| stanford(&rev, tol).map(|a| plan(a, true)));
    }
    match s.len() {
        6 => {
            let forward = spherical_wrist(s, tol);
            let backward = spherical_wrist(&rev, tol);
            // special position variants first: they need fewer, better-conditioned steps
            let plan = |(p, a): (Position, Anchor), reversed| Plan {
                family: Family::SphericalWrist(p),
                reversed,
                anchor: a,
                travel: UNBOUNDED,
            };
            let special =
                |x: &Option<(Position, Anchor)>| x.is_some_and(|(p, _)| p != Position::General);
            if special(&forward) {
                return forward.map(|x| plan(x, false));
            }
            if special(&backward) {
                return backward.map(|x| plan(x, true));
            }
            let parallel_plan = |(i, a): (bool, Anchor), reversed| Plan {
                family: Family::ThreeParallel { intersecting: i },
                reversed,
                anchor: a,
                travel: UNBOUNDED,
            };
            let fwd3 = three_parallel(s, tol);
            let bwd3 = three_parallel(&rev, tol);
            if let Some(x) = fwd3.filter(|x| x.0) {
                return Some(parallel_plan(x, false));
            }
            if let Some(x) = bwd3.filter(|x| x.0) {
                return Some(parallel_plan(x, true));
            }
            if let Some(x) = forward {
                return Some(plan(x, false));
            }
            if let Some(x) = backward {
                return Some(plan(x, true));
            }
            let general = |reversed| Plan {
                family: Family::General6R,
                reversed,
                anchor: Anchor::None,
                travel: UNBOUNDED,
            };
            fwd3.map(|x| parallel_plan(x, false))
                .or_else(|| bwd3.map(|x| parallel_plan(x, true)))
                .or_else(|| crate::family::general_6r::fits(s).then(|| general(false)))
                .or_else(|| crate::family::general_6r::fits(&rev).then(|| general(true)))
        }
        4 => {
            let fits = |s: &[Screw]| {
                parallel(&s[1], &s[2], tol)
                    && parallel(&s[2], &s[3], tol)
                    && !parallel(&s[0], &s[1], tol)
            };
            let plan = |reversed, s: &[Screw]| Plan {
                family: Family::FourDofParallel,
                reversed,
                anchor: Anchor::Parallel {
                    n: s[1].axis,
                    x: s[3].point,
                },
                travel: UNBOUNDED,
            };
            if fits(s) {
                Some(plan(false, s))
            } else if fits(&rev) {
                Some(plan(true, &rev))
            } else {
                None
            }
        }
        _ => None,
    }
}

/// A 4R or 5R completed to a 6R by virtual revolute joints: the 6 screws in chain order
/// and, per position, the index of the chain's free joint there (`None`: virtual).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Completion {
    pub(crate) screws: Vec<Screw>,
    pub(crate) layout: Vec<Option<usize>>,
}

/// The first way to complete a 5R (one virtual joint) or a 4R (two) to a 6R, most
/// structured first, for which `f` gives a value; `None` for other chains or when none does.
///
/// A 6R solution with the virtual angles at 0 is a solution of the chain, and every
/// solution of the chain is one, so the 6R's complete solution set gives the chain's —
/// provided the 6R keeps all six degrees of freedom there. That fails when a virtual
/// twist lies in the span of the chain's own (e.g. a virtual axis through a PUMA's wrist
/// centre, already spanned by its three wrist axes), so a completion whose Jacobian is
/// rank-deficient at generic configurations is skipped; that check (three determinants)
/// is made only for the completions tried, since a sweep classifies every 4- and 5-joint
/// KC once.
///
/// Tip placements go first: on the common normal of the last two axes (through their
/// meeting point when they meet, which makes a spherical wrist), then at the base on the
/// common normal of the first two; a 4R gets two perpendicular axes through a point of its
/// last (or first) axis, a spherical wrist (or shoulder).
pub(crate) fn first_completion<T>(
    s: &[Screw],
    tol: &Tolerance,
    mut f: impl FnMut(Completion) -> Option<T>,
) -> Option<T> {
    if s.iter().any(|x| x.prismatic) || !(s.len() == 4 || s.len() == 5) {
        return None;
    }
    let n = s.len();
    // virtual screws inserted before chain position `at` (n: at the tip), in the order
    // they are tried
    let mut candidates: ArrayVec<ArrayVec<(usize, Screw), 2>, 6> = ArrayVec::new();
    let one = |at: usize, x: Screw| [(at, x)].into_iter().collect();
    if n == 5 {
        candidates.push(one(5, common_normal(&s[3], &s[4], tol)));
        candidates.push(one(0, common_normal(&s[1], &s[0], tol)));
        // between joints k − 1 and k, on their common normal
        for k in [4, 1, 3, 2] {
            candidates.push(one(k, common_normal(&s[k - 1], &s[k], tol)));
        }
    } else {
        let [a, b] = crossed_pair(&s[3]);
        candidates.push([(4, a), (4, b)].into_iter().collect());
        let [a, b] = crossed_pair(&s[0]);
        candidates.push([(0, b), (0, a)].into_iter().collect());
        candidates.push(
            [
                (0, common_normal(&s[1], &s[0], tol)),
                (4, common_normal(&s[2], &s[3], tol)),
            ]
            .into_iter()
            .collect(),
        );
    }
    for inserts in &candidates {
        let mut screws = Vec::with_capacity(6);
        let mut layout = Vec::with_capacity(6);
        let virtual_at = |k: usize| inserts.iter().filter(move |(at, _)| *at == k);
        for (k, x) in s.iter().enumerate() {
            for (_, v) in virtual_at(k) {
                screws.push(*v);
                layout.push(None);
            }
            screws.push(*x);
            layout.push(Some(k));
        }
        for (_, v) in virtual_at(n) {
            screws.push(*v);
            layout.push(None);
        }
        if keeps_every_degree_of_freedom(&screws)
            && let Some(t) = f(Completion { screws, layout })
        {
            return Some(t);
        }
    }
    None
}

/// A 5R's screws (chain order) with a virtual revolute joint second, on the common
/// normal of its first two axes.
pub(crate) fn virtual_second(s: &[Screw], tol: &Tolerance) -> [Screw; 6] {
    let v = common_normal(&s[0], &s[1], tol);
    [s[0], v, s[1], s[2], s[3], s[4]]
}

/// A 5R's screws (chain order) with a virtual revolute joint fifth, on the common normal of
/// its last two axes.
pub(crate) fn virtual_fifth(s: &[Screw], tol: &Tolerance) -> [Screw; 6] {
    let v = common_normal(&s[3], &s[4], tol);
    [s[0], s[1], s[2], s[3], v, s[4]]
}

fn revolute(axis: Vector3<Real>, point: Vector3<Real>) -> Screw {
    Screw {
        axis,
        point,
        prismatic: false,
    }
}

/// The common normal of two axes as a revolute axis, through its foot on `b` (any
/// perpendicular of `b` through a point of it when they are parallel).
fn common_normal(a: &Screw, b: &Screw, tol: &Tolerance) -> Screw {
    if parallel(a, b, tol) {
        return revolute(perpendicular(&b.axis), b.point);
    }
    let n = a.axis.cross(&b.axis).normalize();
    // closest points a.point + s·a.axis and b.point + t·b.axis
    let d = b.point - a.point;
    let ab = a.axis.dot(&b.axis);
    let t = (ab * a.axis.dot(&d) - b.axis.dot(&d)) / (1.0 - ab * ab);
    revolute(n, b.point + b.axis * t)
}

/// Two axes through a point of `a`, perpendicular to it and to each other.
fn crossed_pair(a: &Screw) -> [Screw; 2] {
    let u = perpendicular(&a.axis);
    [revolute(u, a.point), revolute(a.axis.cross(&u), a.point)]
}

/// Whether the 6 screws' Jacobian has full rank at a few generic configurations: its
/// determinant against the product of its column norms (1 for orthogonal columns; the
/// scale of positions taken from the chain).
fn keeps_every_degree_of_freedom(s: &[Screw]) -> bool {
    const GENERIC: [[Real; 6]; 3] = [
        [0.31, -0.72, 1.13, 0.41, -1.29, 0.93],
        [-2.05, 1.47, -0.36, 2.71, 0.58, -1.62],
        [1.21, 2.33, -1.94, -0.67, 1.88, 0.27],
    ];
    let scale = s
        .iter()
        .map(|x| (x.point - s[0].point).norm())
        .fold(1e-3, Real::max);
    GENERIC.iter().all(|q| {
        let mut g = modik_kinematics::Frame {
            r: Matrix3::identity(),
            t: Vector3::zeros(),
        };
        let mut j = nalgebra::Matrix6::<Real>::zeros();
        for (c, (x, &v)) in s.iter().zip(q).enumerate() {
            let w = g.r * x.axis;
            let p = (g.apply(&x.point) - s[0].point) / scale;
            j.fixed_view_mut::<3, 1>(0, c).copy_from(&p.cross(&w));
            j.fixed_view_mut::<3, 1>(3, c).copy_from(&w);
            g = g.mul(&x.motion(v));
        }
        let norms: Real = j.column_iter().map(|c| c.norm()).product();
        norms > 0.0 && j.determinant().abs() > 1e-6 * norms
    })
}

/// What a 6-joint chain with one prismatic joint at 3 (or 4) lacks to be a Stanford arm.
fn stanford_miss(s: &[Screw], tol: &Tolerance) -> String {
    let rev: Vec<Screw> = s.iter().rev().copied().collect();
    let (s, first) = match s.iter().filter(|x| x.prismatic).count() {
        1 if s.len() == 6 && s[2].prismatic => (s, 1),
        1 if s.len() == 6 && s[3].prismatic => (&rev[..], 6),
        _ => return String::new(),
    };
    // joint numbers in chain order
    let n = |k: usize| if first == 1 { k + 1 } else { 6 - k };
    let mut lacks = Vec::new();
    if meet(&s[0], &s[1], tol).is_none() {
        lacks.push(format!("axes {} and {} do not meet", n(0), n(1)));
    }
    if wrist_centre(s, tol).is_none() {
        lacks.push(format!(
            "axes {}–{} do not meet in a point",
            n(3).min(n(5)),
            n(3).max(n(5))
        ));
    }
    if lacks.is_empty() {
        String::new()
    } else {
        format!(", and {}", lacks.join(", "))
    }
}

/// Why a chain of `dof` free joints fits no family (for the error message).
pub(crate) fn explain(s: &[Screw], tol: &Tolerance) -> String {
    if let Some(i) = s.iter().position(|x| x.prismatic) {
        return format!(
            "no closed-form family fits: a prismatic joint is covered only as joint 3 of 6 \
             (or joint 4, the structure at the base) after two revolute joints whose axes \
             meet and before a spherical wrist (the Stanford arm); here free joint {} of {} \
             is prismatic{}",
            i + 1,
            s.len(),
            stanford_miss(s, tol)
        );
    }
    match s.len() {
        6 => {
            let mut found = Vec::new();
            for i in 0..4 {
                if let Some(c) = concurrent(&[&s[i], &s[i + 1], &s[i + 2]], tol)
                    && !parallel(&s[i], &s[i + 1], tol)
                {
                    found.push(format!(
                        "axes {}–{} meet at ({:.3}, {:.3}, {:.3})",
                        i + 1,
                        i + 3,
                        c.x,
                        c.y,
                        c.z
                    ));
                }
            }
            for i in 0..5 {
                if parallel(&s[i], &s[i + 1], tol) {
                    found.push(format!("axes {} and {} are parallel", i + 1, i + 2));
                } else if meet(&s[i], &s[i + 1], tol).is_some() {
                    found.push(format!("axes {} and {} meet", i + 1, i + 2));
                }
            }
            let have = if found.is_empty() {
                "no two consecutive axes meet or are parallel (a general 6R)".to_string()
            } else {
                found.join(", ")
            };
            format!(
                "no closed-form family fits: it needs three consecutive axes meeting in a \
                 point at the tip or the base (a spherical wrist) or axes 2–4 or 3–5 parallel, \
                 or else an axis geometry on which the general-6R elimination is regular (the \
                 products of joints 1 and 2, or of 5 and 6, independent); here {have}"
            )
        }
        4 => "no closed-form family fits: a 4R needs axes 2–4 (or 1–3) parallel and the \
              remaining axis not, or else the 6R it makes with two virtual joints at the tip \
              must fit a family"
            .to_string(),
        5 => "no closed-form family fits: a 5R is solved as the 6R it makes with a virtual \
              joint at the tip, and that 6R fits no family and the general-6R elimination is \
              degenerate on its axes"
            .to_string(),
        n => {
            format!("the analytic families cover 4 to 6 free revolute joints; this problem has {n}")
        }
    }
}

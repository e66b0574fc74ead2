//! URDF → [`Chain`]: find the serial path, validate it, fold fixed joints.

use std::collections::{HashMap, HashSet};

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::chain::Chain;
use crate::error::{Error, Result};
use crate::joint::{Joint, JointKind, LinkFrame};
use crate::{MAX_MAGNITUDE, Real};

/// Converts a URDF `<origin xyz rpy>` to an isometry.
///
/// URDF `rpy` is extrinsic X-Y-Z (R = Rz(y)·Ry(p)·Rx(r)), which is what
/// `UnitQuaternion::from_euler_angles(r, p, y)` builds.
#[must_use]
pub fn isometry_from_urdf_pose(pose: &urdf_rs::Pose) -> Isometry3<Real> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    )
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Chain {
    /// Parses URDF text (see [`parse_urdf`](crate::parse_urdf): depth, size and limit
    /// checks) and builds the chain (see [`Chain::from_urdf`]).
    pub fn from_urdf_str(urdf: &str, base: Option<&str>, tip: Option<&str>) -> Result<Chain> {
        let robot = crate::parse_urdf(urdf)?;
        Chain::from_urdf(&robot, base, tip)
    }

    /// The serial chain from `base` to `tip` of a parsed URDF.
    ///
    /// Without `base`, the root link (the one link that is no joint's child). Without `tip`,
    /// the single leaf link; several leaves give [`Error::MultipleLeaves`] listing them.
    /// Fixed joints are folded into the neighbouring transforms, so the tip may sit behind
    /// fixed joints (a tool flange). Links rigidly attached to the path through fixed joints
    /// are reported by [`Chain::link_poses`] too, so collision checking sees them.
    ///
    /// Time and memory are linear in the number of links and joints: links are indexed by
    /// name once, and every walk over the tree visits each link once.
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Chain> {
        let tree = Tree::new(robot)?;
        let known = || tree.names.join(", ");
        let base = match base {
            Some(b) => tree
                .index
                .get(b)
                .copied()
                .ok_or_else(|| Error::UnknownLink {
                    role: "base",
                    name: b.to_string(),
                    known: known(),
                })?,
            None => {
                let roots: Vec<usize> = (0..tree.names.len())
                    .filter(|&l| tree.parent_joint[l].is_none())
                    .collect();
                match roots.as_slice() {
                    [r] => *r,
                    _ => {
                        return Err(Error::NoSingleRoot {
                            roots: tree.join_names(&roots),
                        });
                    }
                }
            }
        };
        let tip = match tip {
            Some(t) => tree
                .index
                .get(t)
                .copied()
                .ok_or_else(|| Error::UnknownLink {
                    role: "tip",
                    name: t.to_string(),
                    known: known(),
                })?,
            None => {
                let leaves = tree.leaves_below(base);
                match leaves.as_slice() {
                    [t] => *t,
                    [] => base,
                    _ => {
                        return Err(Error::MultipleLeaves {
                            leaves: tree.join_names(&leaves),
                        });
                    }
                }
            }
        };
        let (base_name, tip_name) = (tree.names[base], tree.names[tip]);
        let path = tree.path_up(tip, base).ok_or_else(|| Error::NoPath {
            base: base_name.to_string(),
            tip: tip_name.to_string(),
        })?;

        let (joints, mut links, pending) = fold_path(
            base_name,
            tip_name,
            path.iter().rev().map(|&ji| &robot.joints[ji]),
        )?;
        tree.attach_fixed_descendants(&mut links)?;

        Ok(Chain::from_parts(
            robot.name.clone(),
            base_name,
            tip_name,
            joints,
            pending,
            links,
        ))
    }
}

impl Chain {
    /// [`Chain::from_urdf`] of a URDF whose links are exactly the ends of `joints`, a path
    /// in order from the root link (each joint's parent is the previous one's child), built
    /// without indexing the links by name: for a model made in memory, such as a sweep's
    /// KC, that indexing is most of the time. `None` when `joints` is no such path (or
    /// repeats a name), for the caller to build the model and call `from_urdf`; otherwise
    /// the chain, or the error, `from_urdf` gives.
    #[must_use]
    pub fn from_urdf_path(name: &str, joints: &[urdf_rs::Joint]) -> Option<Result<Chain>> {
        let (first, last) = (joints.first()?, joints.last()?);
        let continuous = joints
            .windows(2)
            .all(|w| w[0].child.link == w[1].parent.link);
        // sorted, a repeat is next to its twin: cheaper than hashing for a few dozen names
        let mut links: Vec<&str> = std::iter::once(first.parent.link.as_str())
            .chain(joints.iter().map(|j| j.child.link.as_str()))
            .collect();
        let mut joint_names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
        links.sort_unstable();
        joint_names.sort_unstable();
        let distinct =
            links.windows(2).all(|w| w[0] != w[1]) && joint_names.windows(2).all(|w| w[0] != w[1]);
        if !(continuous && distinct) {
            return None;
        }
        let (base, tip) = (first.parent.link.as_str(), last.child.link.as_str());
        Some(
            fold_path(base, tip, joints.iter()).map(|(joints, links, tip_offset)| {
                Chain::from_parts(name, base, tip, joints, tip_offset, links)
            }),
        )
    }
}

/// The joints and link frames of the path `path` from `base` to `tip` (joints in order),
/// fixed joints folded into their neighbours, and the tip's offset from the last joint.
fn fold_path<'j>(
    base: &str,
    tip: &str,
    path: impl Iterator<Item = &'j urdf_rs::Joint>,
) -> Result<(Vec<Joint>, Vec<LinkFrame>, Isometry3<Real>)> {
    let mut joints = Vec::new();
    let mut links = vec![LinkFrame {
        name: base.to_string(),
        segment: None,
        offset: Isometry3::identity(),
    }];
    let mut pending = Isometry3::identity();
    for uj in path {
        let origin = checked_origin(uj)?;
        let kind = match uj.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute => Some(JointKind::Revolute),
            urdf_rs::JointType::Continuous => Some(JointKind::Continuous),
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
            urdf_rs::JointType::Floating => return Err(unsupported(uj, "floating")),
            urdf_rs::JointType::Planar => return Err(unsupported(uj, "planar")),
            urdf_rs::JointType::Spherical => return Err(unsupported(uj, "spherical")),
        };
        match kind {
            None => pending *= origin,
            Some(kind) => {
                joints.push(checked_joint(uj, kind, pending * origin)?);
                pending = Isometry3::identity();
            }
        }
        links.push(LinkFrame {
            name: uj.child.link.clone(),
            segment: joints.len().checked_sub(1),
            offset: pending,
        });
    }
    if joints.is_empty() {
        return Err(Error::NoJoints {
            base: base.to_string(),
            tip: tip.to_string(),
        });
    }
    Ok((joints, links, pending))
}

/// The link tree of a URDF, indexed once: links by name, each link's parent joint and child
/// joints (in file order).
struct Tree<'a> {
    robot: &'a urdf_rs::Robot,
    names: Vec<&'a str>,
    index: HashMap<&'a str, usize>,
    /// Per link: the joint whose child it is.
    parent_joint: Vec<Option<usize>>,
    /// Per link: the joints whose parent it is, in file order.
    child_joints: Vec<Vec<usize>>,
    /// Per joint: its parent and child link.
    ends: Vec<(usize, usize)>,
}

impl<'a> Tree<'a> {
    /// Indexes the links and joints; rejects repeated names, undefined links, a link with
    /// two parents and cycles.
    fn new(robot: &'a urdf_rs::Robot) -> Result<Tree<'a>> {
        let names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        if names.is_empty() {
            return Err(Error::NoLinks);
        }
        // a repeated name would make the tree ambiguous (which `a` is the parent?) and a lock
        // or lookup by name pick one of two joints silently
        let mut index = HashMap::with_capacity(names.len());
        for (i, &n) in names.iter().enumerate() {
            if index.insert(n, i).is_some() {
                return Err(Error::DuplicateName {
                    kind: "link",
                    name: n.to_string(),
                });
            }
        }
        let mut joint_names = HashSet::with_capacity(robot.joints.len());
        if let Some(j) = robot
            .joints
            .iter()
            .find(|j| !joint_names.insert(j.name.as_str()))
        {
            return Err(Error::DuplicateName {
                kind: "joint",
                name: j.name.clone(),
            });
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; names.len()];
        let mut child_joints = vec![Vec::new(); names.len()];
        let mut ends = Vec::with_capacity(robot.joints.len());
        for (ji, j) in robot.joints.iter().enumerate() {
            let link = |l: &String| {
                index
                    .get(l.as_str())
                    .copied()
                    .ok_or_else(|| Error::UndefinedLink {
                        joint: j.name.clone(),
                        link: l.clone(),
                    })
            };
            let (parent, child) = (link(&j.parent.link)?, link(&j.child.link)?);
            if let Some(prev) = parent_joint[child] {
                return Err(Error::MultipleParents {
                    link: j.child.link.clone(),
                    first: robot.joints[prev].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[child] = Some(ji);
            child_joints[parent].push(ji);
            ends.push((parent, child));
        }
        let tree = Tree {
            robot,
            names,
            index,
            parent_joint,
            child_joints,
            ends,
        };
        tree.check_acyclic()?;
        Ok(tree)
    }

    /// Every link has one parent at most, so the graph is a forest unless walking up from
    /// some link comes back to it. Each walk stops at a link already known to reach a root,
    /// so every link is visited once.
    fn check_acyclic(&self) -> Result<()> {
        #[derive(Clone, Copy, PartialEq)]
        enum Mark {
            Unseen,
            OnWalk,
            ReachesRoot,
        }
        let mut mark = vec![Mark::Unseen; self.names.len()];
        let mut walk = Vec::new();
        for start in 0..self.names.len() {
            walk.clear();
            let mut cur = start;
            loop {
                match mark[cur] {
                    Mark::ReachesRoot => break,
                    // earlier walks all ended at a root: this walk came back to itself
                    Mark::OnWalk => {
                        return Err(Error::Cycle {
                            link: self.names[cur].to_string(),
                        });
                    }
                    Mark::Unseen => {}
                }
                mark[cur] = Mark::OnWalk;
                walk.push(cur);
                match self.parent_joint[cur] {
                    Some(ji) => cur = self.ends[ji].0,
                    None => break,
                }
            }
            for &l in &walk {
                mark[l] = Mark::ReachesRoot;
            }
        }
        Ok(())
    }

    /// Comma-separated names of `links`.
    fn join_names(&self, links: &[usize]) -> String {
        links
            .iter()
            .map(|&l| self.names[l])
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The links below `base` (itself included) that are no joint's parent, in file order.
    fn leaves_below(&self, base: usize) -> Vec<usize> {
        let mut below = vec![false; self.names.len()];
        let mut stack = vec![base];
        while let Some(l) = stack.pop() {
            below[l] = true;
            stack.extend(self.child_joints[l].iter().map(|&ji| self.ends[ji].1));
        }
        (0..self.names.len())
            .filter(|&l| below[l] && self.child_joints[l].is_empty())
            .collect()
    }

    /// Joint indices from `link` up to `ancestor` (child-most first), or `None` when
    /// `ancestor` is not above `link`.
    fn path_up(&self, link: usize, ancestor: usize) -> Option<Vec<usize>> {
        let mut path = Vec::new();
        let mut cur = link;
        while cur != ancestor {
            let ji = self.parent_joint[cur]?;
            path.push(ji);
            cur = self.ends[ji].0;
        }
        Some(path)
    }

    /// Adds links hanging off the path through fixed joints only (sensors, flanges, tools),
    /// so that collision checking sees their geometry.
    fn attach_fixed_descendants(&self, links: &mut Vec<LinkFrame>) -> Result<()> {
        let mut listed = vec![false; self.names.len()];
        let mut link_index = Vec::with_capacity(links.len());
        for l in links.iter() {
            let i = self.index[l.name.as_str()];
            listed[i] = true;
            link_index.push(i);
        }
        let mut i = 0;
        while i < links.len() {
            let (segment, offset) = (links[i].segment, links[i].offset);
            for &ji in &self.child_joints[link_index[i]] {
                let uj = &self.robot.joints[ji];
                let child = self.ends[ji].1;
                if uj.joint_type == urdf_rs::JointType::Fixed && !listed[child] {
                    listed[child] = true;
                    link_index.push(child);
                    links.push(LinkFrame {
                        name: uj.child.link.clone(),
                        segment,
                        offset: offset * checked_origin(uj)?,
                    });
                }
            }
            i += 1;
        }
        Ok(())
    }
}

fn unsupported(uj: &urdf_rs::Joint, kind: &'static str) -> Error {
    Error::UnsupportedJoint {
        joint: uj.name.clone(),
        kind,
    }
}

fn non_finite(uj: &urdf_rs::Joint, field: &'static str) -> Error {
    Error::NonFinite {
        owner: "joint",
        name: uj.name.clone(),
        field,
    }
}

fn checked_origin(uj: &urdf_rs::Joint) -> Result<Isometry3<Real>> {
    if !all_finite(&uj.origin.xyz.0) {
        return Err(non_finite(uj, "origin xyz"));
    }
    if !all_finite(&uj.origin.rpy.0) {
        return Err(non_finite(uj, "origin rpy"));
    }
    check_magnitude(uj, "origin xyz", &uj.origin.xyz.0)?;
    // an angle of 1e308 rad is finite, but its sine is noise
    check_magnitude(uj, "origin rpy", &uj.origin.rpy.0)?;
    Ok(isometry_from_urdf_pose(&uj.origin))
}

/// The one magnitude rule (see [`MAX_MAGNITUDE`]) for the numbers of a joint.
fn check_magnitude(uj: &urdf_rs::Joint, field: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| v.abs() > MAX_MAGNITUDE) {
        Some(&value) => Err(Error::TooLarge {
            joint: uj.name.clone(),
            field,
            value,
        }),
        None => Ok(()),
    }
}

fn checked_joint(uj: &urdf_rs::Joint, kind: JointKind, origin: Isometry3<Real>) -> Result<Joint> {
    if let Some(m) = &uj.mimic {
        return Err(Error::MimicJoint {
            joint: uj.name.clone(),
            mimicked: m.joint.clone(),
        });
    }
    if !all_finite(&uj.axis.xyz.0) {
        return Err(non_finite(uj, "axis"));
    }
    // scaled to its largest component first: the norm of (1e308, 1e308, 0) overflows, and
    // dividing by an infinite norm would give a zero axis
    let raw = Vector3::from(uj.axis.xyz.0);
    let scale = raw.amax();
    let axis = (scale > 0.0)
        .then(|| Unit::try_new(raw / scale, 1e-9))
        .flatten()
        .ok_or_else(|| Error::ZeroAxis {
            joint: uj.name.clone(),
        })?;
    let lim = &uj.limit;
    if lim.lower.is_nan() || lim.upper.is_nan() {
        return Err(non_finite(uj, "limit"));
    }
    // URDF ≥ 1.2 writes omitted limits as ±inf: a revolute joint without limits turns freely.
    let (kind, lower, upper) = match kind {
        JointKind::Continuous => (kind, -std::f64::consts::PI, std::f64::consts::PI),
        JointKind::Revolute if lim.lower.is_infinite() && lim.upper.is_infinite() => (
            JointKind::Continuous,
            -std::f64::consts::PI,
            std::f64::consts::PI,
        ),
        _ if !(lim.lower.is_finite() && lim.upper.is_finite()) => {
            return Err(non_finite(uj, "limit"));
        }
        _ => (kind, lim.lower, lim.upper),
    };
    check_magnitude(uj, "limit", &[lower, upper])?;
    // infinite effort and velocity are URDF ≥ 1.2's "not given"
    let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
    let (effort, velocity) = (finite_or_zero(lim.effort), finite_or_zero(lim.velocity));
    if effort.is_nan() || velocity.is_nan() {
        return Err(non_finite(uj, "limit"));
    }
    check_magnitude(uj, "effort", &[effort])?;
    check_magnitude(uj, "velocity", &[velocity])?;
    if lower > upper {
        return Err(Error::InvertedLimits {
            joint: uj.name.clone(),
            lower,
            upper,
        });
    }
    Ok(Joint {
        name: uj.name.clone(),
        kind,
        axis,
        origin,
        lower,
        upper,
        effort,
        velocity,
        child_link: uj.child.link.clone(),
    })
}

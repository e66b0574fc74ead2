//! URDF → [`Chain`]: find the serial path, validate it, fold fixed joints.

use std::collections::HashMap;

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
    /// Parses URDF text and builds the chain (see [`Chain::from_urdf`]).
    pub fn from_urdf_str(urdf: &str, base: Option<&str>, tip: Option<&str>) -> Result<Chain> {
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| Error::Urdf(e.to_string()))?;
        Chain::from_urdf(&robot, base, tip)
    }

    /// The serial chain from `base` to `tip` of a parsed URDF.
    ///
    /// Without `base`, the root link (the one link that is no joint's child). Without `tip`,
    /// the single leaf link; several leaves give [`Error::MultipleLeaves`] listing them.
    /// Fixed joints are folded into the neighbouring transforms, so the tip may sit behind
    /// fixed joints (a tool flange). Links rigidly attached to the path through fixed joints
    /// are reported by [`Chain::link_poses`] too, so collision checking sees them.
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<Chain> {
        let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
        if link_names.is_empty() {
            return Err(Error::NoLinks);
        }
        // a repeated name would make the tree ambiguous (which `a` is the parent?) and a lock
        // or lookup by name pick one of two joints silently
        for (kind, names) in [
            ("link", link_names.clone()),
            (
                "joint",
                robot.joints.iter().map(|j| j.name.as_str()).collect(),
            ),
        ] {
            let mut seen = std::collections::HashSet::new();
            if let Some(name) = names.into_iter().find(|n| !seen.insert(*n)) {
                return Err(Error::DuplicateName {
                    kind,
                    name: name.to_string(),
                });
            }
        }
        let known = || link_names.join(", ");
        let has_link = |n: &str| link_names.contains(&n);

        // parent joint of each link, checked for double parents and undefined links.
        let mut parent_of: HashMap<&str, usize> = HashMap::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            for l in [&j.parent.link, &j.child.link] {
                if !has_link(l) {
                    return Err(Error::UndefinedLink {
                        joint: j.name.clone(),
                        link: l.clone(),
                    });
                }
            }
            if let Some(&prev) = parent_of.get(j.child.link.as_str()) {
                return Err(Error::MultipleParents {
                    link: j.child.link.clone(),
                    first: robot.joints[prev].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_of.insert(j.child.link.as_str(), ji);
        }
        // a cycle: walking up from any link never reaches a root.
        for l in &link_names {
            let mut cur = *l;
            for _ in 0..=robot.joints.len() {
                match parent_of.get(cur) {
                    Some(&ji) => cur = robot.joints[ji].parent.link.as_str(),
                    None => break,
                }
            }
            if parent_of.contains_key(cur) {
                return Err(Error::Cycle {
                    link: cur.to_string(),
                });
            }
        }

        let base = match base {
            Some(b) if has_link(b) => b,
            Some(b) => {
                return Err(Error::UnknownLink {
                    role: "base",
                    name: b.to_string(),
                    known: known(),
                });
            }
            None => {
                let roots: Vec<&str> = link_names
                    .iter()
                    .copied()
                    .filter(|l| !parent_of.contains_key(l))
                    .collect();
                match roots.as_slice() {
                    [r] => *r,
                    _ => {
                        return Err(Error::NoSingleRoot {
                            roots: roots.join(", "),
                        });
                    }
                }
            }
        };
        let tip = match tip {
            Some(t) if has_link(t) => t,
            Some(t) => {
                return Err(Error::UnknownLink {
                    role: "tip",
                    name: t.to_string(),
                    known: known(),
                });
            }
            None => {
                let is_parent = |l: &str| robot.joints.iter().any(|j| j.parent.link == l);
                // leaves below the base only
                let below_base = |l: &str| path_up(robot, &parent_of, l, base).is_some();
                let leaves: Vec<&str> = link_names
                    .iter()
                    .copied()
                    .filter(|l| !is_parent(l) && below_base(l))
                    .collect();
                match leaves.as_slice() {
                    [t] => *t,
                    [] => base,
                    _ => {
                        return Err(Error::MultipleLeaves {
                            leaves: leaves.join(", "),
                        });
                    }
                }
            }
        };

        let path = path_up(robot, &parent_of, tip, base).ok_or_else(|| Error::NoPath {
            base: base.to_string(),
            tip: tip.to_string(),
        })?;

        let mut joints = Vec::new();
        let mut links = vec![LinkFrame {
            name: base.to_string(),
            segment: None,
            offset: Isometry3::identity(),
        }];
        let mut pending = Isometry3::identity();
        for &ji in path.iter().rev() {
            let uj = &robot.joints[ji];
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
        attach_fixed_descendants(robot, &mut links)?;

        Ok(Chain::from_parts(
            robot.name.clone(),
            base,
            tip,
            joints,
            pending,
            links,
        ))
    }
}

/// Joint indices from `link` up to `ancestor` (child-most first), or `None` when `ancestor`
/// is not above `link`.
fn path_up(
    robot: &urdf_rs::Robot,
    parent_of: &HashMap<&str, usize>,
    link: &str,
    ancestor: &str,
) -> Option<Vec<usize>> {
    let mut path = Vec::new();
    let mut cur = link;
    while cur != ancestor {
        let &ji = parent_of.get(cur)?;
        path.push(ji);
        cur = robot.joints[ji].parent.link.as_str();
    }
    Some(path)
}

/// Adds links hanging off the path through fixed joints only (sensors, flanges, tools), so
/// that collision checking sees their geometry.
fn attach_fixed_descendants(robot: &urdf_rs::Robot, links: &mut Vec<LinkFrame>) -> Result<()> {
    let mut i = 0;
    while i < links.len() {
        let (parent_name, segment, offset) = {
            let l = &links[i];
            (l.name.clone(), l.segment, l.offset)
        };
        for uj in robot.joints.iter() {
            if uj.parent.link == parent_name
                && uj.joint_type == urdf_rs::JointType::Fixed
                && !links.iter().any(|l| l.name == uj.child.link)
            {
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
    if let Some(&value) = uj.origin.xyz.0.iter().find(|v| v.abs() > MAX_MAGNITUDE) {
        return Err(Error::TooLarge {
            joint: uj.name.clone(),
            field: "origin xyz",
            value,
        });
    }
    Ok(isometry_from_urdf_pose(&uj.origin))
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
    if let Some(value) = [lower, upper].into_iter().find(|v| v.abs() > MAX_MAGNITUDE) {
        return Err(Error::TooLarge {
            joint: uj.name.clone(),
            field: "limit",
            value,
        });
    }
    if lower > upper {
        return Err(Error::InvertedLimits {
            joint: uj.name.clone(),
            lower,
            upper,
        });
    }
    let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
    Ok(Joint {
        name: uj.name.clone(),
        kind,
        axis,
        origin,
        lower,
        upper,
        effort: finite_or_zero(lim.effort),
        velocity: finite_or_zero(lim.velocity),
        child_link: uj.child.link.clone(),
    })
}

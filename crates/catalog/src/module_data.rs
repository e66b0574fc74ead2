//! Validated modules: the checks a catalog runs on each module on load, and the data they
//! derive (body and connector poses at rest, joint data, mass properties, the symmetry
//! group) that assembly, URDF export and enumeration use.

use nalgebra::{Isometry3, Matrix3, Point3, Unit, Vector3};

use crate::error::{Error, Result};
use crate::geometry::isometries_close;
use crate::module::{Body, Clocking, Inertia, JointType, MAX_CLOCKING_STEPS, Module, Role};
use crate::{MAX_MAGNITUDE, Real};

/// Numerical tolerance for symmetry checks (m, and rotation-matrix entries).
const SYM_TOL: Real = 1e-9;
/// One element of a module's symmetry group, with its action on connectors.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Symmetry {
    /// The motion of the module frame.
    pub(crate) motion: Isometry3<Real>,
    /// For each connector `c`: the connector `c'` and turn δ with
    /// `motion · F_c = F_c' · Rz(δ)` (frames in module coordinates at q = 0).
    pub(crate) connector_map: Vec<(usize, Real)>,
}

/// A validated module with derived data (body and connector poses, its symmetry group).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ModuleData {
    /// Pose of each body in the module frame at q = 0.
    pub(crate) body_rest: Vec<Isometry3<Real>>,
    /// Index of each connector's body.
    pub(crate) connector_body: Vec<usize>,
    /// Connector frames in their body frames.
    pub(crate) connector_frame: Vec<Isometry3<Real>>,
    /// Joint origin, unit axis (joint frame), limits; `None` without a joint.
    pub(crate) joint: Option<JointData>,
    /// The tool frame's body and pose.
    pub(crate) tool_frame: Option<(usize, Isometry3<Real>)>,
    /// Centre of mass and inertia per body (given or computed).
    pub(crate) mass_properties: Vec<(Point3<Real>, Inertia)>,
    /// The symmetry group, identity first.
    pub(crate) symmetries: Vec<Symmetry>,
}

/// A validated module joint.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointData {
    pub(crate) kind: JointType,
    pub(crate) origin: Isometry3<Real>,
    pub(crate) axis: Unit<Vector3<Real>>,
    pub(crate) lower: Real,
    pub(crate) upper: Real,
    pub(crate) effort: Real,
    pub(crate) velocity: Real,
}

impl JointData {
    /// Pose of the second body in the first for joint value `q`.
    pub(crate) fn transform(&self, q: Real) -> Isometry3<Real> {
        let motion = match self.kind {
            JointType::Prismatic => {
                Isometry3::translation(self.axis.x * q, self.axis.y * q, self.axis.z * q)
            }
            _ => Isometry3::rotation(self.axis.into_inner() * q),
        };
        self.origin * motion
    }
}
fn invalid(m: &Module, reason: impl Into<String>) -> Error {
    Error::InvalidModule {
        module: m.name.clone(),
        reason: reason.into(),
    }
}

/// Checks one module and derives its data; errors name the module and what is wrong.
pub(crate) fn validate_module(m: &Module) -> Result<ModuleData> {
    if m.name.is_empty() {
        return Err(invalid(m, "empty module name"));
    }
    let nb = m.bodies.len();
    match (&m.joint, nb) {
        (Some(_), 2) | (None, 1) => {}
        (Some(_), n) => {
            return Err(invalid(
                m,
                format!("a module with a joint needs exactly 2 bodies, it has {n}"),
            ));
        }
        (None, n) => {
            return Err(invalid(
                m,
                format!("a module without a joint needs exactly 1 body, it has {n}"),
            ));
        }
    }
    match (m.role, &m.joint) {
        (Role::Joint, None) => return Err(invalid(m, "role Joint but no joint")),
        (Role::Base | Role::Link | Role::Tool, Some(_)) => {
            return Err(invalid(
                m,
                format!("role {:?} cannot carry a joint", m.role),
            ));
        }
        _ => {}
    }
    if m.connectors.is_empty() {
        return Err(invalid(m, "a module needs at least one connector"));
    }
    let body_index = |name: &str, what: &str| {
        m.bodies.iter().position(|b| b.name == name).ok_or_else(|| {
            invalid(
                m,
                format!(
                    "{what} refers to unknown body `{name}` (bodies: {})",
                    m.bodies
                        .iter()
                        .map(|b| b.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
    };
    for (i, b) in m.bodies.iter().enumerate() {
        if m.bodies[..i].iter().any(|o| o.name == b.name) {
            return Err(invalid(m, format!("two bodies named `{}`", b.name)));
        }
        if !(b.mass.is_finite() && b.mass > 0.0) {
            return Err(invalid(
                m,
                format!(
                    "body `{}`: mass {} is not finite and positive",
                    b.name, b.mass
                ),
            ));
        }
        for g in b.visual.iter().chain(b.collision_shapes()) {
            g.origin
                .check()
                .map_err(|r| invalid(m, format!("body `{}`: {r}", b.name)))?;
            g.shape
                .check()
                .map_err(|r| invalid(m, format!("body `{}`: {r}", b.name)))?;
        }
    }
    let joint = match &m.joint {
        None => None,
        Some(j) => {
            j.origin
                .check()
                .map_err(|r| invalid(m, format!("joint origin: {r}")))?;
            let axis = Vector3::from(j.axis);
            // scaled first: the norm of (1e308, 1e308, 0) overflows and would zero the axis
            let scale = axis.amax();
            let axis = if axis.iter().all(|v| v.is_finite()) && scale > 0.0 {
                Unit::try_new(axis / scale, 1e-9)
            } else {
                None
            }
            .ok_or_else(|| invalid(m, format!("joint axis {:?} is zero or not finite", j.axis)))?;
            let (lower, upper) = match j.kind {
                JointType::Continuous => (-std::f64::consts::PI, std::f64::consts::PI),
                _ => (j.lower, j.upper),
            };
            if !(lower.is_finite() && upper.is_finite() && lower <= upper) {
                return Err(invalid(
                    m,
                    format!("joint limits [{lower}, {upper}] are not finite and ordered"),
                ));
            }
            if lower.abs().max(upper.abs()) > MAX_MAGNITUDE {
                return Err(invalid(
                    m,
                    format!(
                        "joint limits [{lower:e}, {upper:e}] are beyond ±{MAX_MAGNITUDE:e} \
                         (m or rad)"
                    ),
                ));
            }
            if !(j.effort.is_finite()
                && j.effort >= 0.0
                && j.velocity.is_finite()
                && j.velocity >= 0.0)
            {
                return Err(invalid(
                    m,
                    format!(
                        "joint effort {} and velocity {} must be finite and ≥ 0",
                        j.effort, j.velocity
                    ),
                ));
            }
            Some(JointData {
                kind: j.kind,
                origin: j.origin.isometry(),
                axis,
                lower,
                upper,
                effort: j.effort,
                velocity: j.velocity,
            })
        }
    };
    let mut body_rest = vec![Isometry3::identity()];
    if let Some(j) = &joint {
        body_rest.push(j.origin);
    }
    let mut connector_body = Vec::new();
    let mut connector_frame = Vec::new();
    for (i, c) in m.connectors.iter().enumerate() {
        if m.connectors[..i].iter().any(|o| o.name == c.name) {
            return Err(invalid(m, format!("two connectors named `{}`", c.name)));
        }
        if c.clocking == Clocking::Discrete(0) {
            return Err(invalid(
                m,
                format!("connector `{}`: Discrete(0) clocking", c.name),
            ));
        }
        if let Clocking::Discrete(n) = c.clocking
            && n > MAX_CLOCKING_STEPS
        {
            // the enumeration tries every step: billions of them never finish
            return Err(invalid(
                m,
                format!(
                    "connector `{}`: Discrete({n}) clocking has more than {MAX_CLOCKING_STEPS} \
                     orientations",
                    c.name
                ),
            ));
        }
        c.frame
            .check()
            .map_err(|r| invalid(m, format!("connector `{}`: {r}", c.name)))?;
        connector_body.push(body_index(&c.body, &format!("connector `{}`", c.name))?);
        connector_frame.push(c.frame.isometry());
    }
    let tool_frame = match &m.tool_frame {
        None => None,
        Some(t) => {
            t.pose
                .check()
                .map_err(|r| invalid(m, format!("tool frame: {r}")))?;
            Some((body_index(&t.body, "the tool frame")?, t.pose.isometry()))
        }
    };
    let mass_properties = m
        .bodies
        .iter()
        .map(|b| mass_properties(b).map_err(|r| invalid(m, format!("body `{}`: {r}", b.name))))
        .collect::<Result<Vec<_>>>()?;
    let mut data = ModuleData {
        body_rest,
        connector_body,
        connector_frame,
        joint,
        tool_frame,
        mass_properties,
        symmetries: Vec::new(),
    };
    data.symmetries = symmetry_group(m, &data)?;
    Ok(data)
}

/// Centre of mass and inertia of a body: as given, or from its collision primitives.
fn mass_properties(b: &Body) -> std::result::Result<(Point3<Real>, Inertia), String> {
    let shapes = b.collision_shapes();
    let volumes: Option<Vec<Real>> = shapes.iter().map(|g| g.shape.volume()).collect();
    let computed = volumes.filter(|v| !v.is_empty()).map(|vols| {
        let total: Real = vols.iter().sum();
        let com = shapes
            .iter()
            .zip(&vols)
            .map(|(g, v)| g.origin.isometry().translation.vector * (v / total))
            .sum::<Vector3<Real>>();
        (Point3::from(com), vols, total)
    });
    let com =
        match (b.com, &computed) {
            (Some(c), _) => Point3::from(c),
            (None, Some((c, _, _))) => *c,
            (None, None) => return Err(
                "give `com` and `inertia`: they cannot be computed from meshes or from no shapes"
                    .into(),
            ),
        };
    if !com.iter().all(|v| v.is_finite()) {
        return Err(format!("centre of mass {com:?} is not finite"));
    }
    let inertia = match (b.inertia, &computed) {
        (Some(i), _) => i,
        (None, Some((_, vols, total))) => {
            // parallel-axis theorem about the body's centre of mass
            let mut sum = Matrix3::zeros();
            for (g, v) in shapes.iter().zip(vols) {
                let m = b.mass * v / total;
                let t = g.origin.isometry();
                let r = t.rotation.to_rotation_matrix().into_inner();
                let local = g.shape.inertia(m).unwrap_or_else(Matrix3::zeros);
                let d = t.translation.vector - com.coords;
                sum += r * local * r.transpose()
                    + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * m;
            }
            Inertia::from_matrix(&sum)
        }
        (None, None) => {
            return Err(
                "give `inertia`: it cannot be computed from meshes or from no shapes".into(),
            );
        }
    };
    let mat = inertia.matrix();
    if !mat.iter().all(|v| v.is_finite())
        || inertia.ixx < 0.0
        || inertia.iyy < 0.0
        || inertia.izz < 0.0
    {
        return Err(format!(
            "inertia {inertia:?} must be finite with non-negative diagonal"
        ));
    }
    Ok((com, inertia))
}

/// Closes the declared generators into a group and checks every element.
fn symmetry_group(m: &Module, d: &ModuleData) -> Result<Vec<Symmetry>> {
    const MAX_ORDER: usize = 64;
    let mut gens = Vec::new();
    for (i, p) in m.symmetries.iter().enumerate() {
        p.check().map_err(|reason| Error::InvalidSymmetry {
            module: m.name.clone(),
            index: i,
            reason,
        })?;
        gens.push((i, p.isometry()));
    }
    let mut group: Vec<(usize, Isometry3<Real>)> = vec![(usize::MAX, Isometry3::identity())];
    let mut k = 0;
    while k < group.len() {
        let (_, g) = group[k];
        for &(i, s) in &gens {
            let h = s * g;
            if !group.iter().any(|(_, e)| isometries_close(e, &h, 1e-7)) {
                if group.len() >= MAX_ORDER {
                    return Err(Error::InvalidSymmetry {
                        module: m.name.clone(),
                        index: i,
                        reason: format!(
                            "the generated group has more than {MAX_ORDER} elements (is the angle a fraction of a full turn?)"
                        ),
                    });
                }
                group.push((i, h));
            }
        }
        k += 1;
    }
    group
        .into_iter()
        .map(|(i, s)| {
            check_symmetry(m, d, &s).map_err(|reason| Error::InvalidSymmetry {
                module: m.name.clone(),
                index: if i == usize::MAX { 0 } else { i },
                reason,
            })
        })
        .collect()
}

fn check_symmetry(
    m: &Module,
    d: &ModuleData,
    s: &Isometry3<Real>,
) -> std::result::Result<Symmetry, String> {
    // each body onto itself: S_b = B_b⁻¹ · S · B_b must preserve the body's shapes and mass
    for (bi, b) in m.bodies.iter().enumerate() {
        let sb = d.body_rest[bi].inverse() * s * d.body_rest[bi];
        let (com, inertia) = &d.mass_properties[bi];
        if (sb * com - com).norm() > SYM_TOL {
            return Err(format!(
                "body `{}`: centre of mass {:?} moves",
                b.name,
                com.coords.as_slice()
            ));
        }
        let r = sb.rotation.to_rotation_matrix().into_inner();
        let i = inertia.matrix();
        if (r * i * r.transpose() - i).norm() > SYM_TOL * (1.0 + i.norm()) {
            return Err(format!("body `{}`: inertia is not invariant", b.name));
        }
        for (what, list) in [
            ("visual", &b.visual[..]),
            ("collision", b.collision_shapes()),
        ] {
            for (gi, g) in list.iter().enumerate() {
                let moved = sb * g.origin.isometry();
                let found = list.iter().any(|o| {
                    o.shape == g.shape
                        && o.shape
                            .is_invariant_under(&(o.origin.isometry().inverse() * moved), SYM_TOL)
                });
                if !found {
                    return Err(format!(
                        "body `{}`: {what} shape {gi} ({:?}) does not map onto a shape",
                        b.name, g.shape
                    ));
                }
            }
        }
    }
    if let Some(j) = &d.joint {
        // the joint frame (second body) was checked above; its axis must keep its direction
        let sb = j.origin.inverse() * s * j.origin;
        if (sb.rotation * j.axis.into_inner() - j.axis.into_inner()).norm() > SYM_TOL {
            return Err("the joint axis changes direction (joint values would change sign)".into());
        }
        let p = sb.translation.vector;
        if j.kind != JointType::Prismatic && p.cross(&j.axis).norm() > SYM_TOL {
            return Err("the joint axis moves off its line".into());
        }
    }
    if let Some((tb, tf)) = d.tool_frame {
        let moved = s * d.body_rest[tb] * tf;
        if !isometries_close(&moved, &(d.body_rest[tb] * tf), SYM_TOL) {
            return Err("the tool frame moves".into());
        }
    }
    let frame = |c: usize| d.body_rest[d.connector_body[c]] * d.connector_frame[c];
    let mut connector_map = Vec::new();
    for (ci, c) in m.connectors.iter().enumerate() {
        let moved = s * frame(ci);
        let target = m.connectors.iter().enumerate().find_map(|(ti, t)| {
            let rel = frame(ti).inverse() * moved;
            let same_kind =
                t.interface == c.interface && t.polarity == c.polarity && t.clocking == c.clocking;
            let z = rel.rotation * Vector3::z();
            (same_kind
                && rel.translation.vector.norm() <= SYM_TOL
                && (z - Vector3::z()).norm() <= SYM_TOL)
                .then(|| {
                    let x = rel.rotation * Vector3::x();
                    (ti, x.y.atan2(x.x))
                })
        });
        match target {
            Some(t) => connector_map.push(t),
            None => {
                return Err(format!(
                    "connector `{}` does not map onto a connector of the same kind",
                    c.name
                ));
            }
        }
    }
    Ok(Symmetry {
        motion: *s,
        connector_map,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Geometry, Pose};

    #[test]
    fn computed_inertia_of_a_cylinder_matches_the_formula() {
        let b = Body {
            name: "b".into(),
            mass: 2.0,
            com: None,
            inertia: None,
            visual: vec![Geometry {
                origin: Pose {
                    xyz: [0.0, 0.0, 0.1],
                    ..Pose::IDENTITY
                },
                shape: crate::Shape::Cylinder {
                    radius: 0.05,
                    length: 0.2,
                },
            }],
            collision: None,
        };
        let (com, i) = mass_properties(&b).unwrap();
        assert!((com.z - 0.1).abs() < 1e-15);
        assert!((i.izz - 2.0 * 0.05 * 0.05 / 2.0).abs() < 1e-15);
        assert!((i.ixx - 2.0 * (3.0 * 0.0025 + 0.04) / 12.0).abs() < 1e-15);
    }
}

//! URDF export of an assembled robot.
//!
//! One URDF link per module body, one URDF joint per module joint, fixed joints for the
//! connections, inertial/visual/collision carried over, and a `tool0` link at the free end.
//! Numbers are written rounded to 12 significant digits so files are stable and readable;
//! the rounding moves frames by well under 1e-9.

use std::fmt::Write as _;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::JointType;
use crate::Real;
use crate::assembly::AssembledRobot;
use crate::error::{Error, Result};
use crate::geometry::{Shape, mating_transform};
use crate::names::joined;

/// A URDF link of an exported robot: which body it carries and where its frame sits.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfLink {
    /// URDF link name.
    pub name: String,
    /// Part index.
    pub part: usize,
    /// Body index within the part's module.
    pub body: usize,
    /// Pose of the URDF link frame in the body frame. The identity, except for the first
    /// body of a module mounted through its second body: its link frame sits at the joint.
    pub offset: Isometry3<Real>,
}

impl AssembledRobot<'_> {
    /// The URDF links the export writes, one per body of every part, in part order.
    #[must_use]
    pub fn urdf_links(&self) -> Vec<UrdfLink> {
        let mut out = Vec::with_capacity(self.urdf_link_count());
        for (pi, p) in self.parts().iter().enumerate() {
            let module = &self.catalog().modules()[p.module];
            let d = self.catalog().data(p.module);
            let reversed = self
                .joint_of_part(pi)
                .is_some_and(|j| self.joints()[j].reversed);
            for (bi, b) in module.bodies.iter().enumerate() {
                let name = if module.bodies.len() == 1 {
                    p.name.clone()
                } else {
                    joined(&[&p.name, "_", &b.name])
                };
                let offset = match (&d.joint, reversed, bi) {
                    (Some(j), true, 0) => j.origin,
                    _ => Isometry3::identity(),
                };
                out.push(UrdfLink {
                    name,
                    part: pi,
                    body: bi,
                    offset,
                });
            }
        }
        out
    }

    /// Names of the tool links the export adds (`tool0`, or `tool0`, `tool1`, … for trees),
    /// matching [`AssembledRobot::tool_frames`].
    #[must_use]
    pub fn tool_link_names(&self) -> Vec<String> {
        (0..self.tool_frames().len())
            .map(|k| format!("tool{k}"))
            .collect()
    }

    /// Direct forward kinematics of every exported URDF link frame (including tool links)
    /// at `q`, computed from the modules without going through URDF: `(link name, pose)`.
    pub fn link_poses(&self, q: &[Real]) -> Result<Vec<(String, Isometry3<Real>)>> {
        let bodies = self.body_poses(q)?;
        let mut out: Vec<(String, Isometry3<Real>)> = self
            .urdf_links()
            .into_iter()
            .map(|l| (l.name, bodies[l.part][l.body] * l.offset))
            .collect();
        for ((part, body, t), name) in self.tool_frames().into_iter().zip(self.tool_link_names()) {
            out.push((name, bodies[part][body] * t));
        }
        Ok(out)
    }

    /// The exported URDF as urdf-rs' model, built straight from the modules: exactly what
    /// parsing [`AssembledRobot::to_urdf_string`] gives (the same links, joints, names and
    /// rounded numbers), without writing and parsing XML, which costs a sweep most of a
    /// candidate's time when the candidate never reaches IK.
    #[must_use]
    pub fn to_urdf_model(&self) -> urdf_rs::Robot {
        self.urdf_model(true)
    }

    /// [`AssembledRobot::to_urdf_model`] without the links' visual and collision elements:
    /// the same chain, masses and inertias, for a caller that draws and checks nothing (a
    /// sweep's KC before any of its task points has an IK solution).
    #[must_use]
    pub fn to_urdf_model_without_geometry(&self) -> urdf_rs::Robot {
        self.urdf_model(false)
    }

    /// The exported URDF's joints, in the order the export writes them (each part's mount,
    /// then its joint; the tool joints last): with [`AssembledRobot::urdf_link_count`], what
    /// a serial chain is built from without the links.
    #[must_use]
    pub fn urdf_joints(&self) -> Vec<urdf_rs::Joint> {
        self.joints_for(&self.urdf_links())
    }

    /// How many links the exported URDF has: one per body of every part, and the tools'.
    #[must_use]
    pub fn urdf_link_count(&self) -> usize {
        let bodies: usize = self
            .parts()
            .iter()
            .map(|p| self.catalog().modules()[p.module].bodies.len())
            .sum();
        bodies + self.tool_frames().len()
    }

    /// The sum of the exported URDF's link masses (kg), in link order, as the model's.
    #[must_use]
    pub fn urdf_mass(&self) -> Real {
        self.parts()
            .iter()
            .flat_map(|p| &self.catalog().modules()[p.module].bodies)
            .map(|b| round(b.mass))
            .chain(self.tool_frames().iter().map(|_| 0.0))
            .sum()
    }

    fn urdf_model(&self, with_geometry: bool) -> urdf_rs::Robot {
        let links = self.urdf_links();
        let catalog = self.catalog();
        let mut urdf_links: Vec<urdf_rs::Link> = links
            .iter()
            .map(|l| {
                let module = &catalog.modules()[self.parts()[l.part].module];
                let d = catalog.data(self.parts()[l.part].module);
                let body = &module.bodies[l.body];
                let inv = l.offset.inverse();
                let (com, inertia) = &d.mass_properties[l.body];
                let com = Isometry3::from_parts(
                    Translation3::from(com.coords),
                    UnitQuaternion::identity(),
                );
                urdf_rs::Link {
                    name: l.name.clone(),
                    inertial: urdf_rs::Inertial {
                        origin: pose(&(inv * com)),
                        mass: urdf_rs::Mass {
                            value: round(body.mass),
                        },
                        inertia: urdf_rs::Inertia {
                            ixx: round(inertia.ixx),
                            ixy: round(inertia.ixy),
                            ixz: round(inertia.ixz),
                            iyy: round(inertia.iyy),
                            iyz: round(inertia.iyz),
                            izz: round(inertia.izz),
                        },
                    },
                    visual: body
                        .visual
                        .iter()
                        .filter(|_| with_geometry)
                        .map(|g| urdf_rs::Visual {
                            name: None,
                            origin: pose(&(inv * g.origin.isometry())),
                            geometry: geometry(&g.shape),
                            material: None,
                        })
                        .collect(),
                    collision: body
                        .collision_shapes()
                        .iter()
                        .filter(|_| with_geometry)
                        .map(|g| urdf_rs::Collision {
                            name: None,
                            origin: pose(&(inv * g.origin.isometry())),
                            geometry: geometry(&g.shape),
                        })
                        .collect(),
                }
            })
            .collect();
        let joints = self.joints_for(&links);
        for name in self.tool_link_names() {
            urdf_links.push(urdf_rs::Link {
                name,
                inertial: urdf_rs::Inertial::default(),
                visual: Vec::new(),
                collision: Vec::new(),
            });
        }
        urdf_rs::Robot {
            name: self.name().to_string(),
            version: None,
            links: urdf_links,
            joints,
            materials: Vec::new(),
        }
    }

    /// [`AssembledRobot::urdf_joints`] for the links `links` (from
    /// [`AssembledRobot::urdf_links`]).
    fn joints_for(&self, links: &[UrdfLink]) -> Vec<urdf_rs::Joint> {
        // the links come part by part, body by body: each part's first link
        let first_link: Vec<usize> = self
            .parts()
            .iter()
            .scan(0, |next, p| {
                let first = *next;
                *next += self.catalog().modules()[p.module].bodies.len();
                Some(first)
            })
            .collect();
        let link_of = |part: usize, body: usize| {
            let l = &links[first_link[part] + body];
            debug_assert!(l.part == part && l.body == body);
            l
        };
        let catalog = self.catalog();
        let mut joints = Vec::with_capacity(2 * self.parts().len() + self.tool_frames().len());
        for (pi, p) in self.parts().iter().enumerate() {
            let d = catalog.data(p.module);
            if let Some(m) = p.mount {
                let pd = catalog.data(self.parts()[m.parent].module);
                let parent = link_of(m.parent, pd.connector_body[m.at]);
                let child = link_of(pi, d.connector_body[m.via]);
                let origin = parent.offset.inverse()
                    * pd.connector_frame[m.at]
                    * mating_transform(m.angle)
                    * d.connector_frame[m.via].inverse()
                    * child.offset;
                joints.push(fixed_joint(
                    joined(&[&p.name, "_mount"]),
                    &parent.name,
                    &child.name,
                    &origin,
                ));
            }
            if let (Some(jd), Some(ji)) = (&d.joint, self.joint_of_part(pi)) {
                let j = &self.joints()[ji];
                // origin: the child body's pose in the parent body at q = 0; reversed, the
                // child link frame sits at the joint, so the URDF origin comes out as identity
                let (parent, child, origin, axis) = if j.reversed {
                    (
                        link_of(pi, 1),
                        link_of(pi, 0),
                        jd.origin.inverse(),
                        -jd.axis.into_inner(),
                    )
                } else {
                    (
                        link_of(pi, 0),
                        link_of(pi, 1),
                        jd.origin,
                        jd.axis.into_inner(),
                    )
                };
                // a continuous joint is written without a range: urdf-rs reads 0, 0
                let (lower, upper) = match jd.kind {
                    JointType::Continuous => (0.0, 0.0),
                    _ => (round(jd.lower), round(jd.upper)),
                };
                joints.push(urdf_rs::Joint {
                    name: j.name.clone(),
                    joint_type: match jd.kind {
                        JointType::Revolute => urdf_rs::JointType::Revolute,
                        JointType::Continuous => urdf_rs::JointType::Continuous,
                        JointType::Prismatic => urdf_rs::JointType::Prismatic,
                    },
                    origin: pose(&(parent.offset.inverse() * origin * child.offset)),
                    parent: link_name(&parent.name),
                    child: link_name(&child.name),
                    axis: urdf_rs::Axis {
                        xyz: urdf_rs::Vec3([round(axis.x), round(axis.y), round(axis.z)]),
                    },
                    limit: urdf_rs::JointLimit {
                        lower,
                        upper,
                        effort: round(jd.effort),
                        velocity: round(jd.velocity),
                        ..urdf_rs::JointLimit::default()
                    },
                    calibration: None,
                    dynamics: None,
                    mimic: None,
                    safety_controller: None,
                });
            }
        }
        for ((part, body, t), name) in self.tool_frames().into_iter().zip(self.tool_link_names()) {
            let parent = link_of(part, body);
            joints.push(fixed_joint(
                joined(&[&name, "_fixed"]),
                &parent.name,
                &name,
                &(parent.offset.inverse() * t),
            ));
        }
        joints
    }

    /// The URDF text of the robot: [`AssembledRobot::to_urdf_model`] written out, the body
    /// links first, then the joints, then each tool link with its joint.
    #[must_use]
    pub fn to_urdf_string(&self) -> String {
        let model = self.to_urdf_model();
        let tools = self.tool_frames().len();
        let (links, tool_links) = model.links.split_at(model.links.len() - tools);
        let (joints, tool_joints) = model.joints.split_at(model.joints.len() - tools);
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\"?>\n");
        let _ = writeln!(
            s,
            "<!-- generated by modik-catalog from assembly `{}` of catalog `{}`; modules: {} -->",
            xml_comment(self.name()),
            xml_comment(self.catalog().name()),
            xml_comment(&self.module_names().join(" "))
        );
        let _ = writeln!(s, "<robot name=\"{}\">", xml_attr(&model.name));
        for l in links {
            write_link(&mut s, l);
        }
        for j in joints {
            write_joint(&mut s, j);
        }
        for (l, j) in tool_links.iter().zip(tool_joints) {
            let _ = writeln!(s, "  <link name=\"{}\"/>", xml_attr(&l.name));
            write_joint(&mut s, j);
        }
        s.push_str("</robot>\n");
        s
    }

    /// The exported URDF, parsed by urdf-rs (what `modik` commands load from an assembly).
    pub fn to_urdf(&self) -> Result<urdf_rs::Robot> {
        urdf_rs::read_from_string(&self.to_urdf_string()).map_err(|e| Error::Urdf {
            assembly: self.name().to_string(),
            message: e.to_string(),
        })
    }
}

fn link_name(name: &str) -> urdf_rs::LinkName {
    urdf_rs::LinkName {
        link: name.to_string(),
    }
}

fn fixed_joint(
    name: String,
    parent: &str,
    child: &str,
    origin: &Isometry3<Real>,
) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name,
        joint_type: urdf_rs::JointType::Fixed,
        origin: pose(origin),
        parent: link_name(parent),
        child: link_name(child),
        axis: urdf_rs::Axis::default(),
        limit: urdf_rs::JointLimit::default(),
        calibration: None,
        dynamics: None,
        mimic: None,
        safety_controller: None,
    }
}

/// An `<origin>` as the export writes it: translation and URDF roll-pitch-yaw, rounded.
fn pose(t: &Isometry3<Real>) -> urdf_rs::Pose {
    let (r, p, y) = t.rotation.euler_angles();
    let v = &t.translation.vector;
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3([round(v.x), round(v.y), round(v.z)]),
        rpy: urdf_rs::Vec3([round(r), round(p), round(y)]),
    }
}

fn geometry(shape: &Shape) -> urdf_rs::Geometry {
    let v3 = |v: &[Real; 3]| urdf_rs::Vec3(v.map(round));
    match shape {
        Shape::Box { size } => urdf_rs::Geometry::Box { size: v3(size) },
        Shape::Cylinder { radius, length } => urdf_rs::Geometry::Cylinder {
            radius: round(*radius),
            length: round(*length),
        },
        Shape::Sphere { radius } => urdf_rs::Geometry::Sphere {
            radius: round(*radius),
        },
        Shape::Mesh { filename, scale } => urdf_rs::Geometry::Mesh {
            filename: filename.clone(),
            scale: Some(v3(scale)),
        },
    }
}

fn write_link(s: &mut String, l: &urdf_rs::Link) {
    let i = &l.inertial;
    let _ = writeln!(s, "  <link name=\"{}\">", xml_attr(&l.name));
    let _ = writeln!(s, "    <inertial>");
    let _ = writeln!(s, "      {}", origin_tag(&i.origin));
    let _ = writeln!(s, "      <mass value=\"{}\"/>", i.mass.value);
    let m = &i.inertia;
    let _ = writeln!(
        s,
        "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
        m.ixx, m.ixy, m.ixz, m.iyy, m.iyz, m.izz
    );
    let _ = writeln!(s, "    </inertial>");
    for v in &l.visual {
        write_geometry(s, "visual", &v.origin, &v.geometry);
    }
    for c in &l.collision {
        write_geometry(s, "collision", &c.origin, &c.geometry);
    }
    let _ = writeln!(s, "  </link>");
}

fn write_joint(s: &mut String, j: &urdf_rs::Joint) {
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        _ => "fixed",
    };
    let _ = writeln!(
        s,
        "  <joint name=\"{}\" type=\"{kind}\">",
        xml_attr(&j.name)
    );
    let _ = writeln!(s, "    <parent link=\"{}\"/>", xml_attr(&j.parent.link));
    let _ = writeln!(s, "    <child link=\"{}\"/>", xml_attr(&j.child.link));
    let _ = writeln!(s, "    {}", origin_tag(&j.origin));
    let l = &j.limit;
    match j.joint_type {
        urdf_rs::JointType::Fixed => {}
        urdf_rs::JointType::Continuous => {
            let _ = writeln!(s, "    <axis xyz=\"{}\"/>", vec3(&j.axis.xyz));
            let _ = writeln!(
                s,
                "    <limit effort=\"{}\" velocity=\"{}\"/>",
                l.effort, l.velocity
            );
        }
        _ => {
            let _ = writeln!(s, "    <axis xyz=\"{}\"/>", vec3(&j.axis.xyz));
            let _ = writeln!(
                s,
                "    <limit lower=\"{}\" upper=\"{}\" effort=\"{}\" velocity=\"{}\"/>",
                l.lower, l.upper, l.effort, l.velocity
            );
        }
    }
    let _ = writeln!(s, "  </joint>");
}

fn write_geometry(s: &mut String, tag: &str, origin: &urdf_rs::Pose, g: &urdf_rs::Geometry) {
    let _ = writeln!(s, "    <{tag}>");
    let _ = writeln!(s, "      {}", origin_tag(origin));
    let shape = match g {
        urdf_rs::Geometry::Box { size } => format!("<box size=\"{}\"/>", vec3(size)),
        urdf_rs::Geometry::Cylinder { radius, length } => {
            format!("<cylinder radius=\"{radius}\" length=\"{length}\"/>")
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            format!("<capsule radius=\"{radius}\" length=\"{length}\"/>")
        }
        urdf_rs::Geometry::Sphere { radius } => format!("<sphere radius=\"{radius}\"/>"),
        urdf_rs::Geometry::Mesh { filename, scale } => format!(
            "<mesh filename=\"{}\" scale=\"{}\"/>",
            xml_attr(filename),
            vec3(&scale.unwrap_or(urdf_rs::Vec3([1.0; 3])))
        ),
    };
    let _ = writeln!(s, "      <geometry>{shape}</geometry>");
    let _ = writeln!(s, "    </{tag}>");
}

fn origin_tag(p: &urdf_rs::Pose) -> String {
    format!(
        "<origin xyz=\"{}\" rpy=\"{}\"/>",
        vec3(&p.xyz),
        vec3(&p.rpy)
    )
}

/// Three numbers already [`round`]ed, in Rust's shortest form (which reads back exactly).
fn vec3(v: &urdf_rs::Vec3) -> String {
    let [x, y, z] = v.0;
    format!("{x} {y} {z}")
}

/// A number rounded to 12 significant digits, no negative zero: the value the URDF text
/// holds (its shortest form reads back exactly).
///
/// The values of a catalog's assemblies repeat (a module's masses, inertias, limits and
/// local origins are the same in every assembly it is in), and formatting and parsing took a
/// fifth of a top-K search's time: each thread keeps the last value per slot of a small
/// direct-mapped table.
fn round(v: Real) -> Real {
    if v.abs() < 1e-12 {
        return 0.0;
    }
    if v.is_nan() {
        return round_by_text(v);
    }
    const SLOTS: usize = 1024;
    thread_local! {
        static ROUNDED: std::cell::RefCell<Vec<(u64, Real)>> =
            std::cell::RefCell::new(vec![(u64::MAX, 0.0); SLOTS]);
    }
    let bits = v.to_bits();
    // Fibonacci hashing of the bits onto a slot (u64::MAX, a NaN pattern, marks an empty one)
    let slot = (bits.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 54) as usize;
    if let Some(r) = ROUNDED.with(|t| {
        let t = t.borrow();
        (t[slot].0 == bits).then_some(t[slot].1)
    }) {
        return r;
    }
    let r = round_by_text(v);
    ROUNDED.with(|t| t.borrow_mut()[slot] = (bits, r));
    r
}

/// [`round`] without the table: the number formatted to 12 significant digits and read back.
fn round_by_text(v: Real) -> Real {
    // `{:.11e}` of an f64 has at most 19 characters: format on the stack, not the heap
    let mut buf = [0u8; 32];
    let mut w = std::io::Cursor::new(&mut buf[..]);
    let written = std::io::Write::write_fmt(&mut w, format_args!("{v:.11e}")).is_ok();
    let len = w.position() as usize;
    std::str::from_utf8(&buf[..len])
        .ok()
        .filter(|_| written)
        .and_then(|s| s.parse().ok())
        .unwrap_or(v)
}

fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

fn xml_comment(s: &str) -> String {
    s.replace("--", "- -")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rounding_table_gives_the_text_rounding() {
        // many values, each several times, more than the table has slots (collisions)
        let values: Vec<Real> = (0..5000)
            .map(|i| (i as Real * 0.618_033_988_749_894_9).sin() * 10f64.powi(i % 7 - 3))
            .collect();
        for _ in 0..3 {
            for &v in &values {
                assert_eq!(round(v).to_bits(), round_by_text(v).to_bits(), "{v:e}");
            }
        }
        assert_eq!(round(-1e-13), 0.0);
        assert!(round(Real::NAN).is_nan());
    }

    /// A number as the URDF text writes it.
    fn num(v: Real) -> String {
        format!("{}", round(v))
    }

    #[test]
    fn numbers_are_rounded_and_clean() {
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(6.123e-17), "0");
        assert_eq!(num(std::f64::consts::PI), "3.14159265359");
        assert_eq!(num(-1.5e-5), "-0.000015");
        assert_eq!(num(1234.5), "1234.5");
    }

    #[test]
    fn xml_escapes() {
        assert_eq!(xml_attr("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
    }
}

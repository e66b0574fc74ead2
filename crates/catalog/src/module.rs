//! Modules, connectors and catalogs: the description of a modular robot kit.

use std::fmt;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::{Geometry, Pose, isometries_close};
use crate::{MAX_MAGNITUDE, Real};

/// The most orientations a `Discrete(n)` clocking may have: 0.1° steps. The enumeration
/// tries every step of every connection.
pub const MAX_CLOCKING_STEPS: u32 = 3600;

/// Numerical tolerance for symmetry checks (m, and rotation-matrix entries).
const SYM_TOL: Real = 1e-9;

/// What a module is for; enumeration rules and the closed-form count use it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    /// Fixed to the world; only ever the root of an assembly.
    Base,
    /// Carries the one joint of the module.
    Joint,
    /// A rigid link (straight or bent).
    Link,
    /// An end effector or tool flange; carries the tool frame.
    Tool,
}

/// Mass properties of a body: mass, centre of mass and inertia about the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// I_xx (kg·m²).
    pub ixx: Real,
    /// I_yy (kg·m²).
    pub iyy: Real,
    /// I_zz (kg·m²).
    pub izz: Real,
    /// I_xy (kg·m², default 0).
    #[serde(default)]
    pub ixy: Real,
    /// I_xz (kg·m², default 0).
    #[serde(default)]
    pub ixz: Real,
    /// I_yz (kg·m², default 0).
    #[serde(default)]
    pub iyz: Real,
}

impl Inertia {
    /// The symmetric 3×3 tensor.
    #[must_use]
    pub fn matrix(&self) -> Matrix3<Real> {
        Matrix3::new(
            self.ixx, self.ixy, self.ixz, self.ixy, self.iyy, self.iyz, self.ixz, self.iyz,
            self.izz,
        )
    }

    /// From a (symmetrised) tensor.
    #[must_use]
    pub fn from_matrix(m: &Matrix3<Real>) -> Inertia {
        let s = (m + m.transpose()) * 0.5;
        Inertia {
            ixx: s[(0, 0)],
            iyy: s[(1, 1)],
            izz: s[(2, 2)],
            ixy: s[(0, 1)],
            ixz: s[(0, 2)],
            iyz: s[(1, 2)],
        }
    }
}

/// One rigid body of a module.
///
/// When `com` or `inertia` is omitted, it is computed from the collision shapes as a
/// uniform-density solid of the given mass (shapes treated as disjoint; meshes then need
/// explicit values). This keeps hand-written catalogs consistent when a dimension changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Body name, unique within the module.
    pub name: String,
    /// Mass (kg, > 0).
    pub mass: Real,
    /// Centre of mass in the body frame (m); default: from the collision shapes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[Real; 3]>,
    /// Inertia about the centre of mass, body axes; default: from the collision shapes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
    /// Visual shapes.
    #[serde(default)]
    pub visual: Vec<Geometry>,
    /// Collision shapes (default: the visual shapes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<Vec<Geometry>>,
}

impl Body {
    /// Collision shapes: the explicit list, or the visual shapes when none is given.
    #[must_use]
    pub fn collision_shapes(&self) -> &[Geometry] {
        self.collision.as_deref().unwrap_or(&self.visual)
    }
}

/// Revolute, continuous or prismatic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum JointType {
    /// Rotation within `[lower, upper]` (rad).
    Revolute,
    /// Unlimited rotation.
    Continuous,
    /// Translation within `[lower, upper]` (m).
    Prismatic,
}

impl JointType {
    /// The URDF spelling.
    #[must_use]
    pub fn urdf_name(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
        }
    }

    /// `R` for rotational joints, `P` for prismatic ones.
    #[must_use]
    pub fn letter(self) -> char {
        match self {
            JointType::Prismatic => 'P',
            _ => 'R',
        }
    }
}

/// The one joint of a module. It moves the module's second body relative to its first.
///
/// As in URDF, the second body's frame is the joint frame: at q = 0 it sits at `origin` in
/// the first body's frame, and `axis` is expressed in it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleJoint {
    /// Joint type.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// Pose of the second body (the joint frame) in the first body at q = 0.
    pub origin: Pose,
    /// Joint axis in the joint frame (normalised on load; default +z).
    #[serde(default = "z_axis")]
    pub axis: [Real; 3],
    /// Lower limit (rad or m; ignored for continuous joints).
    #[serde(default)]
    pub lower: Real,
    /// Upper limit (rad or m; ignored for continuous joints).
    #[serde(default)]
    pub upper: Real,
    /// Effort limit (N·m or N).
    pub effort: Real,
    /// Velocity limit (rad/s or m/s).
    pub velocity: Real,
}

fn z_axis() -> [Real; 3] {
    [0.0, 0.0, 1.0]
}

/// A mechanical interface standard: connectors mate only within the same family and size.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interface {
    /// Family name, e.g. `"wmrr"`.
    pub family: String,
    /// Size within the family, e.g. the flange diameter in mm.
    pub size: u32,
}

impl fmt::Display for Interface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.family, self.size)
    }
}

/// Which connectors fit together: male with female, hermaphrodite with hermaphrodite.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Polarity {
    /// Mates with female.
    Male,
    /// Mates with male.
    Female,
    /// Mates with hermaphrodite.
    Hermaphrodite,
}

impl Polarity {
    /// Whether a connector of this polarity mates with one of `other`.
    #[must_use]
    pub fn fits(self, other: Polarity) -> bool {
        matches!(
            (self, other),
            (Polarity::Male, Polarity::Female)
                | (Polarity::Female, Polarity::Male)
                | (Polarity::Hermaphrodite, Polarity::Hermaphrodite)
        )
    }
}

impl fmt::Display for Polarity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Polarity::Male => "male",
            Polarity::Female => "female",
            Polarity::Hermaphrodite => "hermaphrodite",
        })
    }
}

/// In how many orientations about its z axis a connector can be mated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Clocking {
    /// One orientation: the keying x axes coincide.
    Fixed,
    /// `n` orientations, 2π/n apart.
    Discrete(u32),
    /// Any angle.
    Continuous,
}

impl Clocking {
    /// The clocking of a mating between connectors with clockings `self` and `other`: the
    /// angles both allow. Two discrete patterns of n and m orientations share gcd(n, m);
    /// a continuous connector adopts the other's pattern.
    #[must_use]
    pub fn combine(self, other: Clocking) -> Clocking {
        match (self, other) {
            (Clocking::Fixed, _) | (_, Clocking::Fixed) => Clocking::Fixed,
            (Clocking::Continuous, c) | (c, Clocking::Continuous) => c,
            (Clocking::Discrete(a), Clocking::Discrete(b)) => match gcd(a, b) {
                1 => Clocking::Fixed,
                g => Clocking::Discrete(g),
            },
        }
    }

    /// Number of discrete orientations; `None` for continuous.
    #[must_use]
    pub fn steps(self) -> Option<u32> {
        match self {
            Clocking::Fixed => Some(1),
            Clocking::Discrete(n) => Some(n),
            Clocking::Continuous => None,
        }
    }
}

impl fmt::Display for Clocking {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Clocking::Fixed => f.write_str("fixed"),
            Clocking::Discrete(n) => write!(f, "{n} discrete orientations"),
            Clocking::Continuous => f.write_str("continuous"),
        }
    }
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// A place where another module attaches.
///
/// Its frame sits on the mating face: +z points out of the body, +x is the keying
/// reference that clocking turns are measured from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connector {
    /// Connector name, unique within the module.
    pub name: String,
    /// The body it sits on.
    pub body: String,
    /// Connector frame in the body frame.
    pub frame: Pose,
    /// Interface standard.
    pub interface: Interface,
    /// Polarity.
    pub polarity: Polarity,
    /// Possible orientations about z.
    pub clocking: Clocking,
}

/// A frame on a body, e.g. a tool centre point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyFrame {
    /// The body it is fixed to.
    pub body: String,
    /// Its pose in the body frame.
    pub pose: Pose,
}

/// One module of a kit: one or two bodies, at most one joint, and connectors.
///
/// A module with a joint has exactly two bodies (the joint moves the second relative to the
/// first); a module without one has exactly one body. Extra rigid parts of a body are
/// extra shapes of that body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Module {
    /// Module name, unique within the catalog.
    pub name: String,
    /// What the module is, for people.
    #[serde(default)]
    pub description: String,
    /// Base, joint, link or tool.
    pub role: Role,
    /// The bodies; the first body's frame is the module frame.
    pub bodies: Vec<Body>,
    /// The joint, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint: Option<ModuleJoint>,
    /// The connectors.
    pub connectors: Vec<Connector>,
    /// Tool centre point, exported as the URDF tool frame when the module ends a chain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_frame: Option<BodyFrame>,
    /// Rigid motions of the module frame (at q = 0) that map the module onto itself:
    /// geometry, mass properties, joint axis (same direction) and connectors (same
    /// interface, polarity and clocking). Generators are enough; the group is closed on
    /// load and every element is checked. Assemblies that differ only by such a motion are
    /// the same physical robot.
    #[serde(default)]
    pub symmetries: Vec<Pose>,
}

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

/// The top level of a catalog RON file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct CatalogFile {
    name: String,
    #[serde(default)]
    description: String,
    modules: Vec<Module>,
}

/// A validated set of modules (a kit), read from a RON file.
///
/// ```
/// let text = r#"(name: "tiny", modules: [
///   (name: "base", role: Base,
///    bodies: [(name: "body", mass: 1.0, visual: [(shape: Cylinder(radius: 0.05, length: 0.1))])],
///    connectors: [(name: "out", body: "body", frame: (xyz: (0, 0, 0.05)),
///                  interface: (family: "demo", size: 50), polarity: Male, clocking: Discrete(4))]),
/// ])"#;
/// let catalog = modik_catalog::Catalog::from_ron_str(text, "tiny.ron")?;
/// assert_eq!(catalog.module("base")?.connectors.len(), 1);
/// # Ok::<(), modik_catalog::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Catalog {
    name: String,
    description: String,
    modules: Vec<Module>,
    data: Vec<ModuleData>,
}

impl Catalog {
    /// Reads and validates a catalog file; errors name the file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Catalog> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Catalog::from_ron_str(&text, path).map_err(|e| match e {
            e @ (Error::Ron { .. } | Error::Io { .. }) => e,
            other => Error::InFile {
                path: path.to_path_buf(),
                error: Box::new(other),
            },
        })
    }

    /// Parses and validates catalog RON text; `origin` names it in errors.
    pub fn from_ron_str(text: &str, origin: impl AsRef<Path>) -> Result<Catalog> {
        let file: CatalogFile = crate::ron_options()
            .from_str(text)
            .map_err(|e| Error::ron(origin.as_ref(), "catalog", &e))?;
        Catalog::new(file.name, file.description, file.modules)
    }

    /// Validates modules into a catalog.
    pub fn new(
        name: impl Into<String>,
        description: impl Into<String>,
        modules: Vec<Module>,
    ) -> Result<Catalog> {
        let name = name.into();
        for (i, m) in modules.iter().enumerate() {
            if modules[..i].iter().any(|o| o.name == m.name) {
                return Err(Error::DuplicateModule {
                    catalog: name.clone(),
                    name: m.name.clone(),
                });
            }
        }
        let data = modules
            .iter()
            .map(validate_module)
            .collect::<Result<Vec<_>>>()?;
        Ok(Catalog {
            name,
            description: description.into(),
            modules,
            data,
        })
    }

    /// Catalog name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Catalog description.
    #[must_use]
    pub fn description(&self) -> &str {
        &self.description
    }

    /// All modules, in file order.
    #[must_use]
    pub fn modules(&self) -> &[Module] {
        &self.modules
    }

    /// Index of the module with this name.
    pub fn module_index(&self, name: &str) -> Result<usize> {
        self.modules
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| Error::UnknownModule {
                name: name.to_string(),
                catalog: self.name.clone(),
                known: self
                    .modules
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The module with this name.
    pub fn module(&self, name: &str) -> Result<&Module> {
        self.module_index(name).map(|i| &self.modules[i])
    }

    /// Size of a module's symmetry group (1 when it declares none).
    #[must_use]
    pub fn symmetry_order(&self, module: usize) -> usize {
        self.data[module].symmetries.len()
    }

    pub(crate) fn data(&self, module: usize) -> &ModuleData {
        &self.data[module]
    }

    /// The clocking of mating connector `pc` of module `pm` with connector `cc` of module
    /// `cm`, or why they cannot mate.
    pub(crate) fn mating(
        &self,
        pm: usize,
        pc: usize,
        cm: usize,
        cc: usize,
    ) -> std::result::Result<Clocking, String> {
        let a = &self.modules[pm].connectors[pc];
        let b = &self.modules[cm].connectors[cc];
        if a.interface.family != b.interface.family {
            return Err(format!(
                "interface families differ (`{}` vs `{}`)",
                a.interface.family, b.interface.family
            ));
        }
        if a.interface.size != b.interface.size {
            return Err(format!(
                "interface sizes differ ({} vs {})",
                a.interface.size, b.interface.size
            ));
        }
        if !a.polarity.fits(b.polarity) {
            return Err(format!(
                "polarities do not fit ({} with {})",
                a.polarity, b.polarity
            ));
        }
        Ok(a.clocking.combine(b.clocking))
    }

    /// `family/size polarity` of a connector, for messages.
    pub(crate) fn describe_connector(&self, m: usize, c: usize) -> String {
        let k = &self.modules[m].connectors[c];
        format!("{} {}", k.interface, k.polarity)
    }
}

fn invalid(m: &Module, reason: impl Into<String>) -> Error {
    Error::InvalidModule {
        module: m.name.clone(),
        reason: reason.into(),
    }
}

fn validate_module(m: &Module) -> Result<ModuleData> {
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

    #[test]
    fn clocking_combination() {
        assert_eq!(
            Clocking::Discrete(4).combine(Clocking::Discrete(6)),
            Clocking::Discrete(2)
        );
        assert_eq!(
            Clocking::Discrete(4).combine(Clocking::Discrete(3)),
            Clocking::Fixed
        );
        assert_eq!(
            Clocking::Continuous.combine(Clocking::Discrete(8)),
            Clocking::Discrete(8)
        );
        assert_eq!(
            Clocking::Continuous.combine(Clocking::Continuous),
            Clocking::Continuous
        );
        assert_eq!(
            Clocking::Fixed.combine(Clocking::Continuous),
            Clocking::Fixed
        );
    }

    #[test]
    fn polarity_fits() {
        use Polarity::*;
        assert!(Male.fits(Female) && Female.fits(Male) && Hermaphrodite.fits(Hermaphrodite));
        assert!(!Male.fits(Male) && !Female.fits(Female) && !Male.fits(Hermaphrodite));
    }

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

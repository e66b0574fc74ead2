//! Assemblies: modules of a catalog connected at chosen connectors and clockings.

use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::Real;
use crate::catalog::Catalog;
use crate::error::{Error, MatingMismatch, Result};
use crate::geometry::mating_transform;
use crate::module::{Clocking, JointType};
use crate::names::numbered;

/// The clocking turn at a connection: a step of a discrete pattern or an angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Turn {
    /// Step `k` of the mating's `n` orientations: a turn of 2πk/n about the mated z.
    Step(u32),
    /// A turn in degrees; for discrete clockings it must be a multiple of 360/n.
    Degrees(Real),
}

impl Default for Turn {
    fn default() -> Self {
        Turn::Step(0)
    }
}

impl fmt::Display for Turn {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Turn::Step(k) => write!(f, "Step({k})"),
            Turn::Degrees(d) => write!(f, "Degrees({d})"),
        }
    }
}

/// One module placed in an assembly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// Module name in the catalog.
    pub module: String,
    /// Part name, unique in the assembly (default: `p{index}_{module}`); URDF links are
    /// named after it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The part this one is mounted on (default: the previous part). The first part is the
    /// root and has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    /// Connector of the parent (default: its first free connector that mates).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<String>,
    /// Own connector that mates with `at` (default: the first that fits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub via: Option<String>,
    /// Clocking turn of the connection (default: `Step(0)`).
    #[serde(default)]
    pub turn: Turn,
}

impl Part {
    /// A part of `module` with every other field at its default.
    #[must_use]
    pub fn new(module: impl Into<String>) -> Part {
        Part {
            module: module.into(),
            name: None,
            parent: None,
            at: None,
            via: None,
            turn: Turn::Step(0),
        }
    }
}

/// A robot described as modules of a catalog and how they connect (a sequence or a tree).
///
/// ```
/// use modik_catalog::{Assembly, Catalog, Part, Turn};
/// let catalog = Catalog::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../modules/wmrr.ron"))?;
/// let assembly = Assembly::serial("demo", [("base", 0), ("rot", 0), ("pivot", 1), ("tool", 0)]);
/// let robot = assembly.assemble(&catalog)?;
/// assert_eq!(robot.dof(), 2);
/// let tool = robot.tool_pose(&[0.0, 0.0])?;
/// assert!(tool.translation.z > 0.3);
/// # Ok::<(), modik_catalog::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assembly {
    /// Robot name (the URDF robot name).
    pub name: String,
    /// Catalog file, relative to the assembly file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub catalog: Option<String>,
    /// The parts; the first is the root.
    pub parts: Vec<Part>,
}

impl Assembly {
    /// Reads an assembly file; errors name the file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Assembly> {
        let path = path.as_ref();
        let text = crate::read_file(path, modik_io::FileKind::Assembly)?;
        Assembly::from_ron_str(&text, path)
    }

    /// Parses assembly RON text; `origin` names it in errors.
    pub fn from_ron_str(text: &str, origin: impl AsRef<Path>) -> Result<Assembly> {
        crate::ron_options()
            .from_str(text)
            .map_err(|e| Error::ron(origin.as_ref(), "assembly", &e))
    }

    /// A serial assembly from `(module, clocking step)` pairs with default connectors.
    pub fn serial<'a>(
        name: impl Into<String>,
        parts: impl IntoIterator<Item = (&'a str, u32)>,
    ) -> Assembly {
        Assembly {
            name: name.into(),
            catalog: None,
            parts: parts
                .into_iter()
                .map(|(m, k)| Part {
                    turn: Turn::Step(k),
                    ..Part::new(m)
                })
                .collect(),
        }
    }

    /// The catalog file this assembly names, resolved against the assembly file's folder.
    #[must_use]
    pub fn catalog_path(&self, assembly_file: &Path) -> Option<PathBuf> {
        self.catalog.as_ref().map(|c| {
            let c = Path::new(c);
            if c.is_absolute() {
                c.to_path_buf()
            } else {
                assembly_file.parent().unwrap_or(Path::new("")).join(c)
            }
        })
    }

    /// Resolves modules, connectors and clockings against `catalog`.
    pub fn assemble<'c>(&self, catalog: &'c Catalog) -> Result<AssembledRobot<'c>> {
        if self.parts.is_empty() {
            return Err(Error::EmptyAssembly {
                assembly: self.name.clone(),
            });
        }
        let mut parts: Vec<PlacedPart> = Vec::with_capacity(self.parts.len());
        let mut used: Vec<Vec<bool>> = Vec::with_capacity(self.parts.len());
        for (i, p) in self.parts.iter().enumerate() {
            let module = catalog.module_index(&p.module)?;
            let name = p
                .name
                .clone()
                .unwrap_or_else(|| numbered("p", i, &["_", &p.module]));
            if parts.iter().any(|q| q.name == name) {
                return Err(Error::DuplicatePart {
                    assembly: self.name.clone(),
                    part: name,
                });
            }
            let nconn = catalog.modules()[module].connectors.len();
            if i == 0 {
                if p.parent.is_some()
                    || p.at.is_some()
                    || p.via.is_some()
                    || p.turn != Turn::Step(0)
                {
                    return Err(Error::RootWithParent { part: name });
                }
                parts.push(PlacedPart {
                    name,
                    module,
                    mount: None,
                });
                used.push(vec![false; nconn]);
                continue;
            }
            let parent =
                match &p.parent {
                    None => i - 1,
                    Some(pn) => parts.iter().position(|q| &q.name == pn).ok_or_else(|| {
                        Error::UnknownPart {
                            part: name.clone(),
                            parent: pn.clone(),
                            known: parts
                                .iter()
                                .map(|q| q.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", "),
                        }
                    })?,
                };
            let pm = parts[parent].module;
            let connector_index = |m: usize, n: &str| {
                let module = &catalog.modules()[m];
                module
                    .connectors
                    .iter()
                    .position(|c| c.name == n)
                    .ok_or_else(|| Error::UnknownConnector {
                        module: module.name.clone(),
                        connector: n.to_string(),
                        known: module
                            .connectors
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    })
            };
            let at =
                p.at.as_deref()
                    .map(|n| connector_index(pm, n))
                    .transpose()?;
            let via = p
                .via
                .as_deref()
                .map(|n| connector_index(module, n))
                .transpose()?;
            if let Some(a) = at
                && used[parent][a]
            {
                return Err(Error::ConnectorInUse {
                    part: parts[parent].name.clone(),
                    connector: catalog.modules()[pm].connectors[a].name.clone(),
                });
            }
            // explicit pair: report why it does not mate; otherwise the first pair that does
            let (at, via, clocking) = match (at, via) {
                (Some(a), Some(v)) => {
                    let c = catalog.mating(pm, a, module, v).map_err(|reason| {
                        Error::InvalidMating(Box::new(MatingMismatch {
                            parent: parts[parent].name.clone(),
                            parent_connector: catalog.modules()[pm].connectors[a].name.clone(),
                            parent_interface: catalog.describe_connector(pm, a),
                            child: name.clone(),
                            child_connector: catalog.modules()[module].connectors[v].name.clone(),
                            child_interface: catalog.describe_connector(module, v),
                            reason,
                        }))
                    })?;
                    (a, v, c)
                }
                _ => {
                    let ats: Vec<usize> = match at {
                        Some(a) => vec![a],
                        None => (0..used[parent].len())
                            .filter(|&a| !used[parent][a])
                            .collect(),
                    };
                    let vias: Vec<usize> = match via {
                        Some(v) => vec![v],
                        None => (0..nconn).collect(),
                    };
                    ats.iter()
                        .flat_map(|&a| vias.iter().map(move |&v| (a, v)))
                        .find_map(|(a, v)| catalog.mating(pm, a, module, v).ok().map(|c| (a, v, c)))
                        .ok_or_else(|| Error::NoMatingConnector {
                            parent: parts[parent].name.clone(),
                            parent_module: catalog.modules()[pm].name.clone(),
                            child: name.clone(),
                            child_module: p.module.clone(),
                        })?
                }
            };
            // the magnitude rule of every number in the model: |angle| <= 1e6 rad
            if let Turn::Degrees(degrees) = p.turn
                && !(degrees.is_finite() && degrees.to_radians().abs() <= crate::MAX_MAGNITUDE)
            {
                return Err(Error::TurnTooLarge {
                    part: name.clone(),
                    degrees,
                });
            }
            let angle = turn_angle(p.turn, clocking).ok_or_else(|| Error::InvalidTurn {
                part: name.clone(),
                turn: p.turn.to_string(),
                clocking: clocking.to_string(),
            })?;
            used[parent][at] = true;
            let mut own = vec![false; nconn];
            own[via] = true;
            used.push(own);
            parts.push(PlacedPart {
                name,
                module,
                mount: Some(Mount {
                    parent,
                    at,
                    via,
                    angle,
                }),
            });
        }
        Ok(AssembledRobot::new(self.name.clone(), catalog, parts))
    }
}

/// The angle of a turn under a mating clocking, `None` if the clocking does not allow it.
pub(crate) fn turn_angle(turn: Turn, clocking: Clocking) -> Option<Real> {
    let tau = std::f64::consts::TAU;
    match (turn, clocking.steps()) {
        (Turn::Step(k), Some(n)) => (k < n).then(|| tau * Real::from(k) / Real::from(n)),
        (Turn::Step(0), None) => Some(0.0),
        (Turn::Step(_), None) => None,
        (Turn::Degrees(d), _) if !d.is_finite() => None,
        (Turn::Degrees(d), None) => Some(d.to_radians()),
        (Turn::Degrees(d), Some(n)) => {
            let k = d / (360.0 / Real::from(n));
            ((k - k.round()).abs() < 1e-9)
                .then(|| tau * k.round().rem_euclid(Real::from(n)) / Real::from(n))
        }
    }
}

/// A joint axis as a line: a point on it, its unit direction, and the joint type.
pub type AxisLine = (Point3<Real>, Unit<Vector3<Real>>, JointType);

/// How a part is attached to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mount {
    /// Index of the parent part.
    pub parent: usize,
    /// Connector of the parent's module.
    pub at: usize,
    /// Connector of this part's module.
    pub via: usize,
    /// Clocking turn (rad).
    pub angle: Real,
}

/// A module instance in an [`AssembledRobot`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedPart {
    /// Part name.
    pub name: String,
    /// Module index in the catalog.
    pub module: usize,
    /// `None` for the root.
    pub mount: Option<Mount>,
}

/// A joint of an assembled robot, in joint-value order.
#[derive(Debug, Clone, PartialEq)]
pub struct AssembledJoint {
    /// Joint name (`j1`, `j2`, … in part order).
    pub name: String,
    /// The part that carries it.
    pub part: usize,
    /// Whether the module is mounted through its second body, so the URDF joint runs from
    /// the second body to the first (same joint value, opposite axis).
    pub reversed: bool,
}

/// A resolved assembly: modules placed and connected. Computes forward kinematics directly
/// from the module descriptions (independently of any URDF) and exports URDF.
#[derive(Debug, Clone)]
pub struct AssembledRobot<'c> {
    name: String,
    catalog: &'c Catalog,
    parts: Vec<PlacedPart>,
    children: Vec<Vec<usize>>,
    joints: Vec<AssembledJoint>,
    /// Per part: index into `joints`.
    joint_of_part: Vec<Option<usize>>,
}

impl<'c> AssembledRobot<'c> {
    pub(crate) fn new(name: String, catalog: &'c Catalog, parts: Vec<PlacedPart>) -> Self {
        let mut children = vec![Vec::new(); parts.len()];
        for (i, p) in parts.iter().enumerate() {
            if let Some(m) = p.mount {
                children[m.parent].push(i);
            }
        }
        let mut joints = Vec::new();
        let mut joint_of_part = vec![None; parts.len()];
        for (i, p) in parts.iter().enumerate() {
            if catalog.data(p.module).joint.is_some() {
                let reversed = p
                    .mount
                    .is_some_and(|m| catalog.data(p.module).connector_body[m.via] == 1);
                joint_of_part[i] = Some(joints.len());
                joints.push(AssembledJoint {
                    name: numbered("j", joints.len() + 1, &[]),
                    part: i,
                    reversed,
                });
            }
        }
        AssembledRobot {
            name,
            catalog,
            parts,
            children,
            joints,
            joint_of_part,
        }
    }

    /// Robot name.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The catalog the robot is built from.
    #[must_use]
    pub fn catalog(&self) -> &'c Catalog {
        self.catalog
    }

    /// The parts, root first.
    #[must_use]
    pub fn parts(&self) -> &[PlacedPart] {
        &self.parts
    }

    /// Indices of the parts mounted on part `i`.
    #[must_use]
    pub fn children(&self, i: usize) -> &[usize] {
        &self.children[i]
    }

    /// The joints, in joint-value order.
    #[must_use]
    pub fn joints(&self) -> &[AssembledJoint] {
        &self.joints
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Index into [`AssembledRobot::joints`] of part `i`'s joint.
    #[must_use]
    pub fn joint_of_part(&self, i: usize) -> Option<usize> {
        self.joint_of_part[i]
    }

    /// Whether every part carries at most one other part.
    #[must_use]
    pub fn is_serial(&self) -> bool {
        self.children.iter().all(|c| c.len() <= 1)
    }

    /// Parts that carry nothing: the free ends of the robot, in part order.
    #[must_use]
    pub fn leaves(&self) -> Vec<usize> {
        (0..self.parts.len())
            .filter(|&i| self.children[i].is_empty())
            .collect()
    }

    fn check_q(&self, q: &[Real]) -> Result<()> {
        if q.len() == self.dof() {
            Ok(())
        } else {
            Err(Error::DofMismatch {
                expected: self.dof(),
                got: q.len(),
            })
        }
    }

    /// World poses (root module frame) of every body of every part at joint values `q`:
    /// `out[i][b]` for part `i`, body `b`. Computed from the modules and matings alone.
    pub fn body_poses(&self, q: &[Real]) -> Result<Vec<Vec<Isometry3<Real>>>> {
        self.check_q(q)?;
        let mut out: Vec<Vec<Isometry3<Real>>> = Vec::with_capacity(self.parts.len());
        for (i, p) in self.parts.iter().enumerate() {
            let d = self.catalog.data(p.module);
            // pose of the body that carries the via connector (body 0 for the root)
            let (carrier, carrier_pose) = match p.mount {
                None => (0, Isometry3::identity()),
                Some(m) => {
                    let parent = &self.parts[m.parent];
                    let pd = self.catalog.data(parent.module);
                    let at_world =
                        out[m.parent][pd.connector_body[m.at]] * pd.connector_frame[m.at];
                    let via_world = at_world * mating_transform(m.angle);
                    let vb = d.connector_body[m.via];
                    (vb, via_world * d.connector_frame[m.via].inverse())
                }
            };
            let poses = match (&d.joint, self.joint_of_part[i]) {
                (Some(j), Some(ji)) => {
                    let t = j.transform(q[ji]);
                    if carrier == 0 {
                        vec![carrier_pose, carrier_pose * t]
                    } else {
                        vec![carrier_pose * t.inverse(), carrier_pose]
                    }
                }
                _ => vec![carrier_pose],
            };
            out.push(poses);
        }
        Ok(out)
    }

    /// Tool frames, one per free end ([`AssembledRobot::leaves`]) that has one: the module's
    /// tool frame, or else its first free connector. Returns `(part, body, pose in body)`.
    #[must_use]
    pub fn tool_frames(&self) -> Vec<(usize, usize, Isometry3<Real>)> {
        let mut out = Vec::new();
        for leaf in self.leaves() {
            let p = &self.parts[leaf];
            let d = self.catalog.data(p.module);
            if let Some((b, t)) = d.tool_frame {
                out.push((leaf, b, t));
            } else if let Some(c) =
                (0..d.connector_frame.len()).find(|&c| p.mount.is_none_or(|m| m.via != c))
            {
                out.push((leaf, d.connector_body[c], d.connector_frame[c]));
            }
        }
        out
    }

    /// Pose of the first tool frame in the root frame at `q` (the tip of a serial robot).
    pub fn tool_pose(&self, q: &[Real]) -> Result<Isometry3<Real>> {
        let bodies = self.body_poses(q)?;
        let (part, body, t) =
            self.tool_frames()
                .into_iter()
                .next()
                .ok_or_else(|| Error::NoToolFrame {
                    assembly: self.name.clone(),
                })?;
        Ok(bodies[part][body] * t)
    }

    /// Joint axes as world lines at `q`: `(point on the axis, unit direction, type)` in
    /// joint order. The direction is the module's axis direction (body 1 relative to body 0).
    pub fn joint_axes(&self, q: &[Real]) -> Result<Vec<AxisLine>> {
        let bodies = self.body_poses(q)?;
        Ok(self
            .joints
            .iter()
            .map(|j| {
                let d = self.catalog.data(self.parts[j.part].module);
                let jd = d.joint.as_ref().expect("joint parts carry a joint");
                // the joint frame is body 1's frame
                let frame = bodies[j.part][1];
                (
                    Point3::from(frame.translation.vector),
                    Unit::new_normalize(frame.rotation * jd.axis.into_inner()),
                    jd.kind,
                )
            })
            .collect())
    }

    /// Module names along the parts, space-separated.
    #[must_use]
    pub fn module_names(&self) -> Vec<&str> {
        self.parts
            .iter()
            .map(|p| self.catalog.modules()[p.module].name.as_str())
            .collect()
    }

    /// Back to a plain [`Assembly`] (explicit connectors and turns), e.g. to save it as RON.
    #[must_use]
    pub fn to_assembly(&self) -> Assembly {
        let parts = self
            .parts
            .iter()
            .map(|p| {
                let module = &self.catalog.modules()[p.module];
                match p.mount {
                    None => Part {
                        name: Some(p.name.clone()),
                        ..Part::new(module.name.clone())
                    },
                    Some(m) => Part {
                        module: module.name.clone(),
                        name: Some(p.name.clone()),
                        parent: Some(self.parts[m.parent].name.clone()),
                        at: Some(
                            self.catalog.modules()[self.parts[m.parent].module].connectors[m.at]
                                .name
                                .clone(),
                        ),
                        via: Some(module.connectors[m.via].name.clone()),
                        turn: Turn::Degrees(m.angle.to_degrees()),
                    },
                }
            })
            .collect();
        Assembly {
            name: self.name.clone(),
            catalog: None,
            parts,
        }
    }
}

/// Reads an assembly file and its catalog (the assembly's `catalog` path, resolved against
/// the assembly file's folder, unless `catalog` is given) — the common first step of the
/// `modik` commands that accept an assembly in place of a URDF.
///
/// A catalog that fails to load is named together with the assembly that points to it
/// ([`Error::CatalogOfAssembly`]).
pub fn load_assembly(assembly: &Path, catalog: Option<&Path>) -> Result<(Assembly, Catalog)> {
    let parsed = Assembly::from_file(assembly)?;
    if let Some(c) = catalog {
        return Ok((parsed, Catalog::from_file(c)?));
    }
    let catalog_path = parsed
        .catalog_path(assembly)
        .ok_or_else(|| Error::NoCatalog {
            path: assembly.to_path_buf(),
            assembly: parsed.name.clone(),
        })?;
    let catalog = Catalog::from_file(&catalog_path).map_err(|e| Error::CatalogOfAssembly {
        assembly: assembly.to_path_buf(),
        error: Box::new(e),
    })?;
    Ok((parsed, catalog))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turn_angles() {
        let d4 = Clocking::Discrete(4);
        assert_eq!(
            turn_angle(Turn::Step(1), d4),
            Some(std::f64::consts::FRAC_PI_2)
        );
        assert_eq!(turn_angle(Turn::Step(4), d4), None);
        assert_eq!(
            turn_angle(Turn::Degrees(-90.0), d4),
            Some(1.5 * std::f64::consts::PI)
        );
        assert_eq!(turn_angle(Turn::Degrees(30.0), d4), None);
        assert_eq!(
            turn_angle(Turn::Degrees(30.0), Clocking::Continuous),
            Some(30f64.to_radians())
        );
        assert_eq!(turn_angle(Turn::Step(1), Clocking::Continuous), None);
        assert_eq!(turn_angle(Turn::Step(0), Clocking::Fixed), Some(0.0));
        assert_eq!(
            turn_angle(Turn::Degrees(f64::NAN), Clocking::Continuous),
            None
        );
    }

    #[test]
    fn load_assembly_names_the_assembly_and_its_missing_catalog() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.ron");
        std::fs::write(
            &a,
            r#"(name: "a", catalog: "gone.ron", parts: [(module: "base")])"#,
        )
        .unwrap();
        let e = load_assembly(&a, None).unwrap_err();
        assert!(matches!(e, Error::CatalogOfAssembly { .. }), "{e:?}");
        let chain = format!("{e}: {}", std::error::Error::source(&e).unwrap());
        assert!(
            chain.contains("a.ron") && chain.contains("gone.ron"),
            "{chain}"
        );

        std::fs::write(&a, r#"(name: "a", parts: [(module: "base")])"#).unwrap();
        let e = load_assembly(&a, None).unwrap_err().to_string();
        assert!(e.contains("a.ron") && e.contains("names no catalog"), "{e}");
    }
}

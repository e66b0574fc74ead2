//! Where the KCs come from: the catalog enumerator (streamed) or a list of robot files.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use modik_catalog::{
    Catalog, Enumeration, Inventory, KinematicSignature, Rules, SIGNATURE_TOLERANCE,
};
use modik_kinematics::nalgebra::{Isometry3, Point3, Unit};
use modik_kinematics::{Chain, JointKind, urdf_rs};

use crate::Real;
use crate::error::{Error, Result};

/// The candidate KCs of a sweep, in a deterministic order: `kc` in the tables is the
/// 1-based position in this stream (for the catalog, the same number `modik enumerate`
/// gives the assembly: `a000042` is kc 42).
#[derive(Debug, Clone)]
pub enum CandidateSource {
    /// Every distinct serial assembly of an inventory (the enumerator's order), streamed:
    /// memory does not grow with the count.
    Catalog {
        /// The module catalog.
        catalog: Catalog,
        /// The catalog's folder (mesh files of its modules are relative to it).
        catalog_dir: PathBuf,
        /// Modules on the shelf.
        inventory: Inventory,
        /// Enumeration rules (`modik enumerate`'s options).
        rules: Rules,
        /// Only the first N assemblies of the stream.
        limit: Option<u64>,
    },
    /// Robot files, in the order given.
    Robots(Vec<RobotSource>),
}

/// One robot file of [`CandidateSource::Robots`]: a URDF or a module assembly (`.ron`).
#[derive(Debug, Clone)]
pub struct RobotSource {
    /// The file as given.
    pub path: PathBuf,
    /// The URDF text (the file, or the assembly's export): what `--export-top` writes.
    pub urdf_text: String,
    /// Parsed URDF.
    pub urdf: urdf_rs::Robot,
    /// The chain (root link to the single leaf).
    pub chain: Chain,
    /// `modules` column: the assembly's module names, or the URDF's robot name (the
    /// ranking's "fewer modules" counts its words).
    pub modules: String,
    /// `clockings` column: the assembly's turns, empty for a URDF.
    pub clockings: String,
    /// `class` column: the kinematic class label of `modik enumerate`.
    pub class: String,
}

fn read_text(path: &Path) -> Result<String> {
    Ok(modik_io::read_text(path, modik_io::FileKind::Urdf)?)
}

impl RobotSource {
    /// Reads a URDF or an assembly `.ron` (with the catalog it names); errors name the
    /// file.
    pub fn from_file(path: &Path) -> Result<RobotSource> {
        let in_file = |e: Error| Error::Candidate {
            kc: 0,
            name: path.display().to_string(),
            source: Box::new(e),
        };
        if path.extension().is_some_and(|e| e == "ron") {
            let (assembly, catalog) = modik_catalog::load_assembly(path, None)?;
            let robot = assembly.assemble(&catalog).map_err(|e| in_file(e.into()))?;
            let urdf_text = robot.to_urdf_string();
            let urdf = robot.to_urdf().map_err(|e| in_file(e.into()))?;
            let chain = Chain::from_urdf(&urdf, None, None).map_err(|e| in_file(e.into()))?;
            let class = KinematicSignature::of(&robot, SIGNATURE_TOLERANCE)
                .map_err(|e| in_file(e.into()))?
                .class_id();
            let clockings = assembly
                .parts
                .iter()
                .skip(1)
                .map(|p| format!("{:?}", p.turn))
                .collect::<Vec<_>>()
                .join(" ");
            Ok(RobotSource {
                path: path.to_path_buf(),
                urdf_text,
                urdf,
                modules: robot.module_names().join(" "),
                clockings,
                class,
                chain,
            })
        } else {
            let urdf_text = read_text(path)?;
            let urdf = urdf_rs::read_from_string(&urdf_text).map_err(|e| {
                Error::Invalid(format!("{}: not a valid URDF: {e}", path.display()))
            })?;
            let chain = Chain::from_urdf(&urdf, None, None).map_err(|e| in_file(e.into()))?;
            Ok(RobotSource {
                path: path.to_path_buf(),
                modules: urdf.name.clone(),
                clockings: String::new(),
                class: class_of_chain(&chain),
                urdf_text,
                urdf,
                chain,
            })
        }
    }
}

/// Every collision mesh the candidates use, as `(name, "sha256 HEX")`: the name is the
/// robot's ordinal or the module and the URDF file name, the hash that of the file the
/// collision checker resolves it to (`missing` when it resolves to none: that candidate's
/// evaluation fails and says why).
pub(crate) fn mesh_contents(
    source: &CandidateSource,
    package_paths: &[PathBuf],
) -> Result<Vec<(String, String)>> {
    let mut named: Vec<(String, String, String, PathBuf)> = Vec::new();
    match source {
        CandidateSource::Catalog {
            catalog,
            catalog_dir,
            ..
        } => {
            for m in catalog.modules() {
                for b in &m.bodies {
                    for g in b.collision_shapes() {
                        if let modik_catalog::Shape::Mesh { filename, .. } = &g.shape {
                            named.push((
                                format!("{} {filename}", m.name),
                                filename.clone(),
                                b.name.clone(),
                                catalog_dir.clone(),
                            ));
                        }
                    }
                }
            }
        }
        CandidateSource::Robots(robots) => {
            for (i, r) in robots.iter().enumerate() {
                let dir = r
                    .path
                    .parent()
                    .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
                for link in &r.urdf.links {
                    for c in &link.collision {
                        if let urdf_rs::Geometry::Mesh { filename, .. } = &c.geometry {
                            named.push((
                                format!("robot {} {filename}", i + 1),
                                filename.clone(),
                                link.name.clone(),
                                dir.clone(),
                            ));
                        }
                    }
                }
            }
        }
    }
    let mut out = Vec::with_capacity(named.len());
    for (name, filename, link, dir) in named {
        let hash = match modik_collision::resolve_mesh_file(&filename, &link, &dir, package_paths) {
            Ok(path) => {
                let bytes = modik_io::read_bytes(&path, modik_io::FileKind::Mesh)?;
                format!("sha256 {}", crate::manifest::sha256_hex(&bytes))
            }
            Err(_) => "missing".to_string(),
        };
        out.push((name, hash));
    }
    Ok(out)
}

/// The kinematic class label of any chain: the signature of its axis lines at q = 0.
#[must_use]
pub fn class_of_chain(chain: &Chain) -> String {
    let mut frame = Isometry3::identity();
    let axes: Vec<_> = chain
        .joints()
        .iter()
        .map(|j| {
            frame *= j.origin;
            let kind = match j.kind {
                JointKind::Revolute => modik_catalog::JointType::Revolute,
                JointKind::Continuous => modik_catalog::JointType::Continuous,
                JointKind::Prismatic => modik_catalog::JointType::Prismatic,
            };
            (
                Point3::from(frame.translation.vector),
                Unit::new_normalize(frame.rotation * j.axis.into_inner()),
                kind,
            )
        })
        .collect();
    let tool = frame * chain.tip_offset();
    KinematicSignature::from_axes(&axes, &tool, SIGNATURE_TOLERANCE).class_id()
}

/// Sum of the URDF links' inertial masses (kg).
#[must_use]
pub fn urdf_mass(urdf: &urdf_rs::Robot) -> Real {
    urdf.links.iter().map(|l| l.inertial.mass.value).sum()
}

/// One KC of the stream before it is built.
#[derive(Debug, Clone)]
pub(crate) enum Item {
    Catalog(modik_catalog::Candidate),
    Robot(usize),
}

/// The stream of (kc, item), kc from 1.
// One stream per sweep, never stored in bulk: the size of the walk's variant costs nothing.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Stream<'a> {
    Catalog {
        walk: Enumeration<'a>,
        /// Only KCs up to this id.
        limit: Option<u64>,
    },
    Robots {
        next: usize,
        count: usize,
    },
}

impl<'a> Stream<'a> {
    pub(crate) fn new(source: &'a CandidateSource) -> Result<Stream<'a>> {
        Ok(match source {
            CandidateSource::Catalog {
                catalog,
                inventory,
                rules,
                limit,
                ..
            } => Stream::Catalog {
                walk: Enumeration::new(catalog, inventory, rules.clone())?,
                limit: *limit,
            },
            CandidateSource::Robots(r) => Stream::Robots {
                next: 0,
                count: r.len(),
            },
        })
    }
}

impl Stream<'_> {
    /// The number of KCs of the whole stream (the catalog's from memoised subtree counts);
    /// restarts the stream.
    pub(crate) fn total(&mut self) -> u64 {
        match self {
            Stream::Catalog { walk, limit } => {
                let n = walk.total();
                limit.map_or(n, |l| l.min(n))
            }
            Stream::Robots { next, count } => {
                *next = 0;
                *count as u64
            }
        }
    }

    /// Jumps so that the next item is KC `skip + 1` (the catalog's walk unranks: no walk
    /// through the KCs before it).
    pub(crate) fn seek(&mut self, skip: u64) {
        match self {
            Stream::Catalog { walk, .. } => {
                walk.seek(skip);
            }
            Stream::Robots { next, count } => *next = usize::try_from(skip).unwrap_or(*count),
        }
    }
}

impl Iterator for Stream<'_> {
    type Item = (u64, Item);

    fn next(&mut self) -> Option<(u64, Item)> {
        match self {
            Stream::Catalog { walk, limit } => {
                let c = walk.next()?;
                if limit.is_some_and(|l| c.id > l) {
                    return None;
                }
                Some((c.id, Item::Catalog(c)))
            }
            Stream::Robots { next, count } => {
                if *next >= *count {
                    return None;
                }
                *next += 1;
                Some((*next as u64, Item::Robot(*next - 1)))
            }
        }
    }
}

/// How a KC is named in errors.
pub(crate) fn candidate_name(source: &CandidateSource, item: &Item) -> String {
    match (source, item) {
        (CandidateSource::Catalog { catalog, .. }, Item::Catalog(c)) => {
            c.module_names(catalog).join(" ")
        }
        (CandidateSource::Robots(r), Item::Robot(i)) => r[*i].path.display().to_string(),
        _ => String::new(),
    }
}

/// A KC ready for the filter chain.
#[derive(Debug)]
pub(crate) struct Built<'s> {
    /// What the labels are made from ([`Built::labels`]).
    source: &'s CandidateSource,
    item: &'s Item,
    kc: u64,
    /// Modules in the assembly (a bound of the `modules` key).
    pub(crate) module_count: usize,
    pub(crate) mass: Real,
    /// A catalog KC's URDF model with its geometry, made when collision checking or
    /// dynamics first needs it ([`Built::urdf`]).
    urdf: OnceLock<urdf_rs::Robot>,
    pub(crate) urdf_dir: PathBuf,
    pub(crate) chain: Chain,
}

/// A KC's labels in its row: module names, clockings and kinematic class.
#[derive(Debug)]
pub(crate) struct Labels {
    pub(crate) modules: String,
    pub(crate) clockings: String,
    pub(crate) class: String,
}

impl Built<'_> {
    /// The KC's URDF model, geometry included. A catalog KC's chain and mass come from the
    /// model without geometry (the same links, joints and inertials); the visual and
    /// collision elements, most of a model's making, are added only for a KC with an IK
    /// solution to check.
    pub(crate) fn urdf(&self) -> &urdf_rs::Robot {
        match (self.source, self.item) {
            (CandidateSource::Robots(r), Item::Robot(i)) => &r[*i].urdf,
            (CandidateSource::Catalog { catalog, .. }, Item::Catalog(c)) => {
                self.urdf.get_or_init(|| {
                    c.assemble(catalog, &catalog_robot_name(catalog, self.kc))
                        .to_urdf_model()
                })
            }
            _ => unreachable!("items come from the stream of the same source"),
        }
    }

    /// The KC's labels, made when its row is: a top-K search builds most KCs only to drop
    /// them at a bound, and the kinematic class (a search over the axes' sign choices) was
    /// a tenth of its time.
    pub(crate) fn labels(&self) -> Result<Labels> {
        match (self.source, self.item) {
            (CandidateSource::Catalog { catalog, .. }, Item::Catalog(c)) => {
                let robot = c.assemble(catalog, &catalog_robot_name(catalog, self.kc));
                Ok(Labels {
                    modules: c.module_names(catalog).join(" "),
                    clockings: c
                        .clockings()
                        .iter()
                        .map(u32::to_string)
                        .collect::<Vec<_>>()
                        .join(" "),
                    class: KinematicSignature::of(&robot, SIGNATURE_TOLERANCE)?.class_id(),
                })
            }
            (CandidateSource::Robots(r), Item::Robot(i)) => Ok(Labels {
                modules: r[*i].modules.clone(),
                clockings: r[*i].clockings.clone(),
                class: r[*i].class.clone(),
            }),
            _ => unreachable!("items come from the stream of the same source"),
        }
    }
}

/// The URDF name of catalog KC `kc` (as `modik enumerate --out` names it).
pub(crate) fn catalog_robot_name(catalog: &Catalog, kc: u64) -> String {
    format!("{}_a{kc:06}", catalog.name())
}

pub(crate) fn build<'s>(source: &'s CandidateSource, kc: u64, item: &'s Item) -> Result<Built<'s>> {
    match (source, item) {
        (
            CandidateSource::Catalog {
                catalog,
                catalog_dir,
                ..
            },
            Item::Catalog(c),
        ) => {
            let robot = c.assemble(catalog, &catalog_robot_name(catalog, kc));
            // the chain the exported URDF parses to, without writing and parsing the XML
            // (most of a candidate's time when no task point is within its reach), and
            // from the joints alone when they are the whole serial path; the model with
            // its geometry only when a check needs it
            let joints = robot.urdf_joints();
            let serial = robot.urdf_link_count() == joints.len() + 1;
            let chain = match serial
                .then(|| Chain::from_urdf_path(robot.name(), &joints))
                .flatten()
            {
                Some(chain) => chain?,
                None => Chain::from_urdf(&robot.to_urdf_model_without_geometry(), None, None)?,
            };
            Ok(Built {
                source,
                item,
                kc,
                module_count: c.module_names(catalog).len(),
                mass: robot.urdf_mass(),
                urdf: OnceLock::new(),
                urdf_dir: catalog_dir.clone(),
                chain,
            })
        }
        (CandidateSource::Robots(r), Item::Robot(i)) => {
            let r = &r[*i];
            Ok(Built {
                source,
                item,
                kc,
                module_count: r.modules.split_whitespace().count(),
                mass: urdf_mass(&r.urdf),
                urdf: OnceLock::new(),
                urdf_dir: r
                    .path
                    .parent()
                    .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
                chain: r.chain.clone(),
            })
        }
        _ => unreachable!("items come from the stream of the same source"),
    }
}

/// The URDF text of each of `kcs` of the catalog sweep whose manifest is `manifest`, with
/// the folder its mesh names resolve against: the candidate stream rebuilt from the catalog
/// and inventory files the manifest names and the enumeration it records. Each file must
/// hash as it did at the sweep, and the rebuilt stream must have the sweep's fingerprint, so
/// a KC id names the same assembly it did then.
pub fn manifest_urdfs(
    manifest: &crate::Manifest,
    kcs: &[u64],
) -> Result<Vec<(u64, String, PathBuf)>> {
    let walk = manifest.enumeration.as_ref().ok_or_else(|| {
        Error::Invalid(
            "the manifest records no catalog enumeration (a sweep of robot files, or one \
             written before manifests recorded it)"
                .into(),
        )
    })?;
    let unchanged = |role: &str| -> Result<PathBuf> {
        let recorded = manifest
            .inputs
            .iter()
            .find(|i| i.role == role)
            .ok_or_else(|| Error::Invalid(format!("the manifest names no {role} file")))?;
        let now = crate::InputFile::read(role, &recorded.path)?;
        if now.sha256 != recorded.sha256 {
            return Err(Error::Invalid(format!(
                "{}: the {role} changed since the sweep",
                recorded.path.display()
            )));
        }
        Ok(recorded.path.clone())
    };
    let catalog_path = unchanged("catalog")?;
    let inventory_path = unchanged("inventory")?;
    let catalog_dir = catalog_path
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let source = CandidateSource::Catalog {
        catalog: Catalog::from_file(&catalog_path)?,
        catalog_dir: catalog_dir.clone(),
        inventory: modik_catalog::Inventory::from_file(&inventory_path)?,
        rules: walk.rules.clone(),
        limit: walk.limit,
    };
    if manifest.fingerprint.get("candidates") != Some(&crate::run::candidates_fingerprint(&source))
    {
        return Err(Error::Invalid(
            "the catalog, inventory and rules do not give the sweep's candidates".into(),
        ));
    }
    Ok(urdf_text_of(&source, kcs)?
        .into_iter()
        .map(|(kc, text)| (kc, text, catalog_dir.clone()))
        .collect())
}

/// The URDF text of KC `kc` (for `--export-top`), unranked from the stream.
pub(crate) fn urdf_text_of(source: &CandidateSource, kcs: &[u64]) -> Result<Vec<(u64, String)>> {
    let mut want: Vec<u64> = kcs.to_vec();
    want.sort_unstable();
    let mut out = Vec::new();
    match source {
        CandidateSource::Robots(r) => {
            for &kc in &want {
                out.push((kc, r[(kc - 1) as usize].urdf_text.clone()));
            }
        }
        CandidateSource::Catalog { catalog, .. } => {
            let mut stream = Stream::new(source)?;
            for &kc in &want {
                stream.seek(kc.saturating_sub(1));
                if let Some((id, Item::Catalog(c))) = stream.next()
                    && id == kc
                {
                    out.push((
                        kc,
                        c.assemble(catalog, &catalog_robot_name(catalog, kc))
                            .to_urdf_string(),
                    ));
                }
            }
        }
    }
    Ok(out)
}

/// The shipped catalog and inventory (`modules/`) at `--max-dof max_dof --limit limit`, for
/// the crate's unit tests.
#[cfg(test)]
pub(crate) fn shipped(max_dof: usize, limit: u64) -> CandidateSource {
    use modik_catalog::{Catalog, Inventory, Rules};
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../modules");
    CandidateSource::Catalog {
        catalog: Catalog::from_file(format!("{dir}/wmrr.ron")).unwrap(),
        catalog_dir: dir.into(),
        inventory: Inventory::from_file(format!("{dir}/wmrr_inventory.ron")).unwrap(),
        rules: Rules {
            max_dof: Some(max_dof),
            ..Rules::default()
        },
        limit: Some(limit),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::key::ChainKey;

    /// What a catalog KC was built from before the direct model: its URDF text, parsed.
    #[test]
    fn catalog_kcs_equal_the_parsed_export() {
        let mut checked = 0;
        // the stream's prefix (6-DOF assemblies) and a spread over the first 10⁵ at
        // --max-dof 6 and over --max-dof 3 (other DOF, prismatic-free and tool variants)
        for (max_dof, limit, step) in [(6, 200, 1), (6, 100_000, 1_009), (3, 200_000, 2_003)] {
            let source = shipped(max_dof, limit);
            let CandidateSource::Catalog { catalog, .. } = &source else {
                unreachable!()
            };
            for (kc, item) in Stream::new(&source).unwrap().step_by(step) {
                let Item::Catalog(c) = &item else {
                    unreachable!()
                };
                let built = build(&source, kc, &item).unwrap();
                let robot = c.assemble(catalog, &catalog_robot_name(catalog, kc));
                let parsed = robot.to_urdf().unwrap();
                let chain = Chain::from_urdf(&parsed, None, None).unwrap();
                assert_eq!(built.chain, chain, "kc {kc}");
                // built from the joints alone, not through the model
                assert_eq!(robot.urdf_link_count(), parsed.links.len(), "kc {kc}");
                let direct = Chain::from_urdf_path(robot.name(), &robot.urdf_joints());
                assert_eq!(direct.expect("a serial KC").unwrap(), chain, "kc {kc}");
                assert_eq!(ChainKey::of(&built.chain), ChainKey::of(&chain), "kc {kc}");
                assert_eq!(
                    built.mass.to_bits(),
                    urdf_mass(&parsed).to_bits(),
                    "kc {kc}"
                );
                // urdf-rs' types have no PartialEq; Debug prints every field, f64s exactly
                assert_eq!(
                    format!("{:?}", built.urdf()),
                    format!("{parsed:?}"),
                    "kc {kc}"
                );
                for s in 0..5 {
                    let q: Vec<Real> = chain
                        .joints()
                        .iter()
                        .enumerate()
                        .map(|(j, joint)| {
                            let u = (((kc as usize * 7 + s * 31 + j * 13) as Real) * 0.618).fract();
                            joint.lower + u * (joint.upper - joint.lower)
                        })
                        .collect();
                    let (a, b) = (built.chain.fk(&q).unwrap(), chain.fk(&q).unwrap());
                    assert_eq!(a, b, "kc {kc} q {q:?}");
                }
                checked += 1;
            }
        }
        assert!(checked >= 400, "{checked} KCs checked");
    }
}

//! The scene as plain data: what the page's JSON holds and what the glTF writer reads.
//!
//! Poses are `[x, y, z, qx, qy, qz, qw]` (metres, unit quaternion in glTF's order) in the
//! base frame of their robot, z up. The page computes link poses from the joint model and
//! `q` itself; the Rust-side link poses (FK of the kinematics crate) ride along unserialised
//! for the glTF writer.

use base64::Engine as _;
use serde::{Serialize, Serializer};

/// A pose: translation (m) then unit quaternion `x, y, z, w`.
pub type Pose7 = [f64; 7];

/// Everything one page or one glTF file shows.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Scene {
    /// The page title (from the data: shown as text, never as markup).
    pub title: String,
    /// Triangle meshes shared by every visual and obstacle; the first three are the unit
    /// box, cylinder and sphere the primitives scale.
    pub meshes: Vec<Mesh>,
    /// The robots: one for `view`, `solve` and `plan`; one per KC for a sweep.
    pub robots: Vec<Robot>,
    /// Target poses with their solutions.
    pub targets: Vec<Target>,
    /// Static obstacles in the base frame of robot 0.
    pub obstacles: Vec<Obstacle>,
    /// A plan's paths along time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan: Option<Plan>,
    /// A sweep's ranked KCs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Sweep>,
    /// What the page should say about the data (geometry drawn from a fallback, …).
    pub notes: Vec<String>,
}

/// A triangle mesh. Normals are not stored: the page shades facets from screen-space
/// derivatives, and glTF viewers compute flat normals when none are given.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Mesh {
    /// Where it came from (a file name or `unit box`).
    pub name: String,
    /// `x, y, z` per vertex (m), as base64 little-endian float32 in the JSON.
    #[serde(serialize_with = "base64_f32")]
    pub positions: Vec<f32>,
    /// Three vertex indices per triangle, as base64 little-endian uint32 in the JSON.
    #[serde(serialize_with = "base64_u32")]
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len() / 3
    }

    /// Componentwise bounds of the positions (`[min, max]`); zeros for an empty mesh.
    #[must_use]
    pub fn bounds(&self) -> [[f32; 3]; 2] {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in self.positions.chunks_exact(3) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if self.positions.is_empty() {
            return [[0.0; 3]; 2];
        }
        [lo, hi]
    }
}

fn base64_f32<S: Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    s.serialize_str(&base64::engine::general_purpose::STANDARD.encode(bytes))
}

fn base64_u32<S: Serializer>(v: &[u32], s: S) -> Result<S::Ok, S::Error> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    s.serialize_str(&base64::engine::general_purpose::STANDARD.encode(bytes))
}

/// A serial chain: its joint model (the page's FK) and its links' visuals.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Robot {
    /// URDF robot name.
    pub name: String,
    /// Base link.
    pub base: String,
    /// Tip link.
    pub tip: String,
    /// Movable joints in chain order.
    pub joints: Vec<JointModel>,
    /// Links in the order of the chain's link poses (base first).
    pub links: Vec<Link>,
    /// Pose of the tip frame in the last joint's moved frame.
    pub tip_offset: Pose7,
}

/// One movable joint: frame `i` = frame `i-1` · `origin` · motion(`q_i`).
#[derive(Debug, Clone, Serialize)]
pub struct JointModel {
    /// URDF joint name.
    pub name: String,
    /// `revolute`, `continuous` or `prismatic`.
    pub kind: String,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Joint frame in the previous joint's moved frame.
    pub origin: Pose7,
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
}

/// A link and what is drawn for it.
#[derive(Debug, Clone, Serialize)]
pub struct Link {
    /// URDF link name.
    pub name: String,
    /// Index of its URDF parent link in [`Robot::links`] (`None`: the base, or a parent
    /// outside the chain).
    pub parent: Option<usize>,
    /// `None`: fixed to the base; `Some(i)`: moved by joint `i`.
    pub segment: Option<usize>,
    /// Pose in its segment frame.
    pub offset: Pose7,
    /// Shapes in the link frame.
    pub visuals: Vec<Visual>,
    /// Drawn from its collision geometry because the visual geometry could not be used.
    pub fallback: bool,
}

/// A mesh placed in its link (or the world) frame, scaled, in one colour.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Visual {
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// Pose in the link frame.
    pub pose: Pose7,
    /// Scale applied before the pose.
    pub scale: [f64; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// A target pose and the solutions found for it.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Target {
    /// What the page calls it (`pose 0`, `KC 3 · point 2`).
    pub label: String,
    /// Index into [`Scene::robots`].
    pub robot: usize,
    /// The target pose of the tip; `None` when only joint values were given.
    pub pose: Option<Pose7>,
    /// The orientation is free.
    pub position_only: bool,
    /// For an axis target: the direction the tool axis must point along (the rotation
    /// about it is free); the pose's rotation is then meaningless.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// The solutions are samples of a continuum (the scrub slider walks them).
    pub continuum: bool,
    /// `numeric` or `analytic:<family>`.
    pub method: String,
    /// Something the solve said about the pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// The solutions.
    pub solutions: Vec<Solution>,
    /// Self-motion families (one-degree-redundant poses): runs of `solutions` in order
    /// along each curve; the page draws them and its slider walks one.
    pub families: Vec<FamilyView>,
}

/// A self-motion family: the solutions `first .. first + samples`, in order along it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FamilyView {
    /// What the page calls it (`loop 0: 180 samples, 6.28 rad`).
    pub label: String,
    /// `loop` (the last sample joins the first), `arc` or `point`.
    pub kind: String,
    /// Index of its first solution.
    pub first: usize,
    /// Number of samples.
    pub samples: usize,
    /// The elbow's way along it: the origin of the link moved by the middle joint at each
    /// sample (base frame, m), drawn as a curve.
    pub curve: Vec<[f64; 3]>,
}

/// One joint vector.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Solution {
    /// Joint values in chain order (rad or m).
    pub q: Vec<f64>,
    /// Smallest singular value of the Jacobian (`None`: not known).
    pub sigma_min: Option<f64>,
    /// A singular solution.
    pub singular: bool,
    /// The colliding pairs (`Some(empty)`: collision free; `None`: not checked).
    pub collision: Option<Vec<ContactView>>,
    /// Link poses by FK, in the robot's link order (for the glTF writer).
    #[serde(skip)]
    pub link_poses: Vec<Pose7>,
}

/// A colliding pair and where it touches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactView {
    /// A link.
    pub a: String,
    /// A link or an obstacle.
    pub b: String,
    /// Penetration depth (m).
    pub depth: f64,
    /// `b` is an obstacle.
    pub obstacle: bool,
    /// Contact point on `a` (base frame).
    pub on_a: [f64; 3],
    /// Contact point on `b` (base frame).
    pub on_b: [f64; 3],
}

/// A static obstacle.
#[derive(Debug, Clone, Serialize)]
pub struct Obstacle {
    /// Its name in the obstacles file.
    pub name: String,
    /// Its shape, placed in the base frame.
    pub visual: Visual,
}

/// A plan: paths through the task points along time.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Plan {
    /// Index into [`Scene::robots`].
    pub robot: usize,
    /// What was minimised (`energy`, …) and its unit.
    pub cost_kind: String,
    /// Unit of the costs.
    pub unit: String,
    /// The optimal path first, then the worst.
    pub paths: Vec<PlanPath>,
}

/// One path sampled along time.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PlanPath {
    /// `optimal`, `worst`, `given`.
    pub name: String,
    /// Its total cost.
    pub cost: Option<f64>,
    /// Sample times (s), non-decreasing from 0.
    pub time: Vec<f64>,
    /// Joint values per sample.
    pub q: Vec<Vec<f64>>,
    /// Joint torques per sample (N·m or N).
    pub tau: Vec<Vec<f64>>,
    /// Total mechanical power per sample (W): Σ τ·q̇.
    pub power: Vec<f64>,
    /// Link poses per sample by FK (for the glTF writer).
    #[serde(skip)]
    pub link_poses: Vec<Vec<Pose7>>,
}

/// A sweep's ranked KCs.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Sweep {
    /// Column names of `counts`.
    pub columns: Vec<String>,
    /// Task point positions (base frame, m), for the heat map.
    pub points: Vec<[f64; 3]>,
    /// The KCs in rank order.
    pub kcs: Vec<SweepKc>,
}

/// One KC of a sweep.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SweepKc {
    /// Rank (1 = best).
    pub rank: usize,
    /// Its key or name.
    pub name: String,
    /// Its modules, base to tip.
    pub modules: Vec<String>,
    /// The counts named by [`Sweep::columns`].
    pub counts: Vec<f64>,
    /// Per task point: solutions found (the heat map's cells).
    pub per_point: Vec<u32>,
    /// Index into [`Scene::robots`] when its robot was built.
    pub robot: Option<usize>,
    /// Indices into [`Scene::targets`]: its task points with solutions.
    pub targets: Vec<usize>,
}

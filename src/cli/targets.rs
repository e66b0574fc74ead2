//! The files of `modik solve` that other tools read (`docs/formats.md#targets-json`):
//! the targets file it takes and the results it writes, and the checks that turn user input
//! into rigid transforms.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use modik_kinematics::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A quaternion whose norm is within this of 1 is normalised; any other is rejected. Looser
/// than rounding needs (printed quaternions carry 4–6 digits), tight enough to catch a
/// quaternion that is not one.
pub(crate) const QUATERNION_NORM_TOL: f64 = 1e-3;

/// Where the tip should be: the sweep's task target, in the base link's frame here.
pub(crate) use modik_sweep::Target;

/// How the viewer shows `target`: the pose (identity rotation where the orientation is
/// free), whether only the position counts, and the axis of an axis target.
pub(crate) fn scene_goal(target: &Target) -> (modik_scene::Pose7, bool, Option<[f64; 3]>) {
    let at = |p: &Vector3<f64>| [p.x, p.y, p.z, 0.0, 0.0, 0.0, 1.0];
    match target {
        Target::Pose(t) => (modik_scene::pose7(t), false, None),
        Target::Position(p) => (at(p), true, None),
        Target::Axis { position, axis, .. } => {
            let a = axis.normalize();
            (at(position), false, Some([a.x, a.y, a.z]))
        }
    }
}

/// A direction given in a file or on the command line: finite and not zero.
pub(crate) fn check_direction(v: &Vector3<f64>) -> Result<()> {
    let n = v.norm();
    if !n.is_finite() || n <= 1e-9 {
        bail!(
            "[{}, {}, {}] is no direction: give a nonzero vector",
            v.x,
            v.y,
            v.z
        );
    }
    Ok(())
}

/// One target with the joints it holds fixed (joint name, rad or m).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TargetSpec {
    /// The target.
    pub(crate) target: Target,
    /// Locked joints, in the order given.
    pub(crate) locks: Vec<(String, f64)>,
}

/// A target position whose coordinates are within ±[`MAX_MAGNITUDE`] m: beyond, squared
/// pose errors overflow (E_P was `inf`, `null` in the JSON) and no robot reaches there.
///
/// [`MAX_MAGNITUDE`]: modik_kinematics::MAX_MAGNITUDE
pub(crate) fn check_position(p: &Vector3<f64>) -> Result<()> {
    p.iter()
        .try_for_each(|&v| check_magnitude(v, "coordinate", "m"))
}

/// A length or angle within ±[`MAX_MAGNITUDE`](modik_kinematics::MAX_MAGNITUDE): an angle
/// of 1e300 rad is finite, but no digit of its remainder modulo 2π is left.
pub(crate) fn check_magnitude(v: f64, what: &str, unit: &str) -> Result<()> {
    let max = modik_kinematics::MAX_MAGNITUDE;
    if v.is_nan() || v.abs() > max {
        if unit.is_empty() {
            bail!("{what} {v:e} is beyond ±{max:e}");
        }
        bail!("{what} {v:e} {unit} is beyond ±{max:e} {unit}");
    }
    Ok(())
}

/// A unit quaternion from `[w, x, y, z]`: near-unit ones are normalised, zero and other
/// non-unit ones rejected.
pub(crate) fn quaternion_from_wxyz(q: [f64; 4]) -> Result<UnitQuaternion<f64>> {
    if q.iter().any(|v| !v.is_finite()) {
        bail!("quaternion {q:?} has a non-finite entry");
    }
    let quat = modik_kinematics::nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = quat.norm();
    if norm == 0.0 {
        bail!("quaternion (w, x, y, z) = {q:?} has zero norm: it is no rotation");
    }
    if (norm - 1.0).abs() > QUATERNION_NORM_TOL {
        bail!(
            "quaternion (w, x, y, z) = {q:?} has norm {norm}, not 1 (within {QUATERNION_NORM_TOL}): \
             give a unit quaternion"
        );
    }
    Ok(UnitQuaternion::from_quaternion(quat))
}

/// Reads a targets file; every error names the file, and schema errors the pose and field.
pub(crate) fn read_targets(path: &Path) -> Result<Vec<TargetSpec>> {
    let text = modik_io::read_text(path, modik_io::FileKind::Targets)?;
    parse_targets(&text).with_context(|| format!("targets file {}", path.display()))
}

/// Parses the text of a targets file (`docs/formats.md#targets-json`).
pub(crate) fn parse_targets(text: &str) -> Result<Vec<TargetSpec>> {
    let value: Value = serde_json::from_str(text).context("not valid JSON")?;
    let Value::Object(top) = value else {
        bail!(r#"expected an object {{"poses": [...]}}"#);
    };
    if let Some(k) = top.keys().find(|k| k.as_str() != "poses") {
        bail!("unknown top-level field `{k}` (expected only `poses`)");
    }
    let poses = match top.get("poses") {
        Some(Value::Array(p)) => p,
        Some(_) => bail!("`poses` must be an array"),
        None => bail!("missing field `poses`"),
    };
    if poses.is_empty() {
        bail!("`poses` is empty: nothing to solve");
    }
    poses
        .iter()
        .enumerate()
        .map(|(i, p)| parse_pose(p).with_context(|| format!("pose {i}")))
        .collect()
}

const POSE_FIELDS: [&str; 6] = [
    "position",
    "quaternion",
    "axis",
    "tool_axis",
    "matrix",
    "lock",
];

fn parse_pose(v: &Value) -> Result<TargetSpec> {
    let Value::Object(obj) = v else {
        bail!("expected an object with `position` (+ `quaternion`) or `matrix`");
    };
    if let Some(k) = obj.keys().find(|k| !POSE_FIELDS.contains(&k.as_str())) {
        bail!(
            "unknown field `{k}` (fields: {})",
            POSE_FIELDS.map(|f| format!("`{f}`")).join(", ")
        );
    }
    if obj.contains_key("tool_axis") && !obj.contains_key("axis") {
        bail!("field `tool_axis` needs an `axis`");
    }
    if obj.contains_key("axis") && obj.contains_key("quaternion") {
        bail!(
            "give either `quaternion` (a full pose) or `axis` (the rotation about it free), not both"
        );
    }
    let target = if let Some(m) = obj.get("matrix") {
        if ["position", "quaternion", "axis"]
            .iter()
            .any(|k| obj.contains_key(*k))
        {
            bail!("give either `matrix` or `position` (+ `quaternion` or `axis`), not both");
        }
        let m = matrix_field(m).context("field `matrix`")?;
        let t = modik_kinematics::isometry_from_matrix(&m).context("field `matrix`")?;
        check_position(&t.translation.vector).context("field `matrix`")?;
        Target::Pose(t)
    } else {
        let Some(p) = obj.get("position") else {
            if obj.contains_key("quaternion") {
                bail!("field `quaternion` needs a `position`");
            }
            bail!("missing field `position` or `matrix`");
        };
        let p = Vector3::from(numbers::<3>(p).context("field `position`")?);
        check_position(&p).context("field `position`")?;
        let direction = |field: &str| -> Result<Option<Vector3<f64>>> {
            obj.get(field)
                .map(|v| {
                    let d = Vector3::from(numbers::<3>(v)?);
                    check_direction(&d)?;
                    Ok::<_, anyhow::Error>(d)
                })
                .transpose()
                .with_context(|| format!("field `{field}`"))
        };
        let axis = direction("axis")?;
        let tool = direction("tool_axis")?.unwrap_or_else(Vector3::z);
        match obj.get("quaternion") {
            None if axis.is_some() => Target::Axis {
                position: p,
                axis: axis.expect("checked"),
                tool,
            },
            None => Target::Position(p),
            Some(q) => {
                let q = numbers::<4>(q).context("field `quaternion`")?;
                let rot = quaternion_from_wxyz(q).context("field `quaternion`")?;
                Target::Pose(Isometry3::from_parts(Translation3::from(p), rot))
            }
        }
    };
    let locks = match obj.get("lock") {
        None => Vec::new(),
        Some(l) => locks_field(l).context("field `lock`")?,
    };
    Ok(TargetSpec { target, locks })
}

fn number(v: &Value) -> Result<f64> {
    let x = v
        .as_f64()
        .ok_or_else(|| anyhow!("expected a number, got `{v}`"))?;
    if !x.is_finite() {
        bail!("`{v}` is not a finite number");
    }
    Ok(x)
}

fn numbers<const N: usize>(v: &Value) -> Result<[f64; N]> {
    let Value::Array(a) = v else {
        bail!("expected an array of {N} numbers, got `{v}`");
    };
    if a.len() != N {
        bail!("expected {N} numbers, got {}", a.len());
    }
    let mut out = [0.0; N];
    for (k, (o, x)) in out.iter_mut().zip(a).enumerate() {
        *o = number(x).with_context(|| format!("entry {k}"))?;
    }
    Ok(out)
}

fn matrix_field(v: &Value) -> Result<[[f64; 4]; 4]> {
    let Value::Array(rows) = v else {
        bail!("expected 4 rows of 4 numbers");
    };
    if rows.len() != 4 {
        bail!("expected 4 rows of 4 numbers, got {} rows", rows.len());
    }
    let mut m = [[0.0; 4]; 4];
    for (r, (out, row)) in m.iter_mut().zip(rows).enumerate() {
        *out = numbers::<4>(row).with_context(|| format!("row {r}"))?;
    }
    Ok(m)
}

fn locks_field(v: &Value) -> Result<Vec<(String, f64)>> {
    let Value::Object(map) = v else {
        bail!(r#"expected an object {{"JOINT_NAME": value}}"#);
    };
    map.iter()
        .map(|(k, x)| {
            let v = number(x)
                .and_then(|v| check_magnitude(v, "value", "rad or m").map(|()| v))
                .with_context(|| format!("joint `{k}`"))?;
            Ok((k.clone(), v))
        })
        .collect()
}

/// The targets-file JSON of `specs` (the inverse of [`parse_targets`]).
#[cfg(test)]
fn targets_json(specs: &[TargetSpec]) -> Value {
    use serde_json::Map;
    let poses: Vec<Value> = specs
        .iter()
        .map(|s| {
            let mut o = Map::new();
            match &s.target {
                Target::Pose(t) => {
                    let q = t.rotation.quaternion();
                    o.insert(
                        "position".into(),
                        serde_json::json!(t.translation.vector.as_slice()),
                    );
                    o.insert("quaternion".into(), serde_json::json!([q.w, q.i, q.j, q.k]));
                }
                Target::Position(p) => {
                    o.insert("position".into(), serde_json::json!(p.as_slice()));
                }
                Target::Axis {
                    position,
                    axis,
                    tool,
                } => {
                    o.insert("position".into(), serde_json::json!(position.as_slice()));
                    o.insert("axis".into(), serde_json::json!(axis.as_slice()));
                    o.insert("tool_axis".into(), serde_json::json!(tool.as_slice()));
                }
            }
            if !s.locks.is_empty() {
                let locks: Map<String, Value> = s
                    .locks
                    .iter()
                    .map(|(k, v)| (k.clone(), Value::from(*v)))
                    .collect();
                o.insert("lock".into(), Value::Object(locks));
            }
            Value::Object(o)
        })
        .collect();
    serde_json::json!({ "poses": poses })
}

/// The results file (`docs/formats.md#results-json`). Angles in radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Results {
    /// Robot name from the URDF.
    pub(crate) robot: String,
    /// Base link of the chain.
    pub(crate) base: String,
    /// Tip link of the chain.
    pub(crate) tip: String,
    /// Joint names in chain order: the order of every `q`.
    pub(crate) joints: Vec<String>,
    /// `fast`, `paper` or `multistart`.
    pub(crate) mode: String,
    /// Run seed; pose `i` is solved with [`pose_seed`](modik_solver::pose_seed)`(seed, i)`.
    pub(crate) seed: u64,
    /// Every in-limit lift of each solution is listed (`--windings`); left out when not.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) windings: bool,
    /// One entry per target, in targets order.
    pub(crate) poses: Vec<PoseResult>,
}

/// What one target gave.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct PoseResult {
    /// Index of the target (0-based).
    pub(crate) index: usize,
    /// Wall time of the solve (s).
    pub(crate) seconds: f64,
    /// Distinct global solutions.
    pub(crate) solutions: Vec<SolutionRecord>,
    /// The best local optima: not solutions.
    pub(crate) local_optima: Vec<SolutionRecord>,
    /// Present (and true) when the solution set is a continuum: the solutions are samples.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) continuum: bool,
    /// Present when something about the pose needs saying, e.g. it looks out of reach.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) note: Option<String>,
    /// How the solutions were found: `"numeric"`, `"analytic:<family>"` or
    /// `"self-motion"`.
    #[serde(default)]
    pub(crate) method: String,
    /// The self-motion families of a one-degree-redundant pose (docs/self-motion.md); the
    /// solutions are then their samples.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) families: Vec<modik_solver::SelfMotionFamily>,
    /// The paper's run statistics.
    pub(crate) stats: StatsRecord,
}

/// One joint vector with its pose error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SolutionRecord {
    /// Joint values in chain order (rad or m).
    pub(crate) q: Vec<f64>,
    /// E_P (m).
    pub(crate) position_error: f64,
    /// E_O (rad).
    pub(crate) orientation_error: f64,
    /// Smallest singular value of the free-joint Jacobian at `q` (0 when singular).
    #[serde(default)]
    pub(crate) sigma_min: f64,
    /// A double root, a point of a singular family, or a point that could not be polished
    /// below the tolerance.
    #[serde(default)]
    pub(crate) singular: bool,
    /// Present only when collision checking ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) collision_free: Option<bool>,
    /// The self-motion family this is a sample of (an index into the pose's `families`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) family: Option<usize>,
}

/// The paper's columns (Tables VI–IX) of one solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct StatsRecord {
    /// GA generations.
    pub(crate) generations: usize,
    /// N_GA: niches after clustering.
    pub(crate) niches_ga: usize,
    /// N_NM: solutions after refinement.
    pub(crate) niches_nm: usize,
    /// E^P_GA of the best niche centre before refinement (m); null when no GA ran.
    pub(crate) ga_position_error: Option<f64>,
    /// E^O_GA of the best niche centre before refinement (rad); null when no GA ran.
    pub(crate) ga_orientation_error: Option<f64>,
    /// E^J: mean joint change made by refinement (rad); null when no centre was refined
    /// into a solution.
    pub(crate) joint_correction: Option<f64>,
    /// FK evaluations.
    pub(crate) fk_evaluations: u64,
}

impl From<&modik_solver::RunStats> for StatsRecord {
    fn from(s: &modik_solver::RunStats) -> Self {
        StatsRecord {
            generations: s.generations,
            niches_ga: s.niches_ga,
            niches_nm: s.niches_nm,
            ga_position_error: s.ga_position_error,
            ga_orientation_error: s.ga_orientation_error,
            joint_correction: s.joint_correction,
            fk_evaluations: s.fk_evaluations,
        }
    }
}

impl From<&modik_solver::Solution> for SolutionRecord {
    fn from(s: &modik_solver::Solution) -> Self {
        SolutionRecord {
            q: s.q.clone(),
            position_error: s.error.position,
            orientation_error: s.error.orientation,
            sigma_min: s.sigma_min,
            singular: s.singular,
            collision_free: None,
            family: s.family,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        format!("{:#}", parse_targets(text).unwrap_err())
    }

    #[test]
    fn documented_example_parses() {
        let t = parse_targets(
            r#"{ "poses": [ { "position": [0.4, 0.1, 0.5], "quaternion": [1.0, 0.0, 0.0, 0.0] },
                { "matrix": [[1,0,0,0.4],[0,1,0,0.1],[0,0,1,0.5],[0,0,0,1]] } ] }"#,
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].target, t[1].target);
        assert_eq!(t[0].target.position(), Vector3::new(0.4, 0.1, 0.5));
    }

    #[test]
    fn position_without_quaternion_is_position_only_and_locks_parse() {
        let t = parse_targets(r#"{"poses":[{"position":[1,2,3],"lock":{"j7":0.5}}]}"#).unwrap();
        assert_eq!(t[0].target, Target::Position(Vector3::new(1.0, 2.0, 3.0)));
        assert_eq!(t[0].locks, vec![("j7".to_string(), 0.5)]);
    }

    #[test]
    fn positions_read_back_bit_for_bit() {
        // the shortest text of a double must parse to that double, or a targets file and the
        // same numbers on the command line (or from Python) give different answers
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 3.0;
            let t = parse_targets(&format!(r#"{{"poses":[{{"position":[{v},0,0]}}]}}"#)).unwrap();
            let Target::Position(p) = t[0].target else {
                panic!("a position target")
            };
            assert_eq!(p.x.to_bits(), v.to_bits(), "{v} read back as {}", p.x);
        }
    }

    #[test]
    fn an_axis_makes_an_axis_target_with_the_tip_z_as_default_tool_axis() {
        let t = parse_targets(r#"{"poses":[{"position":[1,2,3],"axis":[0,0,-1]}]}"#).unwrap();
        let expected = Target::Axis {
            position: Vector3::new(1.0, 2.0, 3.0),
            axis: -Vector3::z(),
            tool: Vector3::z(),
        };
        assert_eq!(t[0].target, expected);
        for (text, says) in [
            (
                r#"{"poses":[{"position":[1,2,3],"axis":[0,0,0]}]}"#,
                "no direction",
            ),
            (
                r#"{"poses":[{"position":[1,2,3],"tool_axis":[1,0,0]}]}"#,
                "needs an `axis`",
            ),
            (
                r#"{"poses":[{"position":[1,2,3],"axis":[1,0,0],"quaternion":[1,0,0,0]}]}"#,
                "not both",
            ),
            (
                r#"{"poses":[{"position":[1,2,3],"axis":[1,0]}]}"#,
                "field `axis`",
            ),
        ] {
            let e = format!("{:#}", parse_targets(text).unwrap_err());
            assert!(e.contains(says) && e.contains("pose 0"), "{e}");
        }
    }

    #[test]
    fn targets_json_round_trips() {
        let specs = vec![
            TargetSpec {
                target: Target::Pose(Isometry3::from_parts(
                    Translation3::new(0.1, -0.2, 0.3),
                    UnitQuaternion::from_euler_angles(0.3, -0.4, 1.1),
                )),
                locks: vec![("a".into(), 0.25)],
            },
            TargetSpec {
                target: Target::Position(Vector3::new(0.5, 0.0, 0.2)),
                locks: vec![],
            },
            TargetSpec {
                target: Target::Axis {
                    position: Vector3::new(0.5, 0.0, 0.2),
                    axis: Vector3::new(0.0, 0.6, -0.8),
                    tool: Vector3::x(),
                },
                locks: vec![],
            },
        ];
        let back = parse_targets(&targets_json(&specs).to_string()).unwrap();
        assert_eq!(back.len(), 3);
        assert_eq!(back[1], specs[1]);
        assert_eq!(back[2], specs[2]);
        assert_eq!(back[0].locks, specs[0].locks);
        let (Target::Pose(a), Target::Pose(b)) = (&back[0].target, &specs[0].target) else {
            panic!("pose targets expected");
        };
        assert!(a.rotation.angle_to(&b.rotation) < 1e-12);
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-15);
    }

    #[test]
    fn schema_errors_name_pose_and_field() {
        let e = err(r#"{"poses":[{"position":[0,0,0]},{"position":[0,0]}]}"#);
        assert!(e.contains("pose 1") && e.contains("`position`") && e.contains("3 numbers"));
        let e = err(r#"{"poses":[{"position":[0,0,0],"quat":[1,0,0,0]}]}"#);
        assert!(
            e.contains("pose 0") && e.contains("unknown field `quat`"),
            "{e}"
        );
        let e = err(r#"{"poses":[{"matrix":[[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}"#);
        assert!(e.contains("`matrix`") && e.contains("3 rows"), "{e}");
        let e = err(r#"{"poses":[{"position":[0,"x",0]}]}"#);
        assert!(
            e.contains("entry 1") && e.contains("expected a number"),
            "{e}"
        );
        let e = err(r#"{"poses":[{"quaternion":[1,0,0,0]}]}"#);
        assert!(e.contains("needs a `position`"), "{e}");
        let e = err(r#"{"poses":[{"position":[0,0,0],"matrix":[]}]}"#);
        assert!(e.contains("not both"), "{e}");
        assert!(err(r#"{"poses":[]}"#).contains("empty"));
        assert!(err(r#"{"pose":[]}"#).contains("unknown top-level field `pose`"));
        assert!(err("[1,").contains("not valid JSON"));
        let e = err(r#"{"poses":[{"position":[0,0,0],"lock":{"j1":"a"}}]}"#);
        assert!(e.contains("`lock`") && e.contains("joint `j1`"), "{e}");
    }

    #[test]
    fn quaternions_zero_rejected_near_unit_normalised() {
        let e = format!("{:#}", quaternion_from_wxyz([0.0; 4]).unwrap_err());
        assert!(e.contains("zero norm"), "{e}");
        let e = format!(
            "{:#}",
            quaternion_from_wxyz([1.0, 0.0, 0.0, 1.0]).unwrap_err()
        );
        assert!(e.contains("norm 1.414"), "{e}");
        let q = quaternion_from_wxyz([0.7072, 0.7072, 0.0, 0.0]).unwrap();
        assert!((q.quaternion().norm() - 1.0).abs() < 1e-15);
        assert!((q.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(quaternion_from_wxyz([f64::NAN, 0.0, 0.0, 0.0]).is_err());
    }
}

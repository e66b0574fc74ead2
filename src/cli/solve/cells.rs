//! The text of a pose's target and of a solution's collision status, as the table and the
//! picture both print them.

use modik_collision::Contact;

use crate::cli::common::fixed;
use crate::cli::targets::{Target, TargetSpec};

/// The target of a pose for people: position in m, roll-pitch-yaw in degrees.
pub(super) fn describe_target(spec: &TargetSpec) -> String {
    let p = spec.target.position();
    let xyz = format!(
        "xyz ({}, {}, {}) m",
        fixed(p.x, 4),
        fixed(p.y, 4),
        fixed(p.z, 4)
    );
    match &spec.target {
        Target::Pose(t) => {
            let (r, pi, y) = t.rotation.euler_angles();
            format!(
                "{xyz}, rpy ({}°, {}°, {}°)",
                fixed(r.to_degrees(), 2),
                fixed(pi.to_degrees(), 2),
                fixed(y.to_degrees(), 2)
            )
        }
        Target::Position(_) => format!("{xyz}, orientation free"),
        Target::Axis { axis, tool, .. } => {
            let v = |d: &modik_kinematics::nalgebra::Vector3<f64>| {
                let d = d.normalize();
                format!("({}, {}, {})", fixed(d.x, 4), fixed(d.y, 4), fixed(d.z, 4))
            };
            format!("{xyz}, tool axis {} along {}, roll free", v(tool), v(axis))
        }
    }
}

/// The collision column of one solution: `free`, or the first colliding pair.
pub(super) fn contact_cell(c: Option<&Contact>) -> String {
    match c {
        None => "free".into(),
        Some(c) if c.obstacle => format!("{} x obstacle {}", c.a, c.b),
        Some(c) => format!("{} x {}", c.a, c.b),
    }
}

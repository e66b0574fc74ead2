//! `modik solve --html` / `--gltf`: every pose with its solutions as a viewer scene.

use anyhow::Result;
use modik_scene::{Scene, Target};

use super::config::SolveConfig;
use super::run::PoseOutcome;
use crate::cli::targets::{Results, scene_goal};
use crate::cli::view::{robot_scene, solver_solutions};

/// The scene of a solve: one target per pose (the target pose, the method, the notes) with
/// its solutions (σ_min, singular flags, and the colliding pairs with contact points when
/// collision checking ran).
pub(super) fn solve_scene(
    config: &SolveConfig,
    outcomes: &[PoseOutcome],
    results: &Results,
) -> Result<Scene> {
    let collision = config.collision.as_ref();
    let checker = collision.map(|c| &c.checker);
    let mut scene = robot_scene(&config.robot, &config.package_paths, collision)?;
    for (outcome, record) in outcomes.iter().zip(&results.poses) {
        let solutions = solver_solutions(&scene, 0, &outcome.set.solutions, checker)?;
        let (pose, position_only, axis) = scene_goal(&outcome.target.target);
        let families =
            crate::cli::view::family_views(&mut scene, &outcome.set.families, &solutions);
        scene.add_target(Target {
            label: format!("pose {}", record.index),
            robot: 0,
            pose: Some(pose),
            position_only,
            axis,
            continuum: record.continuum,
            method: record.method.clone(),
            note: record.note.clone(),
            solutions,
            families,
        })?;
    }
    Ok(scene.finish())
}

//! All inverse-kinematics solutions of a target pose for any serial [`Chain`]: the adaptive
//! niching GA via coevolutionary sharing of Tabandeh, Clark & Melek (section 5 of the
//! reference paper), its post-processing (section 6: filtering, subtractive clustering in
//! [-π, π] then [0, 2π), refinement, global/local classification), a `fast` mode tuned
//! against ground truth (refinement restarts with a completion rule), and a multistart
//! baseline.
//!
//! ```
//! use modik_kinematics::Chain;
//! use modik_solver::{solve, Problem, SolveOptions};
//! // planar 2R arm, links 1 m and 0.8 m: a position-only target has two solutions
//! let urdf = r#"<robot name="2r">
//!   <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
//!   <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/>
//!     <axis xyz="0 0 1"/></joint>
//!   <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
//!     <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
//!   <joint name="t" type="fixed"><parent link="l2"/><child link="tip"/>
//!     <origin xyz="0.8 0 0"/></joint></robot>"#;
//! let chain = Chain::from_urdf_str(urdf, None, None)?;
//! let target = modik_kinematics::nalgebra::Vector3::new(1.2, 0.6, 0.0);
//! let problem = Problem::position_only(&chain, target)?;
//! let set = solve(&problem, &SolveOptions::default())?;
//! assert_eq!(set.solutions.len(), 2);
//! for s in &set.solutions {
//!     assert!(s.error.position <= 1e-6);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod analytic;
mod axis;
mod cluster;
mod coaxial;
mod collect;
mod error;
mod fast;
mod niching;
mod observe;
mod params;
mod postprocess;
mod problem;
mod quasi_newton;
mod refine;
mod sbx;
mod self_motion;
mod singular_family;
mod solution;
mod solve;
mod valley;
mod windings;

pub use cluster::{subtractive_clustering, wrap_2pi, wrap_pi};
pub use error::{Error, Result};
pub use niching::{Niching, Termination};
pub use observe::Observe;
pub use params::{
    FastParams, GaParams, MAX_COUNT, MAX_DERIVED_BUSINESSMEN, MAX_FK_BUDGET, MAX_GENERATIONS, Mode,
    RefineMethod, RefineParams, SolveOptions,
};
pub use problem::{MAX_TARGET_DISTANCE, Problem};
pub use refine::{Refined, Refiner};
pub use sbx::{sbx, sbx_pair};
pub use self_motion::{
    FamilyEnd, FamilyKind, LimitSide, SelfMotion, SelfMotionFamily, SelfMotionParams, TracedFamily,
    applies as self_motion_applies, trace_self_motion,
};
pub use solution::{
    RunStats, SINGULAR_SIGMA, Solution, SolutionKind, SolutionSet, map_into_limits, pose_seed,
    same_configuration,
};
pub use solve::{solve, solve_with};
pub use windings::{MAX_WINDINGS, winding_classes};

pub use modik_kinematics::Chain;

/// The scalar type: modik-kinematics' one `Real`, re-exported.
pub use modik_kinematics::Real;

/// Small chains for the unit tests.
#[cfg(test)]
mod test_chains {
    use modik_kinematics::Chain;

    /// Planar 2R arm with ±3.14159 limits, link 1 m.
    pub(crate) fn two_r() -> Chain {
        Chain::from_urdf_str(
            r#"<robot name="2r"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
              <limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/>
              <axis xyz="0 0 1"/><limit lower="-3.14159" upper="3.14159" effort="1" velocity="1"/></joint>
            </robot>"#,
            None,
            None,
        )
        .unwrap()
    }
}

#[cfg(test)]
mod tests {
    fn assert_send_sync<T: Send + Sync>() {}
    #[test]
    fn shared_types_are_send_sync() {
        assert_send_sync::<crate::Problem<'static>>();
        assert_send_sync::<crate::SolutionSet>();
        assert_send_sync::<crate::SolveOptions>();
    }
}

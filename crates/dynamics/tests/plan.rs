//! Trajectories, segment costs, effort limits, and the DP branch choice against exhaustive
//! search.

use std::convert::Infallible;

use modik_dynamics::{
    CostKind, DurationPolicy, Dynamics, Error, Goal, ModelOptions, PlanOptions,
    SEPTIC_PEAK_VELOCITY, Trajectory, evaluate_task, exhaustive_path, gravity_torques,
    optimal_path, segment_cost, shortest_duration,
};
use modik_kinematics::{Chain, urdf_rs};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const PUMA_URDF: &str = include_str!("../../../tests/data/cases/puma560/robot.urdf");

fn puma() -> Dynamics {
    let robot = urdf_rs::read_from_string(PUMA_URDF).unwrap();
    let chain = Chain::from_urdf(&robot, None, None).unwrap();
    Dynamics::from_urdf(&robot, &chain, &ModelOptions::default()).unwrap()
}

fn always(_: &[f64]) -> Result<bool, Infallible> {
    Ok(true)
}

#[test]
fn dp_equals_exhaustive_on_random_tasks() {
    let m = puma();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let kinds = [
        CostKind::Power,
        CostKind::Energy,
        CostKind::Torque,
        CostKind::MaxTorque,
        CostKind::Effort2,
    ];
    for task in 0..8 {
        let points: Vec<Vec<Vec<f64>>> = (0..3 + task % 2)
            .map(|_| {
                (0..rng.random_range(1..=4))
                    .map(|_| (0..6).map(|_| rng.random_range(-3.0..3.0)).collect())
                    .collect()
            })
            .collect();
        let start: Option<Vec<f64>> =
            (task % 3 == 0).then(|| (0..6).map(|_| rng.random_range(-1.0..1.0)).collect());
        let options = PlanOptions {
            samples: 6,
            duration: if task % 2 == 0 {
                DurationPolicy::VelocityLimited
            } else {
                DurationPolicy::Fixed(1.5)
            },
        };
        // some segments infeasible: those passing a wrist angle band
        let blocked = |q: &[f64]| -> Result<bool, Infallible> { Ok(!(1.0..1.2).contains(&q[3])) };
        let table = evaluate_task(&m, &points, start.as_deref(), &options, blocked).unwrap();
        for kind in kinds {
            for goal in [Goal::Minimize, Goal::Maximize] {
                let dp = optimal_path(&table, kind, goal);
                let ex = exhaustive_path(&table, kind, goal);
                match (dp, ex) {
                    (Ok(dp), Ok(ex)) => {
                        assert_eq!(dp.cost, ex.cost, "task {task} {kind:?} {goal:?}");
                        assert_eq!(table.path_cost(&dp.branches, kind), Some(dp.cost));
                    }
                    (Err(Error::NoFeasiblePath), Err(Error::NoFeasiblePath)) => {}
                    other => panic!("task {task}: {other:?}"),
                }
            }
        }
    }
}

#[test]
fn exhaustive_search_is_refused_when_too_large() {
    let m = puma();
    let points = vec![vec![vec![0.1; 6], vec![0.2; 6]]; 21];
    let options = PlanOptions {
        samples: 1,
        duration: DurationPolicy::Fixed(1.0),
    };
    let table = evaluate_task(&m, &points, None, &options, always).unwrap();
    assert_eq!(table.path_count(), 1 << 21);
    assert!(matches!(
        exhaustive_path(&table, CostKind::Energy, Goal::Minimize),
        Err(Error::TooManyPaths { paths: 2097152, .. })
    ));
    assert!(optimal_path(&table, CostKind::Energy, Goal::Minimize).is_ok());
}

#[test]
fn velocity_limited_duration_peaks_at_the_limit() {
    let m = puma();
    let q0 = [0.0; 6];
    let q1 = [0.3, -1.2, 0.5, 0.0, 0.2, 0.1];
    let t = shortest_duration(&m, &q0, &q1).unwrap();
    // PUMA: 3 rad/s on every joint; joint 2 moves most
    assert!((t - 1.2 * SEPTIC_PEAK_VELOCITY / 3.0).abs() < 1e-12);
    let traj = Trajectory::new(&m, &q0, &q1, t).unwrap();
    let (mut q, mut qd, mut qdd) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    traj.state_at(0.5, &mut q, &mut qd, &mut qdd);
    assert!((qd[1].abs() - 3.0).abs() < 1e-12);
    traj.state_at(1.0, &mut q, &mut qd, &mut qdd);
    assert!(q.iter().zip(&q1).all(|(a, b)| (a - b).abs() < 1e-14));
    assert!(qd.iter().all(|v| v.abs() < 1e-12));
    // standing still takes no time and costs only holding
    assert_eq!(shortest_duration(&m, &q1, &q1).unwrap(), 0.0);
    let still = Trajectory::new(&m, &q1, &q1, 0.0).unwrap();
    let c = segment_cost(&m, &mut m.data(), &still, 4).unwrap();
    let mut g = [0.0; 6];
    gravity_torques(&m, &mut m.data(), &q1, &mut g).unwrap();
    assert_eq!(c.total.energy, 0.0);
    assert!((c.joints[1].mean_abs_torque - g[1].abs()).abs() < 1e-12);
    assert!(matches!(
        Trajectory::new(&m, &q0, &q1, 0.0),
        Err(Error::BadDuration(_))
    ));
}

#[test]
fn continuous_joints_take_the_short_way_and_unlimited_ones_need_a_duration() {
    let urdf = r#"<robot name="spin"><link name="base"/>
      <link name="disc"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="c" type="continuous"><parent link="base"/><child link="disc"/><axis xyz="0 0 1"/></joint></robot>"#;
    let robot = urdf_rs::read_from_string(urdf).unwrap();
    let chain = Chain::from_urdf(&robot, None, None).unwrap();
    let m = Dynamics::from_urdf(&robot, &chain, &ModelOptions::default()).unwrap();
    let traj = Trajectory::new(&m, &[3.0], &[-3.0], 1.0).unwrap();
    let short = 2.0 * std::f64::consts::PI - 6.0;
    assert!((traj.delta()[0] - short).abs() < 1e-12);
    let e = shortest_duration(&m, &[3.0], &[-3.0]).unwrap_err();
    assert!(matches!(&e, Error::NoVelocityLimit { joint } if joint == "c"));
    assert!(e.to_string().contains("--duration"));
}

#[test]
fn costs_follow_their_definitions_and_effort_violations_are_reported() {
    let m = puma();
    let q0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let q1 = [1.0, -0.8, 1.2, 0.5, -0.5, 0.3];
    let traj = Trajectory::new(&m, &q0, &q1, 0.6).unwrap();
    let c = segment_cost(&m, &mut m.data(), &traj, 50).unwrap();
    assert_eq!(c.duration, 0.6);
    let sum: f64 = c.joints.iter().map(|j| j.mean_power).sum();
    assert!((c.total.mean_power - sum).abs() < 1e-12);
    let max = c
        .joints
        .iter()
        .map(|j| j.max_abs_torque)
        .fold(0.0, f64::max);
    assert_eq!(c.total.max_abs_torque, max);
    for j in &c.joints {
        assert!(j.max_abs_torque >= j.mean_abs_torque);
        // trapezoid over 52 samples ≈ mean × T for smooth integrands
        assert!((j.energy - j.mean_power * 0.6).abs() <= 0.05 * j.energy.max(1e-9));
    }
    // the PUMA's effort limits are 100 N·m: a fast move of the shoulder exceeds them
    let fast = Trajectory::new(&m, &q0, &q1, 0.25).unwrap();
    let c = segment_cost(&m, &mut m.data(), &fast, 50).unwrap();
    assert!(!c.effort_violations.is_empty());
    for v in &c.effort_violations {
        assert_eq!(v.limit, 100.0);
        assert!(v.peak > 100.0 && v.samples > 0);
        assert!(v.time > 0.0 && v.time < 0.25);
        assert_eq!(c.joints[v.joint].max_abs_torque, v.peak);
        assert_eq!(v.name, m.joints()[v.joint].name);
    }
    // the slow move stays within them
    let slow = Trajectory::new(&m, &q0, &q1, 3.0).unwrap();
    let c = segment_cost(&m, &mut m.data(), &slow, 50).unwrap();
    assert!(c.effort_violations.is_empty(), "{:?}", c.effort_violations);
}

#[test]
fn bad_plan_input_is_rejected() {
    let m = puma();
    let ok = vec![vec![vec![0.0; 6]], vec![vec![0.1; 6]]];
    let opts = |samples, duration| PlanOptions { samples, duration };
    let run = |points: &[Vec<Vec<f64>>], o: &PlanOptions| {
        evaluate_task(&m, points, None, o, always).map(|_| ())
    };
    let fixed = DurationPolicy::Fixed(1.0);
    assert_eq!(run(&[], &opts(5, fixed)), Err(Error::NoPoints));
    assert_eq!(
        run(&[vec![vec![0.0; 6]], vec![]], &opts(5, fixed)),
        Err(Error::EmptyPoint { point: 1 })
    );
    assert_eq!(run(&ok, &opts(0, fixed)), Err(Error::BadSamples(0)));
    assert!(matches!(
        run(&ok, &opts(5, DurationPolicy::Fixed(-1.0))),
        Err(Error::BadDuration(_))
    ));
    assert!(matches!(
        run(&[vec![vec![0.0; 5]]], &opts(5, fixed)),
        Err(Error::DofMismatch { got: 5, .. })
    ));
    // every segment blocked
    let never = |_: &[f64]| -> Result<bool, Infallible> { Ok(false) };
    let table = evaluate_task(&m, &ok, None, &opts(5, fixed), never).unwrap();
    assert_eq!(
        optimal_path(&table, CostKind::Power, Goal::Minimize),
        Err(Error::NoFeasiblePath)
    );
    let failing = |_: &[f64]| -> Result<bool, String> { Err("mesh gone".into()) };
    let e = evaluate_task(&m, &ok, None, &opts(5, fixed), failing).unwrap_err();
    assert_eq!(e, Error::Feasibility("mesh gone".into()));
}

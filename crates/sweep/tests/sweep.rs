//! End-to-end behaviour of the library: ground truth, thread/shard/resume invariance, the
//! IK cache, refusals.

use std::path::{Path, PathBuf};

use modik_catalog::{Catalog, Inventory, Rules};
use modik_kinematics::Chain;
use modik_sweep::nalgebra::{Isometry3, Translation3, UnitQuaternion};
use modik_sweep::{
    CandidateSource, CollisionSettings, Error, RobotSource, Shard, Sweep, SweepOptions, Target,
    Task, TaskPoint, merge, read_kcs, read_points,
};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Poses of FK at seeded joint vectors of `chain` (reachable by construction).
fn fk_task<const N: usize>(chain: &Chain, qs: &[[f64; N]]) -> Task {
    Task::new(
        qs.iter()
            .map(|q| TaskPoint {
                target: Target::Pose(chain.fk(q).unwrap()),
                locks: vec![],
            })
            .collect(),
    )
}

fn puma() -> RobotSource {
    RobotSource::from_file(&repo().join("assemblies/puma_like.ron")).unwrap()
}

const QS: [[f64; 6]; 4] = [
    [0.3, -0.5, 0.8, 0.2, 0.6, -0.4],
    [-1.2, 0.4, -0.9, 1.1, -0.7, 2.0],
    [2.2, -1.0, 0.3, -0.6, 1.3, 0.1],
    [-0.4, 0.9, 1.4, 2.5, -1.1, -2.2],
];

#[test]
fn puma_like_assembly_gets_the_ground_truth_count_on_every_point() {
    let robot = puma();
    let task = fk_task(&robot.chain, &QS);
    let (report, points) = sweep_of(robot, task);
    assert_eq!(points.len(), QS.len());
    for p in &points {
        assert!(p.reach_ok);
        assert_eq!(
            p.solutions, 8,
            "point {}: a PUMA-like arm has 8 IK solutions",
            p.point
        );
        assert!(p.collision_free <= p.solutions);
        assert!(!p.continuum);
    }
    assert_eq!(report.manifest.counts.ik_solved, QS.len() as u64);
    assert_eq!(report.manifest.cache.fk_rejected, 0);
}

/// Two `rot` modules stacked on the base turn about one line: the chain's Jacobian is
/// rank-deficient everywhere (the solver answers with samples of the continuum).
#[test]
fn a_kc_with_coaxial_joints_reaches_its_own_fk_poses() {
    let catalog = Catalog::from_file(repo().join("modules/wmrr.ron")).unwrap();
    let inventory = Inventory::from_file(repo().join("modules/wmrr_inventory.ron")).unwrap();
    let rules = Rules {
        max_dof: Some(6),
        ..Rules::default()
    };
    let first = modik_catalog::Enumeration::new(&catalog, &inventory, rules.clone())
        .unwrap()
        .next()
        .unwrap();
    assert_eq!(
        first.module_names(&catalog)[..3],
        ["base", "rot", "rot"],
        "the stream starts with the coaxial pair"
    );
    let urdf = first.assemble(&catalog, "a1").to_urdf_model();
    let chain = Chain::from_urdf(&urdf, None, None).unwrap();
    let source = CandidateSource::Catalog {
        catalog,
        catalog_dir: repo().join("modules"),
        inventory,
        rules,
        limit: Some(1),
    };
    let sweep = Sweep::new(fk_task(&chain, &QS), source, SweepOptions::default()).unwrap();
    let out = tempfile::tempdir().unwrap();
    let report = sweep.run(out.path(), false, &()).unwrap();
    for p in read_points(&out.path().join("points.parquet")).unwrap() {
        assert!(p.reach_ok, "point {}", p.point);
        assert!(p.continuum, "point {}", p.point);
        assert!(p.solutions >= 1, "point {}: no solution", p.point);
    }
    // every sample of the continuum is a solution of the KC's own chain
    assert_eq!(report.manifest.cache.fk_rejected, 0);
}

fn wmrr(limit: u64, max_dof: usize) -> CandidateSource {
    let catalog = Catalog::from_file(repo().join("modules/wmrr.ron")).unwrap();
    let inventory =
        Inventory::from_file(repo().join("crates/sweep/data/arm3_inventory.ron")).unwrap();
    CandidateSource::Catalog {
        catalog,
        catalog_dir: repo().join("modules"),
        inventory,
        rules: Rules {
            max_dof: Some(max_dof),
            ..Rules::default()
        },
        limit: Some(limit),
    }
}

/// A small task of the kind the catalog's 3-DOF arms reach: positions only.
fn position_task() -> Task {
    let pts = [
        [0.25, 0.1, 0.45],
        [0.1, -0.3, 0.35],
        [0.6, 0.0, 0.2],
        [3.0, 0.0, 0.0],
    ];
    Task::new(
        pts.iter()
            .map(|p| TaskPoint {
                target: Target::Position((*p).into()),
                locks: vec![],
            })
            .collect(),
    )
}

fn options(chunk: u64) -> SweepOptions {
    SweepOptions {
        chunk_size: chunk,
        deterministic_timings: true,
        collision: CollisionSettings {
            acm_samples: 500,
            ..CollisionSettings::default()
        },
        ..SweepOptions::default()
    }
}

fn bytes(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

fn run_in_pool(threads: usize, sweep: &Sweep, out: &Path) {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| sweep.run(out, false, &()).unwrap());
}

#[test]
fn tables_do_not_depend_on_threads_shards_or_resume_and_merge_checks_its_shards() {
    let sweep = Sweep::new(position_task(), wmrr(60, 3), options(7)).unwrap();
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    run_in_pool(1, &sweep, one.path());
    run_in_pool(2, &sweep, two.path());
    for f in ["points.parquet", "kcs.parquet", "top.csv"] {
        assert_eq!(
            bytes(one.path(), f),
            bytes(two.path(), f),
            "{f} differs between 1 and 2 threads"
        );
    }
    let kcs = read_kcs(&one.path().join("kcs.parquet"), true).unwrap();
    assert_eq!(kcs.len(), 60);
    let mut ranks: Vec<u64> = kcs.iter().map(|k| k.rank).collect();
    ranks.sort_unstable();
    assert_eq!(ranks, (1..=60).collect::<Vec<_>>());
    let points = read_points(&one.path().join("points.parquet")).unwrap();
    assert!(
        points.iter().any(|p| p.collision_free > 0),
        "the task is reachable by some KC"
    );
    assert!(
        points.iter().filter(|p| p.point == 3).all(|p| !p.reach_ok),
        "3 m is beyond every KC"
    );

    // three shards, then the merge: the same bytes
    let shards: Vec<tempfile::TempDir> = (0..3).map(|_| tempfile::tempdir().unwrap()).collect();
    for (i, d) in shards.iter().enumerate() {
        let mut o = options(7);
        o.shard = Shard {
            index: i as u64,
            count: 3,
        };
        let s = Sweep::new(position_task(), wmrr(60, 3), o).unwrap();
        let r = s.run(d.path(), false, &()).unwrap();
        assert!(!r.manifest.tables);
        assert!(!d.path().join("points.parquet").exists());
    }
    let dirs: Vec<PathBuf> = shards.iter().map(|d| d.path().to_path_buf()).collect();
    let merged = tempfile::tempdir().unwrap();
    let m = merge(&merged.path().join("all"), &dirs).unwrap();
    assert_eq!(m.manifest.counts.kcs, 60);
    for f in ["points.parquet", "kcs.parquet", "top.csv"] {
        assert_eq!(
            bytes(one.path(), f),
            bytes(&merged.path().join("all"), f),
            "{f}: merge differs"
        );
    }
    // a missing shard, a shard given twice, a shard of another sweep
    let e = merge(&merged.path().join("x"), &dirs[..2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing shard 2"), "{e}");
    let twice = [dirs[0].clone(), dirs[1].clone(), dirs[1].clone()];
    let e = merge(&merged.path().join("y"), &twice)
        .unwrap_err()
        .to_string();
    assert!(e.contains("shard 1 is given twice"), "{e}");
    let other = tempfile::tempdir().unwrap();
    let mut o = options(7);
    o.seed = 2;
    o.shard = Shard { index: 2, count: 3 };
    Sweep::new(position_task(), wmrr(60, 3), o)
        .unwrap()
        .run(other.path(), false, &())
        .unwrap();
    let mixed = [dirs[0].clone(), dirs[1].clone(), other.path().to_path_buf()];
    let e = merge(&merged.path().join("z"), &mixed)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("different sweeps") && e.contains("seed: was 1, now 2"),
        "{e}"
    );

    // resume: drop some finished chunks (as if killed), resume, same bytes
    let parts = one.path().join("parts");
    for name in [
        "kcs-00000003.parquet",
        "points-00000005.parquet",
        "kcs-00000008.parquet",
    ] {
        std::fs::remove_file(parts.join(name)).unwrap();
    }
    std::fs::write(
        parts.join(".points-00000005.parquet.abc.tmp"),
        b"half a file",
    )
    .unwrap();
    let r = sweep.run(one.path(), true, &()).unwrap();
    assert_eq!(
        r.evaluated,
        7 + 7 + 4,
        "chunks 3, 5 and 8 (the last, 4 KCs) run again"
    );
    for f in ["points.parquet", "kcs.parquet", "top.csv"] {
        assert_eq!(
            bytes(one.path(), f),
            bytes(two.path(), f),
            "{f} differs after resume"
        );
    }
    assert!(!parts.join(".points-00000005.parquet.abc.tmp").exists());

    // resuming with other options is refused, naming them; without --resume too
    let mut o = options(7);
    o.seed = 9;
    o.chunk_size = 8;
    let e = Sweep::new(position_task(), wmrr(60, 3), o)
        .unwrap()
        .run(one.path(), true, &())
        .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::DifferentSweep { .. }));
    assert!(
        msg.contains("seed: was 1, now 9") && msg.contains("chunk size: was 7, now 8"),
        "{msg}"
    );
    let e = sweep.run(one.path(), false, &()).unwrap_err().to_string();
    assert!(e.contains("not empty") && e.contains("--resume"), "{e}");
}

#[test]
fn the_cache_changes_nothing_but_the_work() {
    // a stream with many kinematically equal KCs (rot modules are round, links swap)
    let small = SweepOptions {
        cache_entries: 1,
        ..options(16)
    };
    let big = options(16);
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let ra = Sweep::new(position_task(), wmrr(48, 2), small)
        .unwrap()
        .run(a.path(), false, &())
        .unwrap();
    let rb = Sweep::new(position_task(), wmrr(48, 2), big)
        .unwrap()
        .run(b.path(), false, &())
        .unwrap();
    assert!(
        rb.manifest.cache.hit_rate > 0.2,
        "hit rate {}",
        rb.manifest.cache.hit_rate
    );
    assert!(rb.manifest.cache.misses < ra.manifest.cache.misses);
    assert_eq!(
        bytes(a.path(), "points.parquet"),
        bytes(b.path(), "points.parquet")
    );
    assert_eq!(rb.manifest.cache.fk_rejected, 0);
}

#[test]
fn bad_inputs_are_refused_before_the_sweep() {
    let e = Sweep::new(
        Task::new(vec![]),
        CandidateSource::Robots(vec![puma()]),
        SweepOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no points"), "{e}");
    let e = Sweep::new(
        position_task(),
        CandidateSource::Robots(vec![]),
        SweepOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("candidate set is empty"), "{e}");
    let o = SweepOptions {
        shard: Shard { index: 4, count: 4 },
        ..SweepOptions::default()
    };
    let e = Sweep::new(position_task(), CandidateSource::Robots(vec![puma()]), o)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("shard index 4 is not below the shard count 4"),
        "{e}"
    );
    let e = RobotSource::from_file(Path::new("/nonexistent/robot.urdf"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/robot.urdf"), "{e}");
    // resuming into a folder that is no sweep's
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    let far = Task::new(vec![TaskPoint {
        target: Target::Pose(Isometry3::from_parts(
            Translation3::new(9.0, 0.0, 0.0),
            UnitQuaternion::identity(),
        )),
        locks: vec![],
    }]);
    let s = Sweep::new(
        far,
        CandidateSource::Robots(vec![puma()]),
        SweepOptions::default(),
    )
    .unwrap();
    let e = s.run(dir.path(), true, &()).unwrap_err().to_string();
    assert!(e.contains("not a sweep folder"), "{e}");
}

/// `torque_ok` of each point, independently: every IK solution of the robot (complete for
/// a PUMA-like arm whatever the seed), collision-checked with the sweep's settings, then
/// the gravity torque against the URDF effort limits.
fn torque_ok_by_hand(robot: &RobotSource, task: &Task, gravity: [f64; 3]) -> Vec<u32> {
    let collision = modik_collision::CollisionOptions {
        acm_samples: 500,
        urdf_dir: robot.path.parent().unwrap().to_path_buf(),
        ..modik_collision::CollisionOptions::default()
    };
    let checker = modik_collision::CollisionChecker::new(&robot.urdf, &robot.chain, &collision)
        .expect("checker");
    let model = modik_dynamics::Dynamics::from_urdf(
        &robot.urdf,
        &robot.chain,
        &modik_dynamics::ModelOptions {
            gravity,
            ..modik_dynamics::ModelOptions::default()
        },
    )
    .unwrap();
    let mut data = model.data();
    let mut tau = vec![0.0; 6];
    task.points
        .iter()
        .map(|p| {
            let Target::Pose(t) = p.target else {
                unreachable!()
            };
            let problem = modik_solver::Problem::new(&robot.chain, t).unwrap();
            let set =
                modik_solver::solve(&problem, &modik_solver::SolveOptions::default()).unwrap();
            assert_eq!(set.solutions.len(), 8);
            set.solutions
                .iter()
                .filter(|s| checker.is_collision_free(&s.q).unwrap())
                .filter(|s| {
                    modik_dynamics::gravity_torques(&model, &mut data, &s.q, &mut tau).unwrap();
                    model
                        .joints()
                        .iter()
                        .zip(&tau)
                        .all(|(j, t)| j.effort <= 0.0 || t.abs() <= j.effort)
                })
                .count() as u32
        })
        .collect()
}

#[test]
fn static_torque_counts_the_solutions_within_the_effort_limits() {
    let robot = puma();
    let task = fk_task(&robot.chain, &QS);
    let run = |static_torque: Option<modik_sweep::StaticTorque>| {
        let sweep = Sweep::new(
            task.clone(),
            CandidateSource::Robots(vec![puma()]),
            SweepOptions {
                static_torque,
                ..options(4)
            },
        )
        .unwrap();
        let out = tempfile::tempdir().unwrap();
        let report = sweep.run(out.path(), false, &()).unwrap();
        let points = read_points(&out.path().join("points.parquet")).unwrap();
        let kcs = read_kcs(&out.path().join("kcs.parquet"), true).unwrap();
        (report.manifest.counts, points, kcs)
    };
    // without the stage the columns are null
    let (counts, points, kcs) = run(None);
    assert!(points.iter().all(|p| p.torque_ok.is_none()));
    assert_eq!(kcs[0].min_torque_ok, None);
    assert_eq!(counts.torque_ok, None);
    // weightless: every collision-free solution holds
    let (_, points, _) = run(Some(modik_sweep::StaticTorque {
        gravity: [0.0; 3],
        ..Default::default()
    }));
    assert!(points.iter().all(|p| p.torque_ok == Some(p.collision_free)));
    // on Earth the arm holds its collision-free solutions, on a planet of 1.5 g it cannot;
    // both as counted independently
    let mut within = Vec::new();
    for g in [9.81, 14.7] {
        let gravity = [0.0, 0.0, -g];
        let (counts, points, kcs) = run(Some(modik_sweep::StaticTorque {
            gravity,
            ..Default::default()
        }));
        let expected = torque_ok_by_hand(&robot, &task, gravity);
        let got: Vec<u32> = points.iter().map(|p| p.torque_ok.unwrap()).collect();
        assert_eq!(got, expected, "gravity {g}");
        assert!(points.iter().all(|p| p.torque_ok <= Some(p.collision_free)));
        assert_eq!(kcs[0].min_torque_ok, got.iter().copied().min());
        assert_eq!(
            counts.torque_ok,
            Some(got.iter().filter(|&&n| n > 0).count() as u64)
        );
        within.push(got.iter().sum::<u32>());
    }
    let free: u32 = points.iter().map(|p| p.collision_free).sum();
    assert!(free > 0);
    assert_eq!(within, [free, 0], "all hold on Earth, none at 1.5 g");
}

#[test]
fn the_checking_only_matrix_checks_the_same_pairs_as_the_full_one() {
    // the sweep's checker searches the Always pairs alone; its checks must be the full
    // matrix's: the same pairs, the same answers, for any margin
    let (mut free, mut total) = (0, 0);
    for name in ["puma_like", "canadarm2_like", "spatial4"] {
        let robot = RobotSource::from_file(&repo().join(format!("assemblies/{name}.ron"))).unwrap();
        for margin in [0.0, 0.02] {
            let options = modik_collision::CollisionOptions {
                acm_samples: 2000,
                safety_margin: margin,
                disable_never_colliding: false,
                urdf_dir: repo().join("assemblies"),
                ..modik_collision::CollisionOptions::default()
            };
            let full = modik_collision::CollisionChecker::new(&robot.urdf, &robot.chain, &options)
                .unwrap();
            let fast = modik_collision::CollisionChecker::new_for_checking(
                &robot.urdf,
                &robot.chain,
                &options,
            )
            .unwrap();
            assert_eq!(
                full.checked_pairs(),
                fast.checked_pairs(),
                "{name} {margin}"
            );
            assert!(!full.checked_pairs().is_empty());
            let always = |c: &modik_collision::CollisionChecker| {
                c.allowed()
                    .pairs
                    .iter()
                    .filter(|p| p.reason == modik_collision::Reason::Always)
                    .map(|p| (p.a.clone(), p.b.clone()))
                    .collect::<Vec<_>>()
            };
            assert_eq!(always(&full), always(&fast), "{name} {margin}");
            let dof = robot.chain.dof();
            for i in 0..200 {
                let q: Vec<f64> = (0..dof)
                    .map(|j| ((i * 7 + j * 13) as f64 * 0.37).sin() * 1.5)
                    .collect();
                let a = full.is_collision_free(&q).unwrap();
                assert_eq!(a, fast.is_collision_free(&q).unwrap(), "{name} {q:?}");
                free += usize::from(a);
                total += 1;
            }
        }
    }
    assert!(
        0 < free && free < total,
        "both kinds of answer ({free} of {total})"
    );
}

/// A default sweep of `robot` over `task`: its report and points table.
fn sweep_of(
    robot: RobotSource,
    task: Task,
) -> (modik_sweep::RunReport, Vec<modik_sweep::PointRow>) {
    let sweep = Sweep::new(
        task,
        CandidateSource::Robots(vec![robot]),
        SweepOptions::default(),
    )
    .unwrap();
    let out = tempfile::tempdir().unwrap();
    let report = sweep.run(out.path(), false, &()).unwrap();
    (
        report,
        read_points(&out.path().join("points.parquet")).unwrap(),
    )
}

/// A 7-DOF arm's points are answered as self-motion families: each point's row counts them
/// (as `modik solve` traces them) and the joint-space length of their collision-free parts,
/// which is at most their whole length; a 6-DOF KC's rows have neither.
#[test]
fn a_redundant_kc_counts_families_and_collision_free_self_motion_length() {
    let robot = RobotSource::from_file(&repo().join("tests/data/robots/iiwa14.urdf")).unwrap();
    let chain = robot.chain.clone();
    let qs = [
        [0.4, 0.6, -0.3, -1.2, 0.5, 0.9, 0.2],
        [-1.0, -0.4, 0.8, 1.5, -0.6, -0.7, 1.1],
    ];
    let (_, points) = sweep_of(robot, fk_task(&chain, &qs));
    assert_eq!(points.len(), qs.len());
    for (p, q) in points.iter().zip(&qs) {
        let problem = modik_solver::Problem::new(&chain, chain.fk(q).unwrap()).unwrap();
        let set = modik_solver::solve(&problem, &modik_solver::SolveOptions::default()).unwrap();
        assert!(!set.families.is_empty());
        assert_eq!(
            p.families,
            Some(set.families.len() as u32),
            "point {}",
            p.point
        );
        let total: f64 = set.families.iter().map(|f| f.length).sum();
        let free = p.free_length.expect("a length with families");
        assert!(free > 0.0 && free <= total + 1e-9, "{free} of {total}");
        assert!(p.continuum && p.collision_free <= p.solutions);
    }
    let robot = puma();
    let task = fk_task(&robot.chain, &QS[..1]);
    let (_, puma_points) = sweep_of(robot, task);
    assert_eq!(puma_points[0].families, None);
    assert_eq!(puma_points[0].free_length, None);
}

/// Axis targets (the roll about the tool axis free) make a 6-joint KC one-degree redundant:
/// its points count families as `solve` traces them, each sample meets the axis, and the
/// task frame's base pose turns the axis with the position.
#[test]
fn axis_targets_count_families_of_a_six_joint_kc() {
    let robot = puma();
    let chain = robot.chain.clone();
    let tool = modik_sweep::nalgebra::Vector3::new(0.0, 0.6, 0.8);
    let targets: Vec<Target> = QS[..2]
        .iter()
        .map(|q| {
            let t = chain.fk(q).unwrap();
            Target::Axis {
                position: t.translation.vector,
                axis: t.rotation * tool,
                tool,
            }
        })
        .collect();
    let task = Task::new(
        targets
            .iter()
            .map(|t| TaskPoint {
                target: t.clone(),
                locks: vec![],
            })
            .collect(),
    );
    let (_, points) = sweep_of(robot, task);
    for (p, t) in points.iter().zip(&targets) {
        let set = modik_solver::solve(
            &t.problem(&chain).unwrap(),
            &modik_solver::SolveOptions::default(),
        )
        .unwrap();
        assert!(p.reach_ok && p.continuum);
        assert_eq!(
            p.families,
            Some(set.families.len() as u32),
            "point {}",
            p.point
        );
        assert_eq!(p.solutions as usize, set.solutions.len());
        for s in &set.solutions {
            let e = t.error(&chain.fk(&s.q).unwrap());
            assert!(e.position <= 1e-9 && e.orientation <= 1e-9);
        }
    }
}

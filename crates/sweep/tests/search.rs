//! The exact top-K search against the exhaustive sweep: same rows, same order, same ranks,
//! for several inventories, `--limit` prefixes, tasks (reachable, partly, not at all),
//! rankings, K, obstacles and the static-torque stage.

use std::path::{Path, PathBuf};

use modik_catalog::{Catalog, Enumeration, Inventory, Rules};
use modik_collision::Obstacles;
use modik_kinematics::Chain;
use modik_sweep::{
    CandidateSource, CollisionSettings, KcRow, PointRow, Ranking, StaticTorque, Sweep,
    SweepOptions, Target, Task, TaskPoint, read_kcs, read_points,
};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn catalog() -> Catalog {
    Catalog::from_file(repo().join("modules/wmrr.ron")).unwrap()
}

fn source(inventory: Inventory, max_dof: usize, limit: Option<u64>) -> CandidateSource {
    CandidateSource::Catalog {
        catalog: catalog(),
        catalog_dir: repo().join("modules"),
        inventory,
        rules: Rules {
            max_dof: Some(max_dof),
            ..Rules::default()
        },
        limit,
    }
}

fn inventory(text: &str) -> Inventory {
    Inventory::from_ron_str(text, "inline").unwrap()
}

/// Poses of FK of the `nth` KC of a stream at seeded joint vectors (reachable by it), and
/// as many positions 5 m away (reachable by none).
fn task_of(source: &CandidateSource, nth: usize, reachable: usize, far: usize) -> Task {
    let CandidateSource::Catalog {
        catalog,
        inventory,
        rules,
        ..
    } = source
    else {
        unreachable!()
    };
    let c = Enumeration::new(catalog, inventory, rules.clone())
        .unwrap()
        .nth(nth)
        .unwrap();
    let urdf = c.assemble(catalog, "fk").to_urdf_model();
    let chain = Chain::from_urdf(&urdf, None, None).unwrap();
    let mut points: Vec<TaskPoint> = (0..reachable)
        .map(|s| {
            let q: Vec<f64> = (0..chain.dof())
                .map(|j| (((s * 7 + j * 3) as f64) * 0.618).fract() * 2.0 - 1.0)
                .collect();
            TaskPoint {
                target: Target::Pose(chain.fk(&q).unwrap()),
                locks: vec![],
            }
        })
        .collect();
    points.extend((0..far).map(|s| TaskPoint {
        target: Target::Position([5.0, s as f64 * 0.1, 0.3].into()),
        locks: vec![],
    }));
    Task::new(points)
}

fn positions(points: &[[f64; 3]]) -> Task {
    Task::new(
        points
            .iter()
            .map(|p| TaskPoint {
                target: Target::Position((*p).into()),
                locks: vec![],
            })
            .collect(),
    )
}

fn options(ranking: Ranking, torque: bool) -> SweepOptions {
    SweepOptions {
        chunk_size: 64,
        deterministic_timings: true,
        collision: CollisionSettings {
            acm_samples: 300,
            ..CollisionSettings::default()
        },
        ranking,
        top: 5,
        static_torque: torque.then(StaticTorque::default),
        ..SweepOptions::default()
    }
}

/// The exhaustive sweep's tables, ranked.
fn exhaustive(sweep: &Sweep) -> (Vec<KcRow>, Vec<PointRow>) {
    let out = tempfile::tempdir().unwrap();
    sweep.run(out.path(), false, &()).unwrap();
    let mut kcs = read_kcs(&out.path().join("kcs.parquet"), true).unwrap();
    kcs.sort_by_key(|k| k.rank);
    (
        kcs,
        read_points(&out.path().join("points.parquet")).unwrap(),
    )
}

/// Runs the search for each K, without a sample evaluated first and with samples of a few
/// and of a third of the KCs (whose best K then sit later in the stream than KCs the walk
/// meets, ties included), and compares it with the exhaustive tables; returns the fewest
/// KCs the search evaluated (over the K, without a sample).
fn same_as_exhaustive(task: Task, source: CandidateSource, o: SweepOptions, ks: &[usize]) -> u64 {
    let (all, points) = exhaustive(&Sweep::new(task.clone(), source.clone(), o.clone()).unwrap());
    let mut evaluated = u64::MAX;
    for sample in [0, 7, all.len() as u64 / 3] {
        let o = SweepOptions {
            search_sample: Some(sample),
            ..o.clone()
        };
        let sampled = Sweep::new(task.clone(), source.clone(), o).unwrap();
        let e = search_as_exhaustive(&sampled, &all, &points, ks);
        if sample == 0 {
            evaluated = e;
        }
    }
    evaluated
}

/// [`same_as_exhaustive`] for one sample size.
fn search_as_exhaustive(sweep: &Sweep, all: &[KcRow], points: &[PointRow], ks: &[usize]) -> u64 {
    let o = sweep.options();
    let what = format!("ranking {}, sample {:?}", o.ranking, o.search_sample);
    let mut evaluated = u64::MAX;
    for &k in ks {
        let out = tempfile::tempdir().unwrap();
        let report = sweep.search(out.path(), k, &()).unwrap();
        let found = read_kcs(&out.path().join("kcs.parquet"), true).unwrap();
        let expected: Vec<KcRow> = all.iter().take(k).cloned().collect();
        assert_eq!(found, expected, "{what}, K {k}");
        assert_eq!(report.top, expected, "{what}, K {k}");
        let found_points = read_points(&out.path().join("points.parquet")).unwrap();
        let expected_points: Vec<PointRow> = expected
            .iter()
            .flat_map(|k| points.iter().filter(|p| p.kc == k.kc).cloned())
            .collect();
        assert_eq!(found_points, expected_points, "{what}, K {k}");
        let top_csv = std::fs::read_to_string(out.path().join("top.csv")).unwrap();
        assert_eq!(top_csv.lines().count(), 1 + k.min(5).min(all.len()));
        let s = report.manifest.search.clone().unwrap();
        assert_eq!(report.manifest.candidates, all.len() as u64);
        assert_eq!(
            s.prefix_pruned_kcs + s.kc_pruned + s.stopped_early + s.evaluated,
            all.len() as u64,
            "{what}, K {k}: every KC is pruned, stopped or evaluated once"
        );
        assert_eq!(report.manifest.counts.kcs, s.evaluated);
        assert_eq!(s.sampled, o.search_sample.unwrap().min(all.len() as u64));
        evaluated = evaluated.min(s.evaluated);
    }
    evaluated
}

#[test]
fn search_equals_the_exhaustive_top_k_on_a_reachable_task() {
    let inv = inventory(r#"{"base": 1, "rot": 1, "pivot": 2, "link_200": 1, "tool": 1}"#);
    let src = source(inv.clone(), 6, None);
    let total = Enumeration::new(&catalog(), &inv, Rules::default())
        .unwrap()
        .count() as u64;
    // FK poses of a 3-DOF KC: only the kinematically equal ones reach them all
    let task = task_of(&src, 40, 3, 0);
    let mut pruned_somewhere = false;
    for ranking in [
        Ranking::default(),
        "mass".parse().unwrap(),
        "dof,reached,modules".parse().unwrap(),
        "total-free,modules,mass".parse().unwrap(),
    ] {
        let evaluated = same_as_exhaustive(
            task.clone(),
            source(inv.clone(), 6, None),
            options(ranking, false),
            &[1, 10, 1000],
        );
        pruned_somewhere |= evaluated < total;
    }
    assert!(pruned_somewhere, "the bounds never pruned: a weak test");
}

#[test]
fn search_equals_the_exhaustive_top_k_on_partly_and_unreachable_tasks() {
    let inv = Inventory::from_file(repo().join("crates/sweep/data/arm3_inventory.ron")).unwrap();
    // positions of the README's example (the last one out of every KC's reach)
    let partly = positions(&[
        [0.25, 0.1, 0.45],
        [0.1, -0.3, 0.35],
        [0.6, 0.0, 0.2],
        [3.0, 0.0, 0.0],
    ]);
    let none = positions(&[[4.0, 0.0, 0.0], [0.0, -3.5, 1.0]]);
    // a --limit prefix of the stream keeps the run short
    let limit = 2000;
    let mut pruned_somewhere = false;
    for task in [partly, none] {
        for ranking in [Ranking::default(), "modules,mass".parse().unwrap()] {
            let evaluated = same_as_exhaustive(
                task.clone(),
                source(inv.clone(), 3, Some(limit)),
                options(ranking, false),
                &[1, 10, 1000],
            );
            pruned_somewhere |= evaluated < limit;
        }
    }
    assert!(pruned_somewhere, "the bounds never pruned: a weak test");
}

#[test]
fn search_equals_the_exhaustive_top_k_on_limit_prefixes_with_obstacles_and_torque() {
    let shipped = Inventory::from_file(repo().join("modules/wmrr_inventory.ron")).unwrap();
    for limit in [300, 1000] {
        let src = source(shipped.clone(), 6, Some(limit));
        let mut task = task_of(&src, 150, 2, 1);
        // a box in the workspace: some solutions collide with it
        task.obstacles = Obstacles::from_ron_str(
            r#"(obstacles: [(name: "crate", shape: Box(size: (0.3, 0.3, 0.3)), xyz: (0.35, 0.0, 0.3))])"#,
        )
        .unwrap();
        for (ranking, torque) in [
            (Ranking::default(), false),
            (Ranking::with_static_torque(), true),
            ("min-free,mass".parse().unwrap(), false),
        ] {
            same_as_exhaustive(
                task.clone(),
                source(shipped.clone(), 6, Some(limit)),
                options(ranking, torque),
                &[1, 10, 1000],
            );
        }
    }
}

#[test]
fn search_output_does_not_depend_on_threads() {
    let shipped = Inventory::from_file(repo().join("modules/wmrr_inventory.ron")).unwrap();
    let src = source(shipped.clone(), 6, Some(600));
    let task = task_of(&src, 250, 3, 0);
    // with a sample evaluated first, in batches like the walk's
    let o = SweepOptions {
        search_sample: Some(60),
        ..options(Ranking::default(), false)
    };
    let sweep = Sweep::new(task, src, o).unwrap();
    let mut outs = Vec::new();
    for threads in [1, 2, 3] {
        let out = tempfile::tempdir().unwrap();
        let report = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| sweep.search(out.path(), 10, &()).unwrap());
        outs.push((
            std::fs::read(out.path().join("kcs.parquet")).unwrap(),
            std::fs::read(out.path().join("points.parquet")).unwrap(),
            report.manifest.search,
            out,
        ));
    }
    for o in &outs[1..] {
        assert_eq!(o.0, outs[0].0);
        assert_eq!(o.1, outs[0].1);
        assert_eq!(o.2, outs[0].2);
    }
}

"""IK: every solution of the ground-truth cases (recall 1.0), the same sets as the CLI's
JSON, batch = loop, and results independent of the thread count."""

import json

import numpy as np
import pytest

import modik
from conftest import CASE_NAMES, CASES, ROBOTS, recall, run_cli


@pytest.mark.parametrize("name", CASE_NAMES)
def test_every_ground_truth_solution_is_found(name, cases, robots):
    robot, case = robots[name], cases[name]
    for pose in case["poses"]:
        T = np.array(pose["T"])
        result = robot.ik(T)
        if not pose["reachable"]:
            assert len(result) == 0, f"pose {pose['index']} is unreachable"
            assert result.local_optima.shape[1] == robot.dof
            continue
        assert recall(result.q, pose["solutions"]) == 1.0, f"pose {pose['index']}: {result}"
        # every reported solution satisfies FK within the tolerances
        assert np.all(result.position_error <= 1e-6)
        assert np.all(result.orientation_error <= 1e-6)
        for q in result.q:
            np.testing.assert_allclose(robot.fk(q)[:3, 3], T[:3, 3], atol=2e-6)
            assert robot.within_limits(q)


def cli_results(robot_path, Ts, tmp_path, *extra):
    targets = tmp_path / "targets.json"
    targets.write_text(json.dumps({"poses": [{"matrix": T.tolist()} for T in Ts]}))
    p = run_cli("solve", robot_path, "--targets", targets, "--format", "json", *extra)
    return json.loads(p.stdout)


@pytest.mark.parametrize("name", ["puma560", "gen6r", "arm4"])
def test_sets_equal_the_cli_json(name, cases, robots, tmp_path):
    robot = robots[name]
    Ts = [np.array(p["T"]) for p in cases[name]["poses"][:12]]
    cli = cli_results(CASES / name / "robot.urdf", Ts, tmp_path)
    batch = robot.ik_batch(np.array(Ts))
    assert len(cli["poses"]) == len(batch) == len(Ts)
    for i, (c, r) in enumerate(zip(cli["poses"], batch)):
        q = np.array([s["q"] for s in c["solutions"]]).reshape(-1, robot.dof)
        np.testing.assert_allclose(r.q, q, rtol=0, atol=1e-12, err_msg=f"pose {i}")
        assert r.method == c["method"]
        assert r.continuum == c.get("continuum", False)
        np.testing.assert_allclose(r.sigma_min, [s["sigma_min"] for s in c["solutions"]], atol=1e-12)
        assert list(r.singular) == [s["singular"] for s in c["solutions"]]
        # a single solve with the pose's seed is the same solve
        one = robot.ik(Ts[i], seed=modik.pose_seed(1, i))
        np.testing.assert_array_equal(one.q, r.q)


def test_locked_joint_matches_the_cli(tmp_path):
    path = ROBOTS / "iiwa14.urdf"
    robot = modik.Robot(str(path))
    lock = {"iiwa_joint_3": 0.4}
    assert robot.family_with_lock(lock) is not None
    rng = np.random.default_rng(5)
    qs = rng.uniform(-2.0, 2.0, (6, 7))
    qs[:, 2] = 0.4
    Ts = robot.fk(qs)
    cli = cli_results(path, Ts, tmp_path, "--lock", "iiwa_joint_3=0.4")
    for i, (T, q0, c) in enumerate(zip(Ts, qs, cli["poses"])):
        r = robot.ik(T, lock=lock, seed=modik.pose_seed(1, i))
        assert r.method.startswith("analytic:")
        np.testing.assert_allclose(r.q, np.array([s["q"] for s in c["solutions"]]).reshape(-1, 7), atol=1e-12)
        assert np.all(np.abs(r.q[:, 2] - 0.4) < 1e-12)
        assert recall(r.q, [q0]) == 1.0


@pytest.mark.parametrize("name", ["ur5", "gen6r"])
def test_batch_equals_loop_and_any_thread_count(name, cases, robots):
    robot = robots[name]
    Ts = np.array([p["T"] for p in cases[name]["poses"]])
    loop = [robot.ik(T, seed=modik.pose_seed(7, i)) for i, T in enumerate(Ts)]
    for threads in [None, 1, 2, 3]:
        batch = robot.ik_batch(Ts, threads=threads, seed=7)
        assert len(batch) == len(loop)
        for a, b in zip(batch, loop):
            np.testing.assert_array_equal(a.q, b.q)
            np.testing.assert_array_equal(a.sigma_min, b.sigma_min)
            assert a.method == b.method and a.notes == b.notes


def test_numeric_modes_are_deterministic_per_seed(robots, cases):
    robot = robots["puma560"]
    T = np.array(cases["puma560"]["poses"][0]["T"])
    a = robot.ik(T, mode="multistart", seed=3)
    b = robot.ik(T, mode="multistart", seed=3)
    np.testing.assert_array_equal(a.q, b.q)
    assert a.method == "numeric"
    assert recall(a.q, cases["puma560"]["poses"][0]["solutions"]) > 0


def test_position_only_targets(robots):
    robot = robots["arm4"]
    q = np.array([0.3, -0.4, 0.5, 0.2])
    p = robot.fk(q)[:3, 3]
    result = robot.ik(p)
    assert len(result) >= 1
    # four joints and a position: one degree of redundancy, self-motion families
    assert result.continuum and len(result.families) >= 1
    for s in result:
        np.testing.assert_allclose(robot.fk(s.q)[:3, 3], p, atol=2e-6)
    batch = robot.ik_batch(p[None, :])
    np.testing.assert_array_equal(batch[0].q, result.q)


def test_axis_targets_give_self_motion_families(robots):
    robot = robots["puma560"]
    q0 = np.array([0.4, -0.6, 0.9, 0.7, -1.1, 0.3])
    tool = np.array([0.0, 0.6, 0.8])
    T = robot.fk(q0)
    p, axis = T[:3, 3], T[:3, :3] @ tool
    result = robot.ik(p, axis=axis, tool_axis=tool)
    assert result.continuum and result.method == "self-motion"
    assert len(result.families) >= 1
    assert result.family.shape == (len(result),) and result.family.min() == 0
    for i, f in enumerate(result.families):
        assert f["kind"] in ("loop", "arc", "point")
        assert f["arclength"].shape == (f["samples"],)
        assert np.all(result.family[f["first"]:f["first"] + f["samples"]] == i)
    for q in result.q:
        F = robot.fk(q)
        np.testing.assert_allclose(F[:3, 3], p, atol=1e-9)
        np.testing.assert_allclose(F[:3, :3] @ tool, axis, atol=1e-9)
    # one axis for a batch of positions, or one per position
    batch = robot.ik_batch(np.array([p, p]), axis=axis, tool_axis=tool)
    np.testing.assert_array_equal(batch[1].q, result.q)
    batch = robot.ik_batch(np.array([p, p]), axis=np.array([axis, axis]), tool_axis=tool)
    np.testing.assert_array_equal(batch[0].q, result.q)
    # a pose target has no family
    assert len(robot.ik(T).families) == 0 and np.all(robot.ik(T).family == -1)
    with pytest.raises(modik.InputError, match="no direction"):
        robot.ik(p, axis=[0, 0, 0])
    with pytest.raises(modik.InputError, match="not a 4×4 pose"):
        robot.ik(T, axis=axis)
    with pytest.raises(modik.InputError, match="needs an axis"):
        robot.ik(p, tool_axis=tool)


def test_families_keep_their_samples_when_colliding_ones_are_dropped():
    robot = modik.Robot(str(ROBOTS / "iiwa14.urdf"))
    q0 = np.array([0.3, 0.5, -0.4, -1.2, 0.6, 0.9, 0.2])
    everything = robot.ik(robot.fk(q0), collision=True)
    free = robot.ik(robot.fk(q0), collision_free_only=True)
    assert len(everything.families) >= 1
    assert len(free) == int(everything.collision_free.sum())
    assert sum(f["samples"] for f in free.families) == len(free)
    for i, f in enumerate(free.families):
        assert np.all(free.family[f["first"]:f["first"] + f["samples"]] == i)


def test_result_is_iterable_indexable_and_readable(robots, cases):
    robot = robots["puma560"]
    r = robot.ik(np.array(cases["puma560"]["poses"][0]["T"]))
    assert len(r) == 8 and r.q.shape == (8, 6)
    sols = list(r)
    assert len(sols) == 8
    np.testing.assert_array_equal(sols[-1].q, r[-1].q)
    np.testing.assert_array_equal(np.array([s.q for s in sols]), r.q)
    assert all(s.collision_free is None for s in sols)
    assert r.collision_free is None
    with pytest.raises(IndexError):
        r[8]
    assert "8 solutions" in repr(r) and "analytic:" in repr(r)
    assert "Solution(q=[" in repr(sols[0])
    assert r.stats["fk_evaluations"] >= 0 and r.seconds >= 0
    assert r.singular.dtype == np.bool_


def test_collision_checked_solutions(robots, cases):
    robot = robots["ur5"]
    T = np.array(cases["ur5"]["poses"][0]["T"])
    r = robot.ik(T, collision=True)
    assert r.collision_free is not None and r.collision_free.shape == (len(r),)
    for s, free in zip(r, r.collision_free):
        assert robot.collide(s.q).collision_free == free
        assert s.collision_free == free and (s.contact is None) == free
    only = robot.ik(T, collision_free_only=True)
    assert len(only) == int(r.collision_free.sum()) and only.dropped == len(r) - len(only)
    checker = robot.collision_checker(safety_margin=0.0)
    np.testing.assert_array_equal(robot.ik(T, collision=checker).collision_free, r.collision_free)

#!/usr/bin/env python3
"""modik's Python bindings beside EAIK, in one process, on the same poses.

Per call from a Python loop: modik ``Robot.ik`` and EAIK ``IK`` on the PUMA 560 and the UR5
(the ground-truth poses of tests/data/cases) and the KUKA iiwa14 with joint 3 locked at
0.4 rad (poses from FK of seeded random joint vectors); the general 6R (modik only: EAIK
knows no decomposition for it); the binding's own overhead (``fk`` of a 1-joint robot); and
``ik_batch`` of 10⁴ poses on 1 and 2 threads.

Times are the best of ``--rounds`` rounds (the machine is shared: the best round is the one
least disturbed), per call. Recall: ground-truth solutions found / all (cases: the case
files' complete sets; iiwa14: EAIK's closed-form set, and the generating joint vector).

    pip install ./python EAIK
    python python/bench/bench.py [--rounds 5] [--batch 10000]
"""

import argparse
import datetime
import os
import platform
import time
from pathlib import Path

import numpy as np

import modik

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "tests" / "data" / "cases"
IIWA = REPO / "tests" / "data" / "robots" / "iiwa14.urdf"
IIWA_LOCK = ("iiwa_joint_3", 2, 0.4)


def load_cases(name):
    import json

    with open(CASES / name / "cases.json") as f:
        return json.load(f)


def same(a, b, tol=1e-3):
    d = np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)
    return bool(np.all(d <= tol))


def recall(found_sets, truth_sets):
    matched = total = 0
    for found, truth in zip(found_sets, truth_sets):
        total += len(truth)
        matched += sum(any(same(f, t) for f in found) for t in truth)
    return matched / total if total else 1.0


def per_call(fn, items, rounds):
    """Best-of-rounds seconds per call of ``fn(item)`` over ``items``."""
    return per_call_solver(fn, items, rounds)[0]


def per_call_solver(fn, items, rounds):
    """Best-of-rounds seconds per call of ``fn(item)`` over ``items``, and, when ``fn``
    returns modik ``IkResult``s, the solver's own seconds per call in that round (its
    ``seconds``: the Rust solve alone, so the difference is the binding's share)."""
    best, solver = float("inf"), None
    for _ in range(rounds):
        inside = 0.0
        t = time.perf_counter()
        for x in items:
            r = fn(x)
            inside += getattr(r, "seconds", 0.0)
        dt = (time.perf_counter() - t) / len(items)
        if dt < best:
            best, solver = dt, inside / len(items)
    return best, solver


class Eaik:
    """EAIK's URDF robot, with the pose convention bridged: EAIK's end-effector frame sits
    at the last joint with the base's orientation at zero; modik's is the URDF tip link.
    Both ride on the last link, so T_urdf = T_eaik · X for one constant X."""

    def __init__(self, path, robot, fixed=()):
        from eaik.IK_URDF import UrdfRobot

        self.robot = UrdfRobot(str(path), list(fixed))
        rng = np.random.default_rng(0)
        q0, q1 = rng.uniform(-1, 1, (2, robot.dof))
        for i, v in fixed:
            q0[i] = q1[i] = v
        self.x = np.linalg.inv(self.robot.fwdKin(q0)) @ robot.fk(q0)
        check = self.robot.fwdKin(q1) @ self.x
        assert np.allclose(check, robot.fk(q1), atol=1e-9), "EAIK's FK is the URDF's"
        self.x_inv = np.linalg.inv(self.x)

    def target(self, T):
        return T @ self.x_inv

    def ik(self, T_eaik):
        return self.robot.IK(T_eaik)

    def solutions(self, sol):
        return [q for q, ls in zip(sol.Q, sol.is_LS) if not ls]


def row(name, modik_s, eaik_s, n_modik, n_eaik, rec_modik, rec_eaik, poses):
    def us(s):
        return "–" if s is None else f"{s * 1e6:.1f}"

    def r(x):
        return "–" if x is None else f"{x:.3f}"

    total, solver = modik_s
    return (
        f"| {name} | {poses} | {us(total)} | {us(solver)} | {us(eaik_s)} | {n_modik} | "
        f"{'–' if n_eaik is None else n_eaik} | {r(rec_modik)} | {r(rec_eaik)} |"
    )


def bench_case(name, rounds, have_eaik):
    case = load_cases(name)
    robot = modik.Robot(str(CASES / name / "robot.urdf"))
    poses = [p for p in case["poses"] if p["reachable"]]
    Ts = [np.array(p["T"]) for p in poses]
    truth = [p["solutions"] for p in poses]
    found = [robot.ik(T).q for T in Ts]
    t_modik = per_call_solver(robot.ik, Ts, rounds)
    n_modik = sum(len(f) for f in found)
    t_eaik = n_eaik = r_eaik = None
    if have_eaik and name != "gen6r":
        e = Eaik(CASES / name / "robot.urdf", robot)
        Te = [e.target(T) for T in Ts]
        sols = [e.solutions(e.ik(T)) for T in Te]
        t_eaik = per_call(e.ik, Te, rounds)
        n_eaik = sum(len(s) for s in sols)
        r_eaik = recall(sols, truth)
    return row(name, t_modik, t_eaik, n_modik, n_eaik, recall(found, truth), r_eaik, len(Ts))


def bench_iiwa(rounds, have_eaik):
    robot = modik.Robot(str(IIWA))
    joint, index, value = IIWA_LOCK
    rng = np.random.default_rng(1)
    qs = rng.uniform(0.9 * robot.lower, 0.9 * robot.upper, (30, robot.dof))
    qs[:, index] = value
    Ts = list(robot.fk(qs))
    lock = {joint: value}
    found = [robot.ik(T, lock=lock).q for T in Ts]
    t_modik = per_call_solver(lambda T: robot.ik(T, lock=lock), Ts, rounds)
    n_modik = sum(len(f) for f in found)
    generating = recall(found, [[q] for q in qs])
    t_eaik = n_eaik = r_modik = r_eaik = None
    if have_eaik:
        e = Eaik(IIWA, robot, [(index, value)])
        Te = [e.target(T) for T in Ts]
        sols = [e.solutions(e.ik(T)) for T in Te]
        t_eaik = per_call(e.ik, Te, rounds)
        n_eaik = sum(len(s) for s in sols)
        # EAIK's closed-form set as the reference: its solutions within the joint limits
        # (EAIK ignores limits) whose FK is the target
        truth = [
            [q for q in s if robot.within_limits(q) and np.allclose(robot.fk(q), T, atol=1e-6)]
            for s, T in zip(sols, Ts)
        ]
        r_modik = recall(found, truth)
        r_eaik = recall(sols, [[q] for q in qs])
    label = f"iiwa14, {joint} = {value}"
    line = row(label, t_modik, t_eaik, n_modik, n_eaik, r_modik, r_eaik, len(Ts))
    return line, generating


def bench_overhead(rounds):
    one = modik.Robot(
        """<robot name="one"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>"""
    )
    q = np.array([0.3])
    items = [q] * 100_000
    fk = per_call(one.fk, items, rounds)
    dof = per_call(lambda _: one.dof, items, rounds)
    empty = per_call(lambda _: None, items, rounds)
    return fk, dof, empty


def bench_batch(n, rounds):
    robot = modik.Robot(str(CASES / "ur5" / "robot.urdf"))
    rng = np.random.default_rng(2)
    Ts = robot.fk(rng.uniform(-3, 3, (n, robot.dof)))
    times, cores = {}, {}
    for threads in (1, 2):
        best = float("inf")
        out = None
        for _ in range(rounds):
            # the previous round's 10⁴ results are freed before the clock starts: their
            # destructors would otherwise run inside the timed call, on one core
            out = None
            c, t = time.process_time(), time.perf_counter()
            out = robot.ik_batch(Ts, threads=threads)
            wall = time.perf_counter() - t
            if wall < best:
                # CPU seconds of every thread per wall second: the cores the batch got
                best, cores[threads] = wall, (time.process_time() - c) / wall
        times[threads] = best
        assert len(out) == n
    return times, cores


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--batch", type=int, default=10_000)
    args = ap.parse_args()
    try:
        import eaik  # noqa: F401

        have_eaik = True
    except ImportError:
        have_eaik = False
        print("(EAIK is not installed: pip install EAIK; its columns stay empty)")

    print(
        f"# modik {modik.__version__} Python bindings, "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, "
        f"{platform.python_implementation()} {platform.python_version()}, "
        f"{os.cpu_count()} cores (load average {os.getloadavg()[0]:.1f}), "
        f"best of {args.rounds} rounds\n"
    )
    print("| robot | poses | modik µs/call | of it the Rust solve | EAIK µs/call | modik solutions "
          "| EAIK solutions | modik recall | EAIK recall |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in ["puma560", "ur5"]:
        print(bench_case(name, args.rounds, have_eaik))
    line, generating = bench_iiwa(args.rounds, have_eaik)
    print(line)
    print(bench_case("gen6r", args.rounds, False))
    print(f"\niiwa14: the generating joint vector is found for {generating:.3f} of the poses "
          "(modik recall above: against EAIK's solutions within the joint limits).")
    fk, dof, empty = bench_overhead(args.rounds)
    print(f"\nbinding overhead per call: fk of a 1-joint robot {fk * 1e6:.2f} µs "
          f"(a property read {dof * 1e6:.2f} µs, an empty Python lambda {empty * 1e6:.2f} µs)")
    times, cores = bench_batch(args.batch, max(1, args.rounds // 2))
    print(f"\nik_batch of {args.batch} UR5 poses: 1 thread {times[1]:.3f} s, 2 threads "
          f"{times[2]:.3f} s, speed-up {times[1] / times[2]:.2f}× "
          f"(cores used {cores[1]:.2f} and {cores[2]:.2f}; load average "
          f"{os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()

"""robograde benchmarks: `make bench`. Prints figures and ratios; asserts nothing.

Sections: engine (symbolic derivation, simplification, numeric evaluation), kernel (the
compiled kernel against the numpy recursion, and Pinocchio when installed),
grading throughput, start-up and the caches of `check` (startup), and per-student versions (variants: a varied class against the same
class without variants), and the reader (reader: tokenising and parsing against the previous
reader, and checking submissions whose entries are all distinct). Timings are wall-clock medians
on a shared machine (the reader's: CPU time of one process); read
them as orders of magnitude and ratios.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))

from robograde.engine import dynamics_ne, lagrange  # noqa: E402
from robograde.engine.chain import body_poses, chain  # noqa: E402
from robograde.engine.newton_euler import dynamics_program  # noqa: E402
from robograde.engine.numeric import compile_robot  # noqa: E402
from robograde.engine.simplify import tidy_matrix  # noqa: E402
from robograde.spec import ProblemSpec  # noqa: E402


def timed(fn, repeat: int = 1):
    """(median seconds, last result) over ``repeat`` calls."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def clear_caches():
    for fn in (dynamics_ne, lagrange, chain, body_poses):
        fn.cache_clear()


def puma_prefix(k: int) -> ProblemSpec:
    """The first k joints of the bundled numeric Puma 560."""
    data = yaml.safe_load((ROOT / "problems" / "puma560.yaml").read_text())
    data["id"] = f"puma560-first-{k}"
    data["joints"], data["links"] = data["joints"][:k], data["links"][:k]
    return ProblemSpec.from_mapping(data, source=f"puma560.yaml (first {k} joints)")


def robots():
    load = lambda name: ProblemSpec.from_file(ROOT / "problems" / f"{name}.yaml")  # noqa: E731
    yield "1-DOF seed Q-1 (symbolic)", load("seed-q1-one-link")
    yield "2-DOF Craig 6.7 (symbolic)", load("craig-6.7-planar-rr")
    yield "3-DOF Puma arm (symbolic, 23 parameters)", load("puma560-arm3")
    for k in (4, 5, 6):
        yield f"{k}-DOF Puma 560 (numeric)", puma_prefix(k)


def ops(matrices) -> int:
    return sum(sp.count_ops(e) for m in matrices for e in m)


def engine_section(quick: bool) -> None:
    print("== engine: deriving M, V, G, simplifying, evaluating numerically")
    header = f"{'robot':44} {'raw s':>7} {'raw ops':>9} {'compact s':>9} {'compact ops':>11} {'simplify s':>10} {'tidy ops':>9}"
    print(header)
    for label, problem in robots():
        robot = problem.robot
        clear_caches()
        t_raw, mvg = timed(lambda: dynamics_ne(robot))
        raw_ops = ops(mvg)
        clear_caches()
        t_compact, (program, _) = timed(lambda: dynamics_program(robot))
        compact_ops = program.op_count()
        if robot.dof <= 3:
            rates = robot.qd + robot.qdd
            t_tidy, tidied = timed(lambda: [tidy_matrix(m, budget=10.0, rates=rates) for m in mvg])
            tidy_s, tidy_ops = f"{t_tidy:10.2f}", f"{ops(tidied):9d}"
        else:
            tidy_s, tidy_ops = f"{'-':>10}", f"{'-':>9}"
        print(f"{label:44} {t_raw:7.2f} {raw_ops:9d} {t_compact:9.2f} {compact_ops:11d} {tidy_s} {tidy_ops}")
    print()
    print("numeric path (numpy Newton-Euler), Puma 560, 6 DOF:")
    nr = compile_robot(puma_prefix(6).robot)
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-2, 2, (64, 6)) for _ in range(3))
    reps = 50 if quick else 300
    t1, _ = timed(lambda: nr.tau(q[:1], qd[:1], qdd[:1]), reps)
    t64, _ = timed(lambda: nr.tau(q, qd, qdd), reps)
    tdyn, _ = timed(lambda: nr.dynamics(q, qd), max(10, reps // 10))
    probe, _ = timed(lambda: q[:, 0] * qd[:, 0], 2000)
    print(f"  tau, one sample:               {t1 * 1e6:9.1f} us")
    print(f"  tau, 64 samples batched:       {t64 * 1e6:9.1f} us  ({t64 / 64 * 1e6:.1f} us per sample, {t1 * 64 / t64:.1f}x the one-at-a-time rate)")
    print(f"  M, V, G at 64 samples:         {tdyn * 1e6:9.1f} us")
    print(f"  (one numpy multiply of 64 floats takes {probe * 1e6:.2f} us on this machine now)")
    print()


#: in the order `make bench` runs them (the longest, batch, last)
SECTIONS = ["engine", "kernel", "grading", "check", "startup", "variants", "kinematics", "reader", "batch"]


def _section(name: str, quick: bool):
    """Run one section; its figures (a dict, or None when it returns none)."""
    if name == "engine":
        return engine_section(quick)
    module = __import__(f"bench_{name}")
    return module.run(quick)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    parser.add_argument("--section", choices=[*SECTIONS, "all"], default="all")
    args = parser.parse_args(argv)
    import bench_summary

    chosen = SECTIONS if args.section == "all" else [args.section]
    figures, seconds = {}, {}
    started, load = time.perf_counter(), [os.getloadavg()[0]]
    for name in chosen:
        start = time.perf_counter()
        try:
            figures[name] = _section(name, args.quick)
        except Exception as exc:  # one broken section must not lose the others' figures
            print(f"  (section {name} failed: {type(exc).__name__}: {exc})\n")
            figures[name] = None
        seconds[name] = time.perf_counter() - start
        load.append(os.getloadavg()[0])
    bench_summary.show(figures, seconds, time.perf_counter() - started, load, args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The compiled kernel (engine.compiled) against the numpy recursion (engine.numeric), same run.

Rows: the bundled numeric Puma 560 (6 DOF): tau at 1 and at 64 samples, M, V, G at 1 sample
(and at 64), for the numpy recursion ``NumericRobot`` (the numeric path before the kernel),
the kernel's numpy fallback, symengine's interpreted "lambda" backend and the kernel's LLVM
backend (the default); ratios are against the recursion,
measured in this process, alternating so that all see the same machine load. Pinocchio, when
it is importable (it is no dependency of robograde), is timed on the same Puma as a peer:
its model is built here from the problem's modified DH rows and checked against the kernel.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import numpy as np

from robograde.engine import compiled
from robograde.engine.compiled import compile_kernel, dynamics_kernel
from robograde.engine.numeric import compile_robot
from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parent.parent

#: the issue's targets, as ratios to the numpy recursion
TARGETS = {"tau, 1 sample": 10, "tau, 64 samples": 20, "M, V, G, 1 sample": 50}


def _median_us(fn, repeat: int, inner: int) -> float:
    """Median over ``repeat`` rounds of the mean of ``inner`` calls, in microseconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - start) / inner)
    return statistics.median(times) * 1e6


def _interleaved(candidates: dict, repeat: int) -> dict:
    """{name: best us} with the candidates' rounds alternating (the same load for all).

    The best round, not the median: on a shared machine a round that another process
    interrupted is slower by the interruption, never faster, so the minimum is the figure least
    moved by load (the advice of Python's ``timeit``); every candidate is treated alike."""
    rounds: dict = {name: [] for name in candidates}
    for _ in range(repeat):
        for name, (fn, inner) in candidates.items():
            rounds[name].append(_median_us(fn, 1, inner))
    return {name: min(values) for name, values in rounds.items()}


def _pinocchio(robot):
    """A Pinocchio model of ``robot`` (revolute joints, modified DH, numeric), or None when unavailable."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    nr = compile_robot(robot)
    model = pin.Model()
    parent = 0
    for i in range(nr.n):
        if not nr.revolute[i]:
            return None
        ca, sa = np.cos(nr.alpha[i]), np.sin(nr.alpha[i])
        ct, st = np.cos(nr.theta0[i]), np.sin(nr.theta0[i])
        Rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
        Rz = np.array([[ct, -st, 0], [st, ct, 0], [0, 0, 1]])
        # ^{i-1}T_i = Rx(alpha) Dx(a) Rz(theta0) Dz(d), then the joint turns about Z_i
        placement = pin.SE3(Rx @ Rz, np.array([nr.a[i], 0.0, 0.0]) + Rx @ np.array([0.0, 0.0, nr.d0[i]]))
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        inertia = pin.Inertia(nr.mass[i], np.array(nr.com[i]), np.array(nr.inertia[i]))
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
    model.gravity.linear = np.array(nr.gravity)
    return pin, model, model.createData()


def run(quick: bool) -> dict:
    """Print the section; return {row: {"before": us, "after": us (LLVM kernel, else the best kernel), "peer": us or None}}."""
    print("== kernel: one compiled kernel per robot (Puma 560, 6 DOF, numeric)")
    robot = ProblemSpec.from_file(ROOT / "problems" / "puma560.yaml").robot
    llvm_available = compiled._symengine() is not None
    compiled._program.cache_clear()
    compiled._compile.cache_clear()
    start = time.perf_counter()
    compiled._program(robot, "tau"), compiled._program(robot, "mvg")
    program_s = time.perf_counter() - start
    compile_s = {}
    for backend in ("llvm", "lambda", "numpy") if llvm_available else ("numpy",):
        start = time.perf_counter()
        kernel = compile_kernel(robot, backend)
        kernel.tau_function, kernel.mvg_function
        compile_s[backend] = time.perf_counter() - start
    start = time.perf_counter()
    recursion = compile_robot(robot)
    recursion_s = time.perf_counter() - start
    print(f"  building the compact tau and M, V, G programs (sympy): {program_s:.2f} s; compiling both: "
          + ", ".join(f"{b} {s:.2f} s" for b, s in compile_s.items())
          + f" (once per robot and process; the numpy recursion's set-up: {recursion_s * 1e3:.1f} ms)")
    kernels = {b: dynamics_kernel(robot, backend=b) for b in compile_s}
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-2, 2, (64, 6)) for _ in range(3))
    q1, qd1, qdd1 = q[:1], qd[:1], qdd[:1]
    peer = _pinocchio(robot)
    repeat = 5 if quick else 15
    rows = {
        "tau, 1 sample": lambda k: (lambda: k.tau(q1, qd1, qdd1)),
        "tau, 64 samples": lambda k: (lambda: k.tau(q, qd, qdd)),
        "M, V, G, 1 sample": lambda k: (lambda: k.dynamics(q1, qd1)),
        "M, V, G, 64 samples": lambda k: (lambda: k.dynamics(q, qd)),
    }
    slow_inner = {"tau, 1 sample": 20, "tau, 64 samples": 3, "M, V, G, 1 sample": 2, "M, V, G, 64 samples": 1}
    fast_inner = {"tau, 1 sample": 400, "tau, 64 samples": 100, "M, V, G, 1 sample": 300, "M, V, G, 64 samples": 50}
    if peer is not None:
        pin, model, data = peer
        check = []
        for b in range(3):
            tau_pin = pin.rnea(model, data, q[b], qd[b], qdd[b])
            check.append(np.max(np.abs(tau_pin - recursion.tau(q[b], qd[b], qdd[b])[0])))
        print(f"  Pinocchio {pin.__version__}: its Puma model agrees with the kernel to {max(check):.1e} N m")

        def pin_tau_loop(n):
            return lambda: [pin.rnea(model, data, q[b], qd[b], qdd[b]) for b in range(n)]

        def pin_mvg():
            pin.crba(model, data, q[0])
            pin.nonLinearEffects(model, data, q[0], qd[0])
            pin.computeGeneralizedGravity(model, data, q[0])

        peers = {"tau, 1 sample": (pin_tau_loop(1), 400), "tau, 64 samples": (pin_tau_loop(64), 10),
                 "M, V, G, 1 sample": (pin_mvg, 300)}
    else:
        peers = {}
        print("  Pinocchio: not installed (an optional peer: pip install pin)")
    figures: dict = {}
    names = ["numpy recursion (before)", *(f"kernel, {b}" for b in kernels)]
    print(f"  {'task':22} " + " ".join(f"{n:>26}" for n in names) + f" {'Pinocchio':>12}  target")
    for row, make in rows.items():
        candidates = {"numpy recursion (before)": (make(recursion), slow_inner[row])}
        for b, k in kernels.items():
            candidates[f"kernel, {b}"] = (make(k), fast_inner[row] if b == "llvm" else slow_inner[row] * 2)
        if row in peers:
            candidates["Pinocchio"] = peers[row]
        us = _interleaved(candidates, repeat)
        base = us["numpy recursion (before)"]
        cells = [f"{base:11.1f} us" + " " * 13]
        for b in kernels:
            v = us[f"kernel, {b}"]
            cells.append(f"{v:11.1f} us ({base / v:7.1f}x)" + " " * 2)
        pin_cell = f"{us['Pinocchio']:9.1f} us" if "Pinocchio" in us else f"{'-':>12}"
        target = TARGETS.get(row)
        llvm = us.get("kernel, llvm")
        verdict = "" if target is None or llvm is None else f">= {target}x: {'met' if base / llvm >= target else 'NOT met'}"
        print(f"  {row:22} " + " ".join(f"{c:>26}" for c in cells) + f" {pin_cell}  {verdict}")
        after = llvm if llvm is not None else min(us[f"kernel, {b}"] for b in kernels)
        figures[row] = {"before": base, "after": after, "peer": us.get("Pinocchio")}
    print()
    return figures

"""The compiled kernel (engine.compiled) against the symbolic engine and the laws of mechanics.

Ground truth: M, V, G and tau derived symbolically (Newton-Euler unsimplified, and the
independent Lagrangian formulation where it is cheap) and evaluated by sympy at 30 digits;
the identities tau = M qdd + V + G, M = M^T > 0 and qd^T Mdot qd = 2 qd^T V (the skew
symmetry of Mdot - 2C); and the numpy recursion of engine.numeric.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from functools import lru_cache

import numpy as np
import pytest

from conftest import BUNDLED, PROBLEMS, SYMBOLIC, load
from helpers import numeric, random_point
from robograde.engine import compiled
from robograde.engine import dynamics_ne, lagrange, newton_euler
from robograde.engine.compiled import compile_kernel, default_backend, dynamics_kernel
from robograde.engine.numeric import MissingValues, compile_robot
from robograde.errors import EngineError
from robograde.spec import ProblemSpec
from test_numeric import SEVEN_DOF

#: 1e-12 relative to the largest magnitude of the same answer, or to 1 if smaller (an entry that
#: cancels to 0 exactly comes out as a rounding residue of the others, ~1e-16 of them).
RTOL = 1e-12

#: symengine is a declared dependency: under CI its absence fails these tests instead of skipping them
needs_llvm = pytest.mark.skipif(compiled._symengine() is None and os.environ.get("CI") != "true",
                                reason="symengine with LLVM is not installed")
BACKENDS = [pytest.param("llvm", marks=needs_llvm), "numpy"]


def assert_close(actual, expected, what: str, rtol: float = RTOL) -> None:
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = max(1.0, float(np.max(np.abs(expected)))) if expected.size else 1.0
    worst = float(np.max(np.abs(actual - expected))) if expected.size else 0.0
    assert worst <= rtol * scale, f"{what}: differs by {worst:.3g} (scale {scale:.3g})"


def _parameters(robot, point) -> dict:
    return {p.name: point[p.symbol] for p in robot.parameters}


def _state(robot, point):
    return (np.array([point[s] for s in syms]) for syms in (robot.q, robot.qd, robot.qdd))


def _problems():
    for name in BUNDLED:
        yield pytest.param(name, id=name)


def _robot(name):
    return ProblemSpec.from_text(SEVEN_DOF).robot if name == "arm7" else load(name).robot


@lru_cache(maxsize=None)
def _symbolic_at_a_point(name: str):
    """(point, M, V, G, tau): the unsimplified symbolic Newton-Euler answers evaluated by sympy at 30 digits."""
    robot = _robot(name)
    point = random_point(robot, np.random.default_rng(13))
    M, V, G = dynamics_ne(robot)
    return point, numeric(M, point), numeric(V, point).ravel(), numeric(G, point).ravel(), numeric(newton_euler(robot), point).ravel()


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    "name", [*(_problems()), pytest.param("arm7", marks=pytest.mark.slow, id="arm7-seven-dof")]
)
def test_kernel_equals_the_symbolic_newton_euler_on_every_bundled_problem(name, backend):
    robot = _robot(name)
    point, M, V, G, tau = _symbolic_at_a_point(name)
    kernel = dynamics_kernel(robot, _parameters(robot, point), backend)
    q, qd, qdd = _state(robot, point)
    Mk, Vk, Gk = kernel.dynamics(q, qd)
    assert_close(Mk[0], M, f"{name} M")
    assert_close(Vk[0], V, f"{name} V")
    assert_close(Gk[0], G, f"{name} G")
    assert_close(kernel.tau(q, qd, qdd)[0], tau, f"{name} tau")


@pytest.mark.parametrize("name", [*SYMBOLIC, "puma560-arm3"])
def test_kernel_equals_the_lagrangian_dynamics(name):
    """The Lagrangian formulation shares no code with the Newton-Euler program the kernel compiles."""
    robot = load(name).robot
    M, V, G = lagrange(robot)
    rng = np.random.default_rng(21)
    for _ in range(3):
        point = random_point(robot, rng)
        kernel = dynamics_kernel(robot, _parameters(robot, point))
        q, qd, qdd = _state(robot, point)
        Mk, Vk, Gk = kernel.dynamics(q, qd)
        assert_close(Mk[0], numeric(M, point), f"{name} M")
        assert_close(Vk[0], numeric(V, point).ravel(), f"{name} V")
        assert_close(Gk[0], numeric(G, point).ravel(), f"{name} G")
        tau = numeric(M, point) @ qdd + numeric(V, point).ravel() + numeric(G, point).ravel()
        assert_close(kernel.tau(q, qd, qdd)[0], tau, f"{name} tau")


@pytest.mark.parametrize("name", [*BUNDLED, "arm7"])
def test_kernel_satisfies_the_equations_of_motion_identities(name):
    """tau = M qdd + V + G (two separately compiled programs); M symmetric positive definite;
    qd^T Mdot qd = 2 qd^T V, i.e. qd^T (Mdot - 2C) qd = 0 (Mdot by central differences)."""
    robot = _robot(name)
    rng = np.random.default_rng(5)
    point = random_point(robot, rng)
    kernel = dynamics_kernel(robot, _parameters(robot, point))
    n = robot.dof
    q, qd, qdd = (rng.uniform(-2, 2, (16, n)) for _ in range(3))
    M, V, G = kernel.dynamics(q, qd)
    assert_close(np.einsum("bij,bj->bi", M, qdd) + V + G, kernel.tau(q, qd, qdd), f"{name} tau = M qdd + V + G", 1e-11)
    assert_close(M, np.swapaxes(M, 1, 2), f"{name} M symmetric")
    assert np.linalg.eigvalsh(M).min() > 0, f"{name}: M is not positive definite"
    h = 1e-6
    Mdot = (kernel.dynamics(q + h * qd, qd)[0] - kernel.dynamics(q - h * qd, qd)[0]) / (2 * h)
    lhs = np.einsum("bi,bij,bj->b", qd, Mdot, qd)
    np.testing.assert_allclose(lhs, 2 * np.einsum("bi,bi->b", qd, V), rtol=1e-6, atol=1e-6)


@needs_llvm
@pytest.mark.parametrize("other", ["numpy", "lambda"])
@pytest.mark.parametrize("name", [*BUNDLED, "arm7"])
def test_numpy_fallback_equals_the_llvm_backend(name, other):
    """The numpy fallback (and symengine's interpreted backend, measured in the bench) give the LLVM values."""
    robot = _robot(name)
    rng = np.random.default_rng(8)
    values = _parameters(robot, random_point(robot, rng))
    llvm, fallback = dynamics_kernel(robot, values, "llvm"), dynamics_kernel(robot, values, other)
    n = robot.dof
    q, qd, qdd = (rng.uniform(-3, 3, (64, n)) for _ in range(3))
    for k in (slice(0, 1), slice(None)):  # one sample (scalar code) and a batch (array code)
        assert_close(fallback.tau(q[k], qd[k], qdd[k]), llvm.tau(q[k], qd[k], qdd[k]), f"{name} tau")
        for part, a, b in zip("MVG", fallback.dynamics(q[k], qd[k]), llvm.dynamics(q[k], qd[k])):
            assert_close(a, b, f"{name} {part}")


@pytest.mark.parametrize("backend", BACKENDS)
def test_kernel_equals_the_numpy_recursion_on_the_puma(backend):
    robot = load("puma560").robot
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-np.pi, np.pi, (32, 6)) for _ in range(3))
    kernel, recursion = dynamics_kernel(robot, backend=backend), compile_robot(robot)
    assert_close(kernel.tau(q, qd, qdd), recursion.tau(q, qd, qdd), "tau")
    for part, a, b in zip("MVG", kernel.dynamics(q, qd), recursion.dynamics(q, qd)):
        assert_close(a, b, part)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_batch_equals_one_sample_at_a_time(backend):
    robot = load("puma560-arm3").robot
    rng = np.random.default_rng(4)
    kernel = dynamics_kernel(robot, _parameters(robot, random_point(robot, rng)), backend)
    q, qd, qdd = (rng.uniform(-2, 2, (5, 3)) for _ in range(3))
    batch, (M, V, G) = kernel.tau(q, qd, qdd), kernel.dynamics(q, qd)
    for b in range(5):
        assert_close(kernel.tau(q[b], qd[b], qdd[b])[0], batch[b], "tau", 1e-15)
        for part, one, many in zip("MVG", kernel.dynamics(q[b : b + 1], qd[b : b + 1]), (M, V, G)):
            assert_close(one[0], many[b], part, 1e-15)
    # lists and broadcasting: one qd for all samples
    assert_close(kernel.tau(q, qd[0].tolist(), qdd), kernel.tau(q, np.tile(qd[0], (5, 1)), qdd), "broadcast", 0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_parameter_named_like_a_program_variable_keeps_its_value(backend):
    """A compact program names its intermediate values; a joint angle or link length called x1 is another thing."""
    text = (PROBLEMS / "craig-6.7-planar-rr.yaml").read_text(encoding="utf-8")
    for old, new in (("l1", "x1"), ("m2", "x2"), ("theta2", "x3")):
        text = re.sub(rf"\b{old}\b", new, text)
    renamed = ProblemSpec.from_text(text)
    original = load("craig-6.7-planar-rr")
    values = {"m1": 1.3, "m2": 0.7, "l1": 0.9, "l2": 0.4, "g": 9.81}
    renamed_values = {{"l1": "x1", "m2": "x2"}.get(k, k): v for k, v in values.items()}
    rng = np.random.default_rng(9)
    q, qd, qdd = (rng.uniform(-2, 2, (4, 2)) for _ in range(3))
    a = dynamics_kernel(renamed.robot, renamed_values, backend)
    b = compile_robot(original.robot, values)
    assert_close(a.tau(q, qd, qdd), b.tau(q, qd, qdd), "tau")
    for part, x, y in zip("MVG", a.dynamics(q, qd), b.dynamics(q, qd)):
        assert_close(x, y, part)


def test_kernel_names_the_parameters_without_values():
    robot = load("craig-6.7-planar-rr").robot
    with pytest.raises(MissingValues, match=r"need values for: .*l2.*m2"):
        dynamics_kernel(robot, {"m1": 1.0, "l1": 1.0})


def test_kernel_takes_per_sample_parameters_by_name():
    """dynamics_at: every symbol by name, one value per sample (as the reference's sample points are)."""
    robot = load("craig-6.7-planar-rr").robot
    kernel = compile_kernel(robot)
    rng = np.random.default_rng(6)
    points = [random_point(robot, rng) for _ in range(4)]
    values = {s.name: np.array([p[s] for p in points]) for s in points[0]}
    M, V, G = kernel.dynamics_at(values)
    assert M.shape == (4, 2, 2) and V.shape == (4, 2, 1) and G.shape == (4, 2, 1)
    Ms, Vs, Gs = lagrange(robot)
    for k, point in enumerate(points):
        assert_close(M[k], numeric(Ms, point), "M")
        assert_close(V[k], numeric(Vs, point), "V")
        assert_close(G[k], numeric(Gs, point), "G")


def test_folded_program_has_no_operations_with_zero_or_one():
    """Constants are folded before compiling: no multiply by 0 or +-1, no add of 0 (the numpy recursion
    spends over a fifth of its operations on those)."""
    kernel = compile_kernel(load("puma560").robot, "numpy")
    for fn in (kernel.tau_function, kernel.mvg_function):
        constants = {fn.inputs + k: x for k, (op, x) in enumerate(fn.steps) if op == "const"}
        for op, operands in fn.steps:
            if op == "mul":
                assert not any(constants.get(r) in (0.0, 1.0, -1.0) for r in operands), "a multiply by 0 or +-1"
            if op == "add":
                assert not any(constants.get(r) == 0.0 for r in operands), "an add of 0"
        trig = sum(1 for op, x in fn.steps if op == "call" and x[0] in ("sin", "cos"))
        assert trig <= 2 * 6, "one sin and one cos per joint angle"


def test_fallback_is_used_without_symengine(monkeypatch):
    monkeypatch.setattr(compiled, "_symengine", lambda: None)
    assert default_backend() == "numpy"
    robot = load("craig-6.7-planar-rr").robot
    values = {"m1": 1.0, "m2": 2.0, "l1": 0.5, "l2": 0.7, "g": 9.81}
    kernel = dynamics_kernel(robot, values)
    assert kernel.kernel.backend == "numpy"
    q, qd, qdd = [0.3, -0.4], [1.0, 2.0], [0.5, -1.5]
    assert_close(kernel.tau(q, qd, qdd), compile_robot(robot, values).tau(q, qd, qdd), "tau")
    compiled._compile.cache_clear()  # a kernel compiled before the patch would still be found
    with pytest.raises(EngineError, match="needs symengine"):
        compile_kernel(robot, "llvm")


@pytest.mark.parametrize("name, qid", [("craig-6.7-planar-rr", "Mx"), ("seed-q3-pr-cartesian", "Mx"),
                                       ("seed-q3-pr-cartesian", "Vx"), ("seed-q3-pr-cartesian", "Gx")])
def test_cartesian_mistake_check_in_another_frame_equals_the_symbolic_answer(name, qid):
    """The likely mistake "expressed in another frame" of a Cartesian question is evaluated from J, Jdot
    and the kernel's M, V, G (Craig eqs. 6.99-6.101); it is the symbolic answer in that frame."""
    from dataclasses import replace

    from robograde.engine import reference
    from robograde.reference import ProblemReference, _cartesian_numeric

    problem = load(name)
    pr = ProblemReference(problem)
    question = problem.question(qid)
    other = replace(question, frame=1)
    values = pr.draw(17, 4)
    got = _cartesian_numeric(pr, other)(values)
    exact = reference(problem.robot, other)
    symbols = problem.robot.symbols()
    for k in range(4):
        point = {symbols[n]: float(v[k]) for n, v in values.items()}
        assert_close(got[k], numeric(exact, point), f"{name} {qid} in frame 1, point {k}", 1e-9)


def test_kernel_values_are_identical_in_processes_with_other_hash_seeds():
    """The compiled program does not depend on the order of Python's sets and dicts of a run."""
    script = (
        "import json, numpy as np\n"
        "from robograde.spec import ProblemSpec\n"
        f"r = ProblemSpec.from_file({str(PROBLEMS / 'puma560.yaml')!r}).robot\n"
        "out = []\n"
        "from robograde.engine import compiled\n"
        "for backend in ('llvm', 'numpy') if compiled._symengine() else ('numpy',):\n"
        "    k = compiled.dynamics_kernel(r, backend=backend)\n"
        "    x = np.linspace(-2, 2, 18 * 3).reshape(3, 18)\n"
        "    out.append([k.tau(x[:, :6], x[:, 6:12], x[:, 12:]).tolist(), [m.tolist() for m in k.dynamics(x[:1, :6], x[:1, 6:12])]])\n"
        "print(json.dumps(out))\n"
    )
    runs = []
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300)
        assert result.returncode == 0, result.stderr
        runs.append(json.loads(result.stdout))
    assert runs[0] == runs[1]

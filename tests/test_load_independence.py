"""Verdicts and answer keys never depend on how busy the machine is.

Everything robograde decides is counted in work (operations, terms, work units); the wall clock
(:func:`robograde.limits.time_budget`) is only a safety net of at least
:data:`robograde.limits.SAFETY_NET_SECONDS` whose firing is a stated timeout. The tests make the
clock useless through :func:`robograde.limits._arm`, the one place the alarm is set:

* every budget shorter than a safety net fires at once (a machine infinitely busy for any budget
  that could decide something): the corpus verdicts, with and without ``--reveal``, are
  byte-identical to an undisturbed run, ``missing_term`` diagnoses included;
* every budget fires at once, safety nets too: each check is then a stated timeout, never a
  different verdict.

The ground truth of the first is the same checks run undisturbed in another process; the corpus
expectations (tests/test_solutions_corpus.py, derived by hand) say which mistakes must be named.

Also here: the Newton-Euler program's own names (``%x0``, ``%x1``, ...) never capture a problem's
symbol called ``x1``; the ground truth is Craig's closed form for Example 6.7 (eqs. 6.60 and after)
with the arm's symbols renamed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
import sympy as sp
from conftest import PROBLEMS, ROOT, SOLUTIONS
from helpers import assert_identical
from robograde.engine.newton_euler import dynamics_program
from robograde.limits import SAFETY_NET_SECONDS, expanded_terms
from robograde.spec import ProblemSpec

RR = "craig-6.7-planar-rr"
PUMA = "puma560-arm3"

#: Runs `robograde check --format json [--reveal] --no-cache` on the files given, in one process,
#: with the alarm replaced as the mode says; prints {file: {reveal flag: [exit code, stdout]}}.
DRIVER = r"""
import json, signal, sys
import robograde.limits as limits
from click.testing import CliRunner
from robograde.commands import cli

mode, problems, files = sys.argv[1], sys.argv[2], sys.argv[3:]
real_arm = limits._arm
if mode == "short-budgets-fire":  # any budget that is not a safety net fires at once
    limits._arm = lambda s: real_arm(1e-6 if s < limits.SAFETY_NET_SECONDS else s)
elif mode == "every-budget-fires":  # safety nets too
    limits._arm = lambda s: real_arm(1e-6)
out = {}
for f in files:
    problem = f"{problems}/{f.split('/')[0]}.yaml"
    out[f] = {}
    for reveal in ("--no-reveal", "--reveal"):
        r = CliRunner().invoke(cli, ["check", "--format", "json", reveal, "--no-cache", problem, f"solutions/{f}"])
        out[f][reveal] = [r.exit_code, r.stdout]
print(json.dumps(out))
"""


def _corpus(*problems: str) -> list[str]:
    return [f"{p}/{path.name}" for p in problems for path in sorted((SOLUTIONS / p).glob("*.yaml"))]


def _start(mode: str, files: list[str]) -> subprocess.Popen:
    env = dict(os.environ, PYTHONHASHSEED="0")
    return subprocess.Popen([sys.executable, "-c", DRIVER, mode, str(PROBLEMS), *files], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish(proc: subprocess.Popen) -> dict:
    stdout, stderr = proc.communicate(timeout=3600)
    assert proc.returncode == 0, stderr[-3000:]
    return json.loads(stdout)


def _codes(output: str) -> set[str]:
    """Every mistake code of a `check --format json` output."""
    found: set[str] = set()

    def walk(node):
        if isinstance(node, dict):
            for key, value in node.items():
                if key in ("mistakes", "mistake_codes") and isinstance(value, list):
                    found.update(v if isinstance(v, str) else v.get("code", "") for v in value)
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(json.loads(output))
    return found


@pytest.mark.slow
def test_verdicts_are_byte_identical_when_every_budget_short_of_a_safety_net_fires_at_once():
    files = _corpus(RR, PUMA)
    undisturbed, disturbed = _start("undisturbed", files), _start("short-budgets-fire", files)
    baseline, busy = _finish(undisturbed), _finish(disturbed)
    assert sorted(busy) == sorted(baseline) == sorted(files)
    for f in files:
        for reveal in ("--no-reveal", "--reveal"):
            assert busy[f][reveal] == baseline[f][reveal], f"{f} {reveal}: the verdict depends on the clock"
    # the diagnoses the reviewer saw lost under load (expected by hand in test_solutions_corpus.py)
    assert "missing_term" in _codes(busy[f"{PUMA}/mistake-G-missing-y2c.yaml"]["--no-reveal"][1])
    assert "missing_term" in _codes(busy[f"{RR}/mistake-G-missing-term.yaml"]["--no-reveal"][1])
    assert "missing_term" in _codes(busy[f"{RR}/mistake-G-dropped-coupled-term.yaml"]["--reveal"][1])


@pytest.mark.slow
def test_a_safety_net_that_fires_gives_a_stated_timeout_never_another_verdict():
    files = _corpus(RR)[:6]
    for f, outputs in _finish(_start("every-budget-fires", files)).items():
        for reveal, (exit_code, stdout) in outputs.items():
            error = json.loads(stdout).get("error")
            assert error is not None, f"{f} {reveal}: a verdict was given although every budget fired"
            assert "took longer than" in json.dumps(error), error
            assert exit_code != 0


def test_no_budget_in_robograde_is_shorter_than_a_safety_net():
    """Every wall-clock budget robograde sets on its own work is a safety net: no literal shorter
    than SAFETY_NET_SECONDS is given to time_budget, or as the ``budget`` of tidy, tidy_matrix and
    is_zero (a user's own ``--time-limit`` and ``--budget`` are theirs, and stated when they fire)."""
    import ast

    def short(arg) -> bool:
        return isinstance(arg, ast.Constant) and isinstance(arg.value, (int, float)) and arg.value < SAFETY_NET_SECONDS

    found = []
    for path in sorted((ROOT / "cli" / "robograde").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):  # a default budget
                args = node.args.args + node.args.kwonlyargs
                defaults = [None] * (len(node.args.args) - len(node.args.defaults)) + node.args.defaults + node.args.kw_defaults
                if any(a.arg in ("budget", "seconds") and short(d) for a, d in zip(args, defaults)):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
            if not isinstance(node, ast.Call):
                continue
            name = getattr(node.func, "id", None) or getattr(node.func, "attr", None)
            position = {"time_budget": 0, "tidy": 1, "tidy_matrix": 1, "is_zero": 1}.get(name)
            if position is None:
                continue
            budgets = [k.value for k in node.keywords if k.arg in ("budget", "seconds")] + node.args[position:position + 1]
            if any(short(b) for b in budgets):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not found, f"wall-clock budgets short enough to decide something: {found}"


def test_the_expansion_bound_counts_monomials_without_expanding():
    a, b, c, x = sp.symbols("a b c x")
    assert expanded_terms((a + b) * (a + c)) == 4  # a^2 + a c + a b + b c
    assert expanded_terms((a + b + c) ** 3) == 10  # monomials of degree 3 in 3 variables: C(5, 3)
    assert expanded_terms(sp.sin(a + b) * (x + 1)) == 2  # sin(a + b) is one term
    assert expanded_terms((a + b) ** 10_000, cap=1000) == 1001  # stopped past the cap, nothing built
    assert expanded_terms(1 / (a + b) + x) == 2


# ------------------------------------------------------------------------------- program names

RR_YAML = """
id: rr-renamed
parameters:
  m1: {positive: true}
  m2: {positive: true}
  LINK1: {positive: true}
  l2: {positive: true}
  g: {positive: true}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: revolute, variable: JOINT2, alpha: 0, a: LINK1, d: 0, theta: JOINT2}
links:
  - {mass: m1, com: [LINK1, 0, 0], inertia: 0}
  - {mass: m2, com: [l2, 0, 0], inertia: 0}
gravity: [0, -g, 0]
questions:
  - {id: M, ask: mass_matrix}
"""


def _rr(tmp_path, joint2: str, link1: str) -> ProblemSpec:
    path = tmp_path / f"rr-{joint2}-{link1}.yaml"
    path.write_text(RR_YAML.replace("JOINT2", joint2).replace("LINK1", link1))
    return ProblemSpec.from_file(path)


def _craig_6_7(t2: str, l1: str):
    """Craig's closed form for Example 6.7 (M, V, G), the second joint variable called t2, l1 called l1."""
    s = {n: sp.Symbol(n, real=True) for n in ("theta1", t2, "theta1_dot", f"{t2}_dot")}
    m1, m2, L1, l2, g = (sp.Symbol(n, positive=True) for n in ("m1", "m2", l1, "l2", "g"))
    q1, q2, qd1, qd2 = s["theta1"], s[t2], s["theta1_dot"], s[f"{t2}_dot"]
    c2, s2, c1, c12 = sp.cos(q2), sp.sin(q2), sp.cos(q1), sp.cos(q1 + q2)
    M = [l2**2 * m2 + 2 * L1 * l2 * m2 * c2 + L1**2 * (m1 + m2), l2**2 * m2 + L1 * l2 * m2 * c2,
         l2**2 * m2 + L1 * l2 * m2 * c2, l2**2 * m2]
    V = [-m2 * L1 * l2 * s2 * qd2**2 - 2 * m2 * L1 * l2 * s2 * qd1 * qd2, m2 * L1 * l2 * s2 * qd1**2]
    G = [m2 * l2 * g * c12 + (m1 + m2) * L1 * g * c1, m2 * l2 * g * c12]
    return M + V + G


@pytest.mark.parametrize("joint2, link1", [("x1", "x3"), ("x0", "x2"), ("theta2", "l1")])
def test_the_dynamics_program_is_right_for_symbols_named_like_its_own_intermediates(tmp_path, joint2, link1):
    program, n = dynamics_program(_rr(tmp_path, joint2, link1).robot)
    assert n == 2
    assert_identical(sp.Matrix(program.expanded()), sp.Matrix(_craig_6_7(joint2, link1)), f"M, V, G with {joint2}, {link1}")


def test_the_dynamics_program_is_the_same_in_every_process():
    code = ("from robograde.spec import ProblemSpec; from robograde.engine.newton_euler import dynamics_program; "
            f"p, _ = dynamics_program(ProblemSpec.from_file({str(PROBLEMS / (RR + '.yaml'))!r}).robot); "
            "print([(str(s), str(e)) for s, e in p.assignments], [str(e) for e in p.outputs])")
    runs = [subprocess.run([sys.executable, "-c", code], env=dict(os.environ, PYTHONHASHSEED=seed), capture_output=True,
                           text=True, check=True).stdout for seed in ("1", "2")]
    assert runs[0] == runs[1]
    assert "'%x0'" in runs[0]

"""Readable answer keys: one canonical printed form per entry, simplified within work budgets,
text that fits the width, LaTeX that compiles (issue 12, items 1 and 2).

Ground truth is by hand: Craig's example 6.7 (point masses m1, m2 at the ends of links l1, l2)
has M11 = l2^2 m2 + 2 l1 l2 m2 c2 + l1^2 (m1 + m2) and M12 = M21 = l2^2 m2 + l1 l2 m2 c2
(Craig eq. 6.60). Its Cartesian mass matrix in {0}, rows X0, Y0: the tip mass is at the tool
point, so it adds m2 I; the elbow mass moves with J1 J^-1 = [-s1; c1] [c12, s12] / s2 times the
tip velocity, so it adds m1 [c12; s12] [c12, s12] / s2^2 (using s1^2 + c1^2 = 1):

    M_x = [[m2 + m1 c12^2 / s2^2,   m1 c12 s12 / s2^2],
           [m1 c12 s12 / s2^2,      m2 + m1 s12^2 / s2^2]]
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import unicodedata
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from click.testing import CliRunner

from conftest import BUNDLED, PROBLEMS, ROOT
from helpers import numeric, random_point
from robograde.commands import cli
from robograde.engine import dynamics_ne, is_zero, jacobian, reference
from robograde.engine.simplify import SafetyNetWarning, tidy
from robograde.report import decimals, solution_latex, solution_text
from robograde.solving import parse_values, solve
from robograde.spec import ProblemSpec
from robograde.textmatrix import DEFAULT_WIDTH, terminal_width

CRAIG = str(PROBLEMS / "craig-6.7-planar-rr.yaml")
ARM3 = str(PROBLEMS / "puma560-arm3.yaml")
PUMA = str(PROBLEMS / "puma560.yaml")
#: The ready pose of the Makefile's demo (the numeric path).
READY = {"theta1": "0", "theta2": "-90deg", "theta3": "90deg", "theta4": "0", "theta5": "0", "theta6": "0"}
#: Every bundled problem but the six-joint Puma, whose symbolic key takes a while (its cases are slow).
QUICK = [name for name in BUNDLED if name != "puma560"]
ALL = [pytest.param(n, marks=pytest.mark.slow) if n == "puma560" else n for n in BUNDLED]

#: An RPR arm (revolute, prismatic, revolute) whose Cartesian quantities use the pseudo-inverse of its 6x3 J.
RPR = """\
id: rpr-arm
title: RPR arm, point masses
parameters:
  m1: {positive: true}
  m2: {positive: true}
  m3: {positive: true}
  l1: {positive: true}
  l3: {positive: true}
  g: {positive: true}
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
  - {type: prismatic, variable: d2, alpha: 90deg, a: 0, d: d2, theta: 0}
  - {type: revolute, variable: theta3, alpha: 0, a: 0, d: 0, theta: theta3}
links:
  - {mass: m1, com: [l1, 0, 0], inertia: 0}
  - {mass: m2, com: [0, 0, 0], inertia: 0}
  - {mass: m3, com: [l3, 0, 0], inertia: 0}
gravity: [0, 0, -g]
tool: {position: [l3, 0, 0]}
questions:
  - {id: M, ask: mass_matrix, points: 1}
  - {id: Mx, ask: cartesian_mass_matrix, frame: 0, points: 1}
"""

#: One link written with decimals, as a numeric problem is: 4.8 kg, 0.4318 m, 9.81 m/s^2.
DECIMAL = """\
id: decimal-link
title: one link written with decimals
joints:
  - {type: revolute, variable: theta1, alpha: 0, a: 0, d: 0, theta: theta1}
links:
  - {mass: 4.8, com: [0.4318, 0, 0], inertia: [0, 0, 0.066]}
gravity: [0, -9.81, 0]
questions:
  - {id: M, ask: mass_matrix, points: 1}
  - {id: G, ask: gravity_terms, points: 1}
"""


def run(*args: str, env: dict | None = None):
    return CliRunner().invoke(cli, list(args), prog_name="robograde", env=env)


def ok(result) -> str:
    assert result.exit_code == 0, (result.exit_code, result.output, result.exception)
    return result.stdout


def load(path) -> ProblemSpec:
    return ProblemSpec.from_file(path)


def columns(line: str) -> int:
    """A line's width on a terminal: combining marks (the dot of θ̇) take no column."""
    return sum(1 for ch in line if not unicodedata.combining(ch))


# --------------------------------------------------------------------------- one canonical form per entry


@pytest.mark.parametrize("name", ["craig-6.7-planar-rr", "puma560-arm3", "seed-q2-pr", "planar-rr-standard-dh"])
def test_symmetric_mass_matrix_prints_mij_and_mji_identically(name):
    problem = load(PROBLEMS / f"{name}.yaml")
    solution = solve(problem, ["M"])
    M = dict(solution.answers)["M"]
    n = M.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            assert M[i, j] == M[j, i], (i, j)  # the same expression, hence the same print in every format
    data = json.loads(ok(run("solve", str(PROBLEMS / f"{name}.yaml"), "-q", "M", "-f", "json")))["answers"]["M"]
    assert all(data[i][j] == data[j][i] for i in range(n) for j in range(n))
    text = solution_text(solution, width=DEFAULT_WIDTH)
    if "M[1,1] = " in text:  # one block per entry: each off-diagonal pair printed once, named for both
        assert "M[1,2] = M[2,1] = " in text and "  M[2,1] = " not in text


def test_craig_6_7_mass_matrix_by_hand():
    problem = load(CRAIG)
    M = dict(solve(problem, ["M"]).answers)["M"]
    s = problem.robot.symbols()
    m1, m2, l1, l2, c2 = s["m1"], s["m2"], s["l1"], s["l2"], sp.cos(s["theta2"])
    assert sp.expand(M[0, 0] - (l2**2 * m2 + 2 * l1 * l2 * m2 * c2 + l1**2 * (m1 + m2))) == 0
    assert sp.expand(M[0, 1] - (l2**2 * m2 + l1 * l2 * m2 * c2)) == 0
    assert M[0, 1] == M[1, 0]
    assert sp.expand(M[1, 1] - l2**2 * m2) == 0


def test_symmetric_numeric_mass_matrix_is_symmetric_to_the_last_digit():
    data = json.loads(ok(run("solve", PUMA, "-q", "M", "-f", "json", *sum((["--at", f"{k}={v}"] for k, v in READY.items()), []))))
    M = data["answers"]["M"]
    assert all(M[i][j] == M[j][i] for i in range(6) for j in range(6))


def test_craig_6_7_cartesian_mass_matrix_prints_its_compact_form():
    problem = load(CRAIG)
    Mx = dict(solve(problem, ["Mx"]).answers)["Mx"]
    s = problem.robot.symbols()
    m1, m2, t1, t2 = s["m1"], s["m2"], s["theta1"], s["theta2"]
    c12, s12, s2 = sp.cos(t1 + t2), sp.sin(t1 + t2), sp.sin(t2)
    by_hand = sp.Matrix([[m2 + m1 * c12**2 / s2**2, m1 * c12 * s12 / s2**2], [m1 * c12 * s12 / s2**2, m2 + m1 * s12**2 / s2**2]])
    assert sp.Matrix(Mx) == by_hand  # printed as derived by hand, not merely equal to it
    assert Mx[0, 1] == Mx[1, 0]
    exact = reference(problem.robot, problem.question("Mx"))
    for k in range(4):
        assert is_zero(Mx[k] - exact[k], budget=None) is True  # the compact form is the engine's answer
    text = solution_text(solve(problem, ["Mx"]), width=DEFAULT_WIDTH)
    assert "c₁₂" in text and "c₁⋅c₁₂⋅c₂" not in text


def _sin2_plus_cos2(expr: sp.Expr) -> list:
    """Sums in ``expr`` holding k*sin(x)**2 and k*cos(x)**2 for the same x and k (left unsimplified)."""
    found = []
    for node in sp.preorder_traversal(expr):
        if not node.is_Add:
            continue
        coeffs = {}
        for term in node.args:
            for f in sp.Mul.make_args(term):
                if f.is_Pow and f.exp == 2 and isinstance(f.base, (sp.sin, sp.cos)):
                    rest = term / f
                    coeffs.setdefault((f.base.args[0], rest), set()).add(f.base.func)
        found += [key for key, funcs in coeffs.items() if funcs == {sp.sin, sp.cos}]
    return found


def test_rpr_arm_cartesian_mass_matrix_has_no_sin2_plus_cos2(tmp_path):
    path = tmp_path / "rpr.yaml"
    path.write_text(RPR, encoding="utf-8")
    problem = load(path)
    Mx = dict(solve(problem, ["Mx"]).answers)["Mx"]  # J is 6x3: J+ = (J^T J)^-1 J^T
    assert Mx.shape == (6, 6)
    for e in Mx:
        assert not _sin2_plus_cos2(e), e
    # the same quantity by numpy: J+ = pinv(J) of the engine's J, M_x = J+^T M J+ (Craig eq. 6.99)
    robot = problem.robot
    J, M = jacobian(robot, 0), dynamics_ne(robot)[0]
    rng = np.random.default_rng(12)
    for _ in range(3):
        point = random_point(robot, rng)
        P = np.linalg.pinv(numeric(J, point))
        np.testing.assert_allclose(numeric(Mx, point), P.T @ numeric(M, point) @ P, rtol=1e-8, atol=1e-10)
    assert all(Mx[i, j] == Mx[j, i] for i in range(6) for j in range(6))


@pytest.mark.parametrize("name", QUICK)
def test_every_printed_key_is_the_engines_answer(name):
    """Simplification is a chain of identities: each key entry equals the engine's exact answer."""
    problem = load(PROBLEMS / f"{name}.yaml")
    solution = solve(problem)
    rng = np.random.default_rng(len(name))
    point = random_point(problem.robot, rng)
    if problem.robot.trajectory:
        from robograde.spec import TIME

        point[TIME] = 0.7
    for qid, matrix in solution.answers:
        exact = reference(problem.robot, problem.question(qid))
        np.testing.assert_allclose(numeric(matrix, point), numeric(exact, point), rtol=1e-9, atol=1e-9, err_msg=qid)


# --------------------------------------------------------------------------- budgets counted in work


def _arm3_entry():
    problem = load(ARM3)
    robot = problem.robot
    return reference(robot, problem.question("V"))[0], robot.qd + robot.qdd


def test_simplification_is_bounded_by_work_not_seconds():
    entry, rates = _arm3_entry()
    assert tidy(entry, rates=rates, work=50) == entry  # too little work: the exact entry, on any machine
    readable = tidy(entry, rates=rates)
    assert sp.count_ops(readable) < sp.count_ops(entry) / 5
    # the clock plays no part: a generous safety net gives the same key as the default one
    assert tidy(entry, 600.0, rates) == readable == tidy(entry, rates=rates)


def test_the_safety_net_never_changes_a_key_silently(monkeypatch):
    import time

    from robograde.engine import simplify

    def stuck(*args):  # a step the work counts did not bound: only the clock stops it
        while True:
            time.sleep(0.001)

    entry, rates = _arm3_entry()
    monkeypatch.setattr(simplify, "_readable", stuck)
    notes: list = []
    assert tidy(entry, 0.05, rates, notes=notes) == entry  # stopped by the clock: kept exact ...
    assert notes and "safety limit" in notes[0]  # ... and said so
    with pytest.warns(SafetyNetWarning):
        tidy(entry, 0.05, rates)
    solution = solve(load(ARM3), ["G"], budget=0.05)
    assert solution.notes
    assert "note: an entry was left unsimplified" in solution_text(solution, width=DEFAULT_WIDTH)
    assert "Note" in solution_latex(solution) and json.loads(
        __import__("robograde.report", fromlist=["solution_json"]).solution_json(solution))["notes"]


@pytest.mark.slow  # a dozen fresh processes; make test-slow (and CI) runs it
def test_keys_print_identically_in_fresh_processes():
    def key(*args: str, seed: str) -> bytes:
        env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"), PYTHONHASHSEED=seed)
        env.pop("COLUMNS", None)
        proc = subprocess.run([sys.executable, "-m", "robograde", "solve", *args], capture_output=True, env=env,
                              cwd=ROOT, timeout=300)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout

    for args in ((ARM3,), (CRAIG, "-f", "latex"), (CRAIG, "-f", "json")):
        assert key(*args, seed="1") == key(*args, seed="2"), args


# --------------------------------------------------------------------------- numbers


def test_numeric_noise_prints_as_zero_and_problem_decimals_as_written(tmp_path):
    at = sum((["--at", f"{k}={v}"] for k, v in READY.items()), [])
    # the numeric path at the ready pose: M had 1.0654427152582e-19 where the answer is 0
    data = json.loads(ok(run("solve", PUMA, "-q", "M", "-q", "G", "-f", "json", *at)))["answers"]
    entries = [e for qid in ("M", "G") for row in data[qid] for e in row]
    assert "0" in entries
    assert not any(re.search(r"e-(1[3-9]|[2-9]\d)", e) for e in entries), entries
    text = ok(run("solve", PUMA, "-q", "M", *at))
    assert not re.search(r"e-(1\d|[2-9]\d)", text)  # 4.0e-5 is the wrist's Izz; 1e-19 was noise
    # decimals written in the problem print as written, and so do their products
    path = tmp_path / "decimal.yaml"
    path.write_text(DECIMAL, encoding="utf-8")
    text = ok(run("solve", str(path)))
    assert "9.81" not in text or "981/100" not in text
    for line in text.splitlines()[1:]:
        assert not re.search(r"\d/\d", line), line
    assert "0.960965952" in text  # 0.066 + 4.8 * 0.4318**2, exactly
    assert "20.3325984" in text  # 4.8 * 9.81 * 0.4318, exactly
    # --at values are decimals too, and so are the numbers they make; pi/2 stays pi/2
    text = ok(run("solve", CRAIG, "-q", "G", "--at", "g=9.81", "--at", "theta2=90deg"))
    assert "at g = 9.81, theta2 = pi/2" in text and "9.81⋅" in text and "981" not in text.replace("9.81", "")
    data = json.loads(ok(run("solve", CRAIG, "-q", "G", "-f", "json", "--at", "g=9.81")))
    assert "9.81*" in data["answers"]["G"][1][0]
    symbols = load(CRAIG).robot.symbols()
    value = sp.sympify(data["answers"]["G"][1][0], locals=dict(symbols))
    assert sp.nsimplify(value - sp.Rational(981, 100) * symbols["l2"] * symbols["m2"] * sp.cos(symbols["theta1"] + symbols["theta2"])) == 0


def test_decimals_keep_fractions_of_symbolic_problems_and_multiples_of_pi():
    x = sp.Symbol("x")
    assert sp.sstr(decimals(x / 2)) == "x/2"
    assert sp.sstr(decimals(sp.Rational(2159, 5000) * x)) == "0.4318*x"
    assert sp.sstr(decimals(sp.Rational(981, 100) * x, frozenset({sp.Rational(981, 100)}))) == "9.81*x"
    assert sp.sstr(decimals(sp.pi / 2 + x / 4, frozenset({sp.Rational(981, 100)}))) == "0.25*x + pi/2"
    assert sp.sstr(decimals(sp.sqrt(x), frozenset({sp.Rational(1, 2)}))) == "sqrt(x)"


# --------------------------------------------------------------------------- text


@pytest.mark.parametrize("name", ALL)
def test_text_key_lines_fit_the_width(name):
    path = str(PROBLEMS / f"{name}.yaml")
    text = ok(run("solve", path, env={"COLUMNS": ""}))  # not a terminal: 100 columns
    widest = max(columns(line) for line in text.splitlines())
    assert widest <= DEFAULT_WIDTH, widest
    if name == "puma560-arm3":  # 901 columns before: now one entry per block
        assert "  M[1,1] = " in text and "  V[1] = " in text
    narrow = ok(run("solve", path, env={"COLUMNS": "72"}))
    assert max(columns(line) for line in narrow.splitlines()) <= 72


#: The pieces of sympy's tall brackets, top / middle / bottom.
TALL = {"⎛": ("⎜", "⎝"), "⎞": ("⎟", "⎠"), "⎡": ("⎢", "⎣"), "⎤": ("⎥", "⎦")}
SCRIPTS = set("₀₁₂₃₄₅₆₇₈₉⁰¹²³⁴⁵⁶⁷⁸⁹")


def _whole_boxes(text: str, width: int) -> None:
    """No line cut with ↩, none wider than ``width``, no line starting with a subscript or a combining
    dot (θ̇ cut from its ₅), and every tall bracket whole: below each top piece, in the same column,
    only middle pieces down to its bottom piece; in each block as many tops as bottoms."""
    lines = text.splitlines()
    assert "↩" not in text
    for line in lines:
        assert columns(line) <= width, line
        body = line.lstrip()
        assert not body or (body[0] not in SCRIPTS and not unicodedata.combining(body[0])), line
    grid = [[ch for ch in line if not unicodedata.combining(ch)] for line in lines]
    for r, row in enumerate(grid):
        for c, ch in enumerate(row):
            if ch not in TALL:
                continue
            middle, bottom = TALL[ch]
            k = r + 1
            while k < len(grid) and c < len(grid[k]) and grid[k][c] == middle:
                k += 1
            assert k < len(grid) and c < len(grid[k]) and grid[k][c] == bottom, (lines[r], lines[r + 1: k + 1])
    for block in text.split("\n\n"):
        for top, (_, bottom) in TALL.items():
            assert block.count(top) == block.count(bottom), block


@pytest.mark.parametrize("name", ALL)
def test_text_key_never_breaks_inside_a_two_dimensional_box(name):
    path = str(PROBLEMS / f"{name}.yaml")
    for width in (DEFAULT_WIDTH, 72, 40):
        _whole_boxes(ok(run("solve", path, env={"COLUMNS": str(width)})), width)


def _reassembled(rows) -> sp.Expr:
    """The expression the rows of :func:`robograde.linebreak.break_sum` spell, read back piece by piece."""
    stack: list[list] = [[]]  # per open sum: its terms so far
    opened: list[tuple] = []
    product: list = []
    for row in rows:
        for p in row.pieces:
            if p.kind == "open":
                opened.append((p.sign, p.expr))
                stack.append([])
            elif p.kind == "close":
                sign, outer = opened.pop()
                inner = sp.Add(*stack.pop())
                stack[-1].append((-1 if sign == "-" else 1) * outer * inner)
            elif p.kind in ("factor", "flat") and p.sign == "⋅":
                product.append(p.expr)
            else:
                if product:
                    stack[-1].append(sp.Mul(*product))
                product = [(-1 if p.sign == "-" else 1) * p.expr] if p.kind in ("factor", "flat") else []
                if p.kind == "term":
                    stack[-1].append((-1 if p.sign == "-" else 1) * p.expr)
    if product:
        stack[-1].append(sp.Mul(*product))
    assert len(stack) == 1 and not opened
    return sp.Add(*stack[0])


@pytest.mark.parametrize("name", QUICK)
def test_every_line_of_a_broken_entry_holds_whole_terms(name):
    """Read back, the rows of every broken entry spell the entry: each row a run of whole terms (or a
    broken term's own factors), each continuation row of the entry's own sum starting with + or −."""
    from robograde.linebreak import break_sum
    from robograde.report import display_form
    from robograde.textmatrix import _measure

    problem = load(PROBLEMS / f"{name}.yaml")
    for answer in solve(problem).answers:
        for entry in display_form(problem, answer[1]):
            for width in (100, 40):
                rows = break_sum(entry, _measure(width), width, first=12)
                assert sp.expand(_reassembled(rows) - entry) == 0, entry
                for row in rows[1:]:
                    if row.depth == 0 and row.pieces:
                        assert row.pieces[0].sign in "+-" and not row.pieces[0].lead, row


def test_terminal_width_is_the_terminals_or_100(monkeypatch):
    import io

    monkeypatch.delenv("COLUMNS", raising=False)
    assert terminal_width(io.StringIO()) == 100
    monkeypatch.setenv("COLUMNS", "132")
    assert terminal_width(io.StringIO()) == 132


def test_text_and_latex_use_craigs_shorthand():
    text = ok(run("solve", ARM3, "-q", "M", "-q", "V"))
    assert "c₂₃" in text or "s₂₃" in text
    body = text.split("\n", 2)[2]  # after the title and the notation line
    assert "θ̇₁" in body and "cos(" not in body and "theta" not in body
    latex = ok(run("solve", ARM3, "-f", "latex"))
    for piece in (r"I_{zz,1}", r"I_{xx,2}", r"\dot{\theta}_{1}", r"s_{23}", r"c_{2}", r"y_{3c}"):
        assert piece in latex, piece
    answers = latex[latex.index("% question"):]  # after the notation paragraph
    for wrong in (r"Izz_{1}", r"\dot{\theta_{1}}", r"\cos", "theta1"):
        assert wrong not in answers, wrong
    assert r"c_{12}" in ok(run("solve", CRAIG, "-q", "G", "-f", "latex"))


def test_machine_formats_stay_plain_expressions():
    data = json.loads(ok(run("solve", ARM3, "-f", "json")))
    symbols = load(ARM3).robot.symbols()
    for qid, rows in data["answers"].items():
        for row in rows:
            for entry in row:
                assert not re.search(r"\b[cs]\d+\b|θ|\\\\", entry), entry
                value = sp.sympify(entry, locals=dict(symbols))
                assert {s.name for s in value.free_symbols} <= set(symbols), entry
    assert any("cos(theta2 + theta3)" in e for row in data["answers"]["M"] for e in row)


# --------------------------------------------------------------------------- LaTeX


def test_latex_key_is_a_complete_document_and_fragment_its_body():
    document = ok(run("solve", CRAIG, "-f", "latex"))
    assert document.startswith("\\documentclass") and "\\usepackage{amsmath}" in document
    assert "\\title{Answer key: Craig Example 6.7" in document and "\\maketitle" in document
    assert "\\date{}" in document  # no \today: the same bytes every day
    fragment = ok(run("solve", CRAIG, "-f", "latex", "--fragment"))
    assert "\\documentclass" not in fragment and "\\begin{document}" not in fragment
    assert fragment.startswith("% robograde answer key for craig-6.7-planar-rr\n\\subsection*{")


def test_long_latex_entries_are_listed_one_per_line_and_broken_at_plus_and_minus():
    latex = ok(run("solve", ARM3, "-f", "latex", "--fragment"))
    assert "\\begin{align*}" in latex
    assert "  M_{11} &= " in latex and "  M_{12} = M_{21} &= " in latex and "M_{21} &=" not in latex.replace("M_{12} = M_{21} &=", "")
    continuation = [line for line in latex.splitlines() if line.startswith("  &\\quad ")]
    assert continuation and all(re.match(r"  &\\quad (\\quad )*[+-] ", line) for line in continuation)
    narrow = ok(run("solve", CRAIG, "-q", "M", "-f", "latex", "--fragment"))
    assert "\\begin{bmatrix}" in narrow and "align" not in narrow  # a small matrix stays a matrix


def _pdflatex() -> str:
    found = shutil.which("pdflatex")
    if found:
        return found
    if os.environ.get("CI") == "true":
        pytest.fail("pdflatex is missing under CI=true: .ci/run installs texlive-latex-base and -recommended")
    pytest.skip("pdflatex not installed: the LaTeX answer keys are not compiled here (install texlive-latex-base "
                "and texlive-latex-recommended, or run under CI=true)")


#: An overfull box at most this wide is rounding, not a line running into the margin.
OVERFULL_PT = 5.0


@pytest.mark.parametrize("name", ALL + ["rpr-arm"])
def test_latex_key_compiles_without_overfull_boxes(name, tmp_path):
    pdflatex = _pdflatex()
    if name == "rpr-arm":
        path = tmp_path / "rpr.yaml"
        path.write_text(RPR, encoding="utf-8")
    else:
        path = PROBLEMS / f"{name}.yaml"
    (tmp_path / "key.tex").write_text(ok(run("solve", str(path), "-f", "latex")), encoding="utf-8")
    proc = subprocess.run(
        [pdflatex, "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", "key.tex"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )
    log = (tmp_path / "key.log").read_text(encoding="utf-8", errors="replace")
    assert proc.returncode == 0, log[-3000:]
    assert (tmp_path / "key.pdf").stat().st_size > 0
    widths = [float(w) for w in re.findall(r"Overfull \\hbox \(([\d.]+)pt too wide\)", log)]
    assert all(w <= OVERFULL_PT for w in widths), f"{name}: overfull lines of {widths} pt"
    assert "Overfull \\vbox" not in log


def test_latex_escapes_titles_and_unicode():
    problem = load(CRAIG)
    solution = solve(problem, ["G"])
    solution = type(solution)(problem.__class__.from_text(Path(CRAIG).read_text().replace(
        'title: "Craig Example 6.7: planar RR arm, point masses at the link ends"',
        'title: "ω_x & 50% of {θ} — é ☃"'), source=CRAIG), solution.answers)
    latex = solution_latex(solution)
    assert r"\ensuremath{\omega}\_x \& 50\% of \{\ensuremath{\theta}\} — é ?" in latex

"""Grading throughput: submissions checked per second (parse + compare + score)."""

from __future__ import annotations

import time
from pathlib import Path

import sympy as sp

from robograde.compare import ProblemReference
from robograde.engine import reference
from robograde.grade import grade_submission
from robograde.parse import NameResolver, parse_submission
from robograde.report import entry_text
from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parent.parent


def _correct_answers(problem: ProblemSpec, qids) -> dict:
    out = {}
    for qid in qids:
        m = reference(problem.robot, problem.question(qid))
        out[qid] = [[entry_text(m[r, c]) for c in range(m.shape[1])] for r in range(m.shape[0])]
    return out


def _throughput(problem, answers, n, symbolic_budget, distinct=False):
    """Submissions per second; ``distinct`` forgets parsed entries between submissions (no two alike)."""
    ref = ProblemReference(problem)
    data = {"problem": problem.id, "answers": answers}
    grade_submission(parse_submission(data, problem, digest="warm", resolver=ref.resolver), ref, symbolic_budget=symbolic_budget)
    start = time.perf_counter()
    for i in range(n):
        resolver = NameResolver(problem) if distinct else ref.resolver
        sub = parse_submission(data, problem, digest=f"student-{i}", resolver=resolver)
        result = grade_submission(sub, ref, symbolic_budget=symbolic_budget)
    elapsed = time.perf_counter() - start
    assert result.all_correct
    return n / elapsed, elapsed / n


def _sympy_baseline(problem, answers, n):
    """The approach this project avoids: sympify + lambdify every submitted entry (trusted text here)."""
    symbols = problem.robot.symbols()
    args = [symbols[k] for k in sorted(symbols)]
    start = time.perf_counter()
    for _ in range(n):
        for rows in answers.values():
            for row in rows:
                for text in row:
                    sp.lambdify(args, sp.sympify(text, locals=symbols), "numpy")
    return n / (time.perf_counter() - start)


def run(quick: bool) -> dict:
    print("== grading throughput (one core)")
    craig = ProblemSpec.from_file(ROOT / "problems" / "craig-6.7-planar-rr.yaml")
    craig_mvg = _correct_answers(craig, ["M", "V", "G"])
    n = 200 if quick else 1000
    rate, per = _throughput(_only(craig, ["M", "V", "G"]), craig_mvg, n, None)
    print(f"  Craig 6.7 M, V, G, numeric, class-like:   {rate:8.0f} submissions/s ({per * 1e3:.2f} ms each; repeated entries parsed once)")
    rate_d, per_d = _throughput(_only(craig, ["M", "V", "G"]), craig_mvg, max(50, n // 4), None, distinct=True)
    print(f"  Craig 6.7 M, V, G, numeric, all distinct: {rate_d:8.0f} submissions/s ({per_d * 1e3:.2f} ms each; every entry parsed)")
    rate_s, per_s = _throughput(_only(craig, ["M", "V", "G"]), craig_mvg, max(20, n // 10), 1.0)
    print(f"  Craig 6.7 M, V, G, with symbolic proof:   {rate_s:8.0f} submissions/s ({per_s * 1e3:.2f} ms each)")
    base = _sympy_baseline(craig, craig_mvg, max(5, n // 100))
    print(f"  sympify + lambdify baseline:              {base:8.0f} submissions/s  (all distinct: {rate_d / base:.0f}x faster)")
    puma = ProblemSpec.from_file(ROOT / "problems" / "puma560.yaml")
    puma_m = _correct_answers(puma, ["M"])
    size = sum(len(t) for row in puma_m["M"] for t in row)
    rate6, per6 = _throughput(_only(puma, ["M"]), puma_m, 10 if quick else 40, None)
    print(f"  Puma 560 M (6x6, {size // 1000} kB of text), numeric:  {rate6:8.1f} submissions/s ({per6 * 1e3:.1f} ms each)")
    print()
    return {"class-like": rate, "all distinct": rate_d, "symbolic proof": rate_s, "sympify baseline": base, "Puma M": rate6}


def _only(problem: ProblemSpec, qids) -> ProblemSpec:
    from dataclasses import replace

    return replace(problem, questions=tuple(problem.question(q) for q in qids))

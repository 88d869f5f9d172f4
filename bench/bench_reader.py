"""The reader: tokenising and parsing answer entries, and checking whole submissions with every entry distinct.

Three figures, each against a baseline measured in the same run:

- tokenising and parsing the entries of a generated class (``parse_formula`` as grading calls it:
  implicit products, degrees, names resolved against Craig 6.7's symbols), against the previous
  reader kept in ``bench/baseline_safeexpr.py``, alternating the two on the same texts;
- checking Craig 6.7 M, V, G submissions in one process (parse + compare + grade, numeric verdicts,
  the garbage collector tuned as `grade`'s workers tune it), every entry of every submission
  distinct so that no memo helps, against the same loop run on a
  baseline revision of the package (``BENCH_READER_BASELINE``, default 382265a, extracted with
  ``git archive``) in a child process, alternating rounds.

The class is generated deterministically (:func:`distinct_submissions`): Craig's closed forms of
eqs. 6.58-6.60 written the ways students write them (term and factor orders, ``*`` or a space,
``^`` or ``**``, c2 / cos(theta2), rate spellings), about a third of the entries made wrong (a sign,
a dropped term, a coefficient), and a number varied where two texts would otherwise coincide.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_check import _extract  # the baseline revision's package, from git

ROOT = Path(__file__).resolve().parent.parent
BASELINE = os.environ.get("BENCH_READER_BASELINE", "382265a")
PROBLEM = ROOT / "problems" / "craig-6.7-planar-rr.yaml"

# Craig 6.7 (eqs. 6.58-6.60), each entry a list of terms (coefficient, factors).
_C2, _S2, _C1, _C12 = "cos(theta2)", "sin(theta2)", "cos(theta1)", "cos(theta1 + theta2)"
_CLOSED = {
    "M": [[[(1, ["l2^2", "m2"]), (2, ["l1", "l2", "m2", _C2]), (1, ["l1^2", "m1"]), (1, ["l1^2", "m2"])],
           [(1, ["l2^2", "m2"]), (1, ["l1", "l2", "m2", _C2])]],
          [[(1, ["l2^2", "m2"]), (1, ["l1", "l2", "m2", _C2])],
           [(1, ["l2^2", "m2"])]]],
    "V": [[[(-1, ["m2", "l1", "l2", _S2, "{qd2}^2"]), (-2, ["m2", "l1", "l2", _S2, "{qd1}", "{qd2}"])]],
          [[(1, ["m2", "l1", "l2", _S2, "{qd1}^2"])]]],
    "G": [[[(1, ["m2", "l2", "g", _C12]), (1, ["m1", "l1", "g", _C1]), (1, ["m2", "l1", "g", _C1])]],
          [[(1, ["m2", "l2", "g", _C12])]]],
}
_SHORT = {_C2: "c2", _S2: "s2", _C1: "c1", _C12: "c12"}
_RATES = (("theta1_dot", "theta2_dot"), ("thetadot1", "thetadot2"), ("qd1", "qd2"), ("theta1dot", "theta2dot"))


def _factor(rng: random.Random, f: str, rates: tuple[str, str], short: bool, power: str) -> str:
    f = f.replace("{qd1}", rates[0]).replace("{qd2}", rates[1])
    if short and f in _SHORT:
        return _SHORT[f]
    return f.replace("^", power)


def _entry(rng: random.Random, terms: list, wrong: bool, bump: int) -> str:
    terms = [(c, list(fs)) for c, fs in terms]
    if wrong:
        kind = rng.randrange(3)
        k = rng.randrange(len(terms))
        if kind == 0:
            terms[k] = (-terms[k][0], terms[k][1])
        elif kind == 1 and len(terms) > 1:
            del terms[k]
        else:
            terms[k] = (terms[k][0] * 3, terms[k][1])
    rates, short = rng.choice(_RATES), rng.random() < 0.3
    power, times = rng.choice(["^", "**"]), rng.choice(["*", " ", "*"])
    rng.shuffle(terms)
    parts = []
    for i, (coef, factors) in enumerate(terms):
        factors = [_factor(rng, f, rates, short, power) for f in factors]
        rng.shuffle(factors)
        if bump and i == 0:  # an equal value written with other numbers: (2*bump)/bump for 2
            factors.insert(0, f"{abs(coef) * (bump + 1)}/{bump + 1}")
        elif abs(coef) != 1:
            factors.insert(0, str(abs(coef)))
        sep = times if times == "*" or not any("(" in f for f in factors) else "*"
        body = sep.join(factors)
        parts.append(("-" if coef < 0 else "") if i == 0 else (" - " if coef < 0 else " + "))
        parts.append(body)
    return "".join(parts)


def distinct_submissions(n: int, seed: int = 0, wrong: float = 0.3) -> list[dict]:
    """``n`` submission documents for Craig 6.7 M, V, G, each entry wrong with probability ``wrong``;
    no entry text occurs twice in the class."""
    rng = random.Random(seed)
    seen: set[str] = set()
    out = []
    for i in range(n):
        answers = {}
        for qid, rows in _CLOSED.items():
            grid = []
            for row in rows:
                cells = []
                for terms in row:
                    is_wrong = rng.random() < wrong
                    text, bump = _entry(rng, terms, is_wrong, 0), 0
                    while text in seen:
                        bump += 1 + rng.randrange(1000)
                        text = _entry(rng, terms, is_wrong, bump)
                    seen.add(text)
                    cells.append(text)
                grid.append(cells)
            answers[qid] = grid if qid == "M" else [r[0] for r in grid]
        out.append({"problem": "craig-6.7-planar-rr", "student": f"s{i:05d}", "answers": answers})
    return out


def _entries(subs: list[dict]) -> list[str]:
    out = []
    for sub in subs:
        for value in sub["answers"].values():
            for item in value:
                out.extend(item if isinstance(item, list) else [item])
    return out


def throughput(n: int, rounds: int = 3, wrong: float = 0.3) -> dict:
    """Submissions per second (best of ``rounds`` over the same ``n`` distinct submissions, each round
    with a fresh reference so no entry is remembered), parse + compare + grade, numeric verdicts."""
    from dataclasses import replace

    from robograde.compare import ProblemReference
    from robograde.grade import grade_submission
    from robograde.parse import parse_submission
    from robograde.spec import ProblemSpec

    try:
        from robograde.limits import tune_collector_for_grading
    except ImportError:  # the baseline revision has no such tuning: it grades with the default collector
        def tune_collector_for_grading():
            return None

    craig = ProblemSpec.from_file(PROBLEM)
    problem = replace(craig, questions=tuple(craig.question(q) for q in ("M", "V", "G")))
    subs = distinct_submissions(n, wrong=wrong)
    rates, statuses = [], None
    for _ in range(rounds):
        ref = ProblemReference(problem)
        warm = distinct_submissions(3, seed=1)  # derive and compile the references; other texts
        for data in warm:
            grade_submission(parse_submission(data, problem, resolver=ref.resolver), ref, symbolic_budget=None)
        tune_collector_for_grading()  # as each grading worker of `grade` does before its first student
        got = []
        start = time.process_time()  # this process's CPU time: other work on the machine counts less
        for i, data in enumerate(subs):
            sub = parse_submission(data, problem, digest=f"d{i}", resolver=ref.resolver)
            result = grade_submission(sub, ref, symbolic_budget=None)
            got.append(tuple(r.verdict.status for r in result.results))
        rates.append(n / (time.process_time() - start))
        statuses = got
    counts: dict[str, int] = {}
    for row in statuses:
        for s in row:
            counts[s] = counts.get(s, 0) + 1
    return {"rate": max(rates), "statuses": counts}


def _parse_rate(parse, texts: list[str], resolve, repeat: int) -> float:
    """Entries per CPU-second: the best of ``repeat`` passes over ``texts``."""
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        for t in texts:
            parse(t, resolve=resolve, degrees=True, implicit=True)
        best = min(best, time.process_time() - start)
    return len(texts) / best


def _tokenize_rate(tokenize, limits, texts: list[str], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        for t in texts:
            tokenize(t, limits, True)
        best = min(best, time.process_time() - start)
    return len(texts) / best


def _child_throughput(pythonpath: Path, n: int, wrong: float) -> dict:
    env = dict(os.environ, PYTHONPATH=f"{pythonpath}{os.pathsep}{ROOT / 'bench'}", OPENBLAS_NUM_THREADS="1")
    done = subprocess.run([sys.executable, str(Path(__file__)), "--throughput", str(n), str(wrong)], env=env,
                          capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(done.stderr[-2000:])
    return json.loads(done.stdout.strip().splitlines()[-1])


def parsing_section(quick: bool) -> None:
    import baseline_safeexpr as old
    from robograde import safeexpr as new
    from robograde.names import NameResolver
    from robograde.spec import ProblemSpec

    texts = _entries(distinct_submissions(150 if quick else 500))
    resolver = NameResolver(ProblemSpec.from_file(PROBLEM))
    hits: set = set()
    resolve = lambda name: resolver(name, hits)  # as NameResolver.parse resolves
    repeat = 3 if quick else 7
    print(f"  {len(texts)} distinct entries of Craig 6.7 M, V, G ({sum(map(len, texts)) / len(texts):.0f} characters on average)")
    rows = []
    for label, run_old, run_new in (
        ("tokenising", lambda: _tokenize_rate(old._tokenize, old.Limits(), texts, 1),
         lambda: _tokenize_rate(new._tokenize, new.Limits(), texts, 1)),
        ("tokenising + parsing (to a Formula)", lambda: _parse_rate(old.parse_formula, texts, resolve, 1),
         lambda: _parse_rate(new.parse_formula, texts, resolve, 1)),
    ):
        before, after = [], []
        for _ in range(repeat):  # alternating, so both see the same load
            before.append(run_old())
            after.append(run_new())
        b, a = max(before), max(after)
        rows.append((label, b, a))
        print(f"  {label:38s} before {b:9.0f} entries/s   after {a:9.0f} entries/s   {a / b:5.2f}x")
    return rows


def run(quick: bool) -> dict:
    print("== reader: tokenising, parsing, and checking submissions whose entries are all distinct (one core)")
    figures = {"parse": parsing_section(quick)[-1][1:], "throughput": {}, "baseline": BASELINE}  # for the summary
    n = 300 if quick else 1000
    rounds = 2 if quick else 3
    with tempfile.TemporaryDirectory() as tmp:
        base = _extract(BASELINE, Path(tmp))
        for wrong, what in ((0.0, "all right"), (0.3, "30% of entries wrong")):
            now, then = [], []
            for _ in range(rounds):  # alternating, so both see the same load
                if base is not None:
                    then.append(_child_throughput(base, n, wrong))
                now.append(_child_throughput(ROOT / "cli", n, wrong))
            a = max(r["rate"] for r in now)
            figures["throughput"][what] = (max(r["rate"] for r in then) if then else None, a)
            statuses = ", ".join(f"{k} {v}" for k, v in sorted(now[-1]["statuses"].items()))
            print(f"  Craig 6.7 M, V, G, {n} distinct submissions, {what} ({statuses} answers), numeric verdicts:")
            if then:
                b = max(r["rate"] for r in then)
                same = "the same" if then[-1]["statuses"] == now[-1]["statuses"] else "DIFFERENT"
                print(f"    {BASELINE}: {b:7.0f} submissions/s   now: {a:7.0f} submissions/s   {a / b:5.2f}x   "
                      f"(target >= 1000/s; verdict counts {same})")
            else:
                print(f"    now: {a:7.0f} submissions/s (target >= 1000/s)")
    print("  (rates in submissions per CPU-second of one process: parse + compare + grade, in process)")
    print()
    return figures


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--throughput":
        print(json.dumps(throughput(int(sys.argv[2]), wrong=float(sys.argv[3]))))
    else:
        sys.path.insert(0, str(ROOT / "bench"))
        run("--quick" in sys.argv)

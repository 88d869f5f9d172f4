"""Batch grading: `grade` of a class with 1 and 2 jobs, and preparing the Puma's references.

The class is tests/class_factory.make_class: deterministic (the same students, files and
bytes on every run: kinds in fixed proportions, names by index), 1,000 students over the
three seed problems (300 with --quick; BENCH_BATCH_STUDENTS=3000 for issue 13's class). One run
with 1 job, then one with 2, in this one process, for each protocol, so that both see about
the same machine load; the ratio is what counts.

"parent writes" is the protocol robograde had before: each worker holds one task and sends
its record to the parent, which signs, writes and fsyncs every record in turn. It is
reproduced here (bench only) by handing each record back and queueing nothing ahead.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import robograde.batch as batch  # noqa: E402
from class_factory import PROBLEMS, make_class  # noqa: E402
from robograde.gradebook import grade_and_report  # noqa: E402

FILES = [str(ROOT / "problems" / f"{p}.yaml") for p in PROBLEMS]


def _run(klass: Path, out: Path, cache: Path, jobs: int, fresh: bool = True) -> tuple[float, float]:
    """(seconds of the whole `grade`, seconds of its grading phase: grade_class, before the reports)."""
    start = time.perf_counter()
    run, _, _ = grade_and_report(FILES, str(klass), str(out), cache_dir=str(cache), jobs=jobs, fresh=fresh)
    return time.perf_counter() - start, run.seconds


def _files(out: Path) -> dict[str, bytes]:
    found = {}
    for root, _, names in os.walk(out):
        for name in names:
            path = Path(root) / name
            found[path.relative_to(out).as_posix()] = path.read_bytes()
    return found


class _ParentWrites:
    """The earlier protocol, for comparison: records go to the parent, one task per worker."""

    def __enter__(self):
        self.saved = batch._handed_over, batch.QUEUED_PER_WORKER
        batch._handed_over = lambda record, store: ("record", record)
        batch.QUEUED_PER_WORKER = 0

    def __exit__(self, *exc):
        batch._handed_over, batch.QUEUED_PER_WORKER = self.saved


def _burn(n: int = 3_000_000) -> int:
    total = 0
    for i in range(n):
        total += i * i
    return total


def _cpu_ceiling() -> float:
    """What two processes get on this machine now: the throughput of two pure-Python loops run
    side by side, over one run alone (2.0 on two idle cores; less when other work holds them)."""
    import multiprocessing

    start = time.perf_counter()
    _burn()
    alone = time.perf_counter() - start
    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_burn) for _ in range(2)]
    start = time.perf_counter()
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join()
    return 2 * alone / (time.perf_counter() - start)


def _interleaved(klass: Path, tmp: Path, cache: Path, tag: str, order) -> dict[int, list[tuple[float, float]]]:
    times: dict[int, list[tuple[float, float]]] = {1: [], 2: []}
    for n, jobs in enumerate(order):
        CEILING.append(_cpu_ceiling())
        times[jobs].append(_run(klass, tmp / f"out-{tag}-{jobs}-{n}", cache, jobs))
    return times


#: The two-process ceilings measured between the runs.
CEILING: list[float] = []


def _line(label: str, times: dict[int, list[tuple[float, float]]], size: int) -> str:
    one, two = (statistics.median(t for t, _ in times[j]) for j in (1, 2))
    g1, g2 = (statistics.median(g for _, g in times[j]) for j in (1, 2))
    return (f"  {label:15} 1 job {one:7.2f} s   2 jobs {two:7.2f} s   ({size / two:4.0f} students/s)   "
            f"2 jobs are {one / two:.2f}x faster;  grading phase {g1:7.2f} s -> {g2:7.2f} s ({g1 / g2:.2f}x), "
            f"reports after it {one - g1:6.2f} s / {two - g2:6.2f} s")


def batch_section(quick: bool) -> dict:
    size = 300 if quick else int(os.environ.get("BENCH_BATCH_STUDENTS", "1000"))  # 3,000: minutes a run
    print(f"== batch grading: {size} students x {len(PROBLEMS)} problems ({', '.join(PROBLEMS)}), {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        make_class(tmp / "class", size=size)
        warm = min(size, 300)  # the references are per problem: a small class fills the cache
        make_class(tmp / "warm", size=warm)
        cache = tmp / "cache"
        cold = _run(tmp / "warm", tmp / "out-cold", cache, jobs=2)
        now = _interleaved(tmp / "class", tmp, cache, "now", (1, 2))  # one of each: a bounded `make bench`
        with _ParentWrites():
            before = _interleaved(tmp / "class", tmp, cache, "before", (1, 2))
        one, two = _files(tmp / "out-now-1-0"), _files(tmp / "out-now-2-1")
        differ = sorted(f for f in set(one) | set(two) if one.get(f) != two.get(f))
        resumed = _run(tmp / "class", tmp / "out-now-2-1", cache, jobs=2, fresh=False)
    print(f"  cold cache, {warm} students, 2 jobs: {cold[0]:6.2f} s")
    print(_line("workers write:", now, size))
    print(_line("parent writes:", before, size) + "   (the protocol before)")
    print(f"  re-run, nothing changed:  {resumed[0]:6.2f} s")
    print(f"  the limit now: two pure-Python loops side by side run {statistics.median(CEILING):.2f}x one alone "
          f"(median of {len(CEILING)}, between the runs; {min(CEILING):.2f}-{max(CEILING):.2f}; 2.00 on two idle cores)")
    print(f"  output files identical for 1 and 2 jobs (all {len(one)}, byte for byte): "
          f"{'yes' if not differ else 'NO: ' + ', '.join(differ[:5])}")
    print()
    med = lambda times: tuple(statistics.median(t for t, _ in times[j]) for j in (1, 2))  # noqa: E731
    return {"students": size, "now": med(now), "before": med(before), "ceiling": statistics.median(CEILING),
            "identical": not differ}


def _rederived_gravity(qref) -> int:
    """The earlier way, for comparison: each wrong-gravity variant derived again (2 s budget each)."""
    import sympy as sp

    from robograde.engine import reference
    from robograde.errors import ResourceLimitError
    from robograde.limits import time_budget
    from robograde.reference import _lambdify

    robot, q, pr = qref.problem_ref.robot, qref.question, qref.problem_ref
    g = tuple(robot.gravity)
    options = [(sp.Integer(0),) * 3, tuple(-x for x in g)]
    magnitude = sp.sqrt(sum(x**2 for x in g))
    for axis in range(3):
        for sign in (1, -1):
            vec = tuple(sign * magnitude if k == axis else sp.Integer(0) for k in range(3))
            if vec not in (g, options[1]):
                options.append(vec)
    built = 0
    for vec in options:
        try:
            with time_budget(2.0, "deriving a likely mistake"):
                _lambdify(pr.symbols, pr.order, reference(replace(robot, gravity=vec), q))
                built += 1
        except ResourceLimitError:
            continue
    return built


def references_section(quick: bool) -> dict:
    """Preparing the Puma 560's references as `grade` does (exact answers, then the likely mistakes
    and normal forms of every question), and the wrong-gravity variants alone, now and re-derived."""
    from robograde.engine.chain import body_poses, chain
    from robograde.engine.newton_euler import dynamics_ne, link_motion
    from robograde.reference import ProblemReference, _gravity_evaluator, gravity_column
    from robograde.spec import ProblemSpec

    problem = ProblemSpec.from_file(ROOT / "problems" / "puma560.yaml")
    for fn in (dynamics_ne, chain, body_poses, link_motion, gravity_column, _gravity_evaluator):
        fn.cache_clear()
    print("== preparing references in `grade`: Puma 560 (6 DOF, numeric), questions "
          + ", ".join(q.id for q in problem.questions))
    start = time.perf_counter()
    pr = ProblemReference(problem)
    qrefs = [pr.question(q.id) for q in problem.questions]
    derived = time.perf_counter() - start
    start = time.perf_counter()
    for qref in qrefs:
        qref.alternatives  # noqa: B018 (a cached property)
    mistakes = time.perf_counter() - start
    start = time.perf_counter()
    for qref in qrefs:
        batch._prepare(qref)  # the rest: normal forms of the small entries
    normal = time.perf_counter() - start
    gravity = [r for r in qrefs if r.question.ask in ("gravity_terms", "joint_torques")]
    count = sum(sum(code.startswith("gravity_") for code, _, _ in r.alternatives) for r in gravity)
    start = time.perf_counter()
    rederived = sum(_rederived_gravity(r) for r in gravity)
    before = time.perf_counter() - start
    print(f"  exact answers:                        {derived:6.2f} s")
    print(f"  likely mistakes (all questions):      {mistakes:6.2f} s   ({count} wrong-gravity variants of G and tau, "
          "from linearity in g)")
    print(f"  normal forms of small entries:        {normal:6.2f} s")
    print(f"  the gravity variants derived again:   {before:6.2f} s   (the way before: {rederived} of {count} within "
          f"their 2 s budgets; {before / max(mistakes, 1e-9):.1f}x the likely mistakes now)")
    print(f"  preparing references in `grade`:      {derived + mistakes + normal:6.2f} s now; "
          f"{derived + before + normal:6.2f} s with the variants derived again")
    print()
    return {"now": derived + mistakes + normal, "before": derived + before + normal}


def run(quick: bool) -> dict:
    """Print both parts; return their figures for the summary of `make bench` (seconds)."""
    return {"grade": batch_section(quick), "references": references_section(quick)}

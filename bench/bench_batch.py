"""Batch grading: `grade` of a class with 1 and 2 jobs, and preparing the Puma's references.

The class is tests/class_factory.make_class: deterministic (the same students, files and
bytes on every run: kinds in fixed proportions, names by index), 1,000 students over the
three seed problems (300 with --quick; BENCH_BATCH_STUDENTS=3000 for issue 13's class). One run
with 1 job, then one with 2, for each protocol, so that both see about the same machine load.

Each run is a `grade` in a process of its own, as a user runs it (start-up, reading the cached
references and drawing the class report's plots included: nothing is left over from a run
before). It reports its CPU time: the parent process's, split into the part spent while worker
processes run beside it (the worker pool, the parallel rendering) and the rest, which no number
of cores shortens (the serial part: start-up, scanning the class, fingerprints, reading the
records back, the summaries, writing the files), and its children's. Under load the wall-clock
ratio says little (the 2-job run gets what the other work leaves it: its CPU over its wall clock
is printed too); the serial part's share s of the 1-job run's CPU says what two idle cores could
give at most (Amdahl: 1 / (s + (1 - s) / 2)), and the CPU the 2-job run spends over the 1-job
run's says how much work running in parallel adds.

"parent writes" is the protocol robograde had before: each worker holds one task and sends
its record to the parent, which signs, writes and fsyncs every record in turn. It is
reproduced here (bench only) by handing each record back and queueing nothing ahead.
"""

from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import robograde.batch as batch  # noqa: E402
from class_factory import PROBLEMS, make_class  # noqa: E402
from helpers import output_files  # noqa: E402

FILES = [str(ROOT / "problems" / f"{p}.yaml") for p in PROBLEMS]


def _cpu() -> tuple[float, float]:
    """(CPU seconds of this process, of its children that have ended), user + system."""
    me, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime, children.ru_utime + children.ru_stime


def _one(klass: str, out: str, cache: str, jobs: int, fresh: bool, parent_writes: bool) -> dict:
    """One `grade` in this (fresh) process: its CPU split (see the module docstring) and its grading phase."""
    import robograde.forked as forked
    from robograde.gradebook import grade_and_report

    beside = [0.0]  # parent CPU while workers run beside it

    def counted(fn):
        def call(*args, **kw):
            before = _cpu()[0]
            try:
                return fn(*args, **kw)
            finally:
                beside[0] += _cpu()[0] - before
        return call

    batch._Pool.run = counted(batch._Pool.run)
    forked.fork_map = counted(forked.fork_map)
    if parent_writes:
        batch._handed_over = lambda record, store: ("record", record)
        batch.QUEUED_PER_WORKER = 0
    run, _, _ = grade_and_report(FILES, klass, out, cache_dir=cache, jobs=jobs, fresh=fresh)
    parent, children = _cpu()
    return {"parent": parent, "beside": beside[0], "children": children, "grading": run.seconds}


def _run(klass: Path, out: Path, cache: Path, jobs: int, fresh: bool = True, parent_writes: bool = False) -> dict:
    """A `grade` in a process of its own: its wall-clock seconds (start-up included) and CPU split (:func:`_one`)."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, __file__, "--one", json.dumps([str(klass), str(out), str(cache), jobs, fresh,
                                                                          parent_writes])],
                          capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "cli")})
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise RuntimeError(f"grade --jobs {jobs} failed: {done.stderr.strip()[-2000:]}")
    return {"wall": wall, **json.loads(done.stdout.strip().splitlines()[-1])}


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


#: The two-process ceilings measured between the runs, and the 1-minute load averages.
CEILING: list[float] = []
LOAD: list[float] = []


def _pair(klass: Path, tmp: Path, cache: Path, tag: str, parent_writes: bool = False) -> dict[int, dict]:
    """A run with 1 job, then one with 2 (each in its own process)."""
    runs = {}
    for n, jobs in enumerate((1, 2)):
        CEILING.append(_cpu_ceiling())
        LOAD.append(os.getloadavg()[0])
        runs[jobs] = _run(klass, tmp / f"out-{tag}-{jobs}-{n}", cache, jobs, parent_writes=parent_writes)
    LOAD.append(os.getloadavg()[0])
    return runs


def amdahl(runs: dict[int, dict]) -> dict:
    """The CPU account of a pair of runs: the 1-job run's CPU (``t1``, parent and children), the
    2-job run's (``t2``) and its serial part (parent CPU with no worker beside it), the serial
    part's share ``s`` of T1, the speed-up two idle cores could give at most (``amdahl`` =
    1 / (s + (1 - s) / 2)), and the cores the 2-job run had on average (``cores``: its CPU over
    its wall clock; 2 at most, less when other work holds the machine)."""
    one, two = runs[1], runs[2]
    t1, t2 = one["parent"] + one["children"], two["parent"] + two["children"]
    serial = two["parent"] - two["beside"]
    share = serial / t1
    return {"t1": t1, "t2": t2, "serial": serial, "share": share, "amdahl": 1 / (share + (1 - share) / 2),
            "cores": t2 / two["wall"]}


def _line(label: str, runs: dict[int, dict], size: int) -> str:
    one, two = runs[1], runs[2]
    return (f"  {label:15} 1 job {one['wall']:7.2f} s   2 jobs {two['wall']:7.2f} s   ({size / two['wall']:4.0f} students/s)   "
            f"2 jobs are {one['wall'] / two['wall']:.2f}x faster (wall clock);  grading phase {one['grading']:7.2f} s -> "
            f"{two['grading']:7.2f} s ({one['grading'] / two['grading']:.2f}x)")


def _cpu_lines(runs: dict[int, dict]) -> list[str]:
    one, two = runs[1], runs[2]
    a = amdahl(runs)
    return [f"    CPU, 1 job:  parent {one['parent']:6.2f} s, children {one['children']:7.2f} s: T1 = {a['t1']:7.2f} s",
            f"    CPU, 2 jobs: parent {two['parent']:6.2f} s ({two['beside']:.2f} s of it beside the workers, "
            f"{a['serial']:.2f} s alone), children {two['children']:7.2f} s: {a['t2']:7.2f} s in all "
            f"({a['t2'] / a['t1']:.2f}x T1), on {a['cores']:.2f} cores on average (its CPU / its wall clock)",
            f"    serial part {a['serial']:.2f} s = {100 * a['share']:.1f}% of T1: Amdahl bound on 2 idle cores "
            f"{a['amdahl']:.2f}x (>= 1.7x needs <= 17.6%)"]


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
        now = _pair(tmp / "class", tmp, cache, "now")  # one of each: a bounded `make bench`
        before = _pair(tmp / "class", tmp, cache, "before", parent_writes=True)
        one, two = output_files(tmp / "out-now-1-0"), output_files(tmp / "out-now-2-1")
        differ = sorted(f for f in set(one) | set(two) if one.get(f) != two.get(f))
        resumed = _run(tmp / "class", tmp / "out-now-2-1", cache, jobs=2, fresh=False)
    print(f"  cold cache, {warm} students, 2 jobs: {cold['wall']:6.2f} s")
    print(_line("workers write:", now, size))
    print("\n".join(_cpu_lines(now)))
    print(_line("parent writes:", before, size) + "   (the protocol before)")
    print("\n".join(_cpu_lines(before)))
    print(f"  re-run, nothing changed:  {resumed['wall']:6.2f} s")
    print(f"  the limit now: two pure-Python loops side by side run {statistics.median(CEILING):.2f}x one alone "
          f"(median of {len(CEILING)}, between the runs; {min(CEILING):.2f}-{max(CEILING):.2f}; 2.00 on two idle cores); "
          f"1-minute load {min(LOAD):.2f}-{max(LOAD):.2f}")
    print(f"  output files identical for 1 and 2 jobs (all {len(one)}, byte for byte): "
          f"{'yes' if not differ else 'NO: ' + ', '.join(differ[:5])}")
    print()
    walls = lambda runs: (runs[1]["wall"], runs[2]["wall"])  # noqa: E731
    return {"students": size, "now": walls(now), "before": walls(before), "ceiling": statistics.median(CEILING),
            "identical": not differ, "cpu": amdahl(now), "cpu_before": amdahl(before), "load": max(LOAD)}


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


if __name__ == "__main__" and sys.argv[1:2] == ["--one"]:  # one run of `grade`, in a process of its own (see _run)
    print(json.dumps(_one(*json.loads(sys.argv[2]))))

"""Kinematic and Cartesian questions on real arms (issue 13), before -> after in one run.

Rows:
- ``solve --at`` with every value given, as a process, on a 7-joint arm (Panda-like modified
  DH rows, numeric masses): transforms, velocities, accelerations, J, Jd, M_x, V_x, G_x. After:
  the numeric path (engine.numeric_kinematics). Before: the same command with that path
  switched off (symbolic derivation, then substitution), each question cut at ``--cut`` s.
- symbolic derivations (engine.reference, as ``check`` uses them) of kinematic quantities on
  two 6-joint arms: the bundled numeric Puma 560 and a Puma-like arm with symbolic lengths;
  also a 6-joint arm with generic (not 0 / 90 degree) twists, the hard case.
- the readable 6-DOF key: ``robograde solve problems/puma560.yaml`` as a process.

The old paths take minutes on some questions; every "before" figure is cut (``--cut``, 60 s by
default, 30 s with ``--quick``) and printed as "> 60 s (cut)", so the section ends in bounded time.
The old ``solve --at`` path is run on a few questions only (``BEFORE_QUESTIONS``).
"""

from __future__ import annotations

import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
PYTHON = sys.executable

KINEMATIC_QUESTIONS = [
    {"id": "T0N", "ask": "transform", "from": "N", "to": 0},
    {"id": "wN", "ask": "angular_velocity", "link": "N", "frame": "N"},
    {"id": "vN", "ask": "linear_velocity", "link": "N", "frame": 0},
    {"id": "aN", "ask": "linear_acceleration", "link": "N", "frame": "N"},
    {"id": "wdN", "ask": "angular_acceleration", "link": "N", "frame": 0},
    {"id": "acN", "ask": "com_acceleration", "link": "N", "frame": 0},
    {"id": "J0", "ask": "jacobian", "frame": 0},
    {"id": "JN", "ask": "jacobian", "frame": "N"},
    {"id": "Jd0", "ask": "jacobian_derivative", "frame": 0},
    {"id": "JdN", "ask": "jacobian_derivative", "frame": "N"},
]
CARTESIAN_QUESTIONS = [
    {"id": "Mx", "ask": "cartesian_mass_matrix", "frame": 0, "rows": [0, 1, 2, 3, 4, 5]},
    {"id": "Vx", "ask": "cartesian_velocity_terms", "frame": 0, "rows": [0, 1, 2, 3, 4, 5]},
    {"id": "Gx", "ask": "cartesian_gravity_terms", "frame": 0, "rows": [0, 1, 2, 3, 4, 5]},
]


def _questions(n: int, specs) -> list[dict]:
    out = []
    for spec in specs:
        q = {k: (n if v == "N" else v) for k, v in spec.items()}
        q["points"] = 1
        out.append(q)
    return out


def seven_joint_arm(path: Path) -> Path:
    """A Panda-like 7-joint arm (modified DH rows as published for the Franka Panda; made-up masses)."""
    rows = [(0, 0, 0.333), ("-90deg", 0, 0), ("90deg", 0, 0.316), ("90deg", 0.0825, 0), ("-90deg", -0.0825, 0.384),
            ("90deg", 0, 0), ("90deg", 0.088, 0)]
    data = {
        "id": "seven-joint", "title": "seven-joint arm (Panda-like DH)", "convention": "modified",
        "joints": [{"type": "revolute", "variable": f"theta{k}", "alpha": al, "a": a, "d": d, "theta": f"theta{k}"}
                   for k, (al, a, d) in enumerate(rows, start=1)],
        "links": [{"mass": round(3.0 - 0.35 * k, 3), "com": [0.01 * k, -0.02, 0.03], "inertia": [0.02, 0.025, 0.01]}
                  for k in range(7)],
        "gravity": [0, 0, -9.81], "tool": {"position": [0, 0, 0.107]},
        "questions": _questions(7, KINEMATIC_QUESTIONS) + _questions(7, CARTESIAN_QUESTIONS),
    }
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _at(n: int) -> list[str]:
    out = []
    for k in range(1, n + 1):
        out += [f"--at=theta{k}={0.3 * k - 1.0:.2f}", f"--at=theta{k}_dot={0.5 - 0.15 * k:.2f}",
                f"--at=theta{k}_ddot={0.2 * k - 0.6:.2f}"]
    return out


#: ``robograde`` with a switch of robograde.solving set first: the path before this work
_OLD = ("import sys; import robograde.solving as s; s.{switch}; "
        "from robograde.commands import cli; sys.exit(cli.main(sys.argv[1:], prog_name='robograde'))")
_OLD_PATH = _OLD.format(switch="KINEMATIC_ASKS = frozenset()")  # kinematic answers derived symbolically, then substituted
_OLD_KEY = _OLD.format(switch="READABLE_PARTS = False")  # tau derived and simplified on its own


#: the questions the old solve --at path is run on (it is cut at ``cut`` seconds each)
BEFORE_QUESTIONS = {False: ["T0N", "J0", "Mx"], True: ["T0N", "Mx"]}

CPU: dict[str, float] = {}  # the last process's CPU seconds (user + system), robust to a loaded machine


def _process(args, old: bool | str, cut: float) -> tuple[float | None, int]:
    """(wall seconds or None if cut, exit code); CPU["last"] is its CPU time. ``old``: the old path's
    program (True: the symbolic kinematics)."""
    program = _OLD_PATH if old is True else old
    command = [PYTHON, "-c", program, *args] if old else [PYTHON, "-m", "robograde", *args]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    try:
        done = subprocess.run(command, capture_output=True, timeout=cut, check=False, env={**os.environ, "PYTHONHASHSEED": "0"})
    except subprocess.TimeoutExpired:
        CPU["last"] = math.nan
        return None, -1
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU["last"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, done.returncode


def _show(seconds: float | None, cut: float) -> str:
    if seconds is None:
        return f"> {cut:.0f} s (cut)"
    return f"{seconds:.2f} s (cpu {CPU['last']:.2f})"


def solve_at_section(tmp: Path, quick: bool, cut: float) -> dict:
    arm = seven_joint_arm(tmp / "seven.yaml")
    print("== kinematic and Cartesian questions, solve --at with every value given, 7-joint arm (process)")
    import_s, _ = _process(["--help"], old=False, cut=60)
    print(f"  process start-up (robograde --help): {import_s:.2f} s")
    floor = []  # the yardstick: a process that only imports what the numeric path needs
    for _ in range(1 if quick else 5):
        _process([], old="import sympy, numpy", cut=60)
        floor.append(CPU["last"])
    print(f"  yardstick, python -c 'import sympy, numpy' (best of {len(floor)}): cpu {min(floor):.2f} s")
    data = yaml.safe_load(arm.read_text())
    at = _at(7)
    after, rc = _process(["solve", str(arm), *at], old=False, cut=cut)
    print(f"  all {len(data['questions'])} questions in one call, numeric path: {_show(after, cut)} (exit {rc})")
    print(f"  {'question':10} {'before (symbolic, then substituted)':>36} {'after (numeric, best of 5)':>22} {'ratio':>8}")
    # one question of each kind (all 13 are answered in the one call above)
    chosen = ["T0N", "vN", "J0", "JdN", "Mx"] if quick else ["T0N", "vN", "aN", "J0", "JdN", "Mx", "Gx"]
    figures = {"cut": cut, "all in one call": after, "after": {}, "after cpu": {}, "before": {}}
    for qid in chosen:
        # the best of five processes (one with --quick), as timeit advises: other work on this shared
        # machine only ever slows a run down (the same process's CPU time varies up to 2x from minute to minute)
        runs = []
        for _ in range(1 if quick else 5):
            wall, _ = _process(["solve", str(arm), "-q", qid, *at], old=False, cut=cut)
            runs.append((CPU["last"], wall))
        runs.sort(key=lambda r: (math.isnan(r[0]), r[0]))
        new_cpu, new = runs[0]
        CPU["last"] = new_cpu
        new_text = _show(new, cut)
        figures["after"][qid], figures["after cpu"][qid] = new, new_cpu
        if qid not in BEFORE_QUESTIONS[quick]:
            print(f"  {qid:10} {'(not run)':>36} {new_text:>22} {'-':>8}", flush=True)
            continue
        old, _ = _process(["solve", str(arm), "-q", qid, *at], old=True, cut=cut)
        figures["before"][qid] = old
        # CPU ratio where both finished (the machine is shared); wall-clock bound where the old one was cut
        ratio = f">{cut / new:.0f}x" if old is None and new else (f"{CPU['last'] / new_cpu:.1f}x" if new else "-")
        print(f"  {qid:10} {_show(old, cut):>36} {new_text:>22} {ratio:>8}", flush=True)
    print()
    return figures


def symbolic_section(tmp: Path, quick: bool, cut: float) -> dict:
    """Each derivation timed in this process; the old ones cut at ``cut`` s (printed "> cut")."""
    import importlib

    import sympy as sp
    from robograde.engine import reference
    from robograde.engine.chain import body_poses, chain
    from robograde.engine.newton_euler import link_motion
    from robograde.errors import ResourceLimitError
    from robograde.limits import time_budget
    from robograde.spec import ProblemSpec
    from sympy.core.cache import clear_cache

    jacobian_module = importlib.import_module("robograde.engine.jacobian")
    print("== symbolic derivation of kinematic quantities (engine.reference, as check uses it), 6-joint arms")
    print("   before: Jd by differentiating ^kJ; after: Jd from w x z and the recursion's velocities")
    puma = yaml.safe_load((ROOT / "problems" / "puma560.yaml").read_text())
    puma["tool"] = {"position": [0, 0, 0.1]}
    symbolic = {
        "id": "puma-symbolic", "title": "Puma-like arm, symbolic lengths", "convention": "modified",
        "parameters": {n: {"positive": True} for n in ("a2", "a3", "d3", "d4", "l6")},
        "joints": [{"type": "revolute", "variable": f"theta{k}", "alpha": al, "a": a, "d": d, "theta": f"theta{k}"}
                   for k, (al, a, d) in enumerate([(0, 0, 0), ("-90deg", 0, 0), (0, "a2", "d3"), ("-90deg", "a3", "d4"),
                                                   ("90deg", 0, 0), ("-90deg", 0, 0)], start=1)],
        "links": [{"mass": 1, "com": [0, 0, 0], "inertia": 0}] * 6,
        "gravity": [0, 0, -9.81], "tool": {"position": [0, 0, "l6"]},
    }
    generic = {
        "id": "generic6", "title": "generic twists", "convention": "standard",
        "joints": [{"type": "revolute", "variable": f"theta{k}", "theta": f"theta{k}", "d": d, "a": a, "alpha": al}
                   for k, (d, a, al) in enumerate([(0.3, 0.1, 0.7), (0.05, 0.4, -0.4), (-0.1, 0.35, 1.2), (0.2, 0.02, -1.1),
                                                   (0.01, 0.05, 0.9), (0.1, 0.01, 0.3)], start=1)],
        "links": [{"mass": 1, "com": [0.01, 0.02, 0.03], "inertia": [0.01, 0.02, 0.03]}] * 6,
        "gravity": [0, 0, -9.81], "tool": {"position": [0, 0, 0.1]},
    }
    arms = [("Puma 560 (numeric)", puma), ("Puma-like (symbolic lengths)", symbolic)]
    if quick:
        print("   (--quick: the arm with generic twists, the hard case, only in the full run)")
    else:
        arms.append(("generic twists (numeric, standard DH)", generic))
    print(f"  {'arm':38} {'question':8} {'before s':>9} {'ops':>9} {'after s':>8} {'ops':>9}")
    figures: dict = {"cut": cut}
    for label, data in arms:
        data = dict(data, questions=_questions(6, KINEMATIC_QUESTIONS))
        spec = ProblemSpec.from_mapping(data)
        worst = {False: 0.0, True: 0.0}
        was_cut = False
        for q in spec.questions:
            row = []
            for analytic in (False, True):
                if not analytic and was_cut:
                    row += [math.nan, 0]  # an earlier old derivation of this arm was cut: minutes, not run again
                    continue
                jacobian_module.ANALYTIC_DERIVATIVE = analytic
                for fn in (chain, body_poses, link_motion):
                    fn.cache_clear()
                clear_cache()  # sympy's own: each derivation from scratch
                start = time.perf_counter()
                try:
                    with time_budget(None if analytic else cut, "the old derivation"):
                        m = reference(spec.robot, q)
                except ResourceLimitError:
                    clear_cache()
                    was_cut = True
                    row += [math.inf, 0]
                    continue
                seconds = time.perf_counter() - start
                worst[analytic] = max(worst[analytic], seconds)
                row += [seconds, sum(sp.count_ops(e) for e in m)]
            before = f"{'> %.0f' % cut if row[0] == math.inf else ('-' if math.isnan(row[0]) else '%.2f' % row[0]):>9}"
            print(f"  {label:38} {q.id:8} {before} {row[1]:9d} {row[2]:8.2f} {row[3]:9d}", flush=True)
        jacobian_module.ANALYTIC_DERIVATIVE = True
        slowest = f"> {cut:.0f} (cut)" if was_cut else f"{worst[False]:.2f}"
        print(f"  {label:38} {'slowest':8} {slowest:>9} {'':9} {worst[True]:8.2f}   (target <= 10 s)")
        figures[label] = {"before": None if was_cut else worst[False], "after": worst[True]}
    print()
    return figures


def readable_key_section(quick: bool, cut: float) -> dict:
    print("== readable 6-DOF key: robograde solve problems/puma560.yaml (process; before: tau derived and tidied alone)")
    args = ["solve", str(ROOT / "problems" / "puma560.yaml")]
    befores, afters = [], []
    for _ in range(1):  # tens of seconds each: one round
        before, _ = _process(args, old=_OLD_KEY, cut=cut)
        before_text, before_cpu = _show(before, cut), CPU["last"]
        after, rc = _process(args, old=False, cut=cut)
        befores.append(before), afters.append(after)
        after_cpu = CPU["last"]
        ratio = f"{before_cpu / CPU['last']:.2f}x cpu" if before else "-"
        print(f"  before {before_text}  after {_show(after, cut)}  {ratio}  (exit {rc}; target <= 10 s)")
    print()
    worst = lambda xs: None if None in xs else max(xs)  # noqa: E731 (a cut run counts as the slowest)
    return {"cut": cut, "before": worst(befores), "after": worst(afters), "after cpu": after_cpu}


def run(quick: bool, cut: float | None = None) -> dict:
    """Print the section; return {"solve --at": ..., "symbolic": ..., "key": ...} (seconds; None: cut)."""
    cut = cut or (30.0 if quick else 60.0)
    with tempfile.TemporaryDirectory() as tmp:
        return {"solve --at": solve_at_section(Path(tmp), quick, cut),
                "symbolic": symbolic_section(Path(tmp), quick, cut),
                "key": readable_key_section(quick, 2 * cut)}


if __name__ == "__main__":
    run("--quick" in sys.argv)

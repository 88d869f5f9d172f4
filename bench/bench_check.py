"""`check` side by side with a baseline version: median wall time of `robograde check` processes.

The baseline is another git revision of this repository (default: ``BENCH_BASELINE`` or the
revision before the verdict work, 7ed7bc6), extracted with ``git archive`` into a temporary
folder and run with the same Python and the same installed libraries, alternating with the
current tree so that both see the same machine load. Prints medians and the ratio.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BASELINE = os.environ.get("BENCH_BASELINE", "7ed7bc6")

CASES = [
    ("craig-6.7-planar-rr", "solutions/craig-6.7-planar-rr/correct-expanded.yaml"),
    ("craig-6.7-planar-rr", "solutions/craig-6.7-planar-rr/mistake-M-doubled.yaml"),
    ("seed-q3-pr-cartesian", "solutions/seed-q3-pr-cartesian.yaml"),
    ("puma560-arm3", "solutions/puma560-arm3/correct-hand-derived.yaml"),
]


def _extract(rev: str, into: Path) -> Path | None:
    try:
        data = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "cli"], capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        print(f"  (no baseline: cannot extract {rev}: {exc})")
        return None
    archive = into / "base.tar"
    archive.write_bytes(data)
    with tarfile.open(archive) as tar:
        tar.extractall(into, filter="data")
    return into / "cli"


def _time(pythonpath: Path, problem: str, submission: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(pythonpath), OPENBLAS_NUM_THREADS="1")
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "robograde", "check", f"problems/{problem}.yaml", submission, "-f", "json"],
                   cwd=ROOT, env=env, capture_output=True)
    return time.perf_counter() - start


def run(quick: bool) -> dict | None:
    print(f"== check as a process, current tree vs {BASELINE} (median of alternating runs)")
    rounds = 2 if quick else 3
    cases = [c for c in CASES if (ROOT / c[1]).exists()]
    with tempfile.TemporaryDirectory() as tmp:
        base = _extract(BASELINE, Path(tmp))
        if base is None:
            return None
        ratios, figures = [], {}
        for problem, sub in cases:
            now, then = [], []
            for _ in range(rounds):
                then.append(_time(base, problem, sub))
                now.append(_time(ROOT / "cli", problem, sub))
            a, b = statistics.median(now), statistics.median(then)
            ratios.append(a / b)
            figures[sub] = (b, a)
            print(f"  {sub:60s} now {a:6.2f} s   {BASELINE} {b:6.2f} s   ratio {a / b:4.2f}")
        print(f"  median ratio over the cases: {statistics.median(ratios):.2f} (issue 8's bound: at most 1.20)")
    print()
    return {"baseline": BASELINE, "cases": figures, "median ratio": statistics.median(ratios)}

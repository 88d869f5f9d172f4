"""Batch grading: wall time for a class of 300 over the bundled seed problems, cold and warm cache, 1 and 2 jobs."""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from class_factory import PROBLEMS, make_class  # noqa: E402
from robograde.gradebook import grade_and_report  # noqa: E402


def _run(klass: Path, out: Path, cache: Path, jobs: int) -> float:
    files = [str(ROOT / "problems" / f"{p}.yaml") for p in PROBLEMS]
    start = time.perf_counter()
    grade_and_report(files, str(klass), str(out), cache_dir=str(cache), jobs=jobs, fresh=True)
    return time.perf_counter() - start


def run(quick: bool) -> None:
    size = 60 if quick else 300
    print(f"== batch grading: {size} students x {len(PROBLEMS)} problems ({', '.join(PROBLEMS)})")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        make_class(tmp / "class", size=size)
        cache = tmp / "cache"
        cold = _run(tmp / "class", tmp / "out-cold", cache, jobs=2)
        warm2 = _run(tmp / "class", tmp / "out-2", cache, jobs=2)
        warm1 = _run(tmp / "class", tmp / "out-1", cache, jobs=1)
        start = time.perf_counter()
        grade_and_report([str(ROOT / "problems" / f"{p}.yaml") for p in PROBLEMS], str(tmp / "class"), str(tmp / "out-2"),
                         cache_dir=str(cache), jobs=2)
        resumed = time.perf_counter() - start
        same = (tmp / "out-1" / "grades.csv").read_bytes() == (tmp / "out-2" / "grades.csv").read_bytes()
    print(f"  cold cache, 2 jobs:       {cold:6.2f} s")
    print(f"  warm cache, 2 jobs:       {warm2:6.2f} s   ({size / warm2:.0f} students/s)")
    print(f"  warm cache, 1 job:        {warm1:6.2f} s   (2 jobs are {warm1 / warm2:.2f}x faster; {os.cpu_count()} cores)")
    print(f"  re-run, nothing changed:  {resumed:6.2f} s")
    print(f"  grades.csv identical for 1 and 2 jobs: {same}")
    print()

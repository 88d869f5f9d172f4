"""Per-student versions: a class of 150 (60 with --quick) on Craig 6.7 with l1 and l2 varied, against the same class
without variants (the acceptance bound is 3x). Both warm-cache, 2 jobs; figures and the ratio printed."""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from class_factory import make_craig_class, varied_craig_problem  # noqa: E402
from robograde.gradebook import grade_and_report  # noqa: E402
from robograde.spec import ProblemSpec  # noqa: E402
from robograde.variants import formula_text, variant  # noqa: E402

SECRET = b"robograde bench: a course secret of enough length"


def _grade(problem: Path, klass: Path, out: Path, cache: Path, secret: bytes | None) -> float:
    start = time.perf_counter()
    grade_and_report([str(problem)], str(klass), str(out), cache_dir=str(cache), jobs=2, fresh=True, secret=secret)
    return time.perf_counter() - start


def run(quick: bool) -> dict:
    size = 60 if quick else 150
    print(f"== per-student versions: {size} students on Craig 6.7 (l1, l2 varied on a 21 x 21 grid), 2 jobs")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        plain = ROOT / "problems" / "craig-6.7-planar-rr.yaml"
        varied = varied_craig_problem(tmp / "craig-varied.yaml")
        spec = ProblemSpec.from_file(varied)
        versions = {}

        def version_of(student):
            v = variant(spec, SECRET, student)
            versions[student] = v.label
            return {name: formula_text(value) for name, value in v.values}

        make_craig_class(tmp / "plain", size)
        make_craig_class(tmp / "varied", size, version_of)
        cache = tmp / "cache"
        cold_plain = _grade(plain, tmp / "plain", tmp / "out-p0", cache, None)
        cold_varied = _grade(varied, tmp / "varied", tmp / "out-v0", cache, SECRET)
        warm = (1,)  # one warm run each, compared with the cold one (a bounded `make bench`)
        plain_s = min(_grade(plain, tmp / "plain", tmp / f"out-p{k}", cache, None) for k in warm)
        varied_s = min(_grade(varied, tmp / "varied", tmp / f"out-v{k}", cache, SECRET) for k in warm)
        same = (tmp / f"out-v{warm[-1] - 1}" / "grades.csv").read_bytes() == (tmp / f"out-v{warm[-1]}" / "grades.csv").read_bytes()
        header = (tmp / "out-v1" / "grades.csv").read_text().splitlines()[0]
    print(f"  distinct versions in the class: {len(set(versions.values()))} of {size} students")
    print(f"  cold cache: without variants {cold_plain:6.2f} s, with variants {cold_varied:6.2f} s")
    print(f"  without variants:          {plain_s:6.2f} s   ({size / plain_s:.0f} students/s)")
    print(f"  with variants:             {varied_s:6.2f} s   ({size / varied_s:.0f} students/s)")
    print(f"  ratio with / without:      {varied_s / plain_s:6.2f}x  (acceptance: at most 3x; {os.cpu_count()} cores)")
    print(f"  grades.csv identical across runs: {same}; its variant column: {header.split(',')[-1]}")
    print()
    return {"plain": plain_s, "varied": varied_s, "identical": same}


if __name__ == "__main__":
    run("--quick" in sys.argv)

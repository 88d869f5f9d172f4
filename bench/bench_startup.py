"""Start-up and the cache: `robograde check` as a process, against `python -c "import numpy"`.

Rows (medians of alternating runs, so every row sees the same machine load): the numpy import
(the baseline), `robograde --help`, a first check of Craig 6.7 (empty cache), a repeated check of
it (remembered), a first check of the 6-DOF Puma 560 (empty cache) and a check of another Puma
submission with its reference cached; then, in this process, reading the Puma's cached
reference against deriving it, and against reading the same answers from printed text (how the
cache stored them before).
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CRAIG = ("problems/craig-6.7-planar-rr.yaml", "solutions/craig-6.7-planar-rr/correct-expanded.yaml")
PUMA = "problems/puma560.yaml"


def _run(argv: list[str], env: dict) -> float:
    start = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, env=env, capture_output=True)
    return time.perf_counter() - start


def _puma_submissions(folder: Path, env: dict) -> tuple[Path, Path]:
    """Two Puma submissions: the blank template, and the template with one answer written in."""
    blank = folder / "puma-blank.yaml"
    subprocess.run([sys.executable, "-m", "robograde", "template", PUMA, "-o", str(blank)], cwd=ROOT, env=env, check=True,
                   capture_output=True)
    text = blank.read_text()
    other = folder / "puma-other.yaml"
    other.write_text(text + "\n# another submission\n")
    return blank, other


def _heavy_submissions(folder: Path) -> tuple[Path, Path, Path]:
    """Puma arm3 submissions: a light correct one, and two (differing in a comment) whose M[3,3] is
    correct but costly to prove: plus (m2 + m3 + a2 + d3 + z3c)^12 minus its expansion."""
    import sympy as sp
    import yaml

    data = yaml.safe_load((ROOT / "solutions/puma560-arm3/correct-hand-derived.yaml").read_text())
    light = folder / "arm3-light.yaml"
    light.write_text(yaml.safe_dump(data))
    data["answers"] = {"M": data["answers"]["M"]}
    m2, m3, a2, d3, z3c = sp.symbols("m2 m3 a2 d3 z3c")
    expanded = str(sp.expand((m2 + m3 + a2 + d3 + z3c) ** 12)).replace("**", "^")
    data["answers"]["M"][2][2] += f" + (m2 + m3 + a2 + d3 + z3c)^12 - ({expanded})"
    heavy = folder / "arm3-heavy.yaml"
    heavy.write_text(yaml.safe_dump(data))
    again = folder / "arm3-heavy-again.yaml"
    again.write_text(heavy.read_text() + "# the same answers, another file\n")
    return light, heavy, again


def _read_vs_derive(quick: bool) -> dict:
    import sympy as sp

    from robograde.refcache import ReferenceCache
    from robograde.safeexpr import Limits, parse_formula
    from robograde.spec import ProblemSpec

    spec = ProblemSpec.from_file(ROOT / PUMA)
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        ref, _ = ReferenceCache(tmp).reference(spec)
        derive = time.perf_counter() - start
        size = sum(f.stat().st_size for f in Path(tmp).glob("*.json"))
        reads = []
        for _ in range(3 if quick else 7):
            start = time.perf_counter()
            _, hit = ReferenceCache(tmp).reference(spec)
            reads.append(time.perf_counter() - start)
        read = statistics.median(reads)
        assert hit
    # the former form: every entry printed (sympy's sstr) and read back with the whitelist parser
    symbols = spec.robot.symbols()
    limits = Limits(max_chars=50_000_000, max_tokens=20_000_000, max_depth=10_000, max_int_digits=400, max_exponent=10_000)
    start = time.perf_counter()
    texts = [sp.sstr(e) for m in ref.exact.values() for e in m]
    write_text = time.perf_counter() - start
    start = time.perf_counter()
    for t in texts:
        parse_formula(t, limits=limits).to_sympy(symbols, exact=True)
    read_text = time.perf_counter() - start
    chars = sum(map(len, texts))
    print(f"  Puma 560 reference: derive and write {derive:6.2f} s; read {read * 1e3:7.1f} ms ({size / 1e3:.0f} kB); "
          f"read / derive {read / derive:.3f}")
    print(f"  the same answers as printed text ({chars / 1e6:.2f} MB): print {write_text:5.2f} s, read {read_text:5.2f} s "
          f"(text read / derive {read_text / derive:.1f}; serial read is {read_text / read:.0f}x faster)")
    return {"derive": derive, "read": read, "read text": read_text, "kB": size / 1e3}


def run(quick: bool) -> dict:
    """Print the section; return the medians in seconds by row key ("numpy", "craig again", ...) and,
    under "cache", the Puma reference's read and derive seconds."""
    print("== start-up: robograde as a process against `python -c \"import numpy\"` (median of alternating runs)")
    rounds = 3 if quick else 4
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"), OPENBLAS_NUM_THREADS="1",
                   ROBOGRADE_CACHE_KEY_FILE=str(folder / "key"), XDG_CACHE_HOME=str(folder / "xdg"))
        blank, other = _puma_submissions(folder, env)
        robograde = [sys.executable, "-m", "robograde"]
        light, heavy, heavy_again = _heavy_submissions(folder)
        arm3 = "problems/puma560-arm3.yaml"
        rows: dict[str, list[float]] = {k: [] for k in ("numpy", "help", "craig first", "craig again", "puma first", "puma cached",
                                                        "proof decided", "proof remembered")}
        for i in range(rounds):
            cache = folder / f"cache-{i}"
            rows["numpy"].append(_run([sys.executable, "-c", "import numpy"], env))
            rows["help"].append(_run([*robograde, "--help"], env))
            rows["craig first"].append(_run([*robograde, "check", *CRAIG, "--cache", str(cache)], env))
            rows["craig again"].append(_run([*robograde, "check", *CRAIG, "--cache", str(cache)], env))
            if i < (1 if quick else 2):  # seconds each: fewer rounds
                rows["puma first"].append(_run([*robograde, "check", PUMA, str(blank), "--cache", str(cache)], env))
                rows["puma cached"].append(_run([*robograde, "check", PUMA, str(other), "--cache", str(cache)], env))
                _run([*robograde, "check", arm3, str(light), "--cache", str(cache)], env)  # the reference, cached
                rows["proof decided"].append(_run([*robograde, "check", arm3, str(heavy), "--cache", str(cache)], env))
                rows["proof remembered"].append(_run([*robograde, "check", arm3, str(heavy_again), "--cache", str(cache)], env))
            shutil.rmtree(cache, ignore_errors=True)
        med = {k: statistics.median(v) for k, v in rows.items()}
        base = med["numpy"]
        labels = {
            "numpy": 'python -c "import numpy"',
            "help": "robograde --help",
            "craig first": "check Craig 6.7, first (empty cache)",
            "craig again": "check Craig 6.7, repeated (remembered)",
            "puma first": "check Puma 560, first (empty cache)",
            "puma cached": "check Puma 560, new submission (cached ref.)",
            "proof decided": "check arm3, costly M entry, proof decided",
            "proof remembered": "check arm3, same entry, proof remembered",
        }
        for k, label in labels.items():
            print(f"  {label:46s} {med[k]:7.3f} s   {med[k] / base:6.2f}x numpy")
        print(f"  repeated check / numpy import: {med['craig again'] / base:.2f} (target: at most 2.5); "
              f"first Puma check {med['puma first']:.2f} s (target: at most 5 s)")
    figures = dict(med, cache=_read_vs_derive(quick))
    print()
    return figures


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "cli"))
    run("--quick" in sys.argv)

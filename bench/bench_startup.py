"""Start-up and the cache: `robograde check` as a process, against `python -c "import numpy"`.

Rows (medians of alternating runs, so every row sees the same machine load): the numpy import
(the baseline), `robograde --help`, a first check of Craig 6.7 (empty cache), a repeated check of
it (remembered), a first check of the 6-DOF Puma 560 (empty cache) and a check of another Puma
submission with its reference cached; then three checks of the 3-joint Puma arm whose answers
include a mass-matrix entry costly to prove (its reference cached): the first with an empty proof
store (the proof decided), another submission with the same costly entry and another answer
changed (so only the proof store can help, not the remembered whole check), and that same
submission without the costly term (the yardstick the remembered proof should come close to);
then, in this process, reading the Puma's cached reference against deriving it, and against
reading the same answers from printed text (how the cache stored them before).
"""

from __future__ import annotations

import os
import resource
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
    return _run_output(argv, env)[0]


def _run_output(argv: list[str], env: dict) -> tuple[float, float, str]:
    """(seconds, CPU seconds of the process, stdout) of one run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return seconds, after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime, done.stdout


def _puma_submissions(folder: Path, env: dict) -> tuple[Path, Path]:
    """Two Puma submissions: the blank template, and the template with one answer written in."""
    blank = folder / "puma-blank.yaml"
    subprocess.run([sys.executable, "-m", "robograde", "template", PUMA, "-o", str(blank)], cwd=ROOT, env=env, check=True,
                   capture_output=True)
    text = blank.read_text()
    other = folder / "puma-other.yaml"
    other.write_text(text + "\n# another submission\n")
    return blank, other


#: The costly term's symbols: lengths of the arm (0.005 to 0.5 m), so that the term and its
#: expansion cancel exactly in double precision too and the entry reaches the exact decision.
#: (With masses in it, (m2 + m3 + a2 + d3 + z3c)^12 is about 1e17 and the doubles' rounding alone
#: gives a difference of ~30: the entry is judged wrong at the sample points and no proof is tried.)
COSTLY = ("a2", "d3", "z3c", "y3c", "x2c")


def _heavy_submissions(folder: Path) -> dict[str, Path]:
    """Puma arm3 submissions, by row key: ``light`` (all answers right, to cache the reference);
    ``proof decided``: M and G right, M[3,3] plus (a2 + d3 + z3c + y3c + x2c)^12 minus its
    expansion (1,820 terms, an identity of algebra: right, and costly to prove); ``proof
    remembered``: the same M and G written otherwise (Craig's shorthand, s23 for sin(theta2 +
    theta3)), so the remembered whole check cannot serve it, only the proof store can; ``proof
    yardstick``: that submission without the costly term."""
    import sympy as sp
    import yaml

    data = yaml.safe_load((ROOT / "solutions/puma560-arm3/correct-hand-derived.yaml").read_text())
    paths = {"light": folder / "arm3-light.yaml"}
    paths["light"].write_text(yaml.safe_dump(data))
    plain = {"M": data["answers"]["M"]}
    costly = [row[:] for row in plain["M"]]
    symbols = sp.symbols(" ".join(COSTLY))
    expanded = str(sp.expand(sum(symbols) ** 12)).replace("**", "^")
    costly[2][2] += f" + ({' + '.join(COSTLY)})^12 - ({expanded})"
    shorthand = yaml.safe_load((ROOT / "solutions/puma560-arm3/correct-shorthand-identities.yaml").read_text())["answers"]["G"]
    answers = {"proof decided": {"M": costly, "G": data["answers"]["G"]}, "proof remembered": {"M": costly, "G": shorthand},
               "proof yardstick": {"M": plain["M"], "G": shorthand}}
    for key, given in answers.items():
        paths[key] = folder / f"arm3-{key.replace(' ', '-')}.yaml"
        paths[key].write_text(yaml.safe_dump(dict(data, answers=given)))
    return paths


def _costly_entry_proven(stdout: str) -> bool:
    """Whether a `check --format json` output says M[3,3] was proven equal (the rows measure a proof)."""
    import json

    try:
        questions = {q["id"]: q for q in json.loads(stdout)["questions"]}
        entry = next(e for e in questions["M"]["entries"] if e["entry"] == "M[3,3]")
    except (ValueError, KeyError, StopIteration, TypeError):
        return False
    return entry["verdict"] == "correct" and entry["method"] == "symbolic"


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
    """Print the section; return the medians in seconds by row key ("numpy", "craig again", ...,
    "proof decided", "proof remembered", "proof yardstick"), under "cache" the Puma reference's
    read and derive seconds, and under "proof_cpu" the three proof rows' median CPU seconds."""
    print("== start-up: robograde as a process against `python -c \"import numpy\"` (median of alternating runs)")
    rounds = 3 if quick else 4
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        env = dict(os.environ, PYTHONPATH=str(ROOT / "cli"), OPENBLAS_NUM_THREADS="1",
                   ROBOGRADE_CACHE_KEY_FILE=str(folder / "key"), XDG_CACHE_HOME=str(folder / "xdg"))
        blank, other = _puma_submissions(folder, env)
        robograde = [sys.executable, "-m", "robograde"]
        heavy = _heavy_submissions(folder)
        arm3 = "problems/puma560-arm3.yaml"
        rows: dict[str, list[float]] = {k: [] for k in ("numpy", "help", "craig first", "craig again", "puma first", "puma cached",
                                                        "proof decided", "proof remembered", "proof yardstick")}
        proven, stored = True, True
        proof_rows = ("proof decided", "proof remembered", "proof yardstick")
        cpu: dict[str, list[float]] = {k: [] for k in proof_rows}
        for i in range(rounds):
            cache = folder / f"cache-{i}"
            rows["numpy"].append(_run([sys.executable, "-c", "import numpy"], env))
            rows["help"].append(_run([*robograde, "--help"], env))
            rows["craig first"].append(_run([*robograde, "check", *CRAIG, "--cache", str(cache)], env))
            rows["craig again"].append(_run([*robograde, "check", *CRAIG, "--cache", str(cache)], env))
            if i < (1 if quick else 2):  # seconds each: fewer rounds
                rows["puma first"].append(_run([*robograde, "check", PUMA, str(blank), "--cache", str(cache)], env))
                rows["puma cached"].append(_run([*robograde, "check", PUMA, str(other), "--cache", str(cache)], env))
            # every round (a second and a half each): the ratios between these three rows are the point
            _run([*robograde, "check", arm3, str(heavy["light"]), "--cache", str(cache)], env)  # the reference, cached
            kept_before = len(list((cache / "proofs").glob("*/*.json")))
            for key in proof_rows:
                seconds, cpu_seconds, out = _run_output([*robograde, "check", arm3, str(heavy[key]), "--cache", str(cache),
                                                         "--format", "json"], env)
                rows[key].append(seconds)
                cpu[key].append(cpu_seconds)
                if key == "proof decided":
                    stored = stored and len(list((cache / "proofs").glob("*/*.json"))) > kept_before
                if key != "proof yardstick":
                    proven = proven and _costly_entry_proven(out)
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
            "proof remembered": "check arm3, G changed, proof remembered",
            "proof yardstick": "check arm3, G changed, no costly term",
        }
        for k, label in labels.items():
            print(f"  {label:46s} {med[k]:7.3f} s   {med[k] / base:6.2f}x numpy")
        cpu_med = {k: statistics.median(v) for k, v in cpu.items()}
        for what, m in (("seconds", med), ("CPU seconds", cpu_med)):
            print(f"  costly entry, in {what}: proof remembered / decided {m['proof remembered'] / m['proof decided']:.2f}; "
                  f"remembered / the same submission without the costly term {m['proof remembered'] / m['proof yardstick']:.2f}")
        if not (proven and stored):
            print("  WARNING: the costly entry was not proven equal and kept in the proof store: "
                  "the proof rows do not measure a remembered proof")
        print(f"  repeated check / numpy import: {med['craig again'] / base:.2f} (target: at most 2.5); "
              f"first Puma check {med['puma first']:.2f} s (target: at most 5 s)")
    figures = dict(med, cache=_read_vs_derive(quick), proof_cpu=cpu_med)
    print()
    return figures


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "cli"))
    run("--quick" in sys.argv)

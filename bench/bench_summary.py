"""The summary at the end of `make bench`: issue 13's table, before -> after, from this run's figures.

Every figure comes from a section's return value (nothing is measured again here). A row whose
section did not run, or failed, says so. "before" is the path before the work of issue 13 (or the
baseline named in the row), measured in the same run; a figure printed "> 60 s (cut)" is a run
stopped at that many seconds, so its ratio is a lower bound. Processes on a shared machine wait
for a core: where a target is in seconds of a process, it is judged on the process's CPU time
(user + system), the wall time shown beside it.
"""

from __future__ import annotations

import contextlib
import datetime
import math
import os
import platform
import statistics


def _t(seconds: float | None, cut: float | None = None) -> str:
    """A duration in the unit that reads best; None: the run was cut at ``cut`` seconds."""
    if seconds is None:
        return f"> {cut:.0f} s (cut)" if cut else "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 0.01:
        return f"{seconds * 1e3:.2f} ms"
    if seconds < 1:
        return f"{seconds * 1e3:.0f} ms"
    return f"{seconds:.2f} s"


def _x(ratio: float | None, bound: bool = False) -> str:
    if ratio is None or math.isnan(ratio):
        return "-"
    return f"{'>' if bound else ''}{ratio:.1f}x" if ratio >= 10 else f"{'>' if bound else ''}{ratio:.2f}x"


def _verdict(ok: bool | None) -> str:
    return "-" if ok is None else ("met" if ok else "NOT met")


def _speedup(before: float | None, after: float | None, cut: float | None = None) -> tuple[str, float | None, bool]:
    """(ratio text, ratio or lower bound, is a bound): before / after, a bound when before was cut."""
    if after is None or after <= 0:
        return "-", None, False
    if before is None:
        if cut is None:
            return "-", None, False
        return _x(cut / after, bound=True), cut / after, True
    return _x(before / after), before / after, False


@contextlib.contextmanager
def _guard(rows: list, what: str):
    """A row saying so, instead of the summary, when a section's figures are not as expected."""
    try:
        yield
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as exc:
        rows.append((what, f"(figures incomplete: {type(exc).__name__}: {exc})", "", "", "", ""))


def _rows(f: dict) -> list[tuple[str, str, str, str, str, str]]:
    """(task, before or baseline, after, ratio, target, verdict) for each row of issue 13's table."""
    rows = []
    missing = lambda task, section: rows.append((task, f"(section {section} not run)", "", "", "", ""))  # noqa: E731

    kernel = f.get("kernel")
    with _guard(rows, "section kernel"):
        for task, key, need in (("numeric tau, Puma, 1 sample", "tau, 1 sample", 10),
                                ("numeric tau, Puma, 64 samples", "tau, 64 samples", 20),
                                ("numeric M, V, G, Puma, 1 sample", "M, V, G, 1 sample", 50)):
            if not kernel or key not in kernel:
                missing(task, "kernel")
                continue
            k = kernel[key]
            text, ratio, _ = _speedup(k["before"] * 1e-6, k["after"] * 1e-6)
            peer = k.get("peer")
            peer_text = f"; Pinocchio {_t(peer * 1e-6)}" if peer else ""
            if key == "tau, 64 samples" and peer:
                target, ok = f"<= Pinocchio loop ({_t(peer * 1e-6)}), else >= 20x", k["after"] <= peer
            else:
                target, ok = f">= {need}x the numpy recursion{peer_text}", ratio is not None and ratio >= need
            rows.append((task, f"{_t(k['before'] * 1e-6)} (numpy recursion)", f"{_t(k['after'] * 1e-6)} (compiled kernel)", text,
                         target, _verdict(ok)))

    start = f.get("startup")
    with _guard(rows, "section startup"):
        if start:
            base, again = start["numpy"], start["craig again"]
            rows.append(("check as a process, Craig 6.7, repeated", f'{_t(base)} (python -c "import numpy")',
                         f"{_t(again)} (first: {_t(start['craig first'])})", f"{again / base:.2f} of numpy", "<= 2.5 of numpy",
                         _verdict(again / base <= 2.5)))
            rows.append(("check as a process, Puma 560, first", "-", f"{_t(start['puma first'])} (empty cache)", "-", "<= 5 s",
                         _verdict(start["puma first"] <= 5)))
            cpu = start.get("proof_cpu") or {}  # CPU seconds of the processes: steadier under load
            use = cpu if all(k in cpu for k in ("proof decided", "proof remembered", "proof yardstick")) else start
            text, ratio, _ = _speedup(use["proof decided"], use["proof remembered"])
            yard = use["proof remembered"] / use["proof yardstick"]
            rows.append(("check of a costly M entry (arm3): proof", f"{_t(use['proof decided'])} (first, decided)",
                         f"{_t(use['proof remembered'])} (remembered; {yard:.2f} of the same check without the term)",
                         text, "remembered faster" + (" (CPU)" if use is cpu else ""),
                         _verdict(ratio is not None and ratio > 1)))
        else:
            missing("check as a process", "startup")

    reader = f.get("reader")
    with _guard(rows, "section reader"):
        if reader and reader.get("throughput"):
            if reader.get("parse"):
                before, after = reader["parse"]
                rows.append(("tokenising + parsing entries", f"{before:.0f}/s (previous reader)", f"{after:.0f}/s",
                             _x(after / before), ">= 3x", _verdict(after / before >= 3)))
            what, (before, after) = min(reader["throughput"].items(), key=lambda kv: kv[1][1])
            rows.append((f"check Craig 6.7 M, V, G, all distinct ({what})",
                         f"{before:.0f}/s ({reader.get('baseline', 'baseline')})" if before else "-", f"{after:.0f}/s per core",
                         _x(after / before) if before else "-", ">= 1,000/s/core", _verdict(after >= 1000)))
        else:
            missing("check Craig 6.7 M, V, G, all distinct", "reader")

    batch = f.get("batch")
    with _guard(rows, "section batch"):
        if batch and batch.get("grade"):
            g = batch["grade"]
            before, after = g["before"][0] / g["before"][1], g["now"][0] / g["now"][1]
            cpu = g.get("cpu") or {}
            account = (f"; serial {100 * cpu['share']:.1f}% of the CPU, Amdahl bound {cpu['amdahl']:.2f}x, "
                       f"{cpu['cores']:.2f} cores used" if cpu else "")
            rows.append((f"grade {g['students']:,} students, --jobs 2 vs 1", f"{before:.2f}x (before)",
                         f"{after:.2f}x (now{account})", f"{after / before:.2f}x",
                         f">= 1.7x (the machine gives {g['ceiling']:.2f}x now)", _verdict(after >= 1.7)))
        else:
            missing("grade, --jobs 2 vs --jobs 1", "batch")
    with _guard(rows, "section startup"):
        if start and start.get("cache"):
            c = start["cache"]
            rows.append(("reading the Puma reference cache", f"{_t(c['read text'])} (as text; deriving {_t(c['derive'])})",
                         f"{_t(c['read'])} ({c['kB']:.0f} kB)", _x(c["read text"] / c["read"]), "faster than deriving",
                         _verdict(c["read"] < c["derive"])))
        else:
            missing("reading the Puma reference cache", "startup")
    with _guard(rows, "section batch"):
        if batch and batch.get("references"):
            r = batch["references"]
            rows.append(("preparing references in grade (Puma)", f"{_t(r['before'])} (gravity variants re-derived)", _t(r["now"]),
                         _x(r["before"] / r["now"]), "faster (G linear in g)", _verdict(r["now"] < r["before"])))
        else:
            missing("preparing references in grade (Puma)", "batch")

    kin = f.get("kinematics")
    with _guard(rows, "section kinematics"):
        if kin:
            key = kin["key"]
            text, _, _ = _speedup(key["before"], key["after"], key["cut"])
            cpu = key.get("after cpu")
            rows.append(("readable 6-DOF key (solve puma560)", _t(key["before"], key["cut"]),
                         _t(key["after"], key["cut"]) + (f" (cpu {_t(cpu)})" if key["after"] is not None else ""), text,
                         "<= 10 s (cpu)", _verdict(key["after"] is not None and cpu <= 10)))
            at = kin["solve --at"]
            cut, done = at["cut"], [v for v in at["after"].values() if v is not None]
            slowest = max(done) if len(done) == len(at["after"]) and done else None
            befores = list(at["before"].values())
            before = None if None in befores or not befores else max(befores)
            text, _, _ = _speedup(before, slowest, cut)
            cpu = max(at["after cpu"].values()) if slowest is not None else None
            rows.append((f"solve --at, 7-joint arm, slowest of {len(at['after'])}", f"{_t(before, cut)} (slowest of {len(befores)})",
                         _t(slowest, cut) + (f" (cpu {_t(cpu)})" if cpu is not None else ""), text, "<= 1 s per call (cpu)",
                         _verdict(cpu is not None and cpu <= 1)))
            sym = kin["symbolic"]
            for arm, v in sym.items():
                if arm == "cut":
                    continue
                text, _, _ = _speedup(v["before"], v["after"], sym["cut"])
                rows.append((f"symbolic kinematics, 6 joints: {arm}", _t(v["before"], sym["cut"]) + " (slowest)",
                             _t(v["after"]) + " (slowest)", text, "<= 10 s each", _verdict(v["after"] <= 10)))
        else:
            missing("readable key, solve --at, symbolic kinematics", "kinematics")
    return rows


def show(figures: dict, seconds: dict, total: float, load: list[float], quick: bool) -> None:
    """Print the summary table and how long each section took."""
    try:
        rows = _rows(figures)
    except (KeyError, TypeError, ValueError, ZeroDivisionError) as exc:  # a section's figures changed shape
        print(f"== summary: not made ({type(exc).__name__}: {exc}); the figures are in the sections above")
        return
    print(f"== summary: issue 13's table, {'--quick, ' if quick else ''}{datetime.date.today()}, {os.cpu_count()} cores "
          f"({platform.processor() or platform.machine()}), 1-min load {min(load):.1f}-{max(load):.1f} during the run")
    header = ("task", "before / baseline", "after", "ratio", "target", "")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(6)]
    line = lambda r: "  " + "  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip()  # noqa: E731
    print(line(header))
    for r in rows:
        print(line(r))
    met = sum(r[5] == "met" for r in rows)
    print(f"  targets met: {met} of {sum(r[5] in ('met', 'NOT met') for r in rows)}")
    print("  sections: " + ", ".join(f"{k} {v:.0f} s" for k, v in seconds.items())
          + f"; total {total / 60:.1f} min (median load {statistics.median(load):.1f})")

"""The class report of a batch run: ``report.html`` and its plots, per problem, from the records.

For each problem graded, :func:`class_stats` counts, from the students' records alone:

- the **scores**: a histogram of the students' scores on the problem. With a maximum M that is a
  whole number of points from 1 to 20 there is one bin per point, else ten; bin k holds the scores
  s with k <= s·n/M < k + 1 (n bins), the last bin also holds M itself;
- the **verdicts** of every question: how many students were correct, partial, incorrect,
  invalid, missing (drawn as stacked bars);
- the most frequent **mistake codes** (how many answers were given each code, and in which
  questions) and **read errors**: the messages of entries that could not be read, grouped by
  message (the column it points at left out), with the entries they were found in;
- the **wrong entries** of each matrix question (more than one row and more than one column): for
  each entry (M[1,2]), how many students got it wrong (incorrect or unreadable), of the students
  whose answer had the right shape (drawn as a heat map).

:func:`class_report` draws the plots (matplotlib, Agg, no display) as SVG and PNG files in
``plots/`` and writes ``report.html`` showing them, each with its numbers in a table beside it.
The same records give byte-identical files: fixed sizes, fonts (DejaVu Sans, which matplotlib
ships) and colours, ``svg.hashsalt`` set, no dates in the files' metadata, everything sorted.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import re
import textwrap
from collections import Counter, OrderedDict, defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import pairwise

from .escape import html_text, markdown
from .html import page
from .verdicts import MISTAKES

__all__ = ["VERDICTS", "PLOTS", "ClassReport", "class_stats", "histogram", "class_report", "figures", "plot_names",
           "summary_lines"]

VERDICTS = ("correct", "partial", "incorrect", "invalid", "missing")
#: The folder (in --out) holding the plots.
PLOTS = "plots"
#: How many mistake codes and read errors the report lists per problem.
TOP = 10

_COLOURS = {"correct": "#3a9d4f", "partial": "#e8b923", "incorrect": "#d2453b", "invalid": "#8e55b5", "missing": "#a3a3a3"}
_RC = {
    "svg.hashsalt": "robograde",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "path.simplify": False,
    "image.interpolation": "nearest",
    "image.resample": False,
}
_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}


def histogram(scores: Sequence[float], max_score: float) -> tuple[list[float], list[int]]:
    """(bin edges, counts) of ``scores`` out of ``max_score`` (the bins are in the module docstring)."""
    n = int(max_score) if float(max_score).is_integer() and 1 <= max_score <= 20 else 10
    edges = [round(max_score * k / n, 6) for k in range(n + 1)]
    counts = [0] * n
    for s in scores:
        k = math.floor(round(s * n / max_score, 9)) if max_score > 0 else 0
        counts[min(max(k, 0), n - 1)] += 1
    return edges, counts


def _read_error_key(message: str) -> str:
    """A read error's message without what varies between students writing the same thing: the
    column it points at and the answer it is in."""
    text = re.sub(r"\s*\(column \d+\)\s*$", "", message)
    return re.sub(r"^answers\.[^:]*: ", "", text)


def _question_of(record: dict, pid: str, qid: str) -> dict | None:
    return next((q for q in record["problems"][pid]["result"]["questions"] if q["id"] == qid), None)


def class_stats(records: Sequence[dict], problems: Mapping[str, Sequence[dict]]) -> list[dict]:
    """Per problem (in the layout's order) what the report shows; see the module docstring."""
    out = []
    for pid, qs in problems.items():
        max_score = round(sum(q["points"] for q in qs), 6)
        scores = [record["problems"][pid]["result"]["score"] for record in records]
        edges, counts = histogram(scores, max_score)
        verdicts, mistakes, where = [], Counter(), defaultdict(set)
        errors, error_entries = Counter(), defaultdict(list)
        wrong = []
        for q in qs:
            tally = Counter()
            shape = (0, 0)
            grid: Counter = Counter()
            answered = 0
            for record in records:
                entry = _question_of(record, pid, q["id"])
                if entry is None:
                    tally["missing"] += 1
                    continue
                tally[entry["verdict"]] += 1
                for code in entry["mistakes"]:
                    mistakes[code] += 1
                    where[code].add(q["id"])
                if entry["verdict"] == "invalid" and not entry["entries"]:
                    for text in entry["feedback"]:
                        if text.startswith("Could not read the answer: "):
                            key = _read_error_key(text[len("Could not read the answer: "):])
                            errors[key] += 1
                            error_entries[key].append(q["id"])
                if entry["entries"]:
                    answered += 1
                for e in entry["entries"]:
                    shape = (max(shape[0], e["row"]), max(shape[1], e["column"]))
                    if e["verdict"] != "correct":
                        grid[(e["row"], e["column"])] += 1
                    if "unreadable" in e.get("mistakes", []) and e.get("error"):
                        key = _read_error_key(e["error"])
                        errors[key] += 1
                        error_entries[key].append(e["entry"])
            verdicts.append({"question": q["id"], "counts": {v: tally.get(v, 0) for v in VERDICTS}})
            if shape[0] > 1 and shape[1] > 1:
                wrong.append({"question": q["id"], "shape": list(shape), "students": answered,
                              "counts": [[grid.get((r, c), 0) for c in range(1, shape[1] + 1)] for r in range(1, shape[0] + 1)]})
        top = sorted(mistakes.items(), key=lambda kv: (-kv[1], kv[0]))[:TOP]
        read = sorted(errors.items(), key=lambda kv: (-kv[1], kv[0]))[:TOP]
        out.append({
            "problem": pid,
            "title": _title(records, pid),
            "students": len(records),
            "max_score": max_score,
            "mean": round(sum(scores) / len(scores), 4) if scores else 0.0,
            "histogram": {"edges": edges, "counts": counts},
            "verdicts": verdicts,
            "mistakes": [{"code": c, "answers": n, "questions": sorted(where[c], key=[q["id"] for q in qs].index)} for c, n in top],
            "read_errors": [{"message": m, "entries": n, "where": _shown_labels(error_entries[m])} for m, n in read],
            "wrong_entries": wrong,
        })
    return out


def _shown_labels(labels: Sequence[str], limit: int = 8) -> list[str]:
    counts = Counter(labels)
    return [f"{label} ({n})" if n > 1 else label for label, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))][:limit]


def _title(records: Sequence[dict], pid: str) -> str | None:
    for record in records:
        rendered = record["problems"][pid].get("rendered")
        if isinstance(rendered, Mapping) and isinstance(rendered.get("title"), str):
            return rendered["title"]
    return None


# --------------------------------------------------------------------------- plots


def plot_names(stats: Sequence[dict]) -> dict[str, dict[str, str]]:
    """Each problem's plot file stems (in ``plots/``): ``scores``, ``verdicts`` and, when the problem has
    matrix questions, ``entries``; a problem id made safe for a file name, with a short hash when two
    would clash."""
    safe = {s["problem"]: re.sub(r"[^A-Za-z0-9._-]", "_", s["problem"]).lstrip(".")[:80] or "problem" for s in stats}
    taken = Counter(v.casefold() for v in safe.values())
    names = {}
    for s in stats:
        pid = s["problem"]
        stem = safe[pid] if taken[safe[pid].casefold()] == 1 else f"{safe[pid]}-{hashlib.sha256(pid.encode()).hexdigest()[:8]}"
        kinds = ["scores", "verdicts"] + (["entries"] if s["wrong_entries"] else [])
        names[pid] = {k: f"{stem}-{k}" for k in kinds}
    return names


def figures(stat: dict) -> dict:
    """The matplotlib Figures (Agg canvas) of one problem's stats: ``scores``, ``verdicts``, ``entries``."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    figs = {}
    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=(6.4, 3.0))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        edges, counts = stat["histogram"]["edges"], stat["histogram"]["counts"]
        widths = [b - a for a, b in pairwise(edges)]
        ax.bar(edges[:-1], counts, width=widths, align="edge", color="#4a78b5", edgecolor="white", linewidth=0.8,
               label="students")
        ax.set_xlim(0, edges[-1] if edges[-1] > 0 else 1)
        ax.set_ylim(0, max(1, max(counts, default=0)) * 1.1)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel(f"score (of {_fmt(stat['max_score'])})")
        ax.set_ylabel("students")
        ax.set_title(f"{stat['problem']}: scores of {stat['students']} student{'s' if stat['students'] != 1 else ''}")
        _margins(fig, left=0.6, right=0.2, bottom=0.5, top=0.35)
        figs["scores"] = fig

        qs = [v["question"] for v in stat["verdicts"]]
        fig = Figure(figsize=(max(4.0, 0.75 * len(qs) + 2.6), 3.2))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        bottom = [0] * len(qs)
        for verdict in VERDICTS:
            heights = [v["counts"][verdict] for v in stat["verdicts"]]
            ax.bar(range(len(qs)), heights, bottom=bottom, color=_COLOURS[verdict], label=verdict, width=0.65)
            bottom = [b + h for b, h in zip(bottom, heights)]
        ax.set_xticks(range(len(qs)), qs)
        ax.set_ylim(0, max(1, stat["students"]) * 1.05)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel("students")
        ax.set_title(f"{stat['problem']}: verdicts per question")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        _margins(fig, left=0.6, right=1.15, bottom=0.4, top=0.35)
        figs["verdicts"] = fig

        if stat["wrong_entries"]:
            n = len(stat["wrong_entries"])
            width = sum(max(1.6, 0.55 * w["shape"][1] + 0.9) for w in stat["wrong_entries"]) + 0.9
            height = max(2.4, 0.55 * max(w["shape"][0] for w in stat["wrong_entries"]) + 1.3)
            fig = Figure(figsize=(width, height))
            FigureCanvasAgg(fig)
            axes = fig.subplots(1, n, squeeze=False,
                                gridspec_kw={"width_ratios": [max(1.6, 0.55 * w["shape"][1] + 0.9) for w in stat["wrong_entries"]]})[0]
            top = max(1, max((w["students"] for w in stat["wrong_entries"]), default=1))
            for ax, w in zip(axes, stat["wrong_entries"]):
                rows, cols = w["shape"]
                ax.imshow(w["counts"], cmap="Reds", vmin=0, vmax=top, aspect="equal")
                for r in range(rows):
                    for c in range(cols):
                        value = w["counts"][r][c]
                        ax.text(c, r, str(value), ha="center", va="center", fontsize=9,
                                color="white" if value > 0.6 * top else "black")
                ax.set_xticks(range(cols), [str(c + 1) for c in range(cols)])
                ax.set_yticks(range(rows), [str(r + 1) for r in range(rows)])
                ax.tick_params(length=0)
                ax.set_xlabel("column")
                ax.set_ylabel("row")
                ax.set_title(f"{w['question']}: wrong entries\n(of {w['students']})", fontsize=9)
            # wrapped to the figure's width (about 11 characters an inch at 10 points): one narrow
            # question must not clip its problem's title
            title = textwrap.wrap(f"{stat['problem']}: students with each entry wrong", max(16, int(width * 11)))
            fig.suptitle("\n".join(title), fontsize=10)
            _margins(fig, left=0.5, right=0.2, bottom=0.5, top=0.85 + 0.18 * (len(title) - 1), wspace=0.9)
            figs["entries"] = fig
    return figs


def _margins(fig, *, left: float, right: float, bottom: float, top: float, wspace: float | None = None) -> None:
    """Fixed margins, in inches (cheaper than a layout engine, which draws the figure once more)."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        wspace=None if wspace is None else wspace)


def _render(fig, fmt: str) -> bytes:
    import matplotlib

    buffer = io.BytesIO()
    with matplotlib.rc_context(_RC):
        fig.savefig(buffer, format=fmt, metadata=_METADATA[fmt])
    return buffer.getvalue()


# --------------------------------------------------------------------------- the page


def _fmt(x) -> str:
    return format(round(float(x), 4), "g")


@dataclass(frozen=True)
class ClassReport:
    """What :func:`class_report` made: the page, the plot files (name in ``plots/`` -> bytes), the stats."""

    html: str
    images: dict[str, bytes] = field(default_factory=dict)
    stats: list = field(default_factory=list)
    names: dict = field(default_factory=dict)


def class_report(records: Sequence[dict], problems: Mapping[str, Sequence[dict]]) -> ClassReport:
    """``report.html`` and its plots (SVG for the page, PNG for ``summary.md``) for a batch run."""
    stats = class_stats(records, problems)
    names = plot_names(stats)
    images: dict[str, bytes] = {}
    for stat in stats:
        if records:
            for kind, data in _plots(stat).items():
                for fmt, content in data.items():
                    images[f"{names[stat['problem']][kind]}.{fmt}"] = content
    return ClassReport(_page(records, problems, stats, names), images, stats, names)


#: The plots of the last few problems drawn in this process, by a hash of what they show: a re-run
#: over the same records (or merge after grade) writes the same bytes without drawing them again.
_DRAWN: OrderedDict[str, dict] = OrderedDict()
_DRAWN_SIZE = 32


def _plots(stat: dict) -> dict[str, dict[str, bytes]]:
    key = hashlib.sha256(json.dumps(stat, sort_keys=True).encode()).hexdigest()
    if key in _DRAWN:
        _DRAWN.move_to_end(key)
        return _DRAWN[key]
    drawn = {kind: {fmt: _render(fig, fmt) for fmt in ("svg", "png")} for kind, fig in figures(stat).items()}
    _DRAWN[key] = drawn
    while len(_DRAWN) > _DRAWN_SIZE:
        _DRAWN.popitem(last=False)
    return drawn


def _table(table_id: str, head: Sequence[str], rows: Sequence[Sequence[str]], caption: str | None = None) -> str:
    """A table; ``head`` and ``caption`` are plain text, ``rows`` HTML (escaped by the caller)."""
    out = [f'<div class="scroll"><table class="data" id="{html_text(table_id)}">']
    if caption:
        out.append(f"<caption>{html_text(caption)}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{html_text(h)}</th>" for h in head) + "</tr></thead><tbody>")
    out += ["<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows]
    out.append("</tbody></table></div>")
    return "\n".join(out)


def _figure(src: str, alt: str, caption: str) -> str:
    return (f'<figure><img src="{html_text(src)}" alt="{html_text(alt)}">'
            f"<figcaption>{html_text(caption)}</figcaption></figure>")


_CSS = """
table.data { width: auto; min-width: 18rem; max-width: 100%; table-layout: auto; }
.scroll { overflow-x: auto; max-width: 100%; }
table.data td, table.data th { padding: .25em .7em; overflow-wrap: normal; }
table.data th { white-space: nowrap; }
table.data td code { white-space: nowrap; }
details { margin: 0 0 .8rem; } summary { cursor: pointer; color: #555; font-size: .92em; }
table.data td.n, table.data th.n { text-align: right; }
caption { text-align: left; color: #555; font-size: .9em; padding-bottom: .2em; }
nav ul { padding-left: 1.2rem; }
.swatch { display: inline-block; width: .8em; height: .8em; border-radius: .15em; margin-right: .3em; vertical-align: baseline; }
"""


def _page(records, problems, stats, names) -> str:
    n = len(records)
    max_total = round(sum(s["max_score"] for s in stats), 6)
    totals = [sum(r["problems"][pid]["result"]["score"] for pid in problems) for r in records]
    mean = round(sum(totals) / n, 4) if n else 0.0
    body = ["<h1>Class report</h1>",
            f'<p class="total">{n} student{"s" if n != 1 else ""}; mean total {_fmt(mean)} of {_fmt(max_total)}.</p>']
    if len(stats) > 1:
        body.append("<nav><ul>" + "".join(f'<li><a href="#p-{i}">{html_text(s["problem"])}</a></li>' for i, s in enumerate(stats))
                    + "</ul></nav>")
    for i, s in enumerate(stats):
        pid = s["problem"]
        plot = names[pid]
        title = f"{s['title']} ({pid})" if s["title"] else pid
        body.append(f'<section class="problem" id="p-{i}"><h2>{html_text(title)}</h2>')
        body.append(f"<p>mean {_fmt(s['mean'])} of {_fmt(s['max_score'])}.</p>")
        if not records:
            body.append("<p>No students.</p></section>")
            continue
        edges, counts = s["histogram"]["edges"], s["histogram"]["counts"]
        body.append("<h3>Scores</h3>")
        body.append(_figure(f"{PLOTS}/{plot['scores']}.svg", f"histogram of the scores on {pid}",
                            f"Scores on {pid}: students per score range."))
        ranges = [f"{_fmt(a)} – {_fmt(b)}" + (" (incl.)" if k == len(counts) - 1 else "") for k, (a, b) in enumerate(pairwise(edges))]
        body.append("<details><summary>the numbers</summary>"
                    + _table(f"scores-{i}", ["score", "students"], [[html_text(r), str(c)] for r, c in zip(ranges, counts)])
                    + "</details>")
        body.append("<h3>Verdicts per question</h3>")
        body.append(_figure(f"{PLOTS}/{plot['verdicts']}.svg", f"verdicts per question of {pid}, stacked bars",
                            f"Verdicts per question of {pid}: students per verdict."))
        head = ["question", *VERDICTS]
        rows = [[html_text(v["question"]), *(str(v["counts"][k]) for k in VERDICTS)] for v in s["verdicts"]]
        body.append(_table(f"verdicts-{i}", head, rows))
        body.append("<h3>Most frequent mistakes</h3>")
        if s["mistakes"]:
            rows = [[f"<code>{html_text(m['code'])}</code>", str(m["answers"]), html_text(", ".join(m["questions"])),
                     html_text(MISTAKES.get(m["code"], ""))] for m in s["mistakes"]]
            body.append(_table(f"mistakes-{i}", ["mistake", "answers", "questions", "meaning"], rows))
        else:
            body.append("<p>None.</p>")
        body.append("<h3>Read errors</h3>")
        if s["read_errors"]:
            rows = [[html_text(e["message"]), str(e["entries"]), html_text(", ".join(e["where"]))] for e in s["read_errors"]]
            body.append(_table(f"read-errors-{i}", ["message", "entries", "where"], rows))
        else:
            body.append("<p>None: every entry could be read.</p>")
        if s["wrong_entries"]:
            body.append("<h3>Wrong entries of the matrix questions</h3>")
            body.append(_figure(f"{PLOTS}/{plot['entries']}.svg", f"heat map of the wrong entries of {pid}",
                                "Students with each entry wrong (incorrect or unreadable), of those whose answer had the right shape."))
            tables = []
            for w in s["wrong_entries"]:
                rows, cols = w["shape"]
                grid = [[html_text(f"row {r + 1}"), *(str(w["counts"][r][c]) for c in range(cols))] for r in range(rows)]
                tables.append(_table(f"entries-{i}-{w['question']}", ["", *(f"column {c + 1}" for c in range(cols))], grid,
                                     caption=f"{w['question']}: students with the entry wrong, of {w['students']}"))
            body.append("<details><summary>the numbers</summary>" + "\n".join(tables) + "</details>")
        body.append("</section>")
    return page("Class report", "\n".join(body), css=_CSS)


def summary_lines(report: ClassReport) -> list[str]:
    """The lines ``summary.md`` ends with: a link to ``report.html`` and the PNG plots."""
    if not report.images:
        return []
    lines = ["", "## Plots", "", "The class report with every plot and its numbers: [report.html](report.html).", ""]
    for stat in report.stats:
        pid = stat["problem"]
        for kind, stem in report.names[pid].items():
            alt = {"scores": "scores", "verdicts": "verdicts per question", "entries": "wrong entries"}[kind]
            lines += [f"![{markdown(pid)}: {alt}]({PLOTS}/{stem}.png)", ""]
    return lines[:-1]

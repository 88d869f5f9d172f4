"""HTML with rendered mathematics (issue 12, item 3) and the class report with plots (item 5).

The pages are opened in a real headless browser (Debian's Chromium over the DevTools protocol,
see tests/browser.py): every <math> element must be laid out natively (computed display ``math``)
with a non-zero box, fractions taller than a letter, nothing wider than the page, no request
leaving file:. A screenshot of each page is kept under the test's tmp_path.

The class report is checked against a class built here from hand-written Craig 6.7 answers and
known mutations of them: the verdict counts, the wrong entries of M and J, the read errors and the
histogram are counted here from the mutation table (and from grades.csv), and compared with the
report's numbers, its tables, and the heights and pixels of the plotted matplotlib artists.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections import Counter
from html.parser import HTMLParser
from pathlib import Path

import pytest
import sympy as sp
import yaml
from browser import Browser
from class_factory import CRAIG_TAU
from click.testing import CliRunner
from conftest import PROBLEMS
from robograde import classreport
from robograde.commands import cli
from robograde.grade import check_file
from robograde.html import (
    UnsafeMath,
    feedback_page,
    math_fragment,
    problem_section,
    rendered_entries,
    safe_math,
)

PROBLEM = PROBLEMS / "craig-6.7-planar-rr.yaml"
PID = "craig-6.7-planar-rr"

# Craig, Example 6.7, typed by hand (M as Craig prints it, eq. 6.60 and after).
M = [["m2*l2^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", "m2*l2^2 + m2*l1*l2*cos(theta2)"],
     ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]]
V = ["-m2*l1*l2*s2*theta2_dot^2 - 2*m2*l1*l2*s2*theta1_dot*theta2_dot", "m2*l1*l2*s2*theta1_dot^2"]
G = ["m2*l2*g*c12 + (m1 + m2)*l1*g*c1", "m2*l2*g*c12"]
J = [["-l1*s1 - l2*s12", "-l2*s12"], ["l1*c1 + l2*c12", "l2*c12"]]

CARET = "unexpected '^' after '^'; expected a number, a name or '('"
LAYOUT = "expected ',' or ']' in the matrix, found the end"
FOO = "unknown LaTeX command \\foo"

#: student -> (what differs from the right answers, the verdicts that differ from
#: {M, V, G, J: correct; tau, Mx: missing}, the wrong entries (1-based) of M and J, read errors)
CLASS = {
    "ada": ({}, {}, {}, []),
    "bo": ({}, {}, {}, []),
    "cy": ({"tau": CRAIG_TAU}, {"tau": "correct"}, {}, []),
    "dee": ({"M": [[M[0][0], "m2*l2^2"], ["m2*l2^2", M[1][1]]]}, {"M": "partial"}, {"M": {(1, 2), (2, 1)}}, []),
    "eve": ({"M": [["m2*l2^2 + 2*m2*l1*l2*cos(theta2)", M[0][1]], M[1]], "J": [J[0], ["l1*c1 - l2*c12", J[1][1]]]},
            {"M": "partial", "J": "partial"}, {"M": {(1, 1)}, "J": {(2, 1)}}, []),
    "fay": ({"M": [["m2*l2^^2 + 2*m2*l1*l2*cos(theta2) + (m1+m2)*l1^2", M[0][1]], M[1]], "G": [f"-({g})" for g in G]},
            {"M": "partial", "G": "incorrect"}, {"M": {(1, 1)}}, [CARET]),
    "gus": ({"M": [M[0], [M[1][0], "m2*l2^^2"]], "V": None}, {"M": "partial", "V": "missing"}, {"M": {(2, 2)}}, [CARET]),
    "hal": ({"M": "[[1, 2], [3", "V": ["\\foo{x}", V[1]]}, {"M": "invalid", "V": "partial"}, {}, [LAYOUT, FOO]),
    "ivy": (None, {q: "missing" for q in ("M", "V", "G", "J")}, {}, []),  # hands in notes, no submission
    "jo": ({"M": [[0, 0], [0, 0]]}, {"M": "incorrect"}, {"M": {(1, 1), (1, 2), (2, 1), (2, 2)}}, []),
}
QUESTIONS = ["M", "V", "G", "tau", "J", "Mx"]


def verdict(student: str, q: str) -> str:
    return CLASS[student][1].get(q, "missing" if q in ("tau", "Mx") else "correct")


def write_class(folder: Path) -> None:
    for student, (changes, *_) in CLASS.items():
        (folder / student).mkdir(parents=True)
        if changes is None:
            (folder / student / "notes.txt").write_text("I ran out of time.")
            continue
        answers = {"M": M, "V": V, "G": G, "J": J, **changes}
        answers = {k: v for k, v in answers.items() if v is not None}
        (folder / student / "answers.yaml").write_text(yaml.safe_dump({"problem": PID, "answers": answers}, sort_keys=False))


def grade(klass: Path, out: Path, cache: Path, jobs: int):
    args = ["grade", str(PROBLEM), "--submissions", str(klass), "--out", str(out), "--cache", str(cache), "--jobs", str(jobs)]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 0, result.output + result.stderr
    return out


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("class-report")
    write_class(root / "class")
    return root, grade(root / "class", root / "out", root / "cache", jobs=2)


def records(out: Path) -> list[dict]:
    return sorted((json.loads(f.read_text()) for f in (out / "records").glob("*.json")), key=lambda r: r["student"])


class Tables(HTMLParser):
    """The tables of a page by id: rows of cell texts (header row first)."""

    def __init__(self, text: str):
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self._table = self._row = self._cell = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self._table = self.tables.setdefault(dict(attrs).get("id", f"#{len(self.tables)}"), [])
        elif tag == "tr" and self._table is not None:
            self._row = []
            self._table.append(self._row)
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


# --------------------------------------------------------------------------- MathML


def test_symbols_are_typeset_as_craig_writes_them():
    theta1_dot, c12, izz1, l1, theta2_ddot = sp.symbols("theta1_dot c12 Izz1 l1 theta2_ddot")
    assert math_fragment(theta1_dot) == '<msub><mover accent="true"><mi>θ</mi><mo>˙</mo></mover><mn>1</mn></msub>'
    assert math_fragment(theta2_ddot) == '<msub><mover accent="true"><mi>θ</mi><mo>¨</mo></mover><mn>2</mn></msub>'
    assert math_fragment(c12) == "<msub><mi>c</mi><mn>12</mn></msub>"
    assert math_fragment(izz1) == "<msub><mi>I</mi><mrow><mi>z</mi><mi>z</mi><mo>,</mo><mn>1</mn></mrow></msub>"
    assert math_fragment(l1**2) == "<msubsup><mi>l</mi><mn>1</mn><mn>2</mn></msubsup>"  # l₁², not (l₁)²
    assert "<mo>−</mo>" in math_fragment(-l1 - c12) and "-" not in math_fragment(-l1 - c12)
    assert math_fragment(sp.Matrix([[0, -1]])).count("<mo>−</mo><mn>1</mn>") == 1  # a minus sign, not a hyphen


def test_shorthand_and_dots_in_the_rendered_entries(craig_rr, tmp_path):
    sub = tmp_path / "a.yaml"
    sub.write_text(yaml.safe_dump({"problem": PID, "answers": {"V": V, "G": ["m2*l2*g*cos(theta1 + theta2) + (m1 + m2)*l1*g*c1", G[1]]}}))
    rendered = rendered_entries(check_file(craig_rr, sub))["questions"]
    assert "<msub><mi>c</mi><mn>12</mn></msub>" in "".join(rendered["G"]["entries"]["G[1]"]["read"])  # cos(θ1+θ2) as c₁₂
    assert '<mover accent="true"><mi>θ</mi><mo>˙</mo></mover>' in "".join(rendered["V"]["entries"]["V[1]"]["read"])
    # not answered: nothing rendered, the one feedback line kept
    assert rendered["M"] == {"title": "mass matrix M(q)", "entries": {}, "feedback": ["No answer was given."]}


@pytest.mark.parametrize("fragment", [
    "<script>alert(1)</script>", '<mi onclick="alert(1)">x</mi>', '<mi href="javascript:alert(1)">x</mi>',
    '<mi style="background:url(http://x)">x</mi>', "<a>x</a>", "<mi>x</mi><foreignObject/>", "<mi>x",
    '<mi mathvariant="x&quot; onload=&quot;y">x</mi>',
])
def test_safe_math_lets_only_mathml_through(fragment):
    with pytest.raises(UnsafeMath):
        safe_math(fragment)


def test_safe_math_escapes_text():
    assert safe_math("<mi>&lt;script&gt;</mi>") == "<mi>&lt;script&gt;</mi>"


def test_the_students_text_is_read_only_by_robogrades_parser(craig_rr, tmp_path, monkeypatch):
    sub = tmp_path / "a.yaml"
    sub.write_text(yaml.safe_dump({"problem": PID, "answers": {"M": M, "G": ["$m_2 l_2 g \\cos(\\theta_1+\\theta_2) + (m_1+m_2) l_1 g c_1$", G[1]]}}))
    result = check_file(craig_rr, sub)

    def refuse(*args, **kwargs):
        raise AssertionError("sympy's parser was given text")

    import sympy.parsing.sympy_parser as parser

    monkeypatch.setattr(parser, "parse_expr", refuse)
    rendered = rendered_entries(result)["questions"]
    assert all(e.get("read") for q in ("M", "G") for e in rendered[q]["entries"].values())
    assert rendered["G"]["entries"]["G[1]"]["written"].startswith("$m_2 l_2 g")  # LaTeX: echoed as written, rendered as read


def test_a_forged_record_cannot_put_markup_on_the_page():
    data = {"questions": [{"id": "M<b>", "verdict": "partial", "score": 1, "max_score": 4, "method": "numeric", "mistakes": [],
                           "feedback": ["<img src=x onerror=alert(1)>"],
                           "entries": [{"entry": "M[1,1]", "row": 1, "column": 1, "verdict": "incorrect", "method": "numeric",
                                        "constant": False, "written": "</code><script>x</script>"}]}]}
    rendered = {"title": "<script>t</script>", "questions": {"M<b>": {"title": "<i>x</i>", "entries": {
        "M[1,1]": {"read": ["<mi>x</mi></math><script>alert(1)</script>"], "expected": ['<mi onmouseover="x">y</mi>']}}}}}
    html = problem_section(data, rendered)
    assert "<script" not in html and "<img" not in html and "<i>" not in html and "<b>" not in html and "onmouseover" not in html
    assert "&lt;img src=x onerror=alert(1)&gt;" in html and "&lt;/code&gt;&lt;script&gt;x&lt;/script&gt;" in html
    record = {"student": "<script>s</script>", "problems": {PID: {"status": "graded", "result": {**data, "score": 1, "max_score": 4},
                                                                  "rendered": rendered}}, "errors": [], "skipped": [], "identity": []}
    page = feedback_page(record, {PID: []}, total=1, max_total=4)
    assert "<script" not in page and "&lt;script&gt;s&lt;/script&gt;" in page


# --------------------------------------------------------------------------- the commands


def test_solve_format_html_is_a_self_contained_page():
    result = CliRunner().invoke(cli, ["solve", str(PROBLEM), "--format", "html"])
    assert result.exit_code == 0, result.output
    page = result.output
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "<script" not in page and "://" not in page and "<link" not in page  # no JavaScript, nothing fetched
    assert page.count("<math") >= 6 and "<mtable>" in page  # every question; small matrices as matrices
    assert "notation: c<sub>1</sub>" in page


def test_check_format_html_exit_status_and_reveal(tmp_path):
    right = tmp_path / "right.yaml"
    right.write_text(yaml.safe_dump({"problem": PID, "answers": {"M": M, "V": V, "G": G, "tau": CRAIG_TAU, "J": J}}))
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text(yaml.safe_dump({"problem": PID, "answers": {"M": [[M[0][0], "m2*l2^2"], ["m2*l2^2", M[1][1]]]}}))
    result = CliRunner().invoke(cli, ["check", str(PROBLEM), str(right), "--format", "html"])
    assert result.exit_code == 1, result.output  # Mx is not answered
    assert "your entry, as read" in result.output and "expected</th>" not in result.output
    revealed = CliRunner().invoke(cli, ["check", str(PROBLEM), str(wrong), "--format", "html", "--reveal"])
    assert revealed.exit_code == 1 and "<th>expected</th>" in revealed.output
    assert CliRunner().invoke(cli, ["check", str(PROBLEM), str(tmp_path / "none.yaml"), "--format", "html"]).exit_code == 2


def test_one_line_form_is_the_keys_notation_on_one_line():
    from robograde.readable import one_line

    l1, l2, m1, m2, c2, x, y = sp.symbols("l1 l2 m1 m2 c2 x y")
    rate = sp.Symbol("thetadot_1")  # as display_form names theta1_dot
    assert one_line(m2 * l2**2 + m2 * l1 * l2 * c2) == "c₂⋅l₁⋅l₂⋅m₂ + l₂²⋅m₂"  # Craig's M12
    assert one_line(-2 * l1 * rate**2) == "-2⋅l₁⋅θ̇₁²"
    assert one_line(sp.sqrt(x**2 + y**2)) == "√(x² + y²)" and one_line(sp.sqrt(3) / 2) == "√3/2"
    assert one_line(1 / (x + y)**2) == "1/(x + y)²" and one_line(x / (2 * y)) == "x/(2⋅y)"
    assert one_line(x ** sp.Rational(1, 3)) == "x^(1/3)" and one_line(sp.Symbol("Izz2")) == "Izz₂"
    # short groups hold together when prose is wrapped around them; the terms still break
    assert one_line(l1**2 * (m1 + m2) + l2, keep_groups=True) == "l₁²⋅(m₁\u00a0+\u00a0m₂) + l₂"


def _bullets(page: str) -> list[str]:
    """The feedback bullets of a page, as text."""
    import html as html_module

    return [html_module.unescape(re.sub(r"<[^>]+>", "", li))
            for ul in re.findall(r'<ul class="feedback">(.*?)</ul>', page, re.DOTALL) for li in re.findall(r"<li>(.*?)</li>", ul, re.DOTALL)]


def test_html_feedback_does_not_repeat_the_table_as_text(tmp_path):
    puma = PROBLEMS / "puma560-arm3.yaml"
    sub = PROBLEMS.parent / "solutions" / "puma560-arm3" / "mistake-V-sign-G-case.yaml"
    page = CliRunner().invoke(cli, ["check", str(puma), str(sub), "-f", "html", "--reveal", "--no-cache"]).output
    bullets = _bullets(page)
    assert "<th>expected</th>" in page  # the table renders each wrong entry's expected value
    assert not [b for b in bullets if "Expected" in b or "**" in b or "theta" in b], bullets
    # the diagnosis of each wrong entry stays, with its sample point named as Craig writes it
    for label in ("V[1]", "V[2]", "V[3]"):
        (line,) = [b for b in bullets if b.startswith(f"{label}: ")]
        assert "sign is flipped" in line and "θ₂=" in line and "θ̇₁=" in line, line
    assert any("Symbols are case-sensitive" in b for b in bullets)  # G's note, shown nowhere else
    # a LaTeX answer: its reading is in the table (rendered, and as written), not repeated as a bullet
    latex = tmp_path / "latex.yaml"
    latex.write_text("problem: craig-6.7-planar-rr\nanswers:\n  M: [['$m_2 l_2^2 + 2 m_2 l_1 l_2 c_2 + (m_1 + m_2) l_1^2$',"
                     " '$m_2 l_2^2 + m_2 l_1 l_2 c_2$'], ['$m_2 l_2^2 + m_2 l_1 l_2 c_2$', '$m_2 l_2$']]\n", encoding="utf-8")
    page = CliRunner().invoke(cli, ["check", str(PROBLEM), str(latex), "-f", "html", "--reveal", "--no-cache"]).output
    bullets = _bullets(page)
    assert not [b for b in bullets if "read '" in b or "Expected" in b], bullets
    assert page.count('<div class="written">written: <code>$m_2 l_2^2 + m_2 l_1 l_2 c_2$</code></div>') == 2
    (m22,) = [b for b in bullets if b.startswith("M[2,2]: ")]
    assert "l₂=" in m22  # the wrong entry's diagnosis is kept
    # the JSON report of the same check still says it all, in plain form
    data = json.loads(CliRunner().invoke(cli, ["check", str(PROBLEM), str(latex), "-f", "json", "--reveal", "--no-cache"]).output)
    feedback = [f for q in data["questions"] for f in q["feedback"]]
    assert "M[2,1]: read '$m_2 l_2^2 + m_2 l_1 l_2 c_2$' as 'm2*l2**2 + m2*l1*l2*cos(theta2)'." in feedback
    assert any(f.startswith("M[2,2]: ") and f.endswith(" Expected: l2**2*m2.") for f in feedback)


# --------------------------------------------------------------------------- in a browser


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    with Browser(tmp_path_factory.mktemp("chromium-profile")) as b:
        yield b


def assert_renders(browser: Browser, page: Path, shot: Path, *, widths=(1000, 420)) -> dict:
    """Open ``page`` at each width: MathML laid out natively with non-zero boxes, fractions taller than
    letters, nothing overflowing the page, every image loaded, nothing fetched but local files."""
    first = None
    for width in widths:
        browser.resize(width)
        browser.open(page)
        layout = browser.layout()
        assert layout["scripts"] == 0
        assert layout["scrollWidth"] <= layout["clientWidth"], (width, layout["scrollWidth"], layout["clientWidth"])
        for m in layout["maths"]:
            assert m["display"] in ("math", "inline math", "block math"), m  # rendered as MathML, not as text
            assert m["w"] > 0 and m["h"] > 0, m
            assert m["left"] >= 0, m
        letter = max((i["h"] for i in layout["identifiers"]), default=0)
        for f in layout["fractions"]:
            assert f["h"] > 1.5 * letter, (f, letter)  # numerator over denominator
        for image in layout["images"]:
            assert image["w"] > 0 and image["h"] > 0 and image["shown"] > 0, image
        assert all(u.startswith("file:") for u in browser.requests), browser.requests
        if width == widths[0]:
            assert layout["scrolling"] == 0  # at a desktop width even the widest entry fits its box
            browser.screenshot(shot)
            first = layout
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 10_000
    return first


def test_answer_key_renders_in_a_browser(browser, tmp_path):
    page = tmp_path / "key.html"
    page.write_text(CliRunner().invoke(cli, ["solve", str(PROBLEM), "--format", "html"]).output, encoding="utf-8")
    layout = assert_renders(browser, page, tmp_path / "key.png")
    # M, V, G, J, Mx whole; tau entry by entry ("=" and the entry): one <math> per entry, not per term
    assert len(layout["maths"]) >= 9 and len(layout["fractions"]) >= 4  # Mx's entries are fractions


def test_check_page_renders_each_entry_as_read(browser, tmp_path):
    sub = tmp_path / "fay.yaml"
    answers = {"M": CLASS["fay"][0]["M"], "V": V, "G": CLASS["fay"][0]["G"], "J": J,
               "tau": ["$" + "\\dot{\\theta}_1" + "$", "</code><script>alert(1)</script>"]}
    sub.write_text(yaml.safe_dump({"problem": PID, "student": "<img src=x onerror=alert(1)>", "answers": answers}))
    result = CliRunner().invoke(cli, ["check", str(PROBLEM), str(sub), "--format", "html", "--reveal"])
    assert result.exit_code == 1
    assert "<script" not in result.output and "<img" not in result.output
    page = tmp_path / "check.html"
    page.write_text(result.output, encoding="utf-8")
    layout = assert_renders(browser, page, tmp_path / "check.png")
    assert len(layout["maths"]) >= 12


ARM3 = PROBLEMS / "puma560-arm3.yaml"


def test_html_key_of_the_puma_arm_fits_the_page(browser, tmp_path):
    """The 3-joint Puma's V entries are several hundred characters: broken over rows (one <mtable>
    row per run of whole terms), they fit a desktop page without a scrollbar on any entry."""
    page = tmp_path / "arm3-key.html"
    result = CliRunner().invoke(cli, ["solve", str(ARM3), "--format", "html"])
    assert result.exit_code == 0, result.output
    page.write_text(result.output, encoding="utf-8")
    assert_renders(browser, page, tmp_path / "arm3-key.png")
    broken = browser.evaluate("[...document.querySelectorAll('.entry')].filter(e => e.querySelector('mtable'))"
                              ".map(e => [e.querySelector('.label').textContent, e.querySelectorAll('mtr').length])")
    rows = dict(broken)
    assert rows.get("V[1]", 0) >= 3 and rows.get("V[2]", 0) >= 3, rows


def test_html_check_page_of_the_puma_arm_with_the_key_revealed_fits_the_page(browser, tmp_path):
    """Both columns of entries (the student's, as read, and the expected one) stay within their cells."""
    sub = Path(__file__).resolve().parent.parent / "solutions" / "puma560-arm3" / "mistake-V-sign-G-case.yaml"
    result = CliRunner().invoke(cli, ["check", str(ARM3), str(sub), "--format", "html", "--reveal"])
    assert result.exit_code == 1, result.output
    page = tmp_path / "arm3-check.html"
    page.write_text(result.output, encoding="utf-8")
    assert_renders(browser, page, tmp_path / "arm3-check.png")
    cells = browser.evaluate("[...document.querySelectorAll('td')].filter(c => c.scrollWidth > c.clientWidth + 1).length")
    assert cells == 0
    assert browser.evaluate("document.querySelectorAll('td mtable').length") >= 6  # V[1..3], read and expected


def test_feedback_and_class_report_render_in_a_browser(browser, graded, tmp_path):
    _, out = graded
    layout = assert_renders(browser, out / "feedback" / "eve.html", tmp_path / "feedback.png")
    assert len(layout["maths"]) >= 12
    layout = assert_renders(browser, out / "report.html", tmp_path / "report.png")
    assert sorted(i["src"] for i in layout["images"]) == [f"plots/{PID}-{k}.svg" for k in ("entries", "scores", "verdicts")]


# --------------------------------------------------------------------------- the class report


def test_the_class_is_graded_as_built(graded):
    _, out = graded
    got = {r["student"]: {q["id"]: q["verdict"] for q in r["problems"][PID]["result"]["questions"]} for r in records(out)}
    assert got == {s: {q: verdict(s, q) for q in QUESTIONS} for s in CLASS}


def expected_wrong(question: str, shape=(2, 2)) -> list[list[int]]:
    counts = Counter(e for _, _, wrong, _ in CLASS.values() for e in wrong.get(question, ()))
    return [[counts[(r, c)] for c in range(1, shape[1] + 1)] for r in range(1, shape[0] + 1)]


def expected_histogram(out: Path) -> list[int]:
    """From grades.csv: one bin per point of the problem's 16 (the last bin also holds 16)."""
    with open(out / "grades.csv", newline="") as handle:
        scores = [float(row[f"{PID}:total"]) for row in csv.DictReader(handle)]
    counts = [0] * 16
    for s in scores:
        counts[min(math.floor(s), 15)] += 1
    return counts


def test_report_numbers_match_the_class(graded):
    _, out = graded
    [stat] = classreport.class_stats(records(out), json.loads((out / "layout.json").read_text()))
    assert stat["students"] == len(CLASS) and stat["max_score"] == 16
    assert stat["verdicts"] == [{"question": q, "counts": {v: sum(verdict(s, q) == v for s in CLASS) for v in classreport.VERDICTS}}
                                for q in QUESTIONS]
    assert stat["histogram"] == {"edges": list(range(17)), "counts": expected_histogram(out)}
    # the matrix questions: M and J (Mx has no answer at all, so no heat map)
    shaped = {"M": sum(1 for s in CLASS if verdict(s, "M") not in ("missing", "invalid")),
              "J": sum(1 for s in CLASS if verdict(s, "J") != "missing")}
    assert stat["wrong_entries"] == [{"question": q, "shape": [2, 2], "students": shaped[q], "counts": expected_wrong(q)}
                                     for q in ("M", "J")]
    assert expected_wrong("M") == [[3, 2], [2, 2]]  # the mutation table, as counted by hand
    read = Counter(m for *_, errors in CLASS.values() for m in errors)
    got = {e["message"]: e["entries"] for e in stat["read_errors"]}
    assert {next(k for k in read if m.startswith(k)): n for m, n in got.items()} == dict(read)
    assert next(e for e in stat["read_errors"] if e["message"] == CARET)["where"] == ["M[1,1]", "M[2,2]"]
    summary = json.loads((out / "summary.json").read_text())
    codes = Counter()
    for q in summary["questions"]:
        codes.update(q["mistakes"])
    assert [(m["code"], m["answers"]) for m in stat["mistakes"]] == sorted(codes.items(), key=lambda kv: (-kv[1], kv[0]))[:10]


def test_report_page_tables_show_the_same_numbers(graded):
    _, out = graded
    tables = Tables((out / "report.html").read_text(encoding="utf-8")).tables
    verdicts = tables["verdicts-0"]
    assert verdicts[0] == ["question", *classreport.VERDICTS]
    assert verdicts[1:] == [[q, *(str(sum(verdict(s, q) == v for s in CLASS)) for v in classreport.VERDICTS)] for q in QUESTIONS]
    assert [int(row[1]) for row in tables["scores-0"][1:]] == expected_histogram(out)
    for q in ("M", "J"):
        assert [[int(x) for x in row[1:]] for row in tables[f"entries-0-{q}"][1:]] == expected_wrong(q)
    assert {row[0] for row in tables["read-errors-0"][1:]} >= {CARET, LAYOUT}


def test_plotted_artists_hold_the_numbers(graded):
    _, out = graded
    [stat] = classreport.class_stats(records(out), json.loads((out / "layout.json").read_text()))
    figs = classreport.figures(stat)
    [ax] = figs["scores"].axes
    assert [round(p.get_height()) for p in ax.patches] == expected_histogram(out)
    assert [p.get_x() for p in ax.patches] == list(range(16))
    [ax] = figs["verdicts"].axes
    bars = {c.get_label(): [round(p.get_height()) for p in c.patches] for c in ax.containers}
    assert bars == {v: [sum(verdict(s, q) == v for s in CLASS) for q in QUESTIONS] for v in classreport.VERDICTS}
    assert [t.get_text() for t in ax.get_xticklabels()] == QUESTIONS
    heat = figs["entries"].axes
    assert [a.get_title().split(":")[0] for a in heat] == ["M", "J"]
    for a, q in zip(heat, ("M", "J")):
        assert a.images[0].get_array().tolist() == expected_wrong(q)
        assert [int(t.get_text()) for t in a.texts] == [n for row in expected_wrong(q) for n in row]


def test_summary_links_the_plots_and_they_exist(graded):
    _, out = graded
    md = (out / "summary.md").read_text(encoding="utf-8")
    links = re.findall(r"!\[[^\]]*\]\((plots/[^)]+\.png)\)", md)
    assert links == [f"plots/{PID}-{k}.png" for k in ("scores", "verdicts", "entries")]
    for link in links:
        assert (out / link).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "[report.html](report.html)" in md
    assert sorted(p.name for p in (out / "plots").iterdir()) == sorted(f"{PID}-{k}.{f}" for k in ("entries", "scores", "verdicts")
                                                                       for f in ("png", "svg"))


def test_report_and_plots_are_byte_identical_across_runs_and_jobs(graded):
    root, out = graded
    again = grade(root / "class", root / "again", root / "cache", jobs=1)
    classreport._DRAWN.clear()  # draw the plots again, not from this process's memory of them
    third = root / "third"
    from robograde.gradebook import write_outputs

    write_outputs(third, records(out), json.loads((out / "layout.json").read_text()))

    def files(folder: Path, *, feedback: bool = True) -> dict[str, bytes]:
        names = ["report.html", *(f"plots/{p.name}" for p in (folder / "plots").iterdir())]
        if feedback:
            names += ["summary.md", *(f"feedback/{p.name}" for p in (folder / "feedback").glob("*.html"))]
        return {n: (folder / n).read_bytes() for n in sorted(names)}

    assert files(again) == files(out)
    assert files(third, feedback=False) == files(out, feedback=False)  # drawn anew: the same bytes
    svg = (out / "plots" / f"{PID}-scores.svg").read_bytes()
    assert b"<dc:date>" not in svg and b"Matplotlib v" not in svg


def test_a_student_removed_from_the_class_leaves_no_html(graded, tmp_path):
    root, _ = graded
    klass = tmp_path / "class"
    for s in ("ada", "dee"):
        (klass / s).mkdir(parents=True)
        (klass / s / "answers.yaml").write_text((root / "class" / s / "answers.yaml").read_text())
    out = grade(klass, tmp_path / "out", root / "cache", jobs=1)
    assert (out / "feedback" / "dee.html").exists()
    (klass / "dee" / "answers.yaml").unlink()
    (klass / "dee").rmdir()
    grade(klass, out, root / "cache", jobs=1)
    assert sorted(p.name for p in (out / "feedback").iterdir()) == ["ada.html", "ada.json", "ada.md"]
    assert "dee" not in (out / "report.html").read_text()

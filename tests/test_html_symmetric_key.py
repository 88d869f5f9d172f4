"""The HTML answer key shows a symmetric matrix (a mass matrix) as the text and LaTeX keys do.

When a symmetric answer is too wide for one bracketed matrix and is shown entry by entry, each
off-diagonal entry appears once, named for both places (``M[1,2] = M[2,1] = ...``, Craig's 1-based
numbering). A matrix that is not symmetric (a Jacobian) keeps every entry. The expected labels are
written here from the matrix's shape, not taken from the engine; that nothing is lost rests on
M[i,j] = M[j,i] (a mass matrix is symmetric), checked on the rendered entries themselves.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser

import pytest
import sympy as sp
import yaml
from click.testing import CliRunner
from conftest import PROBLEMS
from robograde.commands import cli
from robograde.html import matrix_html, safe_math

ARM3 = PROBLEMS / "puma560-arm3.yaml"
RR = PROBLEMS / "craig-6.7-planar-rr.yaml"


class Entries(HTMLParser):
    """The entry blocks of a page (``<div class="expr entry">``): per block its labels, in order, and
    the MathML after the last ``=``; the page's tags must be balanced (void elements aside)."""

    VOID = frozenset({"meta", "wbr", "br", "col", "img", "link", "hr", "input"})

    def __init__(self, text: str):
        super().__init__(convert_charrefs=True)
        self.blocks: list[tuple[list[str], str]] = []
        self.stack: list[str] = []
        self._depth = None  # stack depth of the entry block being read
        self._label = None
        self.feed(text)
        self.close()

    def handle_starttag(self, tag, attrs):
        if tag in self.VOID:
            return
        self.stack.append(tag)
        cls = dict(attrs).get("class", "")
        if tag == "div" and cls == "expr entry":
            self._depth = len(self.stack)
            self.blocks.append(([], ""))
        elif tag == "span" and cls == "label" and self._depth is not None:
            self._label = []

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1] if self.stack else None}>"
        if tag == "span" and self._label is not None:
            self.blocks[-1][0].append("".join(self._label))
            self._label = None
        if self._depth is not None and len(self.stack) == self._depth:
            self._depth = None
        self.stack.pop()

    def handle_data(self, data):
        if self._label is not None:
            self._label.append(data)


def entry_math(page: str) -> dict[str, tuple[str, ...]]:
    """Label(s) of each entry block -> the symbols, numbers and operators of the entry after its labels, in
    order (how the entry is broken over rows, which depends on the labels' width, left out)."""
    out = {}
    for m in re.finditer(r'<div class="expr entry">(.*?)</div>\n?(?=<div class="expr entry">|</div>)', page, re.DOTALL):
        block = m.group(1)
        labels = re.findall(r'<span class="label">([^<]*)</span>', block)
        rest = block.rsplit('</span> <math><mo>=</mo></math> ', 1)[1]
        tokens = []
        for math in re.findall(r"<math[^>]*>.*?</math>", rest, re.DOTALL):
            tokens += [t.strip() for t in ET.fromstring(math).itertext() if t.strip()]
        out[" = ".join(labels)] = tuple(tokens)
    return out


def all_math_is_valid(page: str) -> None:
    maths = re.findall(r"<math[^>]*>(.*?)</math>", page, re.DOTALL)
    assert maths
    for inner in maths:
        ET.fromstring(f"<math>{inner}</math>")  # well-formed XML
        safe_math(inner)  # only MathML Core presentation elements and attributes


def solve_html(path) -> str:
    result = CliRunner().invoke(cli, ["solve", str(path), "--format", "html"])
    assert result.exit_code == 0, result.output
    return result.output


def upper_triangle_labels(qid: str, n: int) -> list[list[str]]:
    """M[1,1]; M[1,2] = M[2,1]; ...; M[n,n]: the upper triangle row by row, 1-based."""
    return [[f"{qid}[{i},{j}]"] + ([f"{qid}[{j},{i}]"] if i != j else []) for i in range(1, n + 1) for j in range(i, n + 1)]


def test_mass_matrix_key_shows_each_off_diagonal_entry_once():
    page = solve_html(ARM3)  # the Puma arm's 3x3 M is too wide for a bracketed matrix: entry by entry
    parsed = Entries(page)
    assert parsed.stack == []
    mass = [labels for labels, _ in parsed.blocks if labels[0].startswith("M[")]
    assert mass == upper_triangle_labels("M", 3)
    assert "M[1,2] = M[2,1]" not in page  # each label in its own span, the = typeset as MathML
    all_math_is_valid(page)


def test_the_entry_shown_once_stands_for_both_places(monkeypatch):
    """Rendered without the symmetric flag, M[i,j] and M[j,i] typeset the same symbols and operators
    (M is symmetric), and the block shown once for both typesets them too: nothing of the key is lost."""
    from robograde.html import solution_page
    from robograde.solving import solve
    from robograde.spec import ProblemSpec

    solution = solve(ProblemSpec.from_file(ARM3))
    page = solution_page(solution)
    shown = entry_math(page)
    monkeypatch.setattr("robograde.engine.answers.SYMMETRIC_ASKS", frozenset())  # no question folded
    every = entry_math(solution_page(solution))
    assert all(every.values())
    assert [k for k in every if k.startswith("M[")] == [f"M[{i},{j}]" for i in (1, 2, 3) for j in (1, 2, 3)]
    for i in (1, 2, 3):
        for j in (1, 2, 3):
            label = f"M[{min(i, j)},{max(i, j)}]" + (f" = M[{max(i, j)},{min(i, j)}]" if i != j else "")
            assert every[f"M[{i},{j}]"] == shown[label]
    assert {k: v for k, v in every.items() if not k.startswith("M[")} == {k: v for k, v in shown.items() if not k.startswith("M[")}


@pytest.fixture(scope="module")
def long_jacobian(tmp_path_factory):
    """The Puma arm with a tool point off every axis and only a square Jacobian asked for (rows X0, Y0,
    Z0): its entries are too long for one bracketed matrix."""
    spec = yaml.safe_load(ARM3.read_text())
    for name in ("t1", "t2", "t3"):
        spec["parameters"][name] = {"positive": True, "sample": [0.01, 0.05]}
    spec["tool"] = {"position": ["t1", "-t2", "t3"]}
    spec["questions"] = [{"id": "J", "ask": "jacobian", "frame": 0, "rows": [0, 1, 2], "points": 2}]
    path = tmp_path_factory.mktemp("jacobian") / "arm3-tool.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def test_a_jacobian_key_keeps_every_entry(long_jacobian):
    page = solve_html(long_jacobian)
    parsed = Entries(page)
    assert parsed.stack == []
    assert [labels for labels, _ in parsed.blocks] == [[f"J[{i},{j}]"] for i in (1, 2, 3) for j in (1, 2, 3)]
    all_math_is_valid(page)


def test_a_symmetric_matrix_that_fits_is_one_bracketed_matrix():
    """Craig 6.7's 2x2 M fits the page: one bracketed matrix with both off-diagonal entries, as the text key prints it."""
    page = solve_html(RR)
    section = re.search(r"<h2>.*?M: .*?</section>", page, re.DOTALL).group(0)
    assert 'class="expr entry"' not in section
    assert section.count("<mtr>") == 2 and section.count("<mtd>") == 4
    all_math_is_valid(page)


def test_matrix_html_shows_the_upper_triangle_only_when_told():
    a, b = sp.symbols("a b")
    long = sum(sp.Symbol(f"x{k}") * sp.Symbol(f"y{k}") * a for k in range(1, 40))  # too wide for a bracketed matrix
    M = sp.Matrix([[long, long + b], [long + b, long]])
    symmetric = [labels for labels, _ in Entries(matrix_html("M", M, symmetric=True)).blocks]
    plain = [labels for labels, _ in Entries(matrix_html("M", M)).blocks]
    assert symmetric == [["M[1,1]"], ["M[1,2]", "M[2,1]"], ["M[2,2]"]]
    assert plain == [["M[1,1]"], ["M[1,2]"], ["M[2,1]"], ["M[2,2]"]]
    # a matrix that is not square is never folded, whatever the flag says
    N = sp.Matrix([[long, long], [long, long], [long, long]])
    assert len(Entries(matrix_html("N", N, symmetric=True)).blocks) == 6

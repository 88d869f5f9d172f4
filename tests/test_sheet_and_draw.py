"""The problem sheet (robograde sheet) and the arm drawing (robograde draw).

The drawing is checked through what is drawn: the link segments, axis arrows and labels
read back from the matplotlib artists, against frame positions derived by hand here
(the planar RR arm of Craig's example 6.7 in both DH conventions, and Craig's ^0P_3 of the
PUMA 560's first three joints), not against the engine that made them.
"""

from __future__ import annotations

import base64
import math
import os
import re
import shutil
import subprocess
from decimal import Decimal

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from conftest import PROBLEMS
from robograde.commands import cli
from robograde.draw import arm_figure, arm_geometry, drawing_values
from robograde.errors import SpecError
from robograde.sheet import latex_text, make_sheet, markdown_text, render_sheet
from robograde.spec import ProblemSpec

CRAIG = str(PROBLEMS / "craig-6.7-planar-rr.yaml")
STANDARD = str(PROBLEMS / "planar-rr-standard-dh.yaml")
PUMA3 = str(PROBLEMS / "puma560-arm3.yaml")
PR = str(PROBLEMS / "seed-q2-pr.yaml")
PNG = b"\x89PNG\r\n\x1a\n"

#: Chosen numbers for the planar RR arm.
L1, L2, TH1, TH2 = 0.7, 0.4, 30.0, 45.0
RR_POSE = [f"theta1={TH1:g}deg", f"theta2={TH2:g}deg", f"l1={L1}", f"l2={L2}"]

#: Every character Markdown, HTML or LaTeX gives a meaning to, in a problem's strings.
HOSTILE = r'<script>alert("x")</script> $x^2$ #1 a_b \emph{c} & 50% ~ {} [x] | *b* `c` --- θ é 😀'


def load(path: str) -> ProblemSpec:
    return ProblemSpec.from_file(path)


def run(*args: str):
    return CliRunner().invoke(cli, list(args), prog_name="robograde")


def assert_one_line_error(result, *phrases: str) -> str:
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.stderr
    for phrase in phrases:
        assert phrase in lines[0], (phrase, lines[0])
    assert "Traceback" not in result.output
    return lines[0]


def lines_by_gid(fig) -> dict[str, np.ndarray]:
    """gid -> the 3-D points of that Line3D, as an (n, 3) array."""
    out = {}
    for line in fig.axes[0].get_lines():
        if line.get_gid():
            out[line.get_gid()] = np.array(line.get_data_3d(), dtype=float).T
    return out


def labels(fig) -> dict[str, np.ndarray]:
    """Each drawn axis name (X0, Z2, ...) -> the 3-D position of the label that names it."""
    out = {}
    for text in fig.axes[0].texts:
        if text.get_gid() == "label":
            for name in text.get_text().split(", "):
                out[name] = np.array(text.get_position_3d(), dtype=float)
    return out


def close(actual, expected, tol=1e-9) -> bool:
    return np.allclose(np.asarray(actual, float), np.asarray(expected, float), atol=tol)


# --------------------------------------------------------------------------- the drawing: geometry


def test_drawn_frame_origins_match_the_forward_kinematics_of_a_planar_rr_arm():
    problem = load(CRAIG)
    fig = arm_figure(problem, drawing_values(problem, RR_POSE))
    c1, s1 = math.cos(math.radians(TH1)), math.sin(math.radians(TH1))
    c12, s12 = math.cos(math.radians(TH1 + TH2)), math.sin(math.radians(TH1 + TH2))
    origin2 = (L1 * c1, L1 * s1, 0)
    tool = (L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0)
    drawn = lines_by_gid(fig)
    assert close(drawn["segment-0-1"], [(0, 0, 0), (0, 0, 0)])  # {1} sits on {0} (alpha_0 = a_0 = d_1 = 0)
    assert close(drawn["segment-1-2"], [(0, 0, 0), origin2])
    assert close(drawn["segment-2-tool"], [origin2, tool])
    # the axis arrows start at their frame's origin: X2 along (c12, s12, 0), every Z up
    for name, start, direction in [("X0", (0, 0, 0), (1, 0, 0)), ("X1", (0, 0, 0), (c1, s1, 0)),
                                   ("X2", origin2, (c12, s12, 0)), ("Z2", origin2, (0, 0, 1))]:
        a, b = drawn[name]
        assert close(a, start), name
        assert close((b - a) / np.linalg.norm(b - a), direction), name


def test_drawn_frames_of_the_standard_dh_arm_sit_at_the_link_ends():
    problem = load(STANDARD)
    fig = arm_figure(problem, drawing_values(problem, RR_POSE))
    c1, s1 = math.cos(math.radians(TH1)), math.sin(math.radians(TH1))
    c12, s12 = math.cos(math.radians(TH1 + TH2)), math.sin(math.radians(TH1 + TH2))
    drawn = lines_by_gid(fig)
    assert close(drawn["segment-0-1"], [(0, 0, 0), (L1 * c1, L1 * s1, 0)])
    assert close(drawn["segment-1-2"][1], (L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0))
    # standard DH: joint 2 turns about Z1, through {1}'s origin at the end of link 1
    a, b = drawn["joint-2"]
    assert close((a + b) / 2, (L1 * c1, L1 * s1, 0))


def test_drawn_frame_3_of_the_puma_arm_is_where_craig_puts_it():
    # Craig's PUMA (first three rows): 0P_3 = (a2 c1 c2 - d3 s1, a2 s1 c2 + d3 c1, -a2 s2), with the
    # lengths at their sample ranges' midpoints (a2 in [0.3, 0.5], d3 in [0.1, 0.2]).
    problem = load(PUMA3)
    th1, th2 = math.radians(30), math.radians(-40)
    values = drawing_values(problem, ["theta1=30deg", "theta2=-40deg", "theta3=70deg"])
    a2, d3 = 0.4, 0.15
    c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
    expected = (a2 * c1 * c2 - d3 * s1, a2 * s1 * c2 + d3 * c1, -a2 * s2)
    drawn = lines_by_gid(arm_figure(problem, values))
    assert close(drawn["segment-2-3"], [(0, 0, 0), expected])
    a, b = drawn["Z3"]  # Z3 is parallel to Z2 = Rz(theta1) Rx(-90deg) Z = (-s1, c1, 0)
    assert close(a, expected)
    assert close((b - a) / np.linalg.norm(b - a), (-s1, c1, 0))


def test_every_frame_axis_is_labelled_beyond_its_arrow():
    problem = load(PUMA3)
    fig = arm_figure(problem, drawing_values(problem, ["theta2=-30deg", "theta3=60deg"]))
    named = labels(fig)
    assert set(named) == {f"{axis}{i}" for axis in "XZ" for i in range(4)}
    drawn = lines_by_gid(fig)
    for name, where in named.items():
        a, b = drawn[name]
        d = (b - a) / np.linalg.norm(b - a)
        offset = where - b
        along = float(offset @ d)
        # on the arrow's line past its tip, or beside the tip (never behind the frame's origin)
        assert along > 0 or np.linalg.norm(offset) < np.linalg.norm(b - a), name


def test_coinciding_frames_share_one_label():
    problem = load(CRAIG)  # at the zero pose {0} and {1} coincide
    texts = [t.get_text() for t in arm_figure(problem).axes[0].texts if t.get_gid() == "label"]
    assert "X0, X1" in texts and "Z0, Z1" in texts


def test_drawing_has_equal_axis_scaling_and_a_title_with_the_pose():
    problem = load(CRAIG)
    ax = arm_figure(problem, drawing_values(problem, ["theta1=30deg"])).axes[0]
    spans = [hi - lo for lo, hi in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    assert max(spans) - min(spans) < 1e-9 * max(spans)
    assert np.allclose(ax.get_box_aspect(), ax.get_box_aspect()[0])
    title = ax.get_title()
    assert "theta1 = 30°, theta2 = 0°" in title and "l1 = 1, l2 = 1" in title


def test_prismatic_joint_moves_its_frame_along_its_axis():
    problem = load(PR)  # d1 slides along Z0 = Z1
    geometry = arm_geometry(problem, drawing_values(problem, ["d1=0.5"]))
    assert close(geometry.frames[1].origin, (0, 0, 0.5))
    assert close(geometry.frames[2].z_axis, (0, -1, 0))  # alpha_1 = 90deg turns Z2 onto -Y0
    assert not geometry.joints[0].revolute


def test_lengths_without_a_value_use_the_sample_midpoint_or_one():
    assert drawing_values(load(PUMA3)).parameters == (("a2", 0.4, "sample midpoint"), ("d3", 0.15000000000000002, "sample midpoint"))
    assert drawing_values(load(CRAIG)).parameters == (("l1", 1.0, "no sample: 1"), ("l2", 1.0, "no sample: 1"))
    given = drawing_values(load(CRAIG), ["l2=0.25", "theta2=pi/2"])
    assert given.parameters[1] == ("l2", 0.25, "--pose")
    assert given.joints[1] == ("theta2", math.pi / 2, True)


@pytest.mark.parametrize(
    "item, phrase",
    [
        ("theta9=1", "'theta9' is not a joint variable"),
        ("theta1=abc", "expected a number"),
        ("theta1=l1", "expected a number"),
        ("theta1", "expected NAME=VALUE"),
        ("theta1=1/0", "finite"),
        ("m1=2", "does not change the drawing"),
        ("l1=30deg", "l1 is a length"),
    ],
)
def test_a_bad_pose_is_refused_with_what_is_accepted(item, phrase):
    with pytest.raises(SpecError, match=re.escape(phrase)):
        drawing_values(load(CRAIG), [item])
    assert_one_line_error(run("draw", CRAIG, "--pose", item, "-o", "unused.png"), "--pose", phrase)


def test_a_pose_value_given_twice_is_refused():
    with pytest.raises(SpecError, match="given twice"):
        drawing_values(load(CRAIG), ["theta1=1", "theta1=2"])


# --------------------------------------------------------------------------- the draw command


@pytest.mark.parametrize("ext, magic", [("png", PNG), ("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_draw_command_writes_the_picture_in_the_format_of_its_extension(tmp_path, ext, magic):
    out = tmp_path / f"arm.{ext}"
    result = run("draw", CRAIG, "--pose", "theta1=30deg", "-o", str(out))
    assert result.exit_code == 0, result.output
    assert out.read_bytes().startswith(magic)
    assert str(out) in result.stdout


def test_draw_command_refuses_a_format_it_cannot_write(tmp_path):
    assert_one_line_error(run("draw", CRAIG, "-o", str(tmp_path / "arm.jpg")), "arm.jpg", ".png, .svg or .pdf")
    assert not (tmp_path / "arm.jpg").exists()


# --------------------------------------------------------------------------- the sheet: content


def md_table(text: str, first_header: str) -> list[list[str]]:
    """The rows (cells) of the Markdown table whose header starts with ``| first_header |``."""
    lines = text.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith(f"| {first_header} |"))
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip().strip("|").split(" | ")])
    return rows


def md_sheet(path: str, pose=()) -> str:
    problem = load(path)
    return render_sheet(problem, "md", drawing_values(problem, pose), "sheet.png")


def test_sheet_has_the_dh_table_rows_in_order_with_craigs_column_names():
    rows = md_table(md_sheet(PUMA3), "i")
    assert rows[0] == ["i", "α<sub>i−1</sub>", "a<sub>i−1</sub>", "d<sub>i</sub>", "θ<sub>i</sub>", "joint"]
    assert rows[2:] == [
        ["1", "`0`", "`0`", "`0`", "`theta1`", "revolute (`theta1`)"],
        ["2", "`-90°`", "`0`", "`0`", "`theta2`", "revolute (`theta2`)"],
        ["3", "`0`", "`a2`", "`d3`", "`theta3`", "revolute (`theta3`)"],
    ]
    pr = md_table(md_sheet(PR), "i")
    assert pr[2][:5] == ["1", "`0`", "`0`", "`d1`", "`0`"] and "prismatic" in pr[2][5]
    assert pr[3][1] == "`90°`"


def test_standard_dh_sheet_names_the_columns_of_link_i():
    rows = md_table(md_sheet(STANDARD), "i")
    assert rows[0][1:5] == ["α<sub>i</sub>", "a<sub>i</sub>", "d<sub>i</sub>", "θ<sub>i</sub>"]
    assert rows[2][:5] == ["1", "`0`", "`l1`", "`0`", "`theta1`"]
    assert rows[3][:5] == ["2", "`0`", "`l2`", "`0`", "`theta2`"]


def test_sheet_numbers_the_questions_from_one_with_answer_keys_shapes_and_points():
    text = md_sheet(CRAIG)
    numbered = [line for line in text.splitlines() if re.match(r"\d+\. ", line)]
    assert numbered == [
        "1. mass matrix M(q) — answer `M` (2×2), 4 points.",
        "2. velocity terms V(q, qd) — answer `V` (2×1), 3 points.",
        "3. gravity terms G(q) — answer `G` (2×1), 3 points.",
        "4. joint torques tau — answer `tau` (2×1), 2 points.",
        "5. planar Jacobian 0J (rows X0, Y0) — answer `J` (2×2), 2 points.",
        "6. Cartesian mass matrix M_x in frame {0}, rows v_x, v_y — answer `Mx` (2×2), 2 points.",
    ]
    assert "Total: 16 points." in text


def test_sheet_says_which_values_the_drawing_uses():
    craig = md_sheet(CRAIG, ["theta1=30deg"])
    assert "The arm at `theta1 = 30°`, `theta2 = 0°`, drawn with `l1 = 1` (no sample range: 1)" in craig
    assert md_table(craig, "symbol")[3] == ["`l1`", "—", "positive", "—", "`1` (no sample: 1)"]
    puma = md_sheet(PUMA3)
    assert "(the zero pose)" in puma
    assert "`a2 = 0.4` (midpoint of its sample range \\[0.3, 0.5\\])" in puma
    assert "`d3 = 0.15` (midpoint of its sample range \\[0.1, 0.2\\])" in puma


def test_sheet_lists_parameters_links_gravity_and_the_tool():
    text = md_sheet(PUMA3)
    params = {row[0]: row for row in md_table(text, "symbol")[2:]}
    assert params["`g`"] == ["`g`", "—", "positive", "\\[9.7, 9.9\\]", "—"]
    links = md_table(text, "i | m<sub>i</sub>")
    assert links[4] == ["3", "`m3`", "`(0, -y3c, z3c)`", "`diag(Ixx3, Iyy3, Izz3)`"]
    assert "`(0, 0, -g)`" in text and "Tool point: the origin of frame {3}" in text
    craig = md_sheet(CRAIG)
    assert "`0` (point mass)" in craig and "<sup>2</sup>P<sub>T</sub> = `(l2, 0, 0)`" in craig
    one_link = md_sheet(str(PROBLEMS / "seed-q1-one-link.yaml"))
    assert "linear coefficient of theta1(t), rad/s" in one_link
    assert "Prescribed motion: `theta1(t) = b*t + c*t^2`" in one_link


# --------------------------------------------------------------------------- the sheet: files and formats


def test_markdown_sheet_links_a_png_written_beside_it(tmp_path):
    out = tmp_path / "week 3" / "sheet.md"
    result = run("sheet", CRAIG, "--pose", "theta1=30deg", "-o", str(out))
    assert result.exit_code == 0, result.output
    assert (tmp_path / "week 3" / "sheet.png").read_bytes().startswith(PNG)
    assert "![drawing of the arm with its frames](sheet.png)" in out.read_text(encoding="utf-8")


def test_sheet_shows_the_numbers_of_a_problem_written_with_decimals_as_decimals(tmp_path):
    """Every number of the PUMA 560's links and gravity, in every format, as the problem file writes it
    (read here with yaml): 17.4 and 0.35, never 87/5 or 7/20."""
    data = yaml.safe_load((PROBLEMS / "puma560.yaml").read_text(encoding="utf-8"))
    problem = load(str(PROBLEMS / "puma560.yaml"))
    md = render_sheet(problem, "md", drawing_values(problem), "sheet.png")
    rows = md_table(md, "i | m<sub>i</sub>")[2:]
    def number(x) -> str:  # the decimal as the file writes it (YAML's 0.00004 is the float 4e-05)
        return format(Decimal(repr(x)), "f")

    for k, link in enumerate(data["links"]):
        assert rows[k][1] == f"`{number(link['mass'])}`"
        assert rows[k][2] == "`(" + ", ".join(number(c) for c in link["com"]) + ")`"
        assert rows[k][3] == "`diag(" + ", ".join(number(c) for c in link["inertia"]) + ")`"
    assert "`(0, 0, -9.81)`" in md
    assert not re.search(r"`[^`]*\d/\d[^`]*`", md)  # no fraction anywhere in the sheet's numbers
    html = render_sheet(problem, "html", drawing_values(problem), "data:,")
    assert "<code>diag(0, 0, 0.35)</code>" in html and "<code>17.4</code>" in html and not re.search(r"<code>[^<]*\d/\d", html)
    tex = render_sheet(problem, "latex", drawing_values(problem), "arm.pdf")
    assert "\\operatorname{diag}\\left(0, 0, 0.35\\right)" in tex and "$17.4$" in tex and "\\frac" not in tex


def test_sheet_of_a_problem_written_with_fractions_keeps_them(tmp_path):
    data = yaml.safe_load((PROBLEMS / "craig-6.7-planar-rr.yaml").read_text(encoding="utf-8"))
    data["links"][0]["com"] = ["l1/2", 0, 0]  # a uniform rod's centre of mass, written as a fraction
    path = tmp_path / "rod.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    problem = load(str(path))
    md = render_sheet(problem, "md", drawing_values(problem), "sheet.png")
    assert md_table(md, "i | m<sub>i</sub>")[2][2] == "`(l1/2, 0, 0)`"


def test_html_sheet_is_self_contained_with_the_picture_embedded():
    result = run("sheet", CRAIG, "--format", "html")
    assert result.exit_code == 0, result.output
    page = result.stdout
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    sources = re.findall(r'src="([^"]*)"', page)
    assert len(sources) == 1 and sources[0].startswith("data:image/png;base64,")
    assert base64.b64decode(sources[0].split(",", 1)[1]).startswith(PNG)
    assert "<th>α<sub>i−1</sub></th>" in page and "<li>mass matrix M(q) — answer <code>M</code> (2×2), 4 points.</li>" in page


def test_latex_sheet_is_a_complete_document_with_its_picture_beside_it(tmp_path):
    result = run("sheet", PUMA3, "-o", str(tmp_path / "hw.1.tex"))  # the format from the extension
    assert result.exit_code == 0, result.output
    tex = (tmp_path / "hw.1.tex").read_text(encoding="utf-8")
    assert (tmp_path / "hw-1-arm.pdf").read_bytes().startswith(b"%PDF")
    for needed in ("\\documentclass", "\\usepackage{amsmath}", "\\usepackage{graphicx}", "\\usepackage{booktabs}",
                   "\\includegraphics[width=0.9\\linewidth]{hw-1-arm.pdf}", "\\end{document}",
                   "i & $\\alpha_{i-1}$ & $a_{i-1}$ & $d_i$ & $\\theta_i$ & joint \\\\",
                   "2 & $-90^\\circ$ & $0$ & $0$ & $\\theta_{2}$ & revolute ($\\theta_{2}$) \\\\",
                   "\\item mass matrix M(q) --- answer \\texttt{M} ($3\\times 3$), 4 points."):
        assert needed in tex, needed
    assert tex.isascii()


def test_sheet_without_a_file_is_refused_unless_it_is_html():
    assert_one_line_error(run("sheet", CRAIG), "needs -o FILE", "--format html")
    assert_one_line_error(run("sheet", CRAIG, "--format", "latex"), "needs -o FILE")


def test_sheet_command_reports_a_bad_pose_and_an_unwritable_file(tmp_path):
    assert_one_line_error(run("sheet", CRAIG, "--format", "html", "--pose", "theta3=1"), "--pose.theta3", "theta1, theta2, l1, l2")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert_one_line_error(run("sheet", CRAIG, "-o", str(blocker / "sheet.md")), str(blocker))


# --------------------------------------------------------------------------- escaping


@pytest.fixture
def hostile(tmp_path) -> ProblemSpec:
    data = yaml.safe_load((PROBLEMS / "craig-6.7-planar-rr.yaml").read_text(encoding="utf-8"))
    data["title"] = HOSTILE
    data["description"] = f"{HOSTILE}\n\n# not a heading\n===\n- not a list"
    data["parameters"]["l1"]["description"] = HOSTILE
    data["questions"][0]["title"] = HOSTILE
    path = tmp_path / "hostile.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    return ProblemSpec.from_file(path)


def test_markdown_sheet_escapes_the_problems_strings(hostile):
    import html as html_module

    import cmarkgfm  # GitHub's own Markdown parser: the ground truth of what the sheet shows

    text = render_sheet(hostile, "md", drawing_values(hostile), "sheet.png")
    assert not re.search(r"(?<!\\)<", text.replace("<sub>", "").replace("</sub>", "").replace("<sup>", "").replace("</sup>", ""))
    escaped = markdown_text(HOSTILE)
    assert text.startswith(f"# {escaped}\n")
    assert text.count(escaped) == 4  # title, description, parameter description, question title
    rendered = cmarkgfm.github_flavored_markdown_to_html(text)
    tags = set(re.findall(r"<([a-z0-9]+)", rendered))
    assert tags <= {"h1", "h2", "p", "table", "thead", "tbody", "tr", "th", "td", "sub", "sup", "code", "ol", "li", "img"}, tags
    title = re.search(r"<h1>(.*?)</h1>", rendered).group(1)
    assert html_module.unescape(title) == HOSTILE  # shown exactly as written, no markup of its own
    assert re.findall(r"<h[1-6]>", rendered).count("<h1>") == 1 and "not a heading" not in "".join(re.findall(r"<h2>.*?</h2>", rendered))
    assert "<p># not a heading === - not a list</p>" in rendered  # the description's lines, one paragraph
    assert "\\# not a heading === - not a list" in text  # a backslash only where a heading would open


def test_html_sheet_escapes_the_problems_strings(hostile):
    page = render_sheet(hostile, "html", drawing_values(hostile), "data:image/png;base64,")
    assert "<script" not in page
    assert "<title>&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt;" in page
    assert page.count("&lt;script&gt;") == 5  # <title>, <h1>, description, parameter, question


def test_latex_sheet_escapes_the_problems_strings(hostile):
    tex = render_sheet(hostile, "latex", drawing_values(hostile), "sheet-arm.pdf")
    escaped = latex_text(HOSTILE)
    assert f"\\title{{{escaped}}}" in tex
    for piece in ("\\textless{}script\\textgreater{}", "\\$x\\textasciicircum{}2\\$", "\\#1", "a\\_b",
                  "\\textbackslash{}emph\\{c\\}", "\\&", "50\\%", "\\textasciitilde{}", "{[}x{]}", "\\textbar{}",
                  "\\ensuremath{\\theta}", "\\'{e}", "\\texttt{[U+1F600]}"):
        assert piece in escaped, piece
    assert tex.isascii()


def _pdflatex() -> str:
    found = shutil.which("pdflatex")
    if found:
        return found
    if os.environ.get("CI") == "true":
        pytest.fail("pdflatex is missing under CI=true: .ci/run installs texlive-latex-base, -recommended and -extra")
    pytest.skip("pdflatex not installed: the LaTeX sheet is not compiled here (install texlive-latex-base, "
                "texlive-latex-recommended and texlive-latex-extra, or run under CI=true)")


@pytest.mark.parametrize("which", ["puma560-arm3", "hostile"])
def test_latex_sheet_compiles_with_pdflatex(tmp_path, hostile, which):
    pdflatex = _pdflatex()
    problem = hostile if which == "hostile" else load(PUMA3)
    make_sheet(problem, "latex", ["theta2=-30deg"], tmp_path / "sheet.tex")
    done = subprocess.run(
        [pdflatex, "-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", "sheet.tex"],
        cwd=tmp_path, capture_output=True, text=True, errors="replace", timeout=180, stdin=subprocess.DEVNULL,
    )
    assert done.returncode == 0, done.stdout[-3000:]
    assert (tmp_path / "sheet.pdf").read_bytes().startswith(b"%PDF")
    assert "LaTeX Warning: File" not in done.stdout  # the picture was found


# --------------------------------------------------------------------------- a student's version (sheet --student)

VARIED = str(PROBLEMS.parent / "docs" / "examples" / "craig-6.7-varied.yaml")
COURSE_SECRET = "sheet-test-course-secret-0123456789abcdef"


def _student_values(student: str, *secret_args: str) -> tuple[str, str]:
    """(l1, l2) of the student's version, as the problem file `robograde variant` writes gives them."""
    result = run("variant", VARIED, "--student", student, *secret_args)
    assert result.exit_code == 0, result.output
    doc = yaml.safe_load(result.stdout)
    l1, l2 = doc["joints"][1]["a"], doc["links"][1]["com"][0]
    assert doc["links"][0]["com"][0] == l1
    return f"{l1:g}", f"{l2:g}"


def _sheet_md(tmp_path, *args: str) -> tuple[str, object]:
    out = tmp_path / f"sheet-{len(list(tmp_path.iterdir()))}.md"
    result = run("sheet", *args, "-o", str(out))
    return (out.read_text(encoding="utf-8") if out.exists() else ""), result


def test_sheet_for_a_student_shows_the_values_of_that_students_variant(tmp_path, monkeypatch):
    import hashlib
    import hmac

    monkeypatch.setenv("ROBOGRADE_SECRET", COURSE_SECRET)
    for student in ("ann", "s1234567", "bob@uni.edu"):
        l1, l2 = _student_values(student)
        # l2's value by the documented draw (robograde.variants): HMAC-SHA256 over the domain, problem, student, name
        message = b"\x00".join((b"robograde-variant/1", b"craig-6.7-varied", student.encode(), b"l2"))
        k = int.from_bytes(hmac.new(COURSE_SECRET.encode(), message, hashlib.sha256).digest()[:8], "big") % 3
        assert float(l2) == [0.4, 0.6, 0.8][k]
        text, result = _sheet_md(tmp_path, VARIED, "--student", student)
        assert result.exit_code == 0, result.output
        assert f"The version of student {markdown_text(student)}: `l1 = {l1}`, `l2 = {l2}`" in text
        # a_1 of the DH table and the centres of mass are the student's numbers, as decimals like the values given
        a1 = re.search(r"^\| 2 \| `0` \| `([^`]+)` \| `0` \| `theta2` \|", text, re.MULTILINE).group(1)
        com = dict(re.findall(r"^\| ([12]) \| `m[12]` \| `\(([^,`]+), 0, 0\)` \|", text, re.MULTILINE))
        assert [a1, com["1"], com["2"]] == [l1, l1, l2]
        assert "`l1`" not in text.split("## Links")[1].split("## Drawing")[0]  # no symbol left for a varied length
        assert f"the version of student {student}: l1={l1} l2={l2}" in result.stderr


def test_sheet_for_a_student_reads_the_secret_file_like_variant(tmp_path, monkeypatch):
    monkeypatch.delenv("ROBOGRADE_SECRET", raising=False)
    secret = tmp_path / "secret.txt"
    secret.write_text(COURSE_SECRET + "\n")
    l1, l2 = _student_values("ann", "--secret-file", str(secret))
    from_file = run("sheet", VARIED, "--student", "ann", "--secret-file", str(secret), "--format", "html")
    assert from_file.exit_code == 0 and f"<code>l1 = {l1}</code>, <code>l2 = {l2}</code>" in from_file.stdout
    monkeypatch.setenv("ROBOGRADE_SECRET", COURSE_SECRET)
    from_env = run("sheet", VARIED, "--student", "ann", "--format", "html")
    assert from_env.stdout == from_file.stdout  # the same secret from the environment: the same sheet


def test_sheet_for_a_student_of_a_varied_problem_needs_the_course_secret(tmp_path, monkeypatch):
    monkeypatch.delenv("ROBOGRADE_SECRET", raising=False)
    text, result = _sheet_md(tmp_path, VARIED, "--student", "ann")
    assert_one_line_error(result, "vary per student", "--secret-file FILE", "ROBOGRADE_SECRET")
    assert text == "" and list(tmp_path.iterdir()) == []  # nothing written


def test_sheet_for_a_student_of_a_problem_that_does_not_vary_is_everyones_sheet(tmp_path, monkeypatch):
    monkeypatch.delenv("ROBOGRADE_SECRET", raising=False)
    plain = run("sheet", CRAIG, "--format", "html")
    student = run("sheet", CRAIG, "--format", "html", "--student", "ann")
    assert plain.exit_code == student.exit_code == 0
    assert student.stdout == plain.stdout
    assert "nothing in craig-6.7-planar-rr varies per student" in student.stderr


def test_a_varied_problems_sheet_without_a_student_says_what_varies_and_draws_the_middle(tmp_path):
    """craig-6.7-varied: l1 over 0.5..1.5 and l2 over {0.4, 0.6, 0.8}; the sheet in symbols says so and
    draws l1 = 1 and l2 = 0.6, the middles of those spans (never a length of 1 "for want of a sample")."""
    text, result = _sheet_md(tmp_path, VARIED)
    assert result.exit_code == 0, result.output
    assert "varies per student: 0.5 to 1.5" in text and "varies per student: 0.4 to 0.8" in text
    assert "`l1 = 1` (varies per student, from 0.5 to 1.5: the middle)" in text
    assert "`l2 = 0.6` (varies per student, from 0.4 to 0.8: the middle)" in text

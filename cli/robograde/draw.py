"""The arm drawing: Craig's frames {0}..{N}, the links and the joint axes at a pose.

Two layers, kept apart so that tests can check the drawn numbers:

- geometry (pure, no matplotlib): :func:`drawing_values` reads ``--pose NAME=VALUE``
  assignments and picks a number for every other symbol the drawing needs;
  :func:`arm_geometry` (and :func:`frame_geometry`, its frames alone) evaluates the
  engine's transforms (:func:`~robograde.engine.chain.frame_pose`,
  :func:`~robograde.engine.chain.body_poses`, :func:`~robograde.engine.chain.tool_point`)
  at those numbers: the origin, X axis and Z axis of every frame in {0}, the joint axes
  and the tool point.
- plotting (matplotlib, imported only when a picture is made, Agg canvas, no display):
  :func:`arm_figure` draws that geometry on 3-D axes with equal scaling; :func:`save_drawing`
  and :func:`drawing_bytes` write it as PNG, SVG or PDF.

What is drawn: every link as a segment between successive frame origins ({0} to {1},
..., {N} to the tool point), every joint axis as a dashed line through its joint (joint i
moves about Z_i in Craig's modified convention, about Z_{i-1} in the standard one), and
every frame's X and Z axes as arrows labelled ``X0``, ``Z0``, ... Frames that coincide at
the pose share their arrows, labelled together (``X0, X1``). The tool point is a marker
labelled ``tool``.

The values: a joint not given with ``--pose`` is at 0; a parameter of the DH table or
the tool point not given is drawn at the midpoint of its ``sample:`` range, or at 1 (a
length) or 0 rad (a parameter used only in angles) when it has none. :class:`DrawingValues`
keeps which value came from where, so that the sheet can say so.
"""

from __future__ import annotations

import io
import math
import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import sympy as sp

from .engine.chain import body_poses, frame_pose, tool_point
from .errors import FormulaError, OutputError, SpecError
from .escape import printable
from .exprs import as_expr
from .safeexpr import parse_formula
from .spec import ProblemSpec, nearest

__all__ = [
    "DrawingValues",
    "FrameGeometry",
    "JointAxis",
    "ArmGeometry",
    "DRAWING_FORMATS",
    "drawing_values",
    "arm_geometry",
    "frame_geometry",
    "arm_figure",
    "save_drawing",
    "drawing_bytes",
    "draw",
    "number_text",
]

#: The picture formats matplotlib writes for us, by file extension.
DRAWING_FORMATS = ("png", "svg", "pdf")

Point = tuple[float, float, float]


# --------------------------------------------------------------------------- the values


@dataclass(frozen=True)
class DrawingValues:
    """The numbers a drawing is made at.

    ``joints``: (variable, value, revolute) for every joint in order (revolute values in
    radians). ``parameters``: (name, value, origin) for every parameter of the DH table or
    the tool point, where origin says where the value comes from: ``"--pose"``,
    ``"sample midpoint"``, ``"varies per student: midpoint"`` (the middle of the span of the
    students' numbers), ``"no sample: 1"`` or ``"no sample: 0"``.
    """

    joints: tuple[tuple[str, float, bool], ...]
    parameters: tuple[tuple[str, float, str], ...]

    @property
    def zero_pose(self) -> bool:
        return all(value == 0 for _, value, _ in self.joints)

    def substitution(self, problem: ProblemSpec) -> dict[sp.Symbol, sp.Float]:
        """Every symbol of the geometry -> its number."""
        symbols = problem.robot.symbols()
        out = {symbols[name]: sp.Float(value, 17) for name, value, _ in self.joints}
        out.update({symbols[name]: sp.Float(value, 17) for name, value, _ in self.parameters})
        return out

    def pose_text(self) -> str:
        """``theta1 = 30°, d2 = 0.5``: the joint values as plain text."""
        return ", ".join(f"{name} = {joint_value_text(value, revolute)}" for name, value, revolute in self.joints)

    def parameter_text(self) -> str:
        """``l1 = 1, l2 = 1``: the parameter values as plain text."""
        return ", ".join(f"{name} = {number_text(value)}" for name, value, _ in self.parameters)


def number_text(value: float) -> str:
    """A number as a reader wants it: 0.5, 1, 0.15, -0.0934 (six significant digits, no -0)."""
    text = f"{value:.6g}"
    return "0" if text in ("-0", "0") else text


def joint_value_text(value: float, revolute: bool) -> str:
    """A joint value: degrees for a revolute joint (30°), the length for a prismatic one."""
    return f"{number_text(math.degrees(value))}°" if revolute else number_text(value)


def _geometry_symbols(problem: ProblemSpec) -> tuple[list[str], set[str]]:
    """The parameters of the DH table and the tool point, in order of first use; and those used in lengths."""
    robot = problem.robot
    joint_qs = set(robot.q)
    order: list[str] = []
    lengths: set[str] = set()

    def collect(expr, is_length: bool) -> None:
        for s in sorted(as_expr(expr).free_symbols - joint_qs, key=lambda s: s.name):
            if s.name not in order:
                order.append(s.name)
            if is_length:
                lengths.add(s.name)

    for j in robot.joints:
        for key in ("alpha", "a", "d", "theta"):
            collect(getattr(j, key), key in ("a", "d"))
    for c in robot.tool:
        collect(c, True)
    return order, lengths


def drawing_values(problem: ProblemSpec, assignments: Iterable[str] = ()) -> DrawingValues:
    """The values to draw ``problem`` at: ``assignments`` (``"theta1=30deg"``, ``"l1=0.7"``), then defaults.

    NAME is a joint variable or a parameter of the DH table or the tool point; VALUE is a
    number, which may be written ``30deg`` or ``pi/6`` for an angle. Anything else is a
    :class:`SpecError` naming ``--pose`` and saying what is accepted.
    """
    robot = problem.robot
    names, lengths = _geometry_symbols(problem)
    joints = {j.variable: j for j in robot.joints}
    params = {p.name: p for p in robot.parameters}
    accepted = [j.variable for j in robot.joints] + names
    given: dict[str, float] = {}
    for item in assignments:
        name, sep, text = str(item).partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name or not text:
            raise SpecError.at(problem.source, ("--pose",), f"expected NAME=VALUE (such as theta1=30deg), got {item!r}")
        if name not in joints and name not in names:
            if name in robot.symbols():
                why = f"{name!r} does not change the drawing (it is in neither the DH table nor the tool point)"
            else:
                hint = nearest(name, accepted)
                why = (f"{name!r} is not a joint variable or a parameter of the DH table or the tool point"
                       f"{f'; did you mean {hint!r}?' if hint else ''}")
            raise SpecError.at(problem.source, ("--pose", name), f"{why} (--pose takes: {', '.join(accepted)})")
        if name in given:
            raise SpecError.at(problem.source, ("--pose", name), "given twice")
        angle = joints[name].is_revolute if name in joints else name not in lengths
        given[name] = _number(problem, name, text, angle)
    joint_values = tuple((j.variable, given.get(j.variable, 0.0), j.is_revolute) for j in robot.joints)
    param_values = []
    for name in names:
        if name in given:
            param_values.append((name, given[name], "--pose"))
            continue
        sample = params[name].sample if name in params else None
        vary = params[name].vary if name in params else None
        if vary is not None:  # one number per student: the middle of the span of their numbers
            low, high = vary.span()
            param_values.append((name, (low + high) / 2, "varies per student: midpoint"))
        elif sample is not None:
            param_values.append((name, (sample[0] + sample[1]) / 2, "sample midpoint"))
        elif name in lengths:
            param_values.append((name, 1.0, "no sample: 1"))
        else:
            param_values.append((name, 0.0, "no sample: 0"))
    return DrawingValues(joint_values, tuple(param_values))


def _number(problem: ProblemSpec, name: str, text: str, angle: bool) -> float:
    where = ("--pose", name)
    example = "30deg, -90deg or pi/6" if angle else "0.5 or 1.2"
    try:
        formula = parse_formula(text, degrees=angle)
    except FormulaError as exc:
        if not angle:
            try:
                parse_formula(text, degrees=True)
            except FormulaError:
                pass
            else:
                raise SpecError.at(problem.source, where, f"{name} is a length: expected a number such as {example}, "
                                   f"not an angle ({text!r})") from None
        raise SpecError.at(problem.source, where, f"expected a number such as {example}: {exc}") from None
    if not formula.is_constant():
        raise SpecError.at(problem.source, where, f"expected a number such as {example}, got {text!r}")
    value = formula.to_sympy({})
    try:
        number = float(value)
    except TypeError:
        number = math.nan
    if not math.isfinite(number):
        raise SpecError.at(problem.source, where, f"expected a finite real number, got {text!r}")
    return number


# --------------------------------------------------------------------------- the geometry


@dataclass(frozen=True)
class FrameGeometry:
    """Frame {index} in {0}: its origin ^0P_{i ORG} and unit axes ^0X_i, ^0Z_i."""

    index: int
    origin: Point
    x_axis: Point
    z_axis: Point


@dataclass(frozen=True)
class JointAxis:
    """Joint ``index``'s axis in {0}: a point on it (the joint), its direction, the joint type."""

    index: int
    point: Point
    direction: Point
    revolute: bool


@dataclass(frozen=True)
class ArmGeometry:
    """Everything drawn, as numbers in {0}."""

    frames: tuple[FrameGeometry, ...]
    joints: tuple[JointAxis, ...]
    tool: Point
    values: DrawingValues

    def points(self) -> list[Point]:
        """The frame origins {0}..{N}, then the tool point: the ends of the drawn link segments."""
        return [f.origin for f in self.frames] + [self.tool]


def _numbers(exprs: Sequence, subs: dict, what: str, source: str | None = None) -> Point:
    out = []
    for e in exprs:
        value = as_expr(e).xreplace(subs)
        if value.free_symbols:
            names = ", ".join(sorted(s.name for s in value.free_symbols))
            raise SpecError.at(source, ("--pose",), f"{what} still depends on {names}; give a value with --pose")
        out.append(float(sp.re(sp.N(value, 17))))
    return (out[0], out[1], out[2])


def arm_geometry(problem: ProblemSpec, values: DrawingValues | None = None) -> ArmGeometry:
    """The drawn geometry of ``problem`` at ``values`` (default: the zero pose and default lengths)."""
    robot = problem.robot
    values = values if values is not None else drawing_values(problem)
    subs = values.substitution(problem)
    frames = []
    for i in range(robot.dof + 1):
        pose = frame_pose(robot, i)
        R = pose.R
        frames.append(
            FrameGeometry(
                i,
                _numbers(pose.P, subs, f"the origin of frame {{{i}}}"),
                _numbers([R[0][0], R[1][0], R[2][0]], subs, f"X{i}"),
                _numbers([R[0][2], R[1][2], R[2][2]], subs, f"Z{i}"),
            )
        )
    joints = []
    bodies = body_poses(robot)
    for j in robot.joints:  # body frame {B_i}: its Z axis is joint i's axis in both conventions
        pose = bodies[j.index]
        joints.append(
            JointAxis(
                j.index,
                _numbers(pose.P, subs, f"joint {j.index}"),
                _numbers([pose.R[0][2], pose.R[1][2], pose.R[2][2]], subs, f"the axis of joint {j.index}"),
                j.is_revolute,
            )
        )
    tool = _numbers(tool_point(robot), subs, "the tool point")
    return ArmGeometry(tuple(frames), tuple(joints), tool, values)


def frame_geometry(problem: ProblemSpec, values: DrawingValues | None = None) -> list[tuple[Point, Point, Point]]:
    """(origin, X axis, Z axis) of frames {0}..{N} in {0}, as numbers."""
    return [(f.origin, f.x_axis, f.z_axis) for f in arm_geometry(problem, values).frames]


# --------------------------------------------------------------------------- the picture

_LINK = "#3b3b3b"
_X = "#d62728"
_Z = "#1f5fbf"
_JOINT = "#8c8c8c"
_TOOL = "#ff8c00"


def _scale(points: Sequence[Point]) -> float:
    """The size of the arm: the largest distance between two drawn points (1 when they coincide)."""
    arr = np.array(points, dtype=float)
    span = float(np.max(np.linalg.norm(arr[:, None, :] - arr[None, :, :], axis=-1))) if len(arr) > 1 else 0.0
    return span if span > 1e-9 else 1.0


def _key(origin: Point, direction: Point, size: float) -> tuple:
    return tuple(round(v / size, 6) + 0.0 for v in (*origin, *direction))


def _title(problem: ProblemSpec, values: DrawingValues) -> str:
    name = printable(problem.title or problem.id)
    if len(name) > 80:
        name = name[:77] + "..."
    pose = values.pose_text() + (" (zero pose)" if values.zero_pose else "")
    lines = [name, f"at {pose}"]
    if values.parameters:
        lines.append(f"lengths: {values.parameter_text()}")
    return "\n".join(printable(line) for line in lines)


def arm_figure(problem: ProblemSpec, values: DrawingValues | None = None, geometry: ArmGeometry | None = None):
    """A matplotlib Figure (Agg canvas) of the arm; see the module docstring for what is drawn.

    The artists carry gids for readers of the figure: ``segment-0-1`` ... ``segment-N-tool``
    (links), ``X0``, ``Z0``, ... (axis arrows, from the origin to the tip), ``joint-1`` ...
    (joint axes), ``tool`` (the tool marker); the axis labels are the texts.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the 3-D projection)

    geometry = geometry if geometry is not None else arm_geometry(problem, values)
    values = geometry.values
    size = _scale(geometry.points())
    axis_len = 0.22 * size
    head = 0.22 * axis_len

    fig = Figure(figsize=(7.0, 6.6), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(projection="3d")
    drawn: list[Point] = list(geometry.points())

    for j in geometry.joints:  # joint axes: dashed, through the joint, both ways
        p, d = np.array(j.point), np.array(j.direction)
        a, b = p - 0.32 * size * d, p + 0.32 * size * d
        ax.plot(*zip(a, b), linestyle="--" if j.revolute else ":", color=_JOINT, linewidth=1.2, gid=f"joint-{j.index}")
        drawn += [tuple(a), tuple(b)]

    points = geometry.points()
    names = [str(f.index) for f in geometry.frames] + ["tool"]
    for k in range(len(points) - 1):  # links: segments between successive origins
        (x0, y0, z0), (x1, y1, z1) = points[k], points[k + 1]
        ax.plot([x0, x1], [y0, y1], [z0, z1], color=_LINK, linewidth=4.5, solid_capstyle="round",
                gid=f"segment-{names[k]}-{names[k + 1]}")
    ox, oy, oz = zip(*(f.origin for f in geometry.frames))
    ax.plot(ox, oy, oz, linestyle="none", marker="o", markersize=5, color="black", gid="origins")
    ax.plot(*[[c] for c in geometry.tool], linestyle="none", marker="*", markersize=14, color=_TOOL, gid="tool")

    labels: dict[tuple, tuple[list[str], np.ndarray, np.ndarray, np.ndarray, str]] = {}
    arrows: list[tuple[np.ndarray, np.ndarray]] = []
    for f in geometry.frames:
        for axis, vec, other, colour in (("X", f.x_axis, f.z_axis, _X), ("Z", f.z_axis, f.x_axis, _Z)):
            o, d, n = np.array(f.origin), np.array(vec), np.array(other)
            tip = o + axis_len * d
            ax.plot(*zip(o, tip), color=colour, linewidth=2.0, gid=f"{axis}{f.index}")
            for side in (1, -1):  # the arrow head, in the frame's X-Z plane
                barb = tip - head * d + side * 0.45 * head * n
                ax.plot(*zip(tip, barb), color=colour, linewidth=2.0, gid=f"{axis}{f.index}-head")
            arrows.append((o, tip))
            entry = labels.setdefault(_key(f.origin, vec, size), ([], tip, d, n, colour))
            entry[0].append(f"{axis}{f.index}")
            drawn.append(tuple(tip + 0.3 * size * d))

    arr = np.array(drawn, dtype=float)
    centre = (arr.min(axis=0) + arr.max(axis=0)) / 2
    half = max(float((arr.max(axis=0) - arr.min(axis=0)).max()) / 2, 1e-9) * 1.02
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))  # equal scaling: one unit is as long on every axis
    ax.set_xlabel("x in {0}", parse_math=False)
    ax.set_ylabel("y in {0}", parse_math=False)
    ax.set_zlabel("z in {0}", parse_math=False)
    ax.view_init(elev=24, azim=-58)
    ax.set_title(_title(problem, values), fontsize=10, parse_math=False)
    fig.subplots_adjust(left=0.02, right=0.96, bottom=0.09, top=0.88)
    _legend(fig, geometry)
    _place_labels(fig, ax, labels, arrows, points, size)
    return fig


def _legend(fig, geometry: ArmGeometry) -> None:
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=_LINK, linewidth=4.5, label="link (frame origin to frame origin)"),
        Line2D([], [], color=_X, linewidth=2.0, label="X axis of frame {i}"),
        Line2D([], [], color=_Z, linewidth=2.0, label="Z axis of frame {i}"),
    ]
    if any(j.revolute for j in geometry.joints):
        handles.append(Line2D([], [], color=_JOINT, linestyle="--", linewidth=1.2, label="revolute joint axis"))
    if any(not j.revolute for j in geometry.joints):
        handles.append(Line2D([], [], color=_JOINT, linestyle=":", linewidth=1.2, label="prismatic joint axis"))
    handles.append(Line2D([], [], color=_TOOL, linestyle="none", marker="*", markersize=12, label="tool point"))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, framealpha=0.9)


def _place_labels(fig, ax, labels, arrows, points, size: float) -> None:
    """Write each axis label beyond its arrow's tip, where it overlaps other labels and lines least.

    Candidates lie on the arrow's line (further out, for association) or beside the tip in the
    frame's X-Z plane; each is scored in screen space against the labels already placed, the
    tool marker and points sampled along every drawn arrow and link.
    """
    from mpl_toolkits.mplot3d import proj3d

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    M = ax.get_proj()

    def screen(p) -> np.ndarray:
        x, y, _ = proj3d.proj_transform(p[0], p[1], p[2], M)
        return np.asarray(ax.transData.transform((x, y)), dtype=float)

    obstacles = []  # (screen point, weight)
    for a, b in arrows + [(np.array(points[k]), np.array(points[k + 1])) for k in range(len(points) - 1)]:
        for t in np.linspace(0.0, 1.0, 9):
            obstacles.append(screen(a + t * (b - a)))
    obstacles = np.array(obstacles) if obstacles else np.zeros((0, 2))
    tool = screen(points[-1])
    placed: list[tuple[np.ndarray, np.ndarray]] = [(tool - 9, tool + 9)]
    style = dict(fontsize=10, fontweight="bold", ha="center", va="center", parse_math=False, gid="label",
                 bbox=dict(boxstyle="round,pad=0.12", facecolor="white", edgecolor="none", alpha=0.75))
    for names, tip, d, n, colour in labels.values():
        text = ", ".join(names)
        probe = ax.text2D(0, 0, text, **style)
        extent = probe.get_window_extent(renderer)
        probe.remove()
        w, h = extent.width / 2 + 2, extent.height / 2 + 2
        candidates = [tip + f * size * d for f in (0.06, 0.11, 0.17, 0.24)]
        candidates += [tip + 0.03 * size * d + s * 0.08 * size * n for s in (1, -1)]
        best, best_score = candidates[0], math.inf
        for rank, c in enumerate(candidates):
            centre = screen(c)
            lo, hi = centre - (w, h), centre + (w, h)
            score = 0.0
            for plo, phi in placed:
                ox = max(0.0, min(hi[0], phi[0]) - max(lo[0], plo[0]))
                oy = max(0.0, min(hi[1], phi[1]) - max(lo[1], plo[1]))
                score += ox * oy
            if len(obstacles):
                inside = np.all((obstacles >= lo) & (obstacles <= hi), axis=1)
                score += 60.0 * float(inside.sum())
            score += 15.0 * rank
            if score < best_score:
                best, best_score = c, score
        centre = screen(best)
        placed.append((centre - (w, h), centre + (w, h)))
        ax.text(*best, text, color=colour, **style)


def _format_of(path: str | os.PathLike, fmt: str | None) -> str:
    fmt = (fmt or Path(path).suffix.lstrip(".")).lower()
    if fmt not in DRAWING_FORMATS:
        what = f"a .{fmt} file" if fmt else "a file without an extension"
        raise OutputError(f"{os.fspath(path)}: cannot draw to {what}; name the file .png, .svg or .pdf")
    return fmt


def _save(fig, target, fmt: str) -> None:
    metadata = {"png": {"Software": None}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
    with warnings.catch_warnings():  # a title in a script the font lacks draws boxes, not an error
        warnings.filterwarnings("ignore", message=r"Glyph .* missing from")
        fig.savefig(target, format=fmt, dpi=150 if fmt == "png" else 100, metadata=metadata)


def drawing_bytes(problem: ProblemSpec, values: DrawingValues | None = None, fmt: str = "png") -> bytes:
    """The picture as bytes (for a self-contained HTML sheet)."""
    fmt = _format_of(f"picture.{fmt}", fmt)
    buffer = io.BytesIO()
    _save(arm_figure(problem, values), buffer, fmt)
    return buffer.getvalue()


def save_drawing(problem: ProblemSpec, values: DrawingValues | None, path: str | os.PathLike, fmt: str | None = None) -> Path:
    """Write the picture to ``path`` (format from ``fmt`` or the extension: png, svg, pdf)."""
    fmt = _format_of(path, fmt)
    fig = arm_figure(problem, values)
    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        _save(fig, os.fspath(path), fmt)
    except OSError as exc:
        raise OutputError(f"{os.fspath(path)}: cannot write the drawing: {exc.strerror or exc}") from None
    return Path(path)


def draw(problem: ProblemSpec, output: str | os.PathLike, pose: Iterable[str] = ()) -> Path:
    """``robograde draw``: the arm at ``pose`` (``NAME=VALUE`` items) written to ``output``."""
    _format_of(output, None)  # refuse a bad extension before any work
    return save_drawing(problem, drawing_values(problem, pose), output)

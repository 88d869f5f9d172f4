"""Test helpers: exact identity checks and random evaluation points."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import sympy as sp

from robograde.engine import is_zero


def assert_identical(actual, expected, what: str = "matrix") -> None:
    """Every entry of actual - expected is identically zero (exact trigonometric normal form)."""
    actual, expected = sp.Matrix(actual), sp.Matrix(expected)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    for idx in range(len(actual)):
        diff = actual[idx] - expected[idx]
        assert is_zero(diff, budget=None) is True, f"{what}[{idx}]: {actual[idx]} != {expected[idx]}"


def random_point(robot, rng: np.random.Generator) -> dict:
    """Values for every symbol of ``robot``: parameters in their ranges, angles, rates, accelerations."""
    point = {}
    for p in robot.parameters:
        lo, hi = p.sample_range()
        point[p.symbol] = float(rng.uniform(lo, hi))
    for j in robot.joints:
        point[j.q] = float(rng.uniform(-np.pi, np.pi))
        point[j.qd] = float(rng.uniform(-2, 2))
        point[j.qdd] = float(rng.uniform(-2, 2))
    return point


def numeric(matrix, point) -> np.ndarray:
    """Evaluate a sympy matrix at a point to a float array."""
    return np.array(sp.Matrix(matrix).xreplace({k: sp.Float(v, 30) for k, v in point.items()}).evalf(30), dtype=float)


def output_files(out: Path) -> dict[str, bytes]:
    """Every file of an output folder by its path inside it (to compare two runs byte for byte)."""
    found = {}
    for root, _, names in os.walk(out):
        for name in names:
            path = Path(root) / name
            found[path.relative_to(out).as_posix()] = path.read_bytes()
    return found

"""Shared fixtures: the bundled problems, loaded once per test session."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

# The test run signs records and cache entries with a key of its own, never the user's
# ~/.config/robograde/cache-key (subprocesses inherit it through the environment).
os.environ.setdefault("ROBOGRADE_CACHE_KEY_FILE", os.path.join(tempfile.mkdtemp(prefix="robograde-test-key-"), "cache-key"))
# ... and a cache folder of its own (check's default cache: references, proofs, remembered checks).
os.environ["XDG_CACHE_HOME"] = tempfile.mkdtemp(prefix="robograde-test-cache-")
# Text reports are as wide as COLUMNS says: the tests expect the documented default (100 columns,
# output not a terminal), whatever the terminal or the test runner (pytest-xdist's workers) sets.
# A test about the width sets COLUMNS itself.
os.environ.pop("COLUMNS", None)
os.environ.pop("LINES", None)

from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parent.parent
PROBLEMS = ROOT / "problems"
SOLUTIONS = ROOT / "solutions"

BUNDLED = sorted(p.stem for p in PROBLEMS.glob("*.yaml"))
#: Bundled problems small enough for exact symbolic checks in the default run.
SYMBOLIC = [name for name in BUNDLED if name not in ("puma560", "puma560-arm3")]


def load(name: str) -> ProblemSpec:
    """A bundled problem by file stem."""
    return ProblemSpec.from_file(PROBLEMS / f"{name}.yaml")


@pytest.fixture(scope="session")
def problem():
    """Factory: problem(name) -> the bundled ProblemSpec (cached)."""
    cache: dict[str, ProblemSpec] = {}

    def get(name: str) -> ProblemSpec:
        if name not in cache:
            cache[name] = load(name)
        return cache[name]

    return get


@pytest.fixture(scope="session")
def craig_rr(problem):
    return problem("craig-6.7-planar-rr")


@pytest.fixture(scope="session")
def seed_q1(problem):
    return problem("seed-q1-one-link")


@pytest.fixture(scope="session")
def seed_q2(problem):
    return problem("seed-q2-pr")


@pytest.fixture(scope="session")
def seed_q3(problem):
    return problem("seed-q3-pr-cartesian")

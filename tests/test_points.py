"""Sample points: one pool per question, a seeded choice from it per answer (robograde.points)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from robograde import points
from robograde.compare import ProblemReference, compare
from robograde.parse import parse_submission
from robograde.spec import ProblemSpec

ROOT = Path(__file__).resolve().parent.parent
CRAIG = ROOT / "problems" / "craig-6.7-planar-rr.yaml"


def _window_start(seed: int, count: int, size: int) -> int:
    """The choice written out plainly: the first 8 bytes of SHAKE-256 of the seed's 8 little-endian
    bytes, read as a little-endian number, modulo the number of windows that fit in the pool."""
    data = hashlib.shake_256(seed.to_bytes(8, "little")).digest(8)
    number = sum(byte << (8 * k) for k, byte in enumerate(data))
    return number % (size - count + 1)


@pytest.mark.parametrize("seed,count", [(0, 96), (12345, 96), (2**64 - 1, 96), (7, 1), (99, 1024)])
def test_choice_is_the_documented_window_of_consecutive_points(seed, count):
    chosen = points.choose(seed, count)
    start = _window_start(seed, count, points.POOL)
    assert list(range(points.POOL))[chosen] == list(range(start, start + count))


def test_windows_cover_the_whole_pool():
    starts = {points.choose(seed, 96).start for seed in range(20000)}
    assert min(starts) == 0 and max(starts) == points.POOL - 96  # every point can be used
    assert len(starts) == points.POOL - 96 + 1


def test_a_sample_window_is_a_view_of_the_pool_and_its_reference_values_are_read_only(craig):
    _, ref = craig
    qref = ref.question("M")
    values, R = points.sample(qref, 42, 96)
    assert np.shares_memory(values["theta1"], points.pool(qref).table)
    with pytest.raises(ValueError):
        R[0, 0, 0] = 1.0


def test_choosing_more_points_than_the_pool_holds_is_refused():
    with pytest.raises(ValueError):
        points.choose(1, points.POOL + 1)


@pytest.fixture(scope="module")
def craig():
    spec = ProblemSpec.from_file(CRAIG)
    return spec, ProblemReference(spec)


def test_a_sample_is_read_only_and_its_copy_is_a_plain_dict(craig):
    _, ref = craig
    values, _ = points.sample(ref.question("M"), 42, 96)
    with pytest.raises(TypeError):
        values["theta1"] = np.zeros(96)
    copy = dict(values)
    assert type(copy) is dict
    copy["theta1"] = np.zeros(96)  # a copy may change
    assert not np.all(values["theta1"] == 0)


def test_values_from_the_pool_equal_evaluating_at_the_chosen_points(craig):
    _, ref = craig
    for qid in ("M", "V", "G"):
        qref = ref.question(qid)
        values, R = points.sample(qref, 2024, 96)
        plain = dict(values)
        assert np.array_equal(R, qref.evaluate(plain), equal_nan=True)
        for code, detail, fn in qref.alternatives:
            assert np.array_equal(points.at(fn, values), fn(plain), equal_nan=True), code
        for row in qref.terms:
            for fn in row:
                if fn is not None:
                    assert np.array_equal(points.at(fn, values), fn(plain), equal_nan=True)


def test_the_pool_computes_each_point_once(craig):
    _, ref = craig
    qref = ref.question("G")
    calls = []

    def counted(values):
        calls.append(len(next(iter(values.values()))))
        return qref.evaluate(values)

    seen: set[int] = set()
    for seed in range(40):
        values, _ = points.sample(qref, seed, 96)
        before = len(calls)
        points.at(counted, values)
        new = set(range(values.index.start, values.index.stop)) - seen
        seen |= new
        assert calls[before:] == ([len(new)] if new else [])  # only the points not yet computed
    assert sum(calls) == len(seen) <= points.POOL


def test_points_depend_on_the_problem_question_and_seed_only(craig):
    spec, ref = craig
    again = ProblemReference(ProblemSpec.from_file(CRAIG))  # another reference of the same problem
    a, _ = points.sample(ref.question("M"), 5, 96)
    b, _ = points.sample(again.question("M"), 5, 96)
    assert all(np.array_equal(a[n], b[n]) for n in a)
    c, _ = points.sample(ref.question("V"), 5, 96)
    assert not np.array_equal(a["theta1"], c["theta1"])  # each question has its own pool


def test_the_same_answer_gets_the_same_verdict_in_any_order(craig):
    spec, ref = craig
    docs = [{"problem": spec.id, "student": f"s{i}", "answers": {"G": [g, "m2*l2*g*cos(theta1 + theta2)"]}}
            for i, g in enumerate(["m2*l2*g*cos(theta1+theta2) + (m1+m2)*l1*g*cos(theta1)",
                                   "m2*l2*g*cos(theta1+theta2) - (m1+m2)*l1*g*cos(theta1)",
                                   "0"])]
    first = [compare(parse_submission(d, spec, resolver=ref.resolver).answers[0], ref.question("G"),
                     seed_text=d["answers"]["G"][0]) for d in docs]
    fresh = ProblemReference(spec)
    second = [compare(parse_submission(d, spec, resolver=fresh.resolver).answers[0], fresh.question("G"),
                      seed_text=d["answers"]["G"][0]) for d in reversed(docs)]
    assert [v.status for v in first] == [v.status for v in reversed(second)]
    assert first[0].status == "correct" and first[1].status != "correct" and first[2].status != "correct"
    assert [v.feedback for v in first] == [v.feedback for v in reversed(second)]


def _audit_plainly(seed: int, count: int, size: int, window: range) -> list[int]:
    """The audit points written out plainly: 16-bit little-endian words of SHAKE-256 of b"audit\\0" and
    the seed's 8 little-endian bytes, modulo size, each kept the first time it appears outside the window."""
    words = 4 * count
    while True:
        data = hashlib.shake_256(b"audit\x00" + seed.to_bytes(8, "little")).digest(2 * words)
        kept: list[int] = []
        for k in range(0, len(data), 2):
            v = (data[k] | data[k + 1] << 8) % size
            if v not in window and v not in kept:
                kept.append(v)
            if len(kept) == count:
                return kept
        words *= 2


@pytest.mark.parametrize("seed", [0, 7, 2**64 - 1])
def test_audit_points_are_the_documented_points_outside_the_window(craig, seed):
    _, ref = craig
    qref = ref.question("G")
    values, _ = points.sample(qref, seed, 96)
    extra, R = points.audit(values, qref, seed)
    window = range(values.index.start, values.index.stop)
    expected = _audit_plainly(seed, 8, points.POOL, window)
    table = points.pool(qref).table
    names = points.pool(qref).names
    assert all(np.array_equal(extra[n], table[names.index(n), expected]) for n in names)
    assert np.array_equal(R, qref.evaluate(dict(extra)), equal_nan=True)
    with pytest.raises(ValueError):
        extra["theta1"][0] = 0.0  # read-only, as the window's values


def test_an_undecided_entry_is_tested_in_40_digits_outside_its_window(craig):
    spec, ref = craig
    qref = ref.question("G")
    # right to 1e-9 at every point, outside the exact class (exp): the exact decision cannot settle it
    wrong = "m2*l2*g*cos(theta1 + theta2) + 1e-9*exp(theta1)"
    doc = {"problem": spec.id, "answers": {"G": ["m2*l2*g*cos(theta1+theta2) + (m1+m2)*l1*g*cos(theta1)", wrong]}}
    answer = parse_submission(doc, spec, resolver=ref.resolver).answers[0]
    verdict = compare(answer, qref, seed_text="audit-test")
    (entry,) = [e for e in verdict.entries if e.index == (1, 0)]
    assert entry.mistakes == ("close_but_wrong",)
    from robograde.compare import _seed
    window = points.choose(_seed(spec.digest or spec.id, "G", "audit-test"), 3 * ref.samples)
    at = dict(entry.counterexample)["theta1"]
    theta1 = points.pool(qref).values["theta1"]
    where = [int(i) for i in np.flatnonzero(theta1 == at)]
    assert where and not any(window.start <= i < window.stop for i in where)  # a point outside the window

"""Deciding whether a student's entry equals the reference entry: exact, deterministic, bounded by work.

:func:`decide` compares two sympy expressions and answers ``equal``,
``different`` or ``unknown``. It is a pure function of its inputs: the limit
is counted in *work* (terms multiplied, reduced and visited), never in
seconds, so the same inputs give the same :class:`Decision`, with the same
work count, on any machine under any load. Each call gets its own
:class:`WorkBudget`; nothing is shared between entries.

Reuse
-----
A reference is analysed and converted once per process (its *snapshot*),
and angle expansions are remembered; every remembered computation records the
work it cost and the most it needed at any point and charges both again when
reused, so a decision's work is the same whether or not anything was cached.
The answer is analysed against the reference's base angles; only when it
refines one (``theta/2`` against ``theta``) are both sides converted together.

How it decides
--------------
Both sides are brought to a canonical form: a ratio of polynomials with
integer coefficients in *generators*, reduced modulo their relations.

* Symbols (parameters, joint variables, rates, ``t``) are generators.
* ``sin``/``cos`` (and ``tan``, ``cot``, ``sec``, ``csc`` over a denominator):
  every argument is split into a rational multiple of ``pi`` (evaluated
  exactly: ``cos(x + pi/6) = sqrt(3)/2 cos x - sin(x)/2``) and rational
  multiples of *directions* (monomials: ``theta1``, ``omega*t``,
  ``A*sin(omega*t)``). For each direction one base angle is chosen, the gcd of
  all its coefficients (``theta/2`` and ``2*theta`` both present: base
  ``theta/2``), and sin/cos of it become generators ``s``, ``c`` with the
  relation ``s**2 = 1 - c**2``. Arguments nest (trajectories ``theta1 = A
  sin(omega t)``): inner angles are settled first, layer by layer.
* ``p**(a/b)`` for rational ``p``: one generator per prime, ``rho**L = p``
  (square roots of distinct primes are independent, as are real roots in
  general), ``pi`` a free generator (transcendental).
* ``Abs(f)`` is ``sigma*f`` with ``sigma = sign(f)``, ``sigma**2 = 1``, unless the
  assumptions settle the sign (``sqrt(m**2) = m`` for ``m`` positive).
  ``sqrt(f)`` of a non-constant ``f`` is a generator ``y`` with ``y**2 = f``.
* Anything else (``exp``, ``atan2``, ...) is an opaque generator keyed by its
  canonical arguments: enough to prove equality, never used to prove a
  difference.

``p/q = r/s`` is decided by ``p*s - r*q == 0``. *Equal* needs only true
relations, so it is always sound. *Different* is concluded only where the
representation is faithful: symbols and the ``e**(i u)`` of directions that
are rationally independent are algebraically independent (Ax's theorem), so
a non-zero reduced form is a non-zero function. With ``sigma`` generators
every sign pattern is checked on its own and a difference counts only in a
region shown to exist (a witness point); ``y`` generators are eliminated by
norms (``a + b*y != 0`` if ``a**2 - b**2*f != 0``). Coefficients that
involve constants of unknown independence (``sin(1)``, ``E``, ``cos(pi/7)``)
are shown non-zero numerically with 60 digits, or the answer is ``unknown``.

Decimals
--------
DECIMAL RULE. A decimal in an answer is the exact number it writes: 0.866 is
433/500, not sqrt(3)/2, and 0.5236 radians is 1309/2500, not pi/6. An entry
that differs from the correct one only because decimals approximate numbers
that have no exact decimal form (irrational constants such as sqrt(3)/2 or
pi/6, or fractions such as 1/3) is *different*, exactly like any other wrong
number; its diagnosis is ``decimal_approximation`` with the number of
significant figures that agree (the fewest over all such decimals, never
more than the decimal has). The rule is applied the same way to factors
(``0.866*g*(m1 + m2)`` for ``sqrt(3)/2*g*(m1 + m2)``) and to phases
(``cos(theta2 + 0.5236)`` for ``cos(theta2 + pi/6)``). A decimal that agrees
to fewer than 2 significant figures is not an approximation, just wrong; an
exact correct value written as a decimal (0.5 for 1/2) is simply correct.
"""

from __future__ import annotations

import hashlib
import math
import threading
from collections.abc import Iterable
from dataclasses import dataclass
from fractions import Fraction
from itertools import product as _patterns
from operator import add as _add
from operator import ge as _ge

import mpmath
import sympy as sp
from sympy.core.sorting import default_sort_key

from .exprs import as_expr

__all__ = ["DECIMAL_RULE", "DEFAULT_WORK_LIMIT", "Decision", "WorkBudget", "decide"]

#: The rule for decimals in answers (the module docstring's paragraph, for the documentation).
DECIMAL_RULE = (
    "A decimal in an answer is the exact number it writes: 0.866 is 433/500, not sqrt(3)/2, and 0.5236 "
    "radians is 1309/2500, not pi/6. An entry that differs from the correct one only because decimals "
    "approximate numbers that have no exact decimal form (irrational constants such as sqrt(3)/2 or pi/6, "
    "or fractions such as 1/3) is *different*, exactly like any other wrong number; its diagnosis is "
    "``decimal_approximation`` with the number of significant figures that agree (the fewest over all such "
    "decimals, never more than the decimal has). The rule is applied the same way to factors "
    "(``0.866*g*(m1 + m2)`` for ``sqrt(3)/2*g*(m1 + m2)``) and to phases (``cos(theta2 + 0.5236)`` for "
    "``cos(theta2 + pi/6)``). A decimal that agrees to fewer than 2 significant figures is not an "
    "approximation, just wrong; an exact correct value written as a decimal (0.5 for 1/2) is simply correct."
)

#: Work units an entry may use: terms multiplied, reduced and visited. About 1 µs each on a laptop,
#: so an entry is settled (or found too hard) within a fraction of a second; the count, not the time, decides.
DEFAULT_WORK_LIMIT = 400_000

_TRIG = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)
_TRIG_TYPES = frozenset(_TRIG)
_OPAQUE_FUNCS = {
    sp.exp: mpmath.exp, sp.log: mpmath.log, sp.asin: mpmath.asin, sp.acos: mpmath.acos, sp.atan: mpmath.atan,
    sp.sinh: mpmath.sinh, sp.cosh: mpmath.cosh, sp.tanh: mpmath.tanh, sp.atan2: mpmath.atan2,
}
_MAX_RESTARTS = 8
_MAX_SIGMAS = 3
_WITNESS_POINTS = 48
_DIGITS = 60


# --------------------------------------------------------------------------------------------- budget


class _Exhausted(Exception):
    """The work budget ran out."""


class _Unsupported(Exception):
    """Something outside the decided class (the message says what)."""


class _Restart(Exception):
    """A base angle or a radical's root index had to be refined: convert again."""


class WorkBudget:
    """A deterministic work allowance: :meth:`need` before an expensive step, :meth:`charge` after.

    ``used`` only ever grows by amounts computed from the sizes of the
    inputs and intermediate results, so it is the same on every run.
    """

    __slots__ = ("high", "limit", "used")

    def __init__(self, limit: int = DEFAULT_WORK_LIMIT):
        self.limit = int(limit)
        self.used = 0
        self.high = 0  # the most that was needed at any point (used, or used plus an estimate)

    @property
    def remaining(self) -> int:
        return self.limit - self.used

    def need(self, n: int) -> None:
        """Refuse (budget exhausted) a step estimated at ``n`` units before doing it."""
        v = self.used + n
        if v > self.high:  # noqa: PLR1730 - the hot path: a comparison is cheaper than max()
            self.high = v
        if v > self.limit:
            raise _Exhausted

    def charge(self, n: int) -> None:
        self.used += n
        if self.used > self.high:  # noqa: PLR1730
            self.high = self.used
        if self.used > self.limit:
            raise _Exhausted

    def __repr__(self) -> str:
        return f"WorkBudget(limit={self.limit}, used={self.used})"


@dataclass(frozen=True)
class Decision:
    """The outcome of :func:`decide` for one entry.

    ``outcome`` is ``equal``, ``different`` or ``unknown``; ``reason`` a short
    code (``normal_form``, ``sign``, ``decimal_approximation``,
    ``work_limit``, ``unsupported``, ``opaque``, ``constants``, ``sqrt``,
    ``undefined``); ``detail`` a sentence. ``work`` is the work used (capped
    at ``limit`` when it ran out). For ``different``, when cheap:
    ``difference`` is ``answer - reference`` exactly (a number, a small
    expression, or ``k*reference`` unevaluated) and ``relative`` the constant
    ``k`` when ``answer - reference == k*reference``;
    ``approximation_digits`` is set when the difference is only decimals
    approximating exact constants (see :data:`DECIMAL_RULE`).
    """

    outcome: str
    work: int
    limit: int
    reason: str = ""
    detail: str = ""
    difference: sp.Expr | None = None
    relative: sp.Expr | None = None
    approximation_digits: int | None = None

    @property
    def equal(self) -> bool:
        return self.outcome == "equal"

    @property
    def different(self) -> bool:
        return self.outcome == "different"


# --------------------------------------------------------------------------------------------- generators


class _Gen:
    __slots__ = ("_sort", "back", "const", "data", "exact", "faithful", "index", "key", "kind", "level", "why")

    def __init__(self, index, kind, key, back, *, const, exact=False, faithful=True, why="", data=None, level=0):
        self.index, self.kind, self.key, self.back = index, kind, key, back
        self.const, self.exact, self.faithful, self.why = const, exact, faithful, why
        self.data, self.level, self._sort = data, level, None

    @property
    def sort(self):
        if self._sort is None:
            self._sort = default_sort_key(self.back)
        return self._sort


_NO_RULE = 1 << 40


class _Registry:
    """Generators by key, shared by all decisions of the process (indices only lay out monomials:
    no outcome and no work count depends on them). Reset between decisions when it grows large."""

    def __init__(self):
        self.gens: list[_Gen] = []
        self.index: dict = {}
        self.thr: tuple = ()        # per generator: the exponent at which its relation applies
        self.repl: dict = {}        # generator index -> replacement polynomial of gen**thr
        self.const_mask: tuple = ()

    def add(self, key, kind, back, *, rule=None, **kw) -> int:
        i = len(self.gens)
        gen = _Gen(i, kind, key, back, **kw)
        self.gens.append(gen)
        self.index[key] = i
        self.thr = self.thr + ((rule[0] if rule else _NO_RULE),)
        if rule:
            self.repl[i] = rule[1]
        self.const_mask = self.const_mask + (gen.const,)
        return i


_REG = _Registry()
_SNAPSHOTS: dict = {}   # reference expression -> (_Snapshot, work, peak)
_SORT_KEYS: dict = {}   # monomial -> sort key of its sympy form
_ANGLES: dict = {}      # multiple angles, and parts and values of trig atoms with no trig inside
_LOCK = threading.RLock()  # the registry and the cache are per process; one decision at a time
_MAX_GENS = 160
_MAX_CACHE = 400


def _fresh_registry_if_large() -> None:
    global _REG
    if len(_REG.gens) > _MAX_GENS or len(_SNAPSHOTS) > _MAX_CACHE:
        _REG = _Registry()
        _SNAPSHOTS.clear()
        _SORT_KEYS.clear()
        _ANGLES.clear()


def _replayed(cache: dict, key, budget: WorkBudget, compute):
    """compute(), remembered in cache under key; a remembered value charges the work it cost when computed,
    after checking the most it needed at any point: the budget sees the same as if it were computed again."""
    hit = cache.get(key)
    if hit is not None:
        value, work, peak = hit
        budget.need(peak)
        budget.charge(work)
        return value
    start, saved = budget.used, budget.high
    budget.high = start
    try:
        value = compute()
    finally:
        peak = budget.high - start
        budget.high = max(saved, budget.high)
    cache[key] = (value, budget.used - start, peak)
    return value


def _mono(i: int, e: int = 1) -> tuple:
    return (0,) * i + (e,)


def _mono_mul(a: tuple, b: tuple) -> tuple:
    if len(a) < len(b):
        a, b = b, a
    if not b:
        return a
    if len(a) == len(b):
        return tuple(map(_add, a, b))
    return tuple(map(_add, a, b)) + a[len(b):]


def _strip(m: tuple) -> tuple:
    n = len(m)
    while n and not m[n - 1]:
        n -= 1
    return m if n == len(m) else m[:n]


# --------------------------------------------------------------------------------------------- polynomials
# A polynomial is a dict {monomial (exponent tuple, no trailing zeros): int}; a fraction a pair (num, den).
# Polynomials are never mutated once built.

_ONE = {(): 1}


def _reduce(p: dict, budget: WorkBudget) -> dict:
    """Rewrite monomials at or above a relation's exponent (s**2 -> 1 - c**2, rho**L -> p, ...)."""
    thr = _REG.thr
    if not _REG.repl:
        return p
    bad = [m for m in p if any(map(_ge, m, thr))]
    if not bad:
        return p
    out = dict(p)
    stack = [(m, out.pop(m)) for m in bad]
    repl = _REG.repl
    steps = 0
    while stack:
        m, coeff = stack.pop()
        for i, (e, t) in enumerate(zip(m, thr)):
            if e >= t:
                break
        else:
            out[m] = out.get(m, 0) + coeff
            continue
        base = list(m)
        base[i] -= t
        base = _strip(tuple(base))
        r = repl[i]
        steps += len(r)
        if steps > 4096:
            budget.charge(steps)
            steps = 0
        for mr, cr in r.items():
            stack.append((_mono_mul(base, mr), coeff * cr))
    budget.charge(steps)
    return {m: c for m, c in out.items() if c}


def _pmul(p: dict, q: dict, budget: WorkBudget) -> dict:
    if not p or not q:
        return {}
    if len(p) < len(q):
        p, q = q, p
    n = len(p) * len(q)
    budget.need(n)
    if n == 1:  # one term by one term
        ((mp, cp),) = p.items()
        ((mq, cq),) = q.items()
        budget.charge(1)
        out = {_mono_mul(mp, mq): cp * cq}
        return _reduce(out, budget) if mp and mq else out
    if len(q) == 1:
        ((mq, cq),) = q.items()
        if not mq:
            out = {m: c * cq for m, c in p.items()}
            budget.charge(n)
            return out
        out = {_mono_mul(m, mq): c * cq for m, c in p.items()}
    else:
        out = {}
        get = out.get
        for ma, ca in p.items():
            for mb, cb in q.items():
                m = _mono_mul(ma, mb)
                out[m] = get(m, 0) + ca * cb
        out = {m: c for m, c in out.items() if c}
    budget.charge(n)
    return _reduce(out, budget)


def _padd(p: dict, q: dict, budget: WorkBudget, sign: int = 1) -> dict:
    budget.charge(len(q) + 1)
    out = dict(p)
    for m, c in q.items():
        v = out.get(m, 0) + sign * c
        if v:
            out[m] = v
        else:
            out.pop(m, None)
    return out


def _pscale(p: dict, k: int) -> dict:
    return {m: c * k for m, c in p.items()} if k != 1 else p


def _content(p: dict) -> int:
    g = 0
    for c in p.values():
        g = math.gcd(g, c)
        if g == 1:
            break
    return g


def _const_of(p: dict):
    """The integer value of a constant polynomial, else None."""
    if not p:
        return 0
    if len(p) == 1 and () in p:
        return p[()]
    return None


def _norm(num: dict, den: dict) -> tuple:
    if not num:
        return {}, _ONE
    if den is _ONE:
        return num, _ONE
    d = _const_of(den)
    if d == 1:
        return num, _ONE
    if d is not None:
        if d < 0:
            num, d = _pscale(num, -1), -d
        g = math.gcd(_content(num), d)
        if g > 1:
            num, d = {m: c // g for m, c in num.items()}, d // g
        return num, (_ONE if d == 1 else {(): d})
    g = math.gcd(_content(num), _content(den))
    if g > 1:
        num, den = {m: c // g for m, c in num.items()}, {m: c // g for m, c in den.items()}
    return num, den


def _fconst(value: Fraction | int) -> tuple:
    value = Fraction(value)
    if not value:
        return {}, _ONE
    return {(): value.numerator}, (_ONE if value.denominator == 1 else {(): value.denominator})


def _fmul(a: tuple, b: tuple, budget: WorkBudget) -> tuple:
    (an, ad), (bn, bd) = a, b
    if not an or not bn:
        return {}, _ONE
    if ad is _ONE and bd is _ONE:
        return _pmul(an, bn, budget), _ONE
    da, db = _const_of(ad), _const_of(bd)
    if da is not None and db is not None:
        return _norm(_pmul(an, bn, budget), {(): da * db})
    return _norm(_pmul(an, bn, budget), _pmul(ad, bd, budget))


def _finv(a: tuple) -> tuple:
    num, den = a
    if not num:
        raise ZeroDivisionError("division by zero")
    return _norm(den, num)


def _fpow(a: tuple, n: int, budget: WorkBudget) -> tuple:
    if n < 0:
        a, n = _finv(a), -n
    result = (_ONE, _ONE)
    base = a
    while n:
        if n & 1:
            result = _fmul(result, base, budget)
        n >>= 1
        if n:
            base = _fmul(base, base, budget)
    return result


def _fsum(fracs: Iterable[tuple], budget: WorkBudget) -> tuple:
    const: list = []
    groups: dict = {}
    for num, den in fracs:
        if not num:
            continue
        d = _const_of(den)
        if d is not None:
            const.append((num, d))
        else:
            key = frozenset(den.items())
            if key in groups:
                groups[key] = (_padd(groups[key][0], num, budget), den)
            else:
                groups[key] = (num, den)
    lcm = 1
    for _, d in const:
        lcm = lcm * d // math.gcd(lcm, d)
    acc: dict = {}
    for num, d in const:
        budget.charge(len(num))
        k = lcm // d
        for m, c in num.items():
            v = acc.get(m, 0) + c * k
            if v:
                acc[m] = v
            else:
                acc.pop(m, None)
    result = _norm(acc, {(): lcm})
    for num, den in groups.values():
        rn, rd = result
        if not rn:
            result = _norm(num, den)
        else:
            result = _norm(_padd(_pmul(rn, den, budget), _pmul(num, rd, budget), budget), _pmul(rd, den, budget))
    return result


def _fsub(a: tuple, b: tuple, budget: WorkBudget) -> tuple:
    return _fsum([a, ({m: -c for m, c in b[0].items()}, b[1])], budget)


def _pmul_raw(p: dict, q: dict, budget: WorkBudget) -> dict:
    """The product in the plain polynomial ring (no relations applied)."""
    n = len(p) * len(q)
    budget.need(n)
    out: dict = {}
    for ma, ca in p.items():
        for mb, cb in q.items():
            m = _mono_mul(ma, mb)
            out[m] = out.get(m, 0) + ca * cb
    budget.charge(n)
    return {m: c for m, c in out.items() if c}


def _poly_sqrt(p: dict, budget: WorkBudget) -> dict | None:
    """Q with Q*Q == p exactly (as plain polynomials, leading coefficient positive), or None.

    Term by term in lex order: the leading term of p - Q**2 must be 2*lt(Q)*t for the next term t.
    """
    if not p:
        return {}
    n = 4 * (len(p) + 1) ** 2  # charged up front: where a non-square fails depends on the monomial order
    budget.need(n)
    budget.charge(n)
    budget = WorkBudget(1 << 62)
    lead = max(p)
    a = p[lead]
    if a <= 0 or any(e % 2 for e in lead):
        return None
    r = math.isqrt(a)
    if r * r != a:
        return None
    lq = tuple(e // 2 for e in lead)
    q = {lq: r}
    rem = _padd(p, {_mono_mul(lq, lq): a}, budget, -1)
    for _ in range(len(p) + 1):
        if not rem:
            return q
        lm = max(rem)
        if len(lm) < len(lq) and lm[len(lm):] != ():
            return None
        width = max(len(lm), len(lq))
        t = tuple((lm[k] if k < len(lm) else 0) - (lq[k] if k < len(lq) else 0) for k in range(width))
        if any(e < 0 for e in t):
            return None
        t = _strip(t)
        if t >= lq:
            return None
        c = rem[lm]
        if c % (2 * r):
            return None
        term = {t: c // (2 * r)}
        step = _padd(_pmul_raw(_pscale(q, 2), term, budget), _pmul_raw(term, term, budget), budget)
        rem = _padd(rem, step, budget, -1)
        q = _padd(q, term, budget)
    return None


def _sure_sign(p: dict) -> int:
    """+1 (-1) if every term of p is >= 0 (<= 0) wherever defined, from the signs of its factors; else 0."""
    gens = _REG.gens
    found = 0
    for m, c in p.items():
        sgn = 1 if c > 0 else -1
        for i, e in enumerate(m):
            if not e:
                continue
            g = gens[i]
            if g.kind in ("rad", "pi", "y") or (g.kind == "sym" and g.back.is_positive):
                continue
            if e % 2 == 0 and g.kind in ("sym", "s", "c"):
                continue
            return 0
        if found and sgn != found:
            return 0
        found = sgn
    return found


def _frozen(f: tuple):
    return (frozenset(f[0].items()), frozenset(f[1].items()))


def _gens_of(p: dict) -> set:
    out = set()
    for m in p:
        out.update(i for i, e in enumerate(m) if e)
    return out


def _split(p: dict, i: int) -> tuple[dict, dict]:
    """(a, b) with p = a + b * gen_i (gen_i of degree at most 1 in p)."""
    a, b = {}, {}
    for m, c in p.items():
        if len(m) > i and m[i]:
            mm = list(m)
            mm[i] -= 1
            b[_strip(tuple(mm))] = c
        else:
            a[m] = c
    return a, b


# --------------------------------------------------------------------------------------------- back to sympy


def _back_mono(m: tuple) -> sp.Expr:
    gens = _REG.gens
    return sp.Mul(*[gens[i].back ** e for i, e in enumerate(m) if e])


def _back_poly(p: dict) -> sp.Expr:
    return sp.Add(*[c * _back_mono(m) for m, c in p.items()])


def _back_frac(f: tuple) -> sp.Expr:
    num, den = f
    return _back_poly(num) / _back_poly(den)


# --------------------------------------------------------------------------------------------- numbers


def _symbol_value(sym: sp.Symbol, j: int) -> mpmath.mpf:
    """The deterministic j-th witness value of a symbol: spread over (0.2, 2.5) for positive symbols, (-2.5, 2.5) otherwise."""
    h = int.from_bytes(hashlib.sha256(sym.name.encode()).digest()[:8], "little") / 2**64
    v = (h + (j + 1) * 0.6180339887498949) % 1.0
    v = mpmath.mpf(v)
    if sym.is_positive or sym.is_nonnegative:
        return mpmath.mpf("0.2") + mpmath.mpf("2.3") * v
    if sym.is_negative or sym.is_nonpositive:
        return -(mpmath.mpf("0.2") + mpmath.mpf("2.3") * v)
    return mpmath.mpf(5) * v - mpmath.mpf("2.5")


class _NoValue(Exception):
    pass


def _gen_value(i: int, j: int, cache: dict):
    """The numeric value of generator i at witness point j (j = -1: constants only)."""
    if i in cache:
        return cache[i]
    g = _REG.gens[i]
    kind = g.kind
    if kind == "sym":
        if j < 0:
            raise _NoValue
        v = _symbol_value(g.back, j)
    elif kind in ("s", "c"):
        mono, step = g.data
        u = mpmath.mpf(step.numerator) / step.denominator * _mono_value(mono, j, cache)
        v = mpmath.sin(u) if kind == "s" else mpmath.cos(u)
    elif kind == "rad":
        p, L = g.data
        v = mpmath.root(mpmath.mpf(p), L)
    elif kind == "pi":
        v = mpmath.pi
    elif kind == "kappa":
        try:
            v = mpmath.mpmathify(sp.N(g.back, _DIGITS))
        except (TypeError, ValueError) as exc:
            raise _NoValue from exc
    elif kind == "sigma":
        v = _poly_value(g.data, j, cache)
        v = mpmath.sign(v)
    elif kind == "y":
        v = mpmath.sqrt(_poly_value(g.data, j, cache))
    elif kind == "opaque":
        func, args = g.data
        vals = [_frac_value(a, j, cache) for a in args]
        try:
            v = _OPAQUE_FUNCS[func](*vals)
        except (KeyError, ValueError, ZeroDivisionError) as exc:
            raise _NoValue from exc
    else:  # pragma: no cover
        raise _NoValue
    cache[i] = v
    return v


def _mono_value(m: tuple, j: int, cache: dict):
    v = mpmath.mpf(1)
    for i, e in enumerate(m):
        if e:
            v *= _gen_value(i, j, cache) ** e
    return v


def _poly_value(p: dict, j: int, cache: dict):
    return mpmath.fsum(c * _mono_value(m, j, cache) for m, c in p.items())


def _frac_value(f: tuple, j: int, cache: dict):
    return _poly_value(f[0], j, cache) / _poly_value(f[1], j, cache)


def _is_decimal(x: Fraction) -> bool:
    d = x.denominator
    for p in (2, 5):
        while d % p == 0:
            d //= p
    return d == 1


def _sigfigs(x: Fraction) -> int:
    """Significant figures of a terminating decimal."""
    d, k = x.denominator, 0
    while (abs(x.numerator) * 10**k) % d:
        k += 1
    digits = str(abs(x.numerator) * 10**k // d).rstrip("0")
    return max(len(digits), 1)


def _agreeing_figures(x: Fraction, target) -> int:
    """Significant figures to which the decimal x agrees with target (within half a unit of the last one)."""
    with mpmath.workdps(_DIGITS):
        target = mpmath.mpf(target) if not isinstance(target, mpmath.mpc) else target.real
        if not target:
            return 0
        err = abs(mpmath.mpf(x.numerator) / x.denominator - target)
        if not err:
            return _sigfigs(x)
        e = int(mpmath.floor(mpmath.log10(abs(target))))
        n = int(mpmath.floor(e + 1 - mpmath.log10(2 * err)))
    return max(0, min(n, _sigfigs(x)))


# --------------------------------------------------------------------------------------------- conversion


def _nodes(expr: sp.Basic, cap: int) -> int:
    """Nodes of the expression tree, counting no further than cap + 1."""
    n, stack = 0, [expr]
    while stack:
        e = stack.pop()
        n += 1
        if n > cap:
            return n
        stack.extend(e.args)
    return n


class _Ctx:
    """One decision's conversion state: base angles, root indices and memos."""

    def __init__(self, budget: WorkBudget):
        self.budget = budget
        self.table: dict = {}   # direction monomial -> base step (Fraction)
        self.L: dict = {}       # prime -> root index of its generator
        self.reset()

    def reset(self) -> None:
        self.trig: dict = {}     # trig atom -> value (fraction)
        self.parts: dict = {}    # trig atom -> (non-constant terms, constant terms) of its argument
        self.arg_memo: dict = {}
        self.depth_of: dict = {}  # trig atom -> nesting of trig inside its argument

    # ------------------------------------------------------------------ generators

    def _gen(self, key, kind, back, **kw) -> int:
        i = _REG.index.get(key)
        if i is None:
            i = _REG.add(key, kind, back, **kw)
        return i

    def _var(self, i: int) -> tuple:
        return {_mono(i): 1}, _ONE

    def _symbol(self, s: sp.Symbol) -> tuple:
        return self._var(self._gen(("sym", s), "sym", s, const=False))

    def _kappa(self, e: sp.Expr) -> tuple:
        return self._var(self._gen(("kappa", e), "kappa", e, const=True))

    def _pi(self) -> tuple:
        return self._var(self._gen(("pi",), "pi", sp.pi, const=True, exact=True))

    def _rad(self, p: int, L: int) -> int:
        i = _REG.index.get(("rad", p, L))
        if i is None:
            i = _REG.add(("rad", p, L), "rad", sp.Integer(p) ** sp.Rational(1, L), const=True, exact=True,
                         data=(p, L), rule=(L, {(): p}))
        return i

    # ------------------------------------------------------------------ the expression walk

    def conv(self, e: sp.Basic, memo: dict) -> tuple:
        hit = memo.get(e)
        if hit is not None:
            self.budget.charge(1)
            return hit
        self.budget.charge(1)
        out = self._conv(e, memo)
        memo[e] = out
        return out

    def _conv(self, e: sp.Basic, memo: dict) -> tuple:
        b = self.budget
        if e.is_Rational:
            return _fconst(Fraction(int(e.p), int(e.q)))
        if e.is_Symbol:
            return self._symbol(e)
        if e.is_Float:
            return _fconst(Fraction(str(e)))
        if e is sp.S.Pi:
            return self._pi()
        if e.is_Add:
            return _fsum([self.conv(a, memo) for a in e.args], b)
        if e.is_Mul:
            args = e.args
            out = self.conv(args[0], memo)
            for a in args[1:]:
                if not out[0]:
                    break
                out = _fmul(out, self.conv(a, memo), b)
            return out
        if e.is_Pow:
            return self._pow(e, memo)
        kind = type(e)
        if kind in _TRIG_TYPES:
            return self._trig_value(e)
        if kind is sp.Abs:
            return self._abs(e.args[0], self.conv(e.args[0], memo))
        if kind is sp.sign:
            f = self.conv(e.args[0], memo)
            if not f[0]:
                return f
            sig = self._sign_of(e.args[0], f)
            return _fconst(sig) if isinstance(sig, int) else sig
        if e.is_number and e.is_real and not e.free_symbols:  # finite real constants (not oo, zoo, nan)
            if e.is_zero:
                return {}, _ONE
            return self._kappa(e)  # E, EulerGamma, log(2), cos(pi/7), ...
        if kind in _OPAQUE_FUNCS:
            args = tuple(self.conv(a, memo) for a in e.args)
            key = ("opaque", e.func, tuple(_frozen(a) for a in args))
            name = e.func.__name__
            return self._var(self._gen(key, "opaque", e, const=False, faithful=False, why=name, data=(e.func, args)))
        raise _Unsupported(type(e).__name__)

    def _pow(self, e: sp.Pow, memo: dict) -> tuple:
        base, exp = e.args
        b = self.budget
        if exp.is_Integer:
            n = int(exp)
            if abs(n) > 10_000:
                raise _Unsupported("huge power")
            return _fpow(self.conv(base, memo), n, b)
        if exp.is_Rational and base.is_Rational and base > 0:
            return self._radical(Fraction(int(base.p), int(base.q)), Fraction(int(exp.p), int(exp.q)))
        if exp.is_Rational and exp.q == 2:
            f = self.conv(base, memo)
            root = self._sqrt(base, f, memo)
            n = (int(exp.p) - 1) // 2  # base**(p/2) = base**n * sqrt(base)
            return _fmul(_fpow(f, n, b), root, b) if n else root
        if base.is_number and exp.is_number and e.is_real:
            return self._kappa(e)
        args = (self.conv(base, memo), self.conv(exp, memo))
        key = ("opaque", sp.Pow, tuple(_frozen(a) for a in args))
        return self._var(self._gen(key, "opaque", e, const=False, faithful=False, why="power", data=(sp.Pow, args)))

    def _radical(self, base: Fraction, exp: Fraction) -> tuple:
        """base**exp for rational base > 0: one generator rho = p**(1/L) per prime p, rho**L = p."""
        if base.numerator > 10**12 or base.denominator > 10**12:
            return self._kappa(sp.Rational(base.numerator, base.denominator) ** sp.Rational(exp.numerator, exp.denominator))
        factors: dict = {}
        for part, sgn in ((base.numerator, 1), (base.denominator, -1)):
            for p, v in sp.factorint(part).items():
                factors[int(p)] = factors.get(int(p), 0) + sgn * v
        coeff = Fraction(1)
        mono: tuple = ()
        for p in sorted(factors):
            t = exp * factors[p]
            whole = math.floor(t)
            frac = t - whole
            coeff *= Fraction(p) ** whole
            if frac:
                L = self.L.get(p, 1)
                if L % frac.denominator:
                    self.L[p] = L * frac.denominator // math.gcd(L, frac.denominator)
                    raise _Restart
                i = self._rad(p, L)
                mono = _mono_mul(mono, _mono(i, int(frac * L)))
        num, den = _fconst(coeff)
        return _norm(_pmul(num, {mono: 1}, self.budget), den)

    def _sqrt(self, base: sp.Expr, f: tuple, memo: dict) -> tuple:
        num, den = f
        b = self.budget
        if not num:
            return f
        if all(_REG.const_mask[i] for i in _gens_of(num) | _gens_of(den)):
            c, d = _const_of(num), _const_of(den)
            if c is not None and d is not None:
                if c < 0:
                    raise _Unsupported("square root of a negative number")
                return self._radical(Fraction(c, d), Fraction(1, 2))
        d = _const_of(den)
        if d is not None:
            radicand, scale = _pmul(num, {(): d}, b), (_ONE, {(): d})  # sqrt(n/d) = sqrt(n d)/d
        else:
            sig = self._sign_poly(den)
            radicand, scale = _pmul(num, den, b), _fmul(sig if not isinstance(sig, int) else _fconst(sig), (_ONE, den), b)
        content = _content(radicand)  # sqrt(k*P) = sqrt(k)*sqrt(P) for the positive content k
        radicand = {m: c // content for m, c in radicand.items()}
        rooted = _poly_sqrt(radicand, b)
        if rooted is not None:  # P = Q**2 exactly: sqrt(P) = |Q|
            inner = (rooted, _ONE)
            sig = self._sign_poly(rooted)
            inner = _fmul(inner, _fconst(sig) if isinstance(sig, int) else sig, b)
        else:
            inner = self._var(self._gen_y(radicand))
        root = _fmul(self._radical(Fraction(content), Fraction(1, 2)), inner, b)
        return _fmul(root, scale, b)

    def _gen_y(self, radicand: dict) -> int:
        key = ("y", frozenset(radicand.items()))
        self.budget.charge(20 * len(radicand))  # building its sympy form, whether or not it exists already
        i = _REG.index.get(key)
        if i is None:
            inner = [g for g in _gens_of(radicand)]
            const = all(_REG.gens[g].const for g in inner)
            level = 1 + max((_REG.gens[g].level for g in inner if _REG.gens[g].kind == "y"), default=0)
            faithful = all(_REG.gens[g].faithful for g in inner)
            i = _REG.add(key, "y", sp.sqrt(_back_poly(radicand)), const=const, data=radicand, level=level,
                         faithful=faithful, why="sqrt", rule=(2, radicand))
        return i

    def _sign_poly(self, p: dict):
        """sign(p) as an int when p is a constant of settled sign, else a fraction sigma (sigma**2 = 1)."""
        gens = _gens_of(p)
        if all(_REG.const_mask[i] for i in gens):
            c = _const_of(p)
            if c is not None:
                return 1 if c > 0 else -1
            with mpmath.workdps(_DIGITS):
                v = _poly_value(p, -1, {})
                scale = mpmath.fsum(abs(c) * abs(_mono_value(m, -1, {})) for m, c in p.items())
                if abs(v) > mpmath.mpf(10) ** -40 * scale:
                    return 1 if v > 0 else -1
            raise _Unsupported("sign of a constant")
        sure = _sure_sign(p)
        if sure:
            return sure
        self.budget.charge(20 * len(p))
        content = _content(p)
        if _back_poly(p).could_extract_minus_sign():  # sympy's canonical choice of sign: the same in every process
            content = -content
        key_poly = {m: c // content for m, c in p.items()}
        key = ("sigma", frozenset(key_poly.items()))
        i = _REG.index.get(key)
        if i is None:
            faithful = all(_REG.gens[g].faithful for g in gens)
            i = _REG.add(key, "sigma", sp.sign(_back_poly(key_poly)), const=False, data=key_poly, faithful=faithful,
                         why="sign", rule=(2, _ONE))
        return ({_mono(i): 1 if content > 0 else -1}, _ONE)

    def _sign_of(self, expr: sp.Expr, f: tuple):
        num, den = f
        if _const_of(den) is not None and _sure_sign(num):
            return _sure_sign(num)
        if _nodes(expr, 80) <= 80:
            self.budget.charge(200)
            if expr.is_positive:
                return 1
            if expr.is_negative:
                return -1
        num, den = f
        d = _const_of(den)
        return self._sign_poly(num if d is not None else _pmul(num, den, self.budget))

    def _abs(self, expr: sp.Expr, f: tuple) -> tuple:
        if not f[0]:
            return f
        if _const_of(f[1]) is not None and _sure_sign(f[0]):
            return _fmul(f, _fconst(_sure_sign(f[0])), self.budget)
        if _nodes(expr, 80) <= 80:
            self.budget.charge(200)
            if expr.is_nonnegative:
                return f
            if expr.is_nonpositive:
                return _fmul(f, _fconst(-1), self.budget)
        num, den = f
        sig = self._sign_poly(num if _const_of(den) is not None else _pmul(num, den, self.budget))
        return _fmul(f, _fconst(sig) if isinstance(sig, int) else sig, self.budget)

    # ------------------------------------------------------------------ angles

    def analyze(self, exprs: Iterable[sp.Expr]) -> None:
        """Find every trig atom, choose the base angles layer by layer, and value every atom."""
        depth: dict = {}
        order: list = []
        budget = self.budget
        get = depth.get

        def tdepth(e) -> int:
            # trig nesting below e (0: no trig inside); records trig atoms in a deterministic order
            budget.charge(1)
            d = 0
            for a in e.args:
                x = get(a)
                if x is None:
                    x = tdepth(a)
                if x > d:  # noqa: PLR1730
                    d = x
            if type(e) in _TRIG_TYPES:
                order.append((d, e))
                self.depth_of[e] = d
                d += 1
            depth[e] = d
            return d

        for expr in exprs:
            tdepth(expr)
        layers: dict = {}
        for d, atom in order:
            if atom not in self.trig:  # atoms of the reference's snapshot are valued already
                layers.setdefault(d, []).append(atom)
        for d in sorted(layers):
            atoms = layers[d]
            coeffs: dict = {}
            for atom in atoms:
                terms, const = self._arg_parts(atom)
                for m, r in terms.items():
                    coeffs.setdefault(m, []).append(r)
                for m, r in const.items():
                    if not self._is_pi(m):
                        coeffs.setdefault(m, []).append(r)
            refined = False
            for m in sorted(coeffs, key=self._mono_sort):
                g = self.table.get(m)
                new = g
                for r in coeffs[m]:
                    new = _qgcd(new, r)
                if g is not None and new != g:
                    refined = True
                self.table[m] = new
            if refined:
                raise _Restart
            for atom in atoms:
                self.trig[atom] = self._atom_value(atom)

    def _mono_sort(self, m: tuple):
        key = _SORT_KEYS.get(m)
        if key is None:
            key = _SORT_KEYS[m] = default_sort_key(_back_mono(m))
        return key

    def _is_pi(self, m: tuple) -> bool:
        i = _REG.index.get(("pi",))
        return i is not None and m == _mono(i)

    def _arg_parts(self, atom) -> tuple[dict, dict]:
        """The argument of a trig atom as (non-constant monomial -> Fraction, constant monomial -> Fraction)."""
        got = self.parts.get(atom)
        if got is not None:
            return got
        if self.depth_of.get(atom) == 0:  # no trig inside: the same in every decision with these root indices
            key = ("parts", atom, tuple(sorted(self.L.items())))
            got = self.parts[atom] = _replayed(_ANGLES, key, self.budget, lambda: self._parts_of(atom, {}))
            return got
        got = self.parts[atom] = self._parts_of(atom, self.arg_memo)
        return got

    def _parts_of(self, atom, memo: dict) -> tuple[dict, dict]:
        num, den = self.conv(atom.args[0], memo)
        d = _const_of(den)
        terms, const = {}, {}
        if d is None:
            # a rational function as an angle: an opaque direction of its own, up to a rational factor
            # (so that tan(w)/2 and tan(w) share a base angle); it can prove equality, never a difference
            cn, cd = _content(num), _content(den)
            if den[max(den)] < 0:
                cd = -cd
            prim = ({m: c // cn for m, c in num.items()}, {m: c // cd for m, c in den.items()})
            key = ("angle", _frozen(prim))
            i = self._gen(key, "opaque", _back_frac(prim), const=False, faithful=False, why="angle", data=(None, ()))
            terms[_mono(i)] = Fraction(cn, cd)
        else:
            mask = _REG.const_mask
            for m, c in num.items():
                is_const = all(mask[i] for i, e in enumerate(m) if e)
                (const if is_const else terms)[m] = Fraction(c, d)
        return terms, const

    def _placeholders(self, m: tuple, step: Fraction) -> tuple[int, int]:
        key = ("s", m, step)
        i = _REG.index.get(key)
        if i is None:
            gens = _REG.gens
            inner = [gens[k] for k, e in enumerate(m) if e]
            const = all(g.const for g in inner)
            # a faithful direction: symbols, faithful function angles, radicals and pi; constants are shown
            # non-zero numerically, so any constant direction is usable
            faithful = const or all(g.faithful and (g.kind in ("rad", "pi") or (g.kind in ("sym", "s", "c") and not g.const))
                                    for g in inner)
            why = "angle"
            u = sp.Rational(step.numerator, step.denominator) * _back_mono(m)
            c = _REG.add(("c", m, step), "c", sp.cos(u), const=const, faithful=faithful, why=why, data=(m, step))
            c2 = _mono(c, 2)
            i = _REG.add(key, "s", sp.sin(u), const=const, faithful=faithful, why=why, data=(m, step),
                         rule=(2, {(): 1, c2: -1}))
        return i, _REG.index[("c", m, step)]

    def _multiple(self, m: tuple, k: int) -> tuple:
        """(sin, cos) of k base angles of direction m, as polynomials."""
        step = self.table[m]
        return _replayed(_ANGLES, ("multiple", m, step, k), self.budget, lambda: self._multiple_of(m, step, k))

    def _multiple_of(self, m: tuple, step: Fraction, k: int) -> tuple:
        s, c = self._placeholders(m, step)
        S1, C1 = {_mono(s): 1}, {_mono(c): 1}
        n = abs(k)
        S, C = {}, dict(_ONE)
        if n:
            S, C = S1, C1
            b = self.budget
            for _ in range(n - 1):
                S, C = (_padd(_pmul(S, C1, b), _pmul(C, S1, b), b),
                        _padd(_pmul(C, C1, b), _pmul(S, S1, b), b, -1))
        if k < 0:
            S = {mm: -cc for mm, cc in S.items()}
        return S, C

    def _atom_value(self, atom) -> tuple:
        terms, const = self._arg_parts(atom)
        if self.depth_of.get(atom) == 0:
            steps = frozenset((m, self.table.get(m)) for m in (*terms, *const))
            key = ("value", atom, tuple(sorted(self.L.items())), steps)
            return _replayed(_ANGLES, key, self.budget, lambda: self._value_of(atom, terms, const))
        return self._value_of(atom, terms, const)

    def _value_of(self, atom, terms: dict, const: dict) -> tuple:
        b = self.budget
        S, C = {}, dict(_ONE)
        combined: dict = {}
        for m, r in list(terms.items()) + [(m, r) for m, r in const.items() if not self._is_pi(m)]:
            step = self.table.get(m)
            if step is None:
                raise _Unsupported("angle")
            k = r / step
            if k.denominator != 1:
                raise _Unsupported("angle")
            combined[m] = int(k)
        for m in sorted(combined, key=self._mono_sort):
            Sk, Ck = self._multiple(m, combined[m])
            if not S:
                S, C = Sk, Ck
            else:
                S, C = (_padd(_pmul(S, Ck, b), _pmul(C, Sk, b), b),
                        _padd(_pmul(C, Ck, b), _pmul(S, Sk, b), b, -1))
        pi_part = sum((r for m, r in const.items() if self._is_pi(m)), Fraction(0))
        if pi_part:
            angle = sp.Rational(pi_part.numerator, pi_part.denominator) * sp.pi
            cs, sn = sp.cos(angle), sp.sin(angle)
            cv = self._kappa(cs) if cs.has(*_TRIG) else self.conv(cs, {})
            sv = self._kappa(sn) if sn.has(*_TRIG) else self.conv(sn, {})
            S, C = (_fsum([_fmul((S, _ONE), cv, b), _fmul((C, _ONE), sv, b)], b),
                    _fsub(_fmul((C, _ONE), cv, b), _fmul((S, _ONE), sv, b), b))
        else:
            S, C = (S, _ONE), (C, _ONE)
        func = atom.func
        if func is sp.sin:
            return S
        if func is sp.cos:
            return C
        if func is sp.tan:
            return _fmul(S, _finv(C), b)
        if func is sp.cot:
            return _fmul(C, _finv(S), b)
        if func is sp.sec:
            return _finv(C)
        return _finv(S)  # csc

    def _trig_value(self, atom) -> tuple:
        got = self.trig.get(atom)
        if got is None:
            got = self.trig[atom] = self._atom_value(atom)  # an atom sympy made on the way (factor): same table
        return got

    def load(self, snap: _Snapshot) -> None:
        self.table, self.L = dict(snap.table), dict(snap.L)
        self.trig, self.parts, self.depth_of = dict(snap.trig), dict(snap.parts), dict(snap.depth_of)


class _Snapshot:
    """The reference alone, analysed and converted once: reused by every decision against it.

    The work it cost, and the most it needed at any point, are replayed on
    every use, so a decision charges the same whether the snapshot was cached.
    """

    __slots__ = ("L", "depth_of", "parts", "table", "trig", "value")


def _snapshot(reference: sp.Expr, budget: WorkBudget) -> _Snapshot:
    return _replayed(_SNAPSHOTS, reference, budget, lambda: _make_snapshot(reference, budget))


def _make_snapshot(reference: sp.Expr, budget: WorkBudget) -> _Snapshot:
    budget.charge(_nodes(reference, budget.remaining))
    ctx = _Ctx(budget)
    for _ in range(_MAX_RESTARTS):
        try:
            ctx.analyze([reference])
            value = ctx.conv(reference, {})
            break
        except _Restart:
            ctx.reset()
    else:
        raise _Unsupported("angles")
    snap = _Snapshot()
    snap.table, snap.L, snap.trig, snap.parts, snap.value = ctx.table, ctx.L, ctx.trig, ctx.parts, value
    snap.depth_of = ctx.depth_of
    return snap


def _qgcd(a: Fraction | None, b: Fraction) -> Fraction:
    b = abs(b)
    if a is None:
        return b
    return Fraction(math.gcd(a.numerator * b.denominator, b.numerator * a.denominator), a.denominator * b.denominator)


# --------------------------------------------------------------------------------------------- deciding


class _Core:
    """The canonical forms of both sides and the verdict on their difference."""

    def __init__(self, answer: sp.Expr, reference: sp.Expr, budget: WorkBudget):
        self.answer, self.reference, self.budget = answer, reference, budget
        snap = _snapshot(reference, budget)
        ctx = self.ctx = _Ctx(budget)
        ctx.load(snap)
        try:
            # the usual case: the answer's angles fit the reference's base angles
            ctx.analyze([answer])
            self.fr, self.fa = snap.value, ctx.conv(answer, {})
            return
        except _Restart:
            ctx.reset()  # the answer refines a base angle (theta/2 against theta) or a root: both sides again
        for _ in range(_MAX_RESTARTS):
            try:
                ctx.analyze([reference, answer])
                self.fr = ctx.conv(reference, {})
                self.fa = ctx.conv(answer, {})
                return
            except _Restart:
                ctx.reset()
        raise _Unsupported("angles")

    def verdict(self) -> tuple[str, str, str, dict | None]:
        """(outcome, reason, detail, numerator of the difference)."""
        b = self.budget
        (pa, qa), (pr, qr) = self.fa, self.fr
        if not qa or not qr:
            return "unknown", "undefined", "a denominator is zero", None
        D = _padd(_pmul(pa, qr, b), _pmul(pr, qa, b), b, -1)
        if not D:
            return "equal", "normal_form", "the canonical forms agree", D
        return (*self._nonzero(D), D)

    def _nonzero(self, D: dict) -> tuple[str, str]:
        gens = _REG.gens
        present = _gens_of(D)
        sigmas = sorted((i for i in present if gens[i].kind == "sigma"), key=lambda i: gens[i].sort)
        if len(sigmas) > _MAX_SIGMAS:
            return "unknown", "sign", "too many absolute values"
        results = []
        for pattern in _patterns((1, -1), repeat=len(sigmas)):
            Dp = D
            for i, sgn in zip(sigmas, pattern):
                a, bb = _split(Dp, i)
                Dp = _padd(a, bb, self.budget, sgn)
            results.append((pattern, Dp))
        zero_patterns = [p for p, Dp in results if not Dp]
        last = ("unknown", "normal_form", "the difference could not be shown non-zero")
        witnessed_nonzero = []
        for pattern, Dp in results:
            if not Dp:
                continue
            state, why, detail = self._proven_nonzero(Dp)
            if state != "different":
                last = (state, why, detail)
                continue
            conds = [(gens[i].data, s) for i, s in zip(sigmas, pattern)]
            conds += [(gens[i].data, 1) for i in _gens_of(Dp) | present if gens[i].kind == "y" and not gens[i].const]
            if self._witness(conds):
                witnessed_nonzero.append(pattern)
            else:
                last = ("unknown", "sign", "no point found where the signs hold")
        if witnessed_nonzero:
            if zero_patterns:
                where = ", ".join(f"{sp.sstr(_back_poly(gens[i].data))} {'>' if s > 0 else '<'} 0"
                                  for i, s in zip(sigmas, witnessed_nonzero[0]))
                return "different", "sign", f"the answer differs where {where} (a sign or absolute value)"
            return "different", "normal_form", "the canonical forms differ"
        return last

    def _proven_nonzero(self, D: dict) -> tuple[str, str, str]:
        gens = _REG.gens
        b = self.budget
        # eliminate square roots of non-constants by norms: a + b*y != 0 if a**2 - b**2*f != 0
        while True:
            ys = [i for i in _gens_of(D) if gens[i].kind == "y" and not gens[i].const]
            if not ys:
                break
            b.charge(sum(5 * len(gens[k].data) for k in ys))
            i = max(ys, key=lambda k: (gens[k].level, gens[k].sort))
            a, bb = _split(D, i)
            D = _padd(_pmul(a, a, b), _pmul(_pmul(bb, bb, b), gens[i].data, b), b, -1)
            if not D:
                return "unknown", "sqrt", "square roots whose difference could not be settled"
        for i in _gens_of(D):
            if not gens[i].faithful:
                return "unknown", "opaque", f"the difference involves {gens[i].why} terms outside the decided class"
        mask = _REG.const_mask
        groups: dict = {}
        for m, c in D.items():
            f = _strip(tuple(0 if (k < len(mask) and mask[k]) else e for k, e in enumerate(m)))
            k = _strip(tuple(e if (k < len(mask) and mask[k]) else 0 for k, e in enumerate(m)))
            groups.setdefault(f, {})[k] = c
        numeric = []
        for f in sorted(groups, key=lambda m: (len(groups[m]), m)):
            C = groups[f]
            if all(gens[i].exact for i in _gens_of(C)):
                return "different", "normal_form", "the canonical forms differ"
            numeric.append(C)
        b.charge(sum(20 * len(C) for C in numeric))  # up front: the work must not depend on which one settles it
        for C in numeric:
            try:
                with mpmath.workdps(_DIGITS):
                    cache: dict = {}
                    v = _poly_value(C, -1, cache)
                    scale = mpmath.fsum(abs(c) * abs(_mono_value(m, -1, cache)) for m, c in C.items())
                    if abs(v) > mpmath.mpf(10) ** -40 * scale:
                        return "different", "normal_form", "the canonical forms differ (constants checked numerically)"
            except _NoValue:
                continue
        return "unknown", "constants", "the difference is a combination of constants that could not be shown non-zero"

    def _witness(self, conds: list) -> bool:
        """Whether some deterministic point satisfies every (polynomial, sign) condition strictly."""
        if not conds:
            return True
        for j in range(_WITNESS_POINTS):
            self.budget.charge(sum(len(p) for p, _ in conds) + 1)
            try:
                with mpmath.workdps(30):
                    cache: dict = {}
                    ok = True
                    for p, s in conds:
                        v = _poly_value(p, j, cache)
                        if isinstance(v, mpmath.mpc) or not (v * s > mpmath.mpf(10) ** -12):
                            ok = False
                            break
            except (_NoValue, ZeroDivisionError, ValueError):
                continue
            if ok:
                return True
        return False

    # ------------------------------------------------------------------ feedback

    def difference(self, D: dict) -> tuple[sp.Expr | None, sp.Expr | None]:
        """(answer - reference exactly, k with answer - reference = k*reference), when cheap."""
        b = self.budget
        qa, (pr, qr) = self.fa[1], self.fr
        if any(_REG.gens[i].kind in ("sigma", "y", "opaque") for i in _gens_of(D)):
            return None, None
        T = _pmul(pr, qa, b)
        relative = None
        if T and len(D) == len(T):
            m = next(iter(T))
            if m in D:
                k = Fraction(D[m], T[m])
                if all(D.get(mm, 0) == k * cc for mm, cc in T.items()):
                    relative = sp.Rational(k.numerator, k.denominator)
        if relative is not None:
            return sp.Mul(relative, self.reference, evaluate=False), relative
        den = _pmul(qa, qr, b)
        if len(D) <= 16 and len(den) <= 4:
            mask = _REG.const_mask
            if all(mask[i] for i in _gens_of(D) | _gens_of(den)):
                return _back_poly(D) / _back_poly(den), None
            return sp.factor_terms(_back_poly(D)) / sp.factor_terms(_back_poly(den)), None
        return None, None

    def approximation(self, budget: WorkBudget) -> int | None:
        """Significant figures that agree, when the answer is wrong only by decimals approximating exact numbers."""
        if not any(r.q > 1 and _is_decimal(Fraction(int(r.p), int(r.q))) for r in self.answer.atoms(sp.Rational)):
            return None  # no decimal written: nothing can be an approximation
        digits: list[int] = []
        subs = {}
        ctx = self.ctx
        ref_atoms: dict = {}
        for atom in _trig_atoms(self.reference):
            if atom in ctx.parts:
                terms, const = ctx.parts[atom]
                ref_atoms.setdefault(_frozen_terms(terms), []).append((atom, const))
        for atom in _trig_atoms(self.answer):
            parts = ctx.parts.get(atom)
            if parts is None:
                continue
            terms, const = parts
            if set(const) != {()} or not _is_decimal(const[()]) or const[()].denominator == 1:
                continue
            for other, oconst in ref_atoms.get(_frozen_terms(terms), ()):
                if not oconst or oconst == const or (set(oconst) == {()} and _is_decimal(oconst[()])):
                    continue
                exact = sp.Add(*[sp.Rational(r.numerator, r.denominator) * _back_mono(m) for m, r in oconst.items()])
                n = _agreeing_figures(const[()], mpmath.mpmathify(sp.N(exact, _DIGITS)))
                if n >= 2:
                    c = sp.Rational(const[()].numerator, const[()].denominator)
                    subs[atom] = atom.func(atom.args[0] - c + exact)
                    digits.append(n)
                    break
        core = self
        if subs:
            core = _Core(self.answer.xreplace(subs), self.reference, budget)
            outcome, _, _, _ = core.verdict()
            if outcome == "equal":
                return min(digits)
            if outcome != "different":
                return None
        (pa, qa), (pr, qr) = core.fa, core.fr
        da, dr = _const_of(qa), _const_of(qr)
        if da is None or dr is None or not da or not dr:
            return None
        mask = _REG.const_mask

        def grouped(p):
            out: dict = {}
            for m, c in p.items():
                f = _strip(tuple(0 if mask[k] else e for k, e in enumerate(m)))
                k = _strip(tuple(e if mask[k] else 0 for k, e in enumerate(m)))
                out.setdefault(f, {})[k] = c
            return out

        ga, gr = grouped(pa), grouped(pr)
        for f in set(ga) | set(gr):
            a, r = ga.get(f, {}), gr.get(f, {})
            if {m: Fraction(c, da) for m, c in a.items()} == {m: Fraction(c, dr) for m, c in r.items()}:
                continue
            if set(a) != {()}:
                return None
            x = Fraction(a[()], da)
            if not _is_decimal(x) or x.denominator == 1:
                return None
            if set(r) == {()} and _is_decimal(Fraction(r[()], dr)):
                return None
            with mpmath.workdps(_DIGITS):
                try:
                    target = _poly_value(r, -1, {}) / dr
                except _NoValue:
                    return None
            n = _agreeing_figures(x, target)
            if n < 2:
                return None
            digits.append(n)
        return min(digits) if digits else None


def _frozen_terms(terms: dict):
    return frozenset(terms.items())


def _trig_atoms(expr: sp.Expr) -> list:
    out, seen, stack = [], set(), [expr]
    while stack:
        e = stack.pop()
        if e in seen:
            continue
        seen.add(e)
        if type(e) in _TRIG_TYPES:
            out.append(e)
        stack.extend(e.args)
    return out


def _prepare(expr, positive: frozenset) -> sp.Expr:
    expr = as_expr(expr)
    if positive:
        expr = expr.xreplace({s: sp.Symbol(s.name, positive=True) for s in expr.free_symbols
                              if s.name in positive and not s.is_positive})
    return expr


def decide(
    answer: sp.Expr,
    reference: sp.Expr,
    *,
    positive: Iterable[str] = (),
    budget: WorkBudget | None = None,
) -> Decision:
    """Decide whether ``answer`` equals ``reference`` identically (see the module docstring).

    Symbols are real; those with ``positive=True`` assumptions, or named in
    ``positive``, are positive. ``budget`` (a fresh :class:`WorkBudget` by
    default) bounds the work; running out gives ``unknown``, deterministically.
    """
    budget = budget if budget is not None else WorkBudget()
    with _LOCK:
        return _decide(answer, reference, frozenset(positive), budget)


def _decide(answer, reference, names: frozenset, budget: WorkBudget) -> Decision:

    def done(outcome, reason, detail="", **kw) -> Decision:
        return Decision(outcome, min(budget.used, budget.limit), budget.limit, reason, detail, **kw)

    try:
        a, r = _prepare(answer, names), _prepare(reference, names)
        _fresh_registry_if_large()  # (the answer's size is charged node by node as it is read)
        core = _Core(a, r, budget)
        outcome, reason, detail, D = core.verdict()
        if outcome != "different":
            return done(outcome, reason, detail)
    except _Exhausted:
        return done("unknown", "work_limit", f"not settled within {budget.limit} units of work")
    except _Unsupported as exc:
        return done("unknown", "unsupported", f"outside the decided class: {exc}")
    except (ZeroDivisionError, RecursionError, ValueError, TypeError, ArithmeticError) as exc:
        return done("unknown", "unsupported", f"could not be put in normal form: {type(exc).__name__}")
    # different: say by how much and whether decimals explain it; this extra work never changes the outcome
    difference = relative = digits = None
    try:
        difference, relative = core.difference(D)
    except (_Exhausted, _Unsupported, ZeroDivisionError, ValueError, TypeError):
        pass
    if reason != "sign":
        try:
            digits = core.approximation(budget)
        except (_Exhausted, _Unsupported, _Restart, _NoValue, ZeroDivisionError, ValueError, TypeError):
            digits = None
    if digits is not None:
        reason = "decimal_approximation"
        detail = f"a decimal approximates an exact number (they agree to {digits} significant figures)"
    return done("different", reason, detail, difference=difference, relative=relative, approximation_digits=digits)

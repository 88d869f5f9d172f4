"""Exact normal forms and readable simplification of dynamics expressions.

Dynamics entries are polynomials (or ratios of polynomials) in the sines and
cosines of joint angles, the rates and the parameters. Replacing sin(x) and
cos(x) by placeholders S and C and reducing modulo S**2 + C**2 - 1 (keeping
S to at most the first power) gives a *canonical* form: two such expressions
are equal exactly when their normal forms are. :func:`trig_normal_form`
computes it; :func:`is_zero` uses it as an exact zero test.

:func:`tidy` makes an answer-key entry readable: its canonical form as
reduced polynomials over :class:`sympy.polys.rings.PolyRing` (so equal entries
print alike), then the shortest of a few layouts (terms grouped by their
trigonometric factor, common factors pulled out, sums of angles contracted:
c1 c2 - s1 s2 -> cos(theta1 + theta2), other angle bases, a polynomial plus a
proper fraction). Every step is an identity. The limits are counted in work
(:class:`Work`), never in seconds, so a key prints the same on every machine;
a wall-clock safety net remains and says so when it fires.
"""

from __future__ import annotations

import math
import warnings
from typing import Iterable

import sympy as sp
from sympy.core.sorting import default_sort_key
from sympy.polys.domains import QQ
from sympy.polys.orderings import lex
from sympy.polys.rings import PolyRing

from ..errors import ResourceLimitError
from ..exprs import as_expr
from ..limits import SAFETY_NET_SECONDS, expanded_terms, time_budget

__all__ = [
    "SAFETY_SECONDS", "TIDY_WORK", "SafetyNetWarning", "Work", "WorkExhausted", "equal_parts", "is_zero",
    "normal_parts", "symmetric_from_upper", "tidy", "tidy_matrix", "trig_normal_form",
]

_TRIG_REWRITES = (sp.tan, sp.cot, sp.sec, sp.csc)


def as_expr(value) -> sp.Basic:
    """A sympy object for an engine value (a sympy expression or a Python number); never parses text."""
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"expected a sympy expression or a number, got {type(value).__name__}")
    return sp.Integer(value) if isinstance(value, int) else sp.Float(value)


_PLACEHOLDERS: dict[sp.Expr, tuple[sp.Dummy, sp.Dummy]] = {}


def _pair(arg: sp.Expr) -> tuple[sp.Dummy, sp.Dummy]:
    """The placeholders (S, C) for sin(arg), cos(arg): the same ones every time, so normal forms compare."""
    pair = _PLACEHOLDERS.get(arg)
    if pair is None:
        if len(_PLACEHOLDERS) > 10_000:
            _PLACEHOLDERS.clear()
        pair = _PLACEHOLDERS[arg] = (sp.Dummy("S"), sp.Dummy("C"))
    return pair


def _placeholders(expr: sp.Expr) -> tuple[sp.Expr, dict, list]:
    """Replace sin(x), cos(x) by placeholder symbols; return (expr, back-map, pairs)."""
    if expr.has(*_TRIG_REWRITES):
        expr = expr.rewrite(sp.cos)
    expr = sp.expand_trig(expr)
    forward, back, pairs = {}, {}, []
    for arg in {f.args[0] for f in expr.atoms(sp.sin, sp.cos)}:
        s, c = _pair(arg)
        forward[sp.sin(arg)], forward[sp.cos(arg)] = s, c
        back[s], back[c] = sp.sin(arg), sp.cos(arg)
        pairs.append((s, c))
    return expr.xreplace(forward), back, pairs


def _reduce(poly_expr: sp.Expr, pairs: Iterable[tuple[sp.Symbol, sp.Symbol]]) -> sp.Expr:
    """Reduce a polynomial in the placeholders modulo S**2 + C**2 - 1: S**n -> S**(n % 2) (1 - C**2)**(n // 2)."""
    out = sp.expand(poly_expr)
    cosine = dict(pairs)
    powers = {}
    for p in out.atoms(sp.Pow):
        if p.base in cosine and p.exp.is_Integer and p.exp >= 2:
            n = int(p.exp)
            powers[p] = p.base ** (n % 2) * (1 - cosine[p.base] ** 2) ** (n // 2)
    return sp.expand(out.xreplace(powers)) if powers else out


def normal_parts(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr, list]:
    """(numerator, denominator, placeholder pairs) of the normal form, still in placeholders."""
    placed, _, pairs = _placeholders(as_expr(expr))
    if any(p.exp.is_negative for p in placed.atoms(sp.Pow)):
        num, den = sp.fraction(sp.together(placed))
    else:
        num, den = placed, sp.Integer(1)
    return _reduce(num, pairs), _reduce(den, pairs), pairs


def trig_normal_form(expr: sp.Expr) -> sp.Expr:
    """The canonical form of ``expr`` modulo sin**2 + cos**2 = 1 (a ratio of reduced polynomials)."""
    expr = as_expr(expr)
    if not expr.has(sp.sin, sp.cos, *_TRIG_REWRITES):
        return sp.cancel(expr) if expr.is_Add or expr.is_Mul or expr.is_Pow else expr
    placed, back, pairs = _placeholders(expr)
    num, den = sp.fraction(sp.together(placed))
    num, den = _reduce(num, pairs), _reduce(den, pairs)
    if den == 1:
        return num.xreplace(back)
    num, den = sp.fraction(sp.cancel(num / den))
    return (_reduce(num, pairs) / _reduce(den, pairs)).xreplace(back)


def equal_parts(a: tuple, b: tuple) -> bool:
    """Whether two :func:`normal_parts` results are the same expression."""
    (na, da, pa), (nb, db, pb) = a, b
    if da == 1 and db == 1:
        return sp.expand(na - nb) == 0
    return _reduce(na * db - nb * da, pa + pb) == 0


#: :func:`is_zero` leaves an expression whose expansion would have more terms than this untested (None).
ZERO_TEST_TERMS = 20_000


def is_zero(expr: sp.Expr, budget: float | None = SAFETY_NET_SECONDS) -> bool | None:
    """True or False if ``expr`` is identically zero; None if it is outside the normal form or too
    large to test: its expansion would have more than :data:`ZERO_TEST_TERMS` terms, counted
    before trying (:func:`robograde.limits.expanded_terms`), so the answer never depends on the clock.

    ``budget`` is only a wall-clock safety net in seconds: if it fires, ResourceLimitError is
    raised (a stated timeout), never None. ``budget=None``: unbounded, neither clock nor size limit.
    """
    if budget is not None and expanded_terms(as_expr(expr), ZERO_TEST_TERMS) > ZERO_TEST_TERMS:
        return None
    try:
        with time_budget(budget, "symbolic zero test"):
            return normal_parts(expr)[0] == 0
    except (sp.PolynomialError, TypeError, ValueError, ZeroDivisionError):
        return None


# =========================================================================== readable forms
#
# tidy() below brings an entry to a canonical polynomial form and then chooses, among a few
# identities of that form, the one that reads best. Every limit is counted in *work* (terms
# produced by multiplications, reductions, substitutions and divisions; nodes visited), never in
# seconds, so an answer key prints the same on every machine. A wall-clock safety net remains
# for the steps whose work the counts only bound from their inputs' sizes (sympy's gcd, division and
# factorisation, and printing costs); it never fires silently.

#: Work units one entry's simplification may use: 3 to 15 µs each on the development machine, so at
#: most a few seconds. The bundled problems' largest entry (the Puma 560's V) needs about 80,000.
TIDY_WORK = 500_000

#: Entries with more distinct subexpressions than this are kept exact without trying.
MAX_TIDY_NODES = 60_000

#: The wall-clock safety net per entry in seconds, used when the caller gives none. The work
#: budget stops long before it on any ordinary machine; when it fires anyway, the entry is kept
#: exact and a note (or a :class:`SafetyNetWarning`) says so, since the key now depends on the machine.
SAFETY_SECONDS = 60.0

#: Sizes above which the gated steps are skipped (deterministically).
_MAX_FACTOR_TERMS = 40  # factoring a denominator
_MAX_GCD_WORK = 400_000  # len(num) * len(den) for a gcd
_MAX_BASES = 8  # angle bases tried per entry
_MAX_AUTO_ANGLES = 4  # entries with at most this many angles get their pairwise sums when none are given


class WorkExhausted(Exception):
    """An entry's work budget ran out; the count, not the clock, decided."""


class SafetyNetWarning(UserWarning):
    """The wall-clock safety net stopped a simplification the work budget should have stopped."""


class Work:
    """A deterministic allowance: :meth:`need` before a step estimated at ``n`` units, :meth:`charge` after."""

    __slots__ = ("limit", "used")

    def __init__(self, limit: int = TIDY_WORK):
        self.limit = int(limit)
        self.used = 0

    def need(self, n: int) -> None:
        if self.used + n > self.limit:
            raise WorkExhausted

    def charge(self, n: int) -> None:
        self.used += n
        if self.used > self.limit:
            raise WorkExhausted


def _distinct_nodes(expr: sp.Basic, limit: int) -> int:
    """Distinct subexpressions of ``expr``, counting stops past ``limit``."""
    seen: set = set()
    stack = [expr]
    while stack:
        node = stack.pop()
        if node in seen:
            continue
        seen.add(node)
        if len(seen) > limit:
            break
        stack.extend(node.args)
    return len(seen)


def _qgcd(values) -> sp.Rational:
    """The gcd of rationals (gcd of numerators over lcm of denominators)."""
    out = sp.Integer(0)
    for v in values:
        out = sp.gcd(out, v)
    return out


def _split_angle(arg: sp.Expr):
    """arg = k*pi + sum(coefficient * direction), with rational k and coefficients; None if not of that form."""
    pi_part = sp.Integer(0)
    parts: dict = {}
    for term in sp.Add.make_args(arg):
        coeff, rest = term.as_coeff_Mul()
        if not coeff.is_Rational:
            return None
        if rest is sp.pi:
            pi_part += coeff
        elif rest == 1:
            return None  # a constant angle such as cos(1): an opaque generator
        else:
            parts[rest] = parts.get(rest, 0) + coeff
    return pi_part, {d: k for d, k in parts.items() if k != 0}


_TRIG_FUNCS = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc)


class _Ring:
    """One entry's generators and polynomial ring.

    Generators, in lex order: a (sin, cos) placeholder pair per elementary angle and per
    combination angle, then the rates, then the other symbols, square roots and opaque calls.
    Polynomials are kept *reduced*: no sine of an elementary or combination angle to a power
    above one (``s**2 -> 1 - c**2``), no square root squared.
    """

    def __init__(self, expr: sp.Expr, rates: Iterable, angles: Iterable, work: Work):
        self.work = work
        symbols, trig, roots, opaque = set(), set(), set(), set()
        seen: set = set()
        stack = [expr]
        while stack:
            node = stack.pop()
            if node in seen:
                continue
            seen.add(node)
            if node.is_Symbol:
                symbols.add(node)
            elif node.is_Rational or node.is_Float:
                pass
            elif node.is_Add or node.is_Mul:
                stack.extend(node.args)
            elif node.is_Pow:
                base, exp = node.args
                if exp.is_Integer:
                    stack.append(base)
                elif exp.is_Rational and exp.q == 2 and base.is_Rational and base > 0:
                    roots.add(base)
                else:
                    opaque.add(node)
            elif isinstance(node, _TRIG_FUNCS) and _split_angle(node.args[0]) is not None:
                trig.add(node.args[0])
            else:
                opaque.add(node)
        work.charge(len(seen))
        # elementary angles: per direction, the gcd of its coefficients
        coefficients: dict = {}
        for arg in trig:
            for d, k in _split_angle(arg)[1].items():
                coefficients.setdefault(d, []).append(k)
        self.base = {d: _qgcd(ks) for d, ks in coefficients.items()}
        directions = sorted(self.base, key=default_sort_key)
        if angles is None:  # not told which sums to write with: any two of the entry's own angles (c12)
            angles = [] if len(directions) > _MAX_AUTO_ANGLES else [
                self.base[a] * a + self.base[b] * b for i, a in enumerate(directions) for b in directions[i + 1:]]
        # combination angles over the elementary ones, integer coefficients, each with a unit coefficient somewhere
        combos = []
        for angle in angles:
            split = _split_angle(as_expr(angle))
            if split is None or split[0] != 0 or len(split[1]) < 2:
                continue
            vec = {}
            for d, k in split[1].items():
                if d not in self.base or not (k / self.base[d]).is_Integer:
                    break
                vec[d] = int(k / self.base[d])
            else:
                key = tuple(sorted(vec.items(), key=lambda item: default_sort_key(item[0])))
                if key not in [c for c in combos]:
                    combos.append(key)
        self.combos = combos
        names = {s.name for s in symbols}
        counter = iter(range(10**9))

        def fresh(prefix: str) -> sp.Symbol:
            while True:
                name = f"_tidy_{prefix}{next(counter)}"
                if name not in names:
                    return sp.Symbol(name)

        gens: list = []
        self.back: dict = {}
        self.pair: dict = {}  # angle key -> (index of sin, index of cos)
        self.angle_expr: dict = {}

        def add_pair(key, angle_expr):
            s, c = fresh("s"), fresh("c")
            self.pair[key] = (len(gens), len(gens) + 1)
            gens.extend([s, c])
            self.back[s], self.back[c] = sp.sin(angle_expr), sp.cos(angle_expr)
            self.angle_expr[key] = angle_expr

        for d in directions:
            add_pair(((d, 1),), self.base[d] * d)
        for key in combos:
            add_pair(key, sp.Add(*(k * self.base[d] * d for d, k in key)))
        self.n_trig = len(gens)
        rate_set = set(rates)
        rate_syms = sorted((s for s in symbols if s in rate_set), key=default_sort_key)
        others = sorted((s for s in symbols if s not in rate_set), key=default_sort_key)
        self.rate_index = range(len(gens), len(gens) + len(rate_syms))
        gens.extend(rate_syms)
        gens.extend(others)
        self.symbol_index = {s: i for i, s in enumerate(gens) if s in symbols}
        self.root_index = {}
        for r in sorted(roots, key=default_sort_key):
            g = fresh("r")
            self.root_index[r] = len(gens)
            gens.append(g)
            self.back[g] = sp.sqrt(r)
        self.opaque_index = {}
        for o in sorted(opaque, key=default_sort_key):
            g = fresh("o")
            self.opaque_index[o] = len(gens)
            gens.append(g)
            self.back[g] = o
        for s in symbols:
            self.back[gens[self.symbol_index[s]]] = s
        self.gens = gens
        self.ring = PolyRing(gens, QQ, lex) if gens else PolyRing([fresh("x")], QQ, lex)
        self.one, self.zero = self.ring.one, self.ring.zero
        self.exprs = [self.back[g] for g in gens]
        self._memo: dict = {}
        self._multiples: dict = {}

    # ------------------------------------------------------------------ arithmetic

    def reduce(self, p, sin_style: bool = False):
        """p with every sin (cos if ``sin_style``) to at most the first power, square roots squared out."""
        pairs = [(c, s) if sin_style else (s, c) for s, c in self.pair.values()]
        roots = [(i, QQ.from_sympy(r)) for r, i in self.root_index.items()]
        if not pairs and not roots:
            return p
        hi = [h for h, _ in pairs] + [i for i, _ in roots]
        if not any(m[h] >= 2 for m in p.keys() for h in hi):
            return p
        out: dict = {}
        produced = 0
        for monom, coeff in p.items():
            if not any(monom[h] >= 2 for h in hi):
                out[monom] = out.get(monom, 0) + coeff
                produced += 1
                continue
            terms = [(list(monom), coeff)]
            for h, lo in pairs:
                if monom[h] < 2:
                    continue
                q, r = divmod(monom[h], 2)
                new = []
                for m, k in terms:
                    for j in range(q + 1):
                        m2 = list(m)
                        m2[h] = r
                        m2[lo] += 2 * j
                        new.append((m2, k * math.comb(q, j) * (-1) ** j))
                terms = new
            for i, value in roots:
                if monom[i] >= 2:
                    q, r = divmod(monom[i], 2)
                    for m, _ in terms:
                        m[i] = r
                    terms = [(m, k * value**q) for m, k in terms]
            for m, k in terms:
                t = tuple(m)
                out[t] = out.get(t, 0) + k
            produced += len(terms)
        self.work.charge(produced)
        return self.ring.from_dict({m: k for m, k in out.items() if k})

    def mul(self, p, q):
        n = len(p) * len(q)
        self.work.need(n)
        self.work.charge(n)
        return self.reduce(p * q)

    def power(self, p, n: int):
        result, base = self.one, p
        while n:
            if n & 1:
                result = self.mul(result, base)
            n >>= 1
            if n:
                base = self.mul(base, base)
        return result

    def add(self, a, b):
        self.work.charge(len(a) + len(b))
        return a + b

    # rational functions as (num, den) pairs

    def rf_add(self, x, y):
        (n1, d1), (n2, d2) = x, y
        if d1 == d2:
            return self.add(n1, n2), d1
        return self.add(self.mul(n1, d2), self.mul(n2, d1)), self.mul(d1, d2)

    def rf_mul(self, x, y):
        (n1, d1), (n2, d2) = x, y
        return self.mul(n1, n2), (d1 if d2 == 1 else d2 if d1 == 1 else self.mul(d1, d2))

    def rf_pow(self, x, n: int):
        num, den = x
        if n < 0:
            num, den, n = den, num, -n
            if num.is_zero:
                raise ZeroDivisionError
        return self.power(num, n), (den if den == 1 else self.power(den, n))

    def cancel(self, num, den):
        """num/den with common factors divided out, den with a positive leading coefficient."""
        if num.is_zero:
            return self.zero, self.one
        if den.is_ground:
            return num * (1 / den.LC), self.one
        size = len(num) * len(den)
        if size <= _MAX_GCD_WORK:
            self.work.need(8 * size)
            self.work.charge(8 * size)
            num, den = num.cancel(den)
        if den.is_ground:
            return num * (1 / den.LC), self.one
        lead = den.LC
        content = den.content()
        scale = 1 / content if lead > 0 else -1 / content
        return num * scale, den * scale

    # ------------------------------------------------------------------ conversion

    def trig_multiple(self, key, n: int):
        """(sin(n*u), cos(n*u)) of the angle u of ``key``, reduced."""
        memo = self._multiples.get((key, n))
        if memo is not None:
            return memo
        if n < 0:
            s, c = self.trig_multiple(key, -n)
            out = (-s, c)
        elif n == 0:
            out = (self.zero, self.one)
        else:
            i_s, i_c = self.pair[key]
            s1, c1 = self.ring.gens[i_s], self.ring.gens[i_c]
            if n == 1:
                out = (s1, c1)
            else:
                s, c = self.trig_multiple(key, n - 1)
                out = (self.add(self.mul(s, c1), self.mul(c, s1)), self.add(self.mul(c, c1), -self.mul(s, s1)))
        self._multiples[(key, n)] = out
        return out

    def trig_of(self, pi_part, vector: dict):
        """(sin, cos) of pi_part*pi + sum(n_key * angle_key) as reduced polynomials."""
        s, c = self.zero, self.one
        for key, n in vector.items():
            sn, cn = self.trig_multiple(key, n)
            s, c = self.add(self.mul(s, cn), self.mul(c, sn)), self.add(self.mul(c, cn), -self.mul(s, sn))
        turns = pi_part % 2
        if (2 * turns).is_Integer:
            for _ in range(int(2 * turns)):  # add pi/2 each time: (sin, cos) -> (cos, -sin)
                s, c = c, -s
        else:
            sa, _ = self.convert(sp.sin(turns * sp.pi))
            ca, _ = self.convert(sp.cos(turns * sp.pi))
            s, c = self.add(self.mul(s, ca), self.mul(c, sa)), self.add(self.mul(c, ca), -self.mul(s, sa))
        return s, c

    def elementary_vector(self, arg):
        pi_part, parts = _split_angle(arg)
        return pi_part, {((d, 1),): int(k / self.base[d]) for d, k in sorted(parts.items(), key=lambda it: default_sort_key(it[0]))}

    def convert(self, expr):
        """(num, den) of ``expr``: reduced polynomials (den not yet cancelled against num)."""
        memo = self._memo
        hit = memo.get(expr)
        if hit is not None:
            return hit
        # iterative post-order over the DAG (deep expressions must not hit the recursion limit)
        stack = [(expr, False)]
        while stack:
            node, ready = stack.pop()
            if node in memo:
                continue
            children = self._children(node)
            if not ready and any(ch not in memo for ch in children):
                stack.append((node, True))
                stack.extend((ch, False) for ch in children if ch not in memo)
                continue
            memo[node] = self._convert_node(node)
            self.work.charge(1)
        return memo[expr]

    def _children(self, node):
        if node.is_Add or node.is_Mul:
            return node.args
        if node.is_Pow and node.args[1].is_Integer:
            return (node.args[0],)
        return ()

    def _convert_node(self, node):
        ring = self.ring
        if node in self.symbol_index:
            return ring.gens[self.symbol_index[node]], self.one
        if node.is_Rational:
            return ring.ground_new(QQ.from_sympy(node)), self.one
        if node.is_Float:
            return ring.ground_new(QQ.from_sympy(sp.Rational(str(node)))), self.one
        if node.is_Add:
            out = (self.zero, self.one)
            for a in node.args:
                out = self.rf_add(out, self._memo[a])
            return out
        if node.is_Mul:
            out = (self.one, self.one)
            for a in node.args:
                out = self.rf_mul(out, self._memo[a])
            return out
        if node.is_Pow:
            base, exp = node.args
            if exp.is_Integer:
                return self.rf_pow(self._memo[base], int(exp))
            if base in self.root_index:  # p**(k/2) = sqrt(p)**k
                return self.rf_pow((ring.gens[self.root_index[base]], self.one), int(exp * 2))
        if node in self.opaque_index:
            return ring.gens[self.opaque_index[node]], self.one
        if isinstance(node, _TRIG_FUNCS):
            s, c = self.trig_of(*self.elementary_vector(node.args[0]))
            return {sp.sin: (s, self.one), sp.cos: (c, self.one), sp.tan: (s, c), sp.cot: (c, s),
                    sp.sec: (self.one, c), sp.csc: (self.one, s)}[node.func]
        raise TypeError(f"cannot convert {type(node).__name__}")  # unreachable: the scan made it opaque

    def normal(self, expr):
        """The canonical (num, den): reduced, cancelled, den normalised."""
        num, den = self.convert(expr)
        return self.cancel(num, den)

    # ------------------------------------------------------------------ other angle bases

    def bases(self):
        """Alternative bases: one elementary angle replaced by a combination angle that contains it."""
        out = []
        for combo in self.combos:
            for d, k in combo:
                if abs(k) == 1:
                    out.append((((d, 1),), combo, k))
        return out[:_MAX_BASES]

    def in_basis(self, p, basis):
        """p with sin/cos of the replaced elementary angle rewritten over the combination angle."""
        old, combo, k = basis
        # u_old = (w - sum_{d != old} k_d u_d) / k, with k = +-1
        vector = {combo: k}
        for d, kd in combo:
            if ((d, 1),) != old:
                vector[((d, 1),)] = -kd * k
        s_img, c_img = self.trig_of(sp.Integer(0), vector)
        i_s, i_c = self.pair[old]
        if not any(m[i_s] or m[i_c] for m in p.keys()):
            return p
        powers_c = [self.one]
        groups: dict = {}
        for monom, coeff in p.items():
            a, b = monom[i_s], monom[i_c]
            rest = list(monom)
            rest[i_s] = rest[i_c] = 0
            groups.setdefault((a, b), {})[tuple(rest)] = coeff
        out = self.zero
        for (a, b), rest in sorted(groups.items()):
            while len(powers_c) <= b:
                powers_c.append(self.mul(powers_c[-1], c_img))
            factor = powers_c[b] if a == 0 else self.mul(powers_c[b], self.power(s_img, a))
            out = self.add(out, self.mul(self.ring.from_dict(rest), factor))
        return self.reduce(out)

    # ------------------------------------------------------------------ angle sums

    def _triples(self):
        """(a, b, w): angle keys with u_a + u_b = u_w, w a combination angle."""
        if hasattr(self, "_triple_list"):
            return self._triple_list

        def vector(key):
            out: dict = {}
            for d, k in key:
                out[d] = out.get(d, 0) + k
            return out

        keys = list(self.pair)
        vectors = {k: vector(k) for k in keys}
        combos = {tuple(sorted(vectors[k].items(), key=lambda it: default_sort_key(it[0]))): k for k in self.combos}
        out = []
        for i, a in enumerate(keys):
            for b in keys[i + 1:]:
                total = dict(vectors[a])
                for d, k in vectors[b].items():
                    total[d] = total.get(d, 0) + k
                key = tuple(sorted(((d, k) for d, k in total.items() if k), key=lambda it: default_sort_key(it[0])))
                if key in combos:
                    out.append((a, b, combos[key]))
        self._triple_list = out
        return out

    def contract(self, p):
        """p with angle sums contracted where terms pair up exactly (c1 c2 - s1 s2 -> c12, s2 c3 + c2 s3 -> s23).

        Only sums that are combination angles are formed, so the result reads in Craig's c12, s23.
        """
        triples = self._triples()
        if not triples or len(p) < 2:
            return p
        terms = dict(p)
        changed = True
        rounds = 0
        while changed and rounds < 4:
            changed, rounds = False, rounds + 1
            self.work.charge(len(terms) * len(triples) * 2)
            for a, b, w in triples:
                sa, ca = self.pair[a]
                sb, cb = self.pair[b]
                sw, cw = self.pair[w]
                for monom in sorted(terms):
                    k = terms.get(monom)
                    if k is None:
                        continue
                    m = list(monom)
                    if m[ca] and m[cb]:  # c_a c_b - s_a s_b = c_w
                        partner = list(m)
                        partner[ca] -= 1
                        partner[cb] -= 1
                        partner[sa] += 1
                        partner[sb] += 1
                        target, out_index = -k, cw
                    elif m[sa] and m[cb]:  # s_a c_b + c_a s_b = s_w
                        partner = list(m)
                        partner[sa] -= 1
                        partner[cb] -= 1
                        partner[ca] += 1
                        partner[sb] += 1
                        target, out_index = k, sw
                    else:
                        continue
                    partner = tuple(partner)
                    if terms.get(partner) != target:
                        continue
                    del terms[monom]
                    del terms[partner]
                    new = list(m)
                    if out_index == cw:
                        new[ca] -= 1
                        new[cb] -= 1
                    else:
                        new[sa] -= 1
                        new[cb] -= 1
                    new[out_index] += 1
                    new = tuple(new)
                    terms[new] = terms.get(new, 0) + k
                    if not terms[new]:
                        del terms[new]
                    changed = True
        return self.ring.from_dict(terms) if terms else self.zero

    # ------------------------------------------------------------------ back to sympy

    def term_expr(self, monom, coeff) -> sp.Expr:
        factors = [QQ.to_sympy(coeff)]
        for i, e in enumerate(monom):
            if e:
                factors.append(self.exprs[i] ** e)
        return sp.Mul(*factors)

    def as_expr(self, p) -> sp.Expr:
        self.work.charge(len(p))
        return sp.Add(*(self.term_expr(m, k) for m, k in p.terms()))


# --------------------------------------------------------------------------- layout


def _cost(expr: sp.Expr) -> tuple[int, int]:
    """(operations, leaves) of a layout, the shorter reading first; counted on the tree, cheaply."""
    ops = leaves = 0
    stack = [expr]
    while stack:
        node = stack.pop()
        args = node.args
        if not args:
            leaves += 1
            continue
        if node.is_Add:
            ops += len(args) - 1 + sum(1 for a in args if a.could_extract_minus_sign())
        elif node.is_Mul:
            ops += len(args) - 1 - (1 if args[0] is sp.S.NegativeOne else 0)
            if args[0].is_Rational and not args[0].is_Integer:
                ops += 1  # a fraction: one more division
        elif node.is_Pow:
            ops += 1 if node.exp is not sp.S.NegativeOne else 1
        else:
            ops += 1
        stack.extend(args)
    return ops, leaves


def _collect(terms: list, ring: _Ring, indices: range | list, depth: int = 2) -> sp.Expr:
    """A sum of monomials (``(monom, coeff)``) with common factors pulled out greedily (l1**2*(m1 + m2) + l2**2*m2)."""
    if len(terms) < 2 or depth == 0:
        return sp.Add(*(ring.term_expr(m, k) for m, k in terms))
    ring.work.charge(len(terms) * max(1, len(indices)))
    best = None
    for i in indices:
        top = max(m[i] for m, _ in terms)
        for e in range(1, top + 1):
            count = sum(1 for m, _ in terms if m[i] >= e)
            if count < 2:
                break
            saving = (count - 1) * (2 if e > 1 else 1)
            key = (saving, e, -i)
            if best is None or key > best[0]:
                best = (key, i, e)
    if best is None:
        return sp.Add(*(ring.term_expr(m, k) for m, k in terms))
    _, i, e = best
    inside, outside = [], []
    for m, k in terms:
        if m[i] >= e:
            m2 = list(m)
            m2[i] -= e
            inside.append((tuple(m2), k))
        else:
            outside.append((m, k))
    factor = ring.exprs[i] ** e
    content, inside = _content(inside)
    return sp.Mul(content, factor, _collect(inside, ring, indices, depth - 1)) + _collect(outside, ring, indices, depth)


def _content(terms: list) -> tuple[sp.Rational, list]:
    """A numeric factor worth pulling out of a sum: 2*(d3 + z3c), 4.905*(m1 + m2); not (4*l2**2 + 1)/4."""
    if len(terms) < 2:
        return sp.Integer(1), terms
    content = _qgcd(QQ.to_sympy(k) for _, k in terms)
    quotients = [k / QQ.from_sympy(content) for _, k in terms]
    if content == 1 or not (content.is_Integer or all(abs(k) == 1 for k in quotients)):
        return sp.Integer(1), terms
    return content, [(m, k) for (m, _), k in zip(terms, quotients)]


def _group_by(p, indices) -> dict:
    """{exponents at ``indices``: {monomial with those exponents zeroed: coeff}}."""
    groups: dict = {}
    for monom, coeff in p.terms():
        key = tuple(monom[i] for i in indices)
        rest = list(monom)
        for i in indices:
            rest[i] = 0
        groups.setdefault(key, []).append((tuple(rest), coeff))
    return groups


def _monomial(ring: _Ring, indices, exps) -> sp.Expr:
    return sp.Mul(*(ring.exprs[i] ** e for i, e in zip(indices, exps) if e))


def _layout_trig(ring: _Ring, p) -> sp.Expr:
    """A polynomial without rates: grouped by trigonometric monomials, or with angle sums contracted."""
    trig = range(ring.n_trig)
    params = [i for i in range(len(ring.gens)) if i >= ring.n_trig]
    candidates = [_by_trig(ring, p, trig, params)]
    contracted = ring.contract(p)
    if contracted != p:
        candidates.append(_by_trig(ring, contracted, trig, params))
    return _signs_out(min(candidates, key=_cost))


def _by_trig(ring: _Ring, p, trig, params) -> sp.Expr:
    """p grouped by trigonometric monomials, each coefficient collected (c1*g*l1*(m1 + m2) + ...)."""
    parts = []
    for exps, rest in sorted(_group_by(p, trig).items()):
        monomial = _monomial(ring, trig, exps)
        content, rest = _content(rest) if monomial != 1 else (sp.Integer(1), rest)
        parts.append(sp.Mul(content, _collect(rest, ring, params), monomial))  # one Mul: 2*(a + b) would distribute
    return sp.Add(*parts)


def _signs_out(expr: sp.Expr) -> sp.Expr:
    """Factors such as (-d3 - z3c) written as -(d3 + z3c)."""
    if expr.is_Add:
        return sp.Add(*(_signs_out(a) for a in expr.args))
    if expr.is_Mul:
        sign, factors = 1, []
        for f in expr.args:
            if f.is_Add and f.could_extract_minus_sign():
                sign, f = -sign, -f
            factors.append(f)
        return sp.Mul(sign, *factors) if sign < 0 else (expr if factors == list(expr.args) else sp.Mul(*factors))
    return expr


def _layout(ring: _Ring, p, versions=()) -> sp.Expr:
    """A polynomial grouped by its products of rates (M qdd + V + G), each coefficient laid out.

    ``versions``: the same polynomial written over other angle bases; each rate's coefficient
    takes the best of them.
    """
    if p.is_zero:
        return sp.Integer(0)
    rates = list(ring.rate_index)
    if rates and any(m[i] for m in p.keys() for i in rates):
        grouped = [_group_by(v, rates) for v in (p, *versions)]
        parts = []
        for exps in sorted(grouped[0]):
            options = [_styled(ring, ring.ring.from_dict(dict(g[exps])), _layout_trig) for g in grouped if exps in g]
            parts.append(min(options, key=_cost) * _monomial(ring, rates, exps))
        return sp.Add(*parts)
    return min((_styled(ring, v, _layout_trig) for v in (p, *versions)), key=_cost)


def _styled(ring: _Ring, p, layout) -> sp.Expr:
    """The better of the cosine-reduced and sine-reduced ``layout`` of p."""
    candidates = [layout(ring, p)]
    if ring.n_trig:
        other = ring.reduce(p, sin_style=True)
        if other != p:
            candidates.append(layout(ring, other))
    return min(candidates, key=_cost)


def _shown_poly(ring: _Ring, p) -> sp.Expr:
    """The better of the cosine-reduced and sine-reduced layouts of p."""
    return _styled(ring, p, _layout)


def _shown_den(ring: _Ring, den) -> sp.Expr:
    """A denominator, factored where that is cheap (l1*l2*sin(theta2)**2)."""
    candidates = []
    for style in (False, True) if ring.n_trig else (False,):
        d = ring.reduce(den, sin_style=True) if style else den
        candidates.append(_shown_poly(ring, d))
        if 1 < len(d) <= _MAX_FACTOR_TERMS:
            ring.work.charge(len(d) ** 3 * 10)
            coeff, factors = d.factor_list()
            if len(factors) > 1 or any(e > 1 for _, e in factors):
                expr = QQ.to_sympy(coeff) * sp.Mul(*(_shown_poly(ring, f) ** e for f, e in factors))
                candidates.append(expr)
    return min(candidates, key=_cost)


def _shown(ring: _Ring, num, den) -> sp.Expr:
    """num/den laid out for reading: a polynomial, a fraction, or a polynomial plus a proper fraction."""
    if den == ring.one:
        return _shown_poly(ring, num)
    den_expr = _shown_den(ring, den)
    candidates = [_shown_poly(ring, num) / den_expr]
    for style in (False, True) if ring.n_trig else (False,):
        n = ring.reduce(num, sin_style=True) if style else num
        d = ring.reduce(den, sin_style=True) if style else den
        ring.work.need(len(n) * len(d) * 4)
        ring.work.charge(len(n) * len(d) * 4)
        (q,), r = n.div([d])
        if not q.is_zero and len(r) < len(n):
            quotient = _shown_poly(ring, q)
            candidates.append(quotient if r.is_zero else quotient + _shown_poly(ring, ring.reduce(r)) / den_expr)
    return min(candidates, key=_cost)


def _readable(expr: sp.Expr, work: Work, rates, angles) -> sp.Expr:
    ring = _Ring(expr, rates, angles, work)
    num, den = ring.normal(expr)
    if num.is_zero:
        return sp.Integer(0)
    if den == ring.one and num.is_ground:
        return QQ.to_sympy(num.LC)
    fallback = ring.as_expr(num) / ring.as_expr(den)
    versions = []  # the entry over other angle bases, while the budget lasts
    for basis in ring.bases():
        try:
            n_b, d_b = ring.cancel(ring.in_basis(num, basis), ring.in_basis(den, basis))
        except WorkExhausted:
            break
        if (n_b, d_b) != (num, den) and (n_b, d_b) not in versions:
            versions.append((n_b, d_b))
    try:
        if den == ring.one and all(d == ring.one for _, d in versions):
            return _layout(ring, num, [n for n, _ in versions]) if not ring.n_trig else min(
                [_layout(ring, num, [n for n, _ in versions]), _layout(ring, ring.reduce(num, sin_style=True),
                                                                       [ring.reduce(n, sin_style=True) for n, _ in versions])],
                key=_cost)
        best = _shown(ring, num, den)
    except WorkExhausted:
        return fallback
    best_cost = _cost(best)
    for n_b, d_b in versions:
        try:
            cand = _shown(ring, n_b, d_b)
        except WorkExhausted:
            break
        cost = _cost(cand)
        if cost < best_cost:
            best, best_cost = cand, cost
    return best


def tidy(expr: sp.Expr, budget: float | None = None, rates: tuple = (), *, angles: tuple | None = None,
         work: int = TIDY_WORK, notes: list | None = None) -> sp.Expr:
    """A readable exact form of ``expr``, chosen within ``work`` units of deterministic work.

    The entry is brought to its canonical form (a ratio of polynomials in the sines and cosines
    of its angles, no sine squared, common factors cancelled), so equal entries print alike;
    then the shortest of a few layouts is kept: grouped by trigonometric factors with common
    factors pulled out, angle sums contracted (c1 c2 - s1 s2 -> c12), rewritten over the
    combination ``angles`` (theta1 + theta2; by default the sums of any two of the entry's
    angles, when it has at most four), sines or cosines squared, a polynomial plus a proper
    fraction. ``rates`` (joint rates and accelerations) are grouped on, so that joint
    torques read as M qdd + V + G does. Work past the budget keeps the canonical form, or the
    exact input when even that is out of reach.

    ``budget`` is the wall-clock safety net in seconds (default :data:`SAFETY_SECONDS`); if it
    fires, the exact input is returned and a message appended to ``notes`` (a
    :class:`SafetyNetWarning` when ``notes`` is None).
    """
    expr = as_expr(expr)
    if expr.is_Atom:
        return expr
    if _distinct_nodes(expr, MAX_TIDY_NODES) > MAX_TIDY_NODES:
        return expr
    seconds = SAFETY_SECONDS if budget is None else budget
    try:
        with time_budget(seconds, "simplification"):
            out = _readable(expr, Work(work), rates, angles)
        if expr.has(sp.Float):  # floating-point in, floating-point out (the arithmetic was exact)
            out = out.xreplace({r: sp.Float(r, 15) for r in out.atoms(sp.Rational) if not r.is_Integer})
        return out
    except WorkExhausted:
        return expr
    except ResourceLimitError:
        message = (f"an entry was left unsimplified: the {seconds:g} s safety limit stopped it before its work "
                   "budget did, so this key may print differently on another machine")
        if notes is not None:
            notes.append(message)
        else:
            warnings.warn(message, SafetyNetWarning, stacklevel=2)
        return expr
    except (sp.PolynomialError, ZeroDivisionError, TypeError, ValueError, RecursionError):
        return expr  # outside what the normal form handles: the exact entry


def symmetric_from_upper(matrix: sp.MatrixBase) -> sp.ImmutableMatrix:
    """A square matrix with each entry below the diagonal replaced by its mirror above it."""
    n = matrix.shape[0]
    return sp.ImmutableMatrix(n, n, lambda r, c: matrix[min(r, c), max(r, c)])


def tidy_matrix(matrix: sp.MatrixBase, budget: float | None = None, rates: tuple = (), *, angles: tuple | None = None,
                symmetric: bool = False, work: int = TIDY_WORK, notes: list | None = None) -> sp.ImmutableMatrix:
    """:func:`tidy` applied to every entry, each with its own budgets.

    ``symmetric`` (a mass matrix): the upper triangle is tidied and mirrored, so that M[j, i]
    prints exactly as M[i, j] does.
    """
    rows, cols = matrix.shape
    out = {}
    for r in range(rows):
        for c in range(cols):
            if symmetric and rows == cols and r > c:
                continue
            out[r, c] = tidy(matrix[r, c], budget, rates, angles=angles, work=work, notes=notes)
    if symmetric and rows == cols:
        return sp.ImmutableMatrix(rows, cols, lambda r, c: out[min(r, c), max(r, c)])
    return sp.ImmutableMatrix(rows, cols, lambda r, c: out[r, c])

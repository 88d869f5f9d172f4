"""Names students write, resolved to the problem's symbols.

:class:`NameResolver` maps a written name to a symbol of the problem: its
declared symbols first, then its ``aliases:``, then course notation: Unicode
Greek (``θ2``), dotted rates (``θ̇2``, ``ḋ1``), rate spellings
(``thetadot2``, ``dtheta2``, ``theta2dot``, ``theta2_dot``), Craig's
shorthand for revolute angles (``c1``, ``s12`` = sin(theta1 + theta2)),
q-notation for joint i's variable and rates (``q1``, ``qd1``, ``q1_dot``,
``qdd1``, ...) where the problem has no such name, and finally a symbol that
differs only in letter case (``B`` for ``b``), which is accepted but
reported as the mistake ``symbol_case``.

An unknown name is refused with a hint: the split of a glued name into
known names (``m2l1``: did you mean m2*l1?), the rate of a joint angle for
``w1`` / ``omega1``, or the closest symbol. Entries are parsed with products
written without ``*`` (``2 m2 l1``) and degrees (``30deg``) allowed.
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Sequence

from .errors import FormulaError
from .safeexpr import _FUNCTIONS, Formula, Limits, meaning, parse_formula
from .spec import ProblemSpec

__all__ = ["NameResolver", "ENTRY_LIMITS"]

_GREEK = {
    "α": "alpha", "β": "beta", "γ": "gamma", "δ": "delta", "ε": "epsilon", "ζ": "zeta", "η": "eta",
    "θ": "theta", "ϑ": "theta", "ι": "iota", "κ": "kappa", "λ": "lambda", "μ": "mu", "ν": "nu",
    "ξ": "xi", "π": "pi", "ρ": "rho", "σ": "sigma", "τ": "tau", "φ": "phi", "ϕ": "phi", "χ": "chi",
    "ψ": "psi", "ω": "omega", "Θ": "Theta", "Φ": "Phi", "Ψ": "Psi", "Ω": "Omega", "Δ": "Delta",
}
_DOT, _DDOT = "\u0307", "\u0308"
ENTRY_LIMITS = Limits()
_LIMITS = ENTRY_LIMITS
#: The parse memo keeps at most this many texts, of at most this many characters in all
#: (a remembered entry costs ~80 bytes of memory per character of its text) ...
_MEMO_SIZE = 50_000
_MEMO_CHARS = 1_000_000
#: ... and never a text longer than this: the entries a class shares are short ("0", "m1 + m2").
_MEMO_TEXT = 2_000
#: At most this many resolved names are remembered (then forgotten all at once), none longer
#: than this many characters.
_MEMO_NAMES = 10_000
_MEMO_NAME_CHARS = 64
#: Longest glued name that is tried for a split into known names.
_MAX_SPLIT = 64
#: w1, omega_1 (the rate of theta1) and w1_dot, wdot1, wd1 (its second derivative).
_OMEGA_RATE = re.compile(r"(?:omega|w)_?(\d+)")
_OMEGA_ACCEL = re.compile(r"(?:omega|w)_?(\d+)_?dot|(?:omega|w)_?(?:dot|d)_?(\d+)")


class NameResolver:
    """Maps the names a student writes to the problem's symbols (see the module docstring).

    Built once per problem; ``case_hits`` collects names accepted only
    through a letter-case correction, for the mistake ``symbol_case``.
    """

    def __init__(self, problem: ProblemSpec, fixed: Sequence[tuple[str, object]] = ()):
        """``fixed``: in a student's version of a varied problem, the varied parameters and their
        numbers (no symbols there: an answer using one is told its number)."""
        robot = problem.robot
        self._fixed = {name: value for name, value in fixed}
        self.symbols = robot.symbols()
        self.table: dict[str, str | Formula] = {name: name for name in self.symbols}
        for alias, target in problem.aliases:
            self.table.setdefault(alias, target)
        self._ambiguous: dict[str, tuple[str, str]] = {}
        for joint in robot.joints:
            self._add_rate_spellings(joint.variable)
        # q-notation numbers the joints 1, 2, ... unless their variables are named q1, q2, ...
        own = {int(m.group(1)): j for j in robot.joints if (m := re.fullmatch(r"q_?(\d+)", j.variable))}
        for index, joint in (own or {j.index: j for j in robot.joints}).items():
            self._add_q_notation(index, (joint.variable, joint.qd.name, joint.qdd.name))
        self._joint_names = {n for j in robot.joints for n in (j.variable, j.qd.name, j.qdd.name)}
        revolute = {j.index: j.variable for j in robot.joints if j.is_revolute}
        self._robot_joints = tuple(robot.joints)
        self._shorthand = revolute if len(robot.joints) <= 9 else {}
        self._rates = {j.index: (j.variable, j.qd.name, j.qdd.name)
                       for j in robot.joints if j.is_revolute}
        self._longest = max(map(len, self.table), default=0) + 2
        self._memo: dict[str, tuple] = {}
        self._memo_chars = 0
        self._craig_memo: dict[str, Formula] = {}
        #: names resolved exactly (no case correction: nothing to report), each looked up once
        self._known: dict[str, str | Formula] = {}
        #: the same names, as the parser's instructions (safeexpr.meaning), so it need not ask
        self._meanings: dict[str, tuple] = {}
        self._lower = {}
        for name in self.symbols:
            self._lower.setdefault(name.lower(), []).append(name)

    def _add_rate_spellings(self, v: str) -> None:
        m = re.fullmatch(r"([A-Za-z]+?)_?(\d+)", v)
        base, idx = (m.group(1), m.group(2)) if m else (v, "")
        for suffix, canon in (("dot", f"{v}_dot"), ("ddot", f"{v}_ddot")):
            spellings = {f"{v}{suffix}", f"{v}_{suffix}"}
            if idx:
                spellings |= {f"{base}{suffix}{idx}", f"{base}_{suffix}{idx}", f"{base}{suffix}_{idx}", f"{base}_{suffix}_{idx}"}
            prefix = "d" if suffix == "dot" else "dd"
            spellings |= {f"{prefix}{v}", f"{prefix}{base}_{idx}" if idx else f"{prefix}{v}"}
            if base == "d" and suffix == "dot":
                # for a variable named d2, "ddot2" and "dd2" read as d-dot 2 but also as a double dot:
                # refused with both spellings rather than guessed
                ambiguous = {f"ddot{idx}", f"ddot_{idx}", f"dd{idx}", f"dd_{idx}"} if idx else {"ddot", "dd"}
                for s in ambiguous & spellings:
                    self._ambiguous[s] = (f"{v}_dot", f"{v}_ddot")
                spellings -= ambiguous
            for s in spellings:
                self.table.setdefault(s, canon)

    def _add_q_notation(self, i: int, names: tuple[str, str, str]) -> None:
        """q1 for joint 1's variable, qd1 / q1_dot / dq1 ... for its rate, qdd1 ... for its
        second derivative, where the problem has no such name (set after everything else)."""
        self.table.setdefault(f"q{i}", names[0])
        self.table.setdefault(f"q_{i}", names[0])
        for short, suffix, canon in (("d", "dot", names[1]), ("dd", "ddot", names[2])):
            spellings = (f"q{short}{i}", f"q{short}_{i}", f"q{suffix}{i}", f"q{suffix}_{i}",
                         f"q_{suffix}{i}", f"q_{suffix}_{i}", f"q{i}{suffix}", f"q{i}_{suffix}",
                         f"q_{i}{suffix}", f"q_{i}_{suffix}", f"{short}q{i}", f"{short}q_{i}")
            for spelling in spellings:
                self.table.setdefault(spelling, canon)

    def _craig(self, name: str) -> Formula | None:
        m = re.fullmatch(r"([cs])(\d+)", name)
        if not m or not self._shorthand:
            return None
        if name in self._craig_memo:  # at most 2 * 9! names; each parsed once
            return self._craig_memo[name]
        digits = [int(ch) for ch in m.group(2)]
        if len(set(digits)) != len(digits) or any(d not in self._shorthand for d in digits):
            return None
        angle = " + ".join(self._shorthand[d] for d in digits)
        func = "cos" if m.group(1) == "c" else "sin"
        formula = self._craig_memo[name] = parse_formula(f"{func}({angle})")
        return formula

    def _plain(self, name: str) -> str:
        """Greek letters spelled out, combining dots turned into _dot/_ddot suffixes."""
        decomposed = unicodedata.normalize("NFD", name)
        dots = decomposed.count(_DOT) + 2 * decomposed.count(_DDOT)
        letters = "".join(_GREEK.get(ch, ch) for ch in decomposed if ch not in (_DOT, _DDOT))
        letters = unicodedata.normalize("NFC", letters)
        if dots == 1:
            return f"{letters}_dot"
        if dots == 2:
            return f"{letters}_ddot"
        return letters

    def __call__(self, name: str, case_hits: set | None = None) -> str | Formula:
        found = self._known.get(name)
        if found is not None:
            return found
        found = self._exact(name)
        if found is not None:
            if len(self._known) >= _MEMO_NAMES:
                self._known.clear()
                self._meanings.clear()
            if len(name) <= _MEMO_NAME_CHARS:
                self._known[name] = found
                try:
                    self._meanings[name] = meaning(found, name)
                except TypeError:  # the parser asks, and reports it
                    pass
            return found
        plain = self._plain(name)
        candidates = self._lower.get(plain.lower(), [])
        if len(candidates) == 1:
            if case_hits is not None:
                case_hits.add((name, candidates[0]))
            return candidates[0]
        known = sorted(self.symbols)
        raise FormulaError(
            f"{name!r} is not a symbol of this problem{self._hint(name, plain, known)} "
            f"(symbols: {', '.join(known)})"
        )

    def _exact(self, name: str) -> str | Formula | None:
        """The meaning of ``name`` by every rule but the case correction; None if it has none."""
        found = self.lookup(name)
        if found is not None:
            return found
        plain = self._plain(name)
        if plain != name:
            found = self.lookup(plain)
            if found is not None:
                return found
        if plain in ("pi", "E"):
            return plain
        joined = re.sub(r"(?<=[A-Za-z])_(?=\d)", "", plain)  # theta_1 -> theta1, theta_1_dot -> theta1_dot
        if joined != plain and joined in self._joint_names:
            return self.table[joined]
        return None

    def _hint(self, name: str, plain: str, known: list[str]) -> str:
        """What to say after "'x' is not a symbol of this problem" (may be empty)."""
        if plain in self._fixed:
            value = self._fixed[plain]
            return (f"; in your version of the problem {plain} is the number {value} (it varies per student): "
                    f"write {value} where the formula has {plain}")
        if plain in self._ambiguous:
            rate, accel = self._ambiguous[plain]
            return f"; it is ambiguous (a dot or a double dot?): write {rate} for the rate or {accel} for the acceleration"
        for pattern, what, which in ((_OMEGA_RATE, "rate", 1), (_OMEGA_ACCEL, "acceleration", 2)):
            m = pattern.fullmatch(plain)
            index = m and int(next(g for g in m.groups() if g is not None))
            if index in self._rates:
                variable, canon = self._rates[index][0], self._rates[index][which]
                return f"; if you mean the {what} of {variable}, write {canon}"
        m = re.fullmatch(r"([cs])_?\{?(\d+)\}?", plain)
        if m and self._robot_joints:  # Craig's shorthand for an angle this problem does not have
            func, digits = ("cos", "sin")[m.group(1) == "s"], [int(ch) for ch in m.group(2)]
            joints = {j.index: j for j in self._robot_joints}
            missing = [d for d in digits if d not in joints]
            prismatic = [joints[d] for d in digits if d in joints and not joints[d].is_revolute]
            if missing:
                return f"; Craig's {m.group(1)}{m.group(2)} means {func}(...) of joint angles, and there is no joint {missing[0]}"
            if prismatic:
                j = prismatic[0]
                return (f"; Craig's {m.group(1)}{m.group(2)} means {func}(...) of joint angles, but joint {j.index} is "
                        f"prismatic (its variable {j.variable} is a length, not an angle)")
            if "_" in plain and len(set(digits)) == len(digits):
                angle = " + ".join(joints[d].variable for d in digits)
                return f"; for Craig's shorthand write {m.group(1)}{m.group(2)}, which means {func}({angle})"
        for func in _FUNCTIONS:
            rest = name[len(func):].lstrip("_")
            if name.startswith(func) and rest and _FUNCTIONS[func][0] == 1 and self._exact(rest):
                return f"; did you mean {func}({rest})?"
        pieces = self._split(name)
        if pieces:
            return f"; did you mean {'*'.join(pieces)}?"
        hint = difflib.get_close_matches(plain, known, n=1, cutoff=0.5)
        return f"; did you mean {hint[0]!r}?" if hint else ""

    def _split(self, name: str) -> list[str] | None:
        """The fewest known names (at least two) that written together, or joined by single
        '_', make up ``name``; None if there are none (or the name is too long to try)."""
        n = len(name)
        if n > _MAX_SPLIT:
            return None
        best: list[list[str] | None] = [[]] + [None] * n  # best[i]: the split of name[:i]
        for i in range(1, n + 1):
            for j in range(max(0, i - self._longest - 1), i):
                start = j + 1 if j and name[j] == "_" else j
                prev, piece = best[j], name[start:i]
                if prev is None or not piece or (best[i] is not None and len(prev) + 1 >= len(best[i])):
                    continue
                if piece != name and self._exact(piece) is not None:
                    best[i] = prev + [piece]
        return best[n] if best[n] is not None and len(best[n]) > 1 else None

    def parse(self, text: str, case_hits: set) -> Formula:
        """Parse one entry against this problem's names, remembering the outcome for identical text.

        Products may be written without '*' (``2 m2 l1``; the Formula's
        ``implicit`` is then True) and angles in degrees (``30deg``). A class
        writes the same entries again and again ("0", "m1 + m2"); the memo
        makes each distinct text cost one parse. The memo is shared by every
        student a worker grades, so it is bounded by the characters it holds
        (the oldest texts are forgotten first) and never holds a long text:
        what one student wrote cannot use up the memory of the next.
        """
        memo = self._memo.get(text)
        if memo is None:
            hits: set = set()
            try:
                memo = (parse_formula(text, resolve=lambda name: self(name, hits), limits=_LIMITS,
                                      degrees=True, implicit=True, meanings=self._meanings), frozenset(hits))
            except FormulaError as exc:
                memo = (exc, frozenset(hits))
            if len(text) <= _MEMO_TEXT:
                self._remember(text, memo)
        result, hits = memo
        case_hits.update(hits)
        if isinstance(result, FormulaError):
            raise FormulaError(result.message, column=result.column)
        return result

    def _remember(self, text: str, memo: tuple) -> None:
        self._memo[text] = memo
        self._memo_chars += len(text)
        while self._memo_chars > _MEMO_CHARS or len(self._memo) > _MEMO_SIZE:
            oldest = next(iter(self._memo))
            del self._memo[oldest]
            self._memo_chars -= len(oldest)

    @property
    def memo_chars(self) -> int:
        """How many characters of entry text the parse memo holds."""
        return self._memo_chars

    def forget(self) -> None:
        """Empty the parse memo (after a student whose grading ran out of time or memory)."""
        self._memo.clear()
        self._memo_chars = 0
        self._known.clear()
        self._meanings.clear()

    def lookup(self, name: str) -> str | Formula | None:
        """The exact meaning of ``name``, without case correction; None if unknown."""
        if name in self.table:
            return self.table[name]
        if name in ("pi", "E"):
            return None
        return self._craig(name)

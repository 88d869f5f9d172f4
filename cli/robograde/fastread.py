"""The fast path of :func:`robograde.safeexpr.parse_formula`: a plain formula read and compiled in one go.

Most entries a class writes are plain: ASCII, operators of the grammar, whitelisted calls, far
from every limit. :func:`read` reads those straight into everything a
:class:`~robograde.safeexpr.Formula` holds (its postfix program, its compiled numpy program,
its names, functions and operation count), the very values the general reader
(:func:`robograde.tokens.tokenize`, :func:`robograde.safeexpr._parse`, then
:func:`robograde.program._build`) makes of the same text. It gives up (None) at the first thing
that is not plain, and the general reader then reads the text and reports what is wrong, so
every message is the general reader's.

Three steps, each one pass:

1. One compiled regular expression (:data:`_FAST_RE`) splits the text into pieces (a token with
   the whitespace before it; a name with a '(' that follows it; a number with its ``deg``; an
   operator with the name or number after it). What a piece is, is remembered per piece text
   (:func:`_classify`, a bounded memo), so the common pieces of a class's entries (`` m2``,
   ``*l1``, `` + cos(``, ``^2``) cost one dictionary look-up.
2. An operator-precedence (shunting-yard) loop over the pieces builds the postfix program with
   names not yet resolved. A chain of ``+ -`` or of ``* /`` stays one open operator that each
   operator of the chain extends, and becomes one n-ary instruction, the one
   :func:`robograde.safeexpr._reduce` makes of it.
3. One loop over that program resolves the names (in reading order, each once, as the general
   reader asks the resolver), splices the formulas they stand for, and compiles the registers and
   numpy steps as :func:`robograde.program._build_fast` does. The size of the numbers sympy may
   build is bounded for the whole formula at once (see :func:`read`); when that bound is not
   surely within the limits the checked compilation decides.

Nothing here evaluates text: a piece is classified by string comparisons and dictionary
look-ups, numbers are read by :func:`robograde.tokens._number`, and the only functions put in
a program are the whitelisted numpy ones.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping

import numpy as np

from .errors import FormulaError
from .program import _CONSTANTS, _FUNCTIONS, _MAX_DIGITS, _build_fast, _fold, _Overflow
from .tokens import _MEMO_SIZE, _MEMO_TEXT, _NUMBERS, _name, _number, _remember

__all__ = ["read"]

#: One piece of a plain formula: the whitespace before a token and the token, where a number
#: takes the ``deg`` written right after it, a name the '(' that follows it (after any
#: whitespace), and an operator the name or number after it. Names, numbers and the operators of
#: the grammar are matched as by :data:`robograde.tokens._PIECES_RE` (on ASCII text a name is
#: ``[A-Za-z_][A-Za-z0-9_]*``), so a text the fast path reads splits into the same tokens; the
#: refused operators ('==', '<=' ...) split into characters that are refused too.
_OPERAND = (r"(?:[A-Za-z_][A-Za-z0-9_]*(?:\s*\()?"
            r"|[0-9]+\.?[0-9]*(?:[eE][+-]?[0-9]+)?(?:deg(?![A-Za-z0-9_]))?"
            r"|\.[0-9]+(?:[eE][+-]?[0-9]+)?(?:deg(?![A-Za-z0-9_]))?)")
_FAST_RE = re.compile(rf"\s*(?:(?:\*\*|\.[*/^]|[-+*/^])\s*)?{_OPERAND}|\s*(?:\*\*|//|\.[*/^]|\S)")
_OPERATOR_RE = re.compile(rf"(\*\*|\.[*/^]|[-+*/^])(?=\s*{_OPERAND})")
_LEAD_RE = re.compile(r"\s*")

# Kinds of pieces, in an order that lets ``kind <= _OPEN`` tell what may start an implicit product.
_NAME, _CALL, _OPEN, _NUM, _DEG, _CLOSE, _COMMA, _BAD, _OPERATOR = range(9)
# What a name followed by '(' is: a call, an operand multiplied by the parenthesis, or refused.
_IS_CALL, _IS_PRODUCT, _REFUSED = range(3)
#: Binary operators -> (instruction, inverse flag, precedence).
_OPERATORS = {"+": ("add", False, 1), "-": ("add", True, 1), "*": ("mul", False, 2),
              "/": ("mul", True, 2), "**": ("pow", False, 4), "^": ("pow", False, 4),
              ".*": ("mul", False, 2), "./": ("mul", True, 2), ".^": ("pow", False, 4)}

_NEG_PREC = 3


def _operand_name(name: str, builtin_names: frozenset) -> bool:
    """Tell whether the general reader takes ``name`` as a symbol without a question (it is no
    function, no built-in, not ``deg``, and :func:`robograde.tokens._name` accepts it)."""
    if name in _FUNCTIONS or name in builtin_names or name == "deg":
        return False
    try:
        _name(name, 1, [])
    except FormulaError:
        return False
    return True


def _classify(piece: str, digits: int, tables: tuple) -> tuple:
    """What a piece is: (kind, the token's column counted from the piece's start, the piece's
    length, details): for a name the name; for a call (name, columns from the name to its '(',
    the explicit reading, the implicit reading); for a number (the number, its float64, the
    bound ``program._build_fast`` gives its size); for an operator (instruction, inverse flag,
    precedence, and for the operand after it in the piece: its kind, its column counted from the
    operator's, its details; None, 0, None if there is none)."""
    lead = _LEAD_RE.match(piece).end()
    word = piece[lead:]
    start, size = lead + 1, len(piece)
    first = word[0]
    builtin_names, calls = tables
    if first.isalpha() or first == "_":
        if word[-1] != "(":
            return (_NAME if _operand_name(word, builtin_names) else _BAD, start, size, word)
        name = word[:-1].rstrip()
        spaced = len(name) + 1 < len(word)
        call = _IS_CALL if name in _FUNCTIONS else _REFUSED
        product = _IS_PRODUCT if _operand_name(name, builtin_names) else _REFUSED
        implicit = call if not spaced or name in calls else product
        return (_CALL, start, size, (name, len(word) - 1, call, implicit))
    if first.isdigit() or (first == "." and len(word) > 1 and word[1].isdigit()):
        is_deg = word.endswith("deg")
        text = word[:-3] if is_deg else word
        key = (text, is_deg, digits)
        number = _NUMBERS.get(key)
        if number is None:
            try:
                number = _remember(_NUMBERS, key, _number(text, is_deg, 1, _Digits(digits)))
            except FormulaError:
                return (_BAD, start, size, None)
        value = number.base * math.pi / 180 if number.degrees else number.base
        bound = len(str(number.mant)) + abs(number.exp) + 3.0  # as program._build_fast bounds it
        return (_DEG if is_deg else _NUM, start, size, (number, np.float64(value), bound))
    operator = _OPERATOR_RE.match(word)
    if operator:  # an operator and the operand after it
        symbol = operator.group(1)
        then, at, _, operand = _classify(word[len(symbol):], digits, tables)
        return (_OPERATOR, start, size, (*_OPERATORS[symbol], then, len(symbol) + at - 1, operand))
    if word in _OPERATORS:
        return (_OPERATOR, start, size, (*_OPERATORS[word], None, 0, None))
    kind = {"(": _OPEN, ")": _CLOSE, ",": _COMMA}.get(word, _BAD)
    return (kind, start, size, None)


class _Digits:
    """The one limit :func:`robograde.tokens._number` reads."""

    __slots__ = ("max_int_digits",)

    def __init__(self, digits: int) -> None:
        self.max_int_digits = digits


class _State:
    """What is remembered for one set of limits: pieces (by their text) and what resolved names
    stand for (by the resolver's answer)."""

    __slots__ = ("key", "meanings", "pieces")

    def __init__(self, key: tuple) -> None:
        self.key = key
        self.pieces: dict[str, tuple] = {}
        self.meanings: dict = {}


_STATES: dict[tuple, _State] = {}
#: (the limits last read with, their state), replaced as a whole (so that a reader in another
#: thread never pairs limits with another's state)
_last: list = [(None, None)]


def _state(limits) -> _State:
    last = _last[0]
    if limits is last[0]:
        return last[1]
    key = (limits.max_int_digits, limits.max_exponent, limits.max_depth)
    state = _STATES.get(key)
    if state is None:
        if len(_STATES) >= 8:
            _STATES.clear()
        state = _STATES[key] = _State(key)
    _last[0] = (limits, state)
    return state


def _remembered(memo: dict, key: object, value: object) -> object:
    if len(memo) >= _MEMO_SIZE:
        memo.clear()
    memo[key] = value
    return value


def _name_info(pairs: tuple, limits) -> tuple | None:
    """What a name's meaning (the (op, arg) instructions it stands for) puts in a program:
    (0, symbol), (1, constant, its value) or (2, a spliced formula, see :func:`_splice`);
    None when the fast path leaves it to the general reader."""
    if len(pairs) == 1:
        op, arg = pairs[0]
        if op == "name":
            return (0, arg)
        if op == "const":
            return (1, arg, np.float64(_CONSTANTS[arg][1]))
    return _splice(pairs, limits)


def _splice(pairs: tuple, limits) -> tuple | None:
    """A spliced formula compiled once: its instructions, and its registers as a plan.

    The plan lists, in the order :func:`robograde.program._build_fast` allocates them, the
    formula's registers: a symbol's name, or the value (a folded constant, or None for a
    step's result). Spliced where its name is read, a symbol that already has a register takes
    that one and every other register the next free one, which is the allocation
    ``_build_fast`` makes of the same instructions there; the steps are renumbered likewise.
    A formula ending in a chain (which the next operator may extend) is left to the general
    reader.
    """
    if pairs[-1][0] in ("add", "mul"):
        return None
    try:
        built = _build_fast(tuple((op, arg, None) for op, arg in pairs), limits)
    except _Overflow:
        return None
    if built is None:
        return None
    _, functions, op_count, (regs, slots, steps, result) = built
    symbol = {reg: name for name, reg in slots}
    plan = tuple((True, symbol[r]) if r in symbol else (False, regs[r]) for r in range(len(regs)))
    literals = sum(len(str(arg.mant)) + abs(arg.exp) + 3.0 for op, arg in pairs if op == "num")
    sums = sum(op == "add" for op, _ in pairs)
    nested = sum(op in ("pow", "call") for op, _ in pairs)
    powers = sum(op == "pow" for op, _ in pairs)
    return (2, pairs, plan, steps, result, op_count, functions, nested, literals, sums, powers)


def read(text: object, resolve: Callable | None, limits, implicit: bool, degrees: bool,
         known: Mapping[str, tuple] | None, meaning: Callable, tables: tuple) -> tuple | None:
    """Read a plain formula: (code, program, names, functions, op_count, implicit), exactly what
    the general reader and :func:`robograde.program._build` make of it; None for anything else.

    ``resolve``, ``known``, ``implicit`` and ``degrees`` are as for ``parse_formula``;
    ``meaning`` is :func:`robograde.safeexpr.meaning` and ``tables`` the names the parser reads
    as built-ins and as calls even with a space before '('. Names are resolved only once the
    whole text has been read, in reading order, so the resolver is asked exactly what the
    general reader asks it (a name it refuses is asked again by the general reader, which
    reports the refusal).

    The numbers sympy may build are bounded for the whole formula at once: with L the sum of
    the literals' bounds (as :func:`robograde.program._build_fast` bounds a literal), n the
    number of instructions, s the number of sums and m_j = max(1, |p_j|) for each constant
    exponent (max(1, max_exponent) for each power in a spliced formula, which the limits bound),
    every bound ``_build_fast`` follows is below (L + n) * 2**s * prod(m_j) (by
    induction over the formula: a sum of bounds b_i is at most 2 * sum(b_i) + k, a product, call
    or negation sum(b_i), a power m * b + 1 + e). When that is within ``program._MAX_DIGITS``,
    ``_build_fast`` compiles this same program; otherwise the postfix program is handed to
    ``_build``, which decides.
    """
    if type(text) is not str or not text.isascii():
        return None
    length = len(text)
    if length > limits.max_chars or length > limits.max_tokens:  # at most one token per character
        return None
    last = _last[0]
    state = last[1] if limits is last[0] else _state(limits)
    pieces = _FAST_RE.findall(text)
    if not pieces:
        return None
    memo = state.pieces
    memo_get = memo.get
    digits = state.key[0]
    max_depth = limits.max_depth
    out: list = []  # the postfix program, names unresolved
    # The operators read and not yet reduced: (precedence, instruction, inverse flag or
    # function, column, index in out of the last instruction of the left operand), where a chain
    # of '+ -' or of '* /' is one open entry [precedence, "add" or "mul", flags, column of its
    # last operator, index] that each operator of the chain extends. The left
    # operand of an operator is complete when the operator is read, and nothing but that
    # operator's reduction touches it.
    ops: list = []
    counts: list[int] = []  # the arguments read so far by each open call
    values: list = []  # the float64 of each literal, in reading order
    emit, push_op = out.append, ops.append
    literals = 0.0
    depth = 0
    want_operand = True
    used_implicit = False
    pos = 0  # where the current piece starts
    for piece in pieces:
        info = memo_get(piece)
        if info is None:
            info = _classify(piece, digits, tables)
            if len(piece) <= _MEMO_TEXT:
                _remembered(memo, piece, info)
        kind, start, size, what = info
        col = pos + start
        pos += size
        if kind == _OPERATOR or not want_operand:
            if kind == _OPERATOR:  # an operator, and the operand after it if the piece has one
                op, flag, prec, then, offset, operand = what
            elif kind <= _OPEN and implicit:  # a name, a call or '(' after an operand
                op, flag, prec, then, offset, operand = "mul", False, 2, kind, 0, what
                used_implicit = True
            elif kind == _CLOSE or kind == _COMMA:
                while ops and ops[-1][0]:  # a binary operator or a negation
                    _reduce(ops.pop(), out)
                if not ops:
                    return None
                if kind == _COMMA:
                    if ops[-1][1] != "call":
                        return None
                    counts[-1] += 1
                    want_operand = True
                else:
                    _, opener, name, at, _ = ops.pop()
                    depth -= 1
                    if opener == "call":
                        if counts.pop() != _FUNCTIONS[name][0]:
                            return None
                        emit(("call", name, at))
                continue
            else:
                return None
            if want_operand:  # a sign before an operand
                if op != "add":
                    return None
                if flag:
                    push_op((_NEG_PREC, "neg", None, col, None))
            else:
                want_operand = True
                while ops:  # reduce what binds at least as tightly (** is right-associative)
                    top = ops[-1]
                    above = top[0]
                    if above < prec or above == prec == 4:
                        push_op([prec, op, [flag], col, len(out) - 1] if prec < 4
                                else (4, "pow", None, col, None))
                        break
                    if above == prec:  # the open chain of this operator goes on
                        top[2].append(flag)
                        top[3] = col
                        break
                    del ops[-1]
                    _reduce(top, out)
                else:
                    push_op([prec, op, [flag], col, len(out) - 1] if prec < 4
                            else (4, "pow", None, col, None))
            if then is None:
                continue
            kind, what = then, operand
            col += offset
        if kind == _NAME:
            emit(("name", what, col))
            want_operand = False
        elif kind == _NUM or (kind == _DEG and degrees):
            number, value, bound = what
            emit(("num", number, col))
            values.append(value)
            literals += bound
            want_operand = False
        elif kind == _OPEN:
            push_op(_PARENTHESIS)
            depth += 1
            if depth > max_depth:
                return None
        elif kind == _CALL:
            name, offset, explicit_reading, implicit_reading = what
            reading = implicit_reading if implicit else explicit_reading
            if reading == _IS_CALL:
                push_op((0, "call", name, col, None))
                counts.append(1)
            elif reading == _IS_PRODUCT:  # name (...): the name times the parenthesis
                emit(("name", name, col))
                col += offset
                while ops and ops[-1][0] > 2:  # a negation or a power
                    top = ops.pop()
                    emit((top[1], None, top[3]))
                if ops and ops[-1][0] == 2:
                    ops[-1][2].append(False)
                    ops[-1][3] = col
                else:
                    push_op([2, "mul", [False], col, len(out) - 1])
                push_op(_PARENTHESIS)
                used_implicit = True
            else:
                return None
            depth += 1
            if depth > max_depth:
                return None
        else:
            return None
    if want_operand:
        return None
    for top in reversed(ops):
        if not top[0]:  # a '(' or a call never closed
            return None
        _reduce(top, out)
    return _compile(out, values, literals, resolve, limits, known, meaning, state, used_implicit)


_PARENTHESIS = (0, "(", None, None, None)


def _reduce(top, out: list) -> None:
    """Emit the instruction of the operator ``top`` (an entry of ``read``'s operator stack) whose
    operands are complete: a negation or a power, or a chain of '+ -' or '* /' (merged into its left
    operand when that is a chain of the same operator, see :func:`_merge`)."""
    kind = top[1]
    if kind == "neg" or kind == "pow":
        out.append((kind, None, top[3]))
    elif out[top[4]][0] == kind:
        _merge(top, out)
    else:
        out.append((kind, top[2], top[3]))


def _merge(entry: list, out: list) -> None:
    """Emit a chain whose left operand is a chain of the same operator, as one (``(a + b) + c``
    is one sum, as :func:`robograde.safeexpr._reduce` makes it)."""
    _, op, flags, col, at = entry
    left = out[at]
    del out[at]  # no pending operator refers to an instruction after ``left``
    left[1].extend(flags)
    out.append((op, left[1], col))


def _compile(out: list, values: list, literals: float, resolve: Callable | None, limits,
             known: Mapping | None, meaning: Callable, state: _State, used_implicit: bool
             ) -> tuple | None:
    """Resolve the names of a program read by :func:`read` and compile it (one pass)."""
    code: list = []
    regs: list = []
    slots: dict[str, int] = {}
    steps: list[tuple] = []
    stack: list[int] = []
    functions: set[str] = set()
    seen: dict[str, tuple] = {}  # name -> what it stands for in this formula
    plain: dict[str, int] = {}  # name that stands for itself -> its register
    told = known.get if known else None
    remembered = state.meanings
    add, push, step = code.append, stack.append, steps.append
    op_count = nested = sums = powers = 0
    growth = 1.0  # the product of max(1, |p|) over the constant exponents
    max_exponent = limits.max_exponent
    number = 0
    add_ufunc, subtract, multiply, divide = np.add, np.subtract, np.multiply, np.divide
    try:
        for ins in out:
            op, arg, col = ins
            if op == "name":
                reg = plain.get(arg)
                if reg is not None:  # a symbol that stands for itself, seen before
                    add(ins)
                    push(reg)
                    continue
                what = seen.get(arg)
                if what is None:
                    pairs = told(arg) if told is not None else None
                    if pairs is None:
                        try:
                            answer = resolve(arg) if resolve is not None else arg
                        except FormulaError:  # the general reader asks again and reports it
                            return None
                        if type(answer) is str:
                            what = remembered.get(answer)
                        if what is None:
                            what = _meaning_of(answer, arg, meaning, remembered, limits)
                    else:  # remembered by the instructions themselves (see _meaning_of)
                        what = remembered.get(id(pairs))
                        if what is not None and what[0] is pairs:
                            what = what[1]
                        else:
                            what = _meaning_of(pairs, None, meaning, remembered, limits)
                    if what is None:
                        return None
                    seen[arg] = what
                how = what[0]
                if how == 0:
                    symbol = what[1]
                    reg = slots.get(symbol)
                    if reg is None:
                        reg = slots[symbol] = len(regs)
                        regs.append(None)
                    if symbol == arg:
                        plain[arg] = reg
                        add(ins)
                    else:
                        add(("name", symbol, col))
                    push(reg)
                elif how == 1:
                    add(("const", what[1], col))
                    push(len(regs))
                    regs.append(what[2])
                else:
                    (_, pairs, plan, spliced_steps, result, count, called, deep, lits, adds,
                     pows) = what
                    for o, a in pairs:
                        add((o, a, col))
                    mapping = []
                    for is_symbol, item in plan:
                        if is_symbol:
                            reg = slots.get(item)
                            if reg is None:
                                reg = slots[item] = len(regs)
                                regs.append(None)
                            mapping.append(reg)
                        else:
                            mapping.append(len(regs))
                            regs.append(item)
                    for func, a, b, o in spliced_steps:
                        step((func, mapping[a], mapping[b] if b >= 0 else -1, mapping[o]))
                    push(mapping[result])
                    op_count += count
                    functions |= called
                    nested += deep
                    literals += lits
                    sums += adds
                    powers += pows
                continue
            if op == "num":
                add(ins)
                push(len(regs))
                regs.append(values[number])
                number += 1
                continue
            if op == "add" or op == "mul":
                flags = arg
                add((op, tuple(flags), col))
                count = len(flags) + 1
                op_count += count - 1
                if op == "add":
                    sums += 1
                plus, minus = (add_ufunc, subtract) if op == "add" else (multiply, divide)
                terms = stack[-count:]
                del stack[-count:]
                reg = terms[0]
                at = len(regs)
                folded = 0  # constants folded while the left operand and the next are known
                if regs[reg] is not None:
                    for term, inverse in zip(terms[1:], flags):
                        right = regs[term]
                        if right is None:
                            break
                        regs.append(_fold(minus if inverse else plus, regs[reg], right))
                        reg = at
                        at += 1
                        folded += 1
                if folded < count - 1:  # a step for each operand left (the result is unknown)
                    for term, inverse in zip(terms[folded + 1:], flags[folded:]):
                        step((minus if inverse else plus, reg, term, at))
                        reg = at
                        at += 1
                    regs += [None] * (count - 1 - folded)
                push(reg)
                continue
            add(ins)
            if op == "pow":
                op_count += 1
                nested += 1
                b, a = stack.pop(), stack.pop()
                power = regs[b]
                if power is not None:
                    size = abs(float(power))
                    if not size <= max_exponent:  # nan, infinite or too large
                        return None
                    if size > 1.0:
                        growth *= size
                    if regs[a] is not None:
                        regs.append(_fold(np.power, regs[a], regs[b]))
                        push(len(regs) - 1)
                        continue
                step((np.power, a, b, len(regs)))
            elif op == "neg":
                op_count += 1
                a = stack.pop()
                if regs[a] is not None:
                    regs.append(np.negative(regs[a]))
                    push(len(regs) - 1)
                    continue
                step((np.negative, a, -1, len(regs)))
            else:  # call
                functions.add(arg)
                nested += 1
                arity, _, func = _FUNCTIONS[arg]
                op_count += max(arity - 1, 1)
                if arity == 1:
                    a = stack.pop()
                    if regs[a] is not None:
                        regs.append(_fold(func, regs[a]))
                        push(len(regs) - 1)
                        continue
                    step((func, a, -1, len(regs)))
                else:
                    b, a = stack.pop(), stack.pop()
                    if regs[a] is not None and regs[b] is not None:
                        regs.append(_fold(func, regs[a], regs[b]))
                        push(len(regs) - 1)
                        continue
                    step((func, a, b, len(regs)))
            push(len(regs))
            regs.append(None)
    except _Overflow:  # a constant beyond float range: the checked compilation reports it
        return None
    code = tuple(code)
    if nested > limits.max_depth:
        return None
    if powers:  # at most max_exponent per spliced power (float ** may raise OverflowError)
        scale = max(1.0, max_exponent)
        growth = growth * scale ** powers if powers * math.log10(scale) < 8 else math.inf
    if sums > 20 or (literals + len(code)) * 2.0 ** sums * growth > _MAX_DIGITS:
        return code, None, None, None, None, used_implicit  # program._build decides
    program = (tuple(regs), tuple(slots.items()), tuple(steps), stack[0])
    return code, program, frozenset(slots), frozenset(functions), op_count, used_implicit


def _meaning_of(answer: object, name: str | None, meaning: Callable, remembered: dict,
                limits) -> tuple | None:
    """What a name stands for (see :func:`_name_info`), given the resolver's ``answer`` for
    ``name``, or (``name`` None) the instructions ``known`` holds for it; None if the fast path
    leaves it to the general reader (which then asks again and reports what is wrong).

    It is remembered: for a symbol name by its text, for a formula (or instructions) by the
    object itself, which the memo keeps.
    """
    if type(answer) is str:
        try:
            found = _name_info(meaning(answer, name), limits)
        except TypeError:
            return None
        if found is not None and len(answer) <= _MEMO_TEXT:
            _remembered(remembered, answer, found)
        return found
    entry = remembered.get(id(answer))
    if entry is not None and entry[0] is answer:
        return entry[1]
    if name is None:
        pairs = answer
    else:
        try:
            pairs = meaning(answer, name)
        except TypeError:
            return None
    found = _name_info(pairs, limits)
    if found is not None:
        _remembered(remembered, id(answer), (answer, found))
    return found

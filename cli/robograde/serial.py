"""A compact, safe serial form of robograde's own sympy expressions (reference cache, proof outcomes).

An expression is written as a list of nodes in which every distinct subexpression appears
once (a DAG in post-order): ``["S", name]`` a symbol of the problem, ``["I", "12"]`` an
integer, ``["Q", "1", "3"]`` a rational, ``["F", sign, mantissa, exponent, bits, precision]``
a float, ``["C", "pi"]`` a named constant, and ``[op, i, j, ...]`` an operation (``Add``,
``Mul``, ``Pow`` or a function of :data:`FUNCTIONS`) of the nodes ``i, j, ...`` written before
it. Reading builds each node once from its already built arguments, exactly as written (sympy's
``_from_args``, no re-evaluation), so the expression read back is the one written, node for
node, and a Puma's 360,000-node reference reads in a fraction of the time its derivation (or
parsing its printed text) takes.

Nothing is evaluated: only the tags above are understood, symbols must be the problem's own
(by name), and any other node is :class:`SerialError` (a cache miss). Expressions that hold
anything else are not written in this form (:func:`dump_exprs` raises; callers keep them
out of the cache).
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

import sympy as sp

from .exprs import as_expr

__all__ = ["FUNCTIONS", "SerialError", "dump_exprs", "load_exprs"]

#: The functions the serial form knows, by the name written.
FUNCTIONS: dict[str, type] = {
    f.__name__: f
    for f in (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc, sp.asin, sp.acos, sp.atan, sp.atan2,
              sp.sinh, sp.cosh, sp.tanh, sp.exp, sp.log, sp.Abs, sp.sign, sp.Heaviside)
}
_CONSTANTS: dict[str, sp.Expr] = {"pi": sp.pi, "E": sp.E, "I": sp.I, "oo": sp.oo, "-oo": -sp.oo, "zoo": sp.zoo, "nan": sp.nan}
_CONSTANT_NAMES = {v: k for k, v in _CONSTANTS.items()}
#: Digits an integer of the serial form may have (our references hold small ones).
MAX_INT_DIGITS = 400


class SerialError(ValueError):
    """A node the serial form does not hold (on writing), or a damaged or foreign list (on reading)."""


def dump_exprs(exprs: Iterable[sp.Basic], symbols: Mapping[str, sp.Symbol]) -> tuple[list, list[int]]:
    """(nodes, roots): the serial form of ``exprs``, sharing every repeated subexpression.

    ``symbols`` are the problem's symbols by name; an expression with another symbol (or one with
    the same name and other assumptions) raises :class:`SerialError`.
    """
    nodes: list[list] = []
    index: dict[sp.Basic, int] = {}

    def visit(root: sp.Basic) -> int:
        # iterative post-order: a 6-DOF reference nests deeper than Python's recursion allows
        stack = [(root, False)]
        while stack:
            e, ready = stack.pop()
            if e in index:
                continue
            if not ready and e.args and not e.is_Atom:
                stack.append((e, True))
                stack.extend((a, False) for a in reversed(e.args) if a not in index)
                continue
            index[e] = len(nodes)
            nodes.append(_node(e, index, symbols))
        return index[root]

    roots = [visit(as_expr(e)) for e in exprs]
    return nodes, roots


def _node(e: sp.Basic, index: Mapping[sp.Basic, int], symbols: Mapping[str, sp.Symbol]) -> list:
    if e.is_Symbol:
        if symbols.get(e.name) != e:
            raise SerialError(f"symbol {e.name!r} is not the problem's")
        return ["S", e.name]
    if e in _CONSTANT_NAMES:
        return ["C", _CONSTANT_NAMES[e]]
    if e.is_Integer:
        return ["I", str(int(e))]
    if e.is_Rational:
        return ["Q", str(e.p), str(e.q)]
    if e.is_Float:
        sign, man, exp, bc = e._mpf_
        return ["F", sign, str(man), str(exp), bc, e._prec]
    name = "Add" if e.is_Add else "Mul" if e.is_Mul else "Pow" if e.is_Pow else type(e).__name__
    if name not in ("Add", "Mul", "Pow") and FUNCTIONS.get(name) is not type(e):
        raise SerialError(f"no serial form for {type(e).__name__}")
    return [name, *(index[a] for a in e.args)]


def _int(text) -> int:
    if not isinstance(text, str) or len(text) > MAX_INT_DIGITS:
        raise SerialError("bad integer")
    return int(text)


def load_exprs(nodes: Sequence, roots: Sequence, symbols: Mapping[str, sp.Symbol]) -> list[sp.Basic]:
    """The expressions :func:`dump_exprs` wrote, rebuilt node by node (raises :class:`SerialError`)."""
    if not isinstance(nodes, list) or not isinstance(roots, list):
        raise SerialError("not a serial form")
    built: list[sp.Basic] = []
    add, mul = sp.Add._from_args, sp.Mul._from_args

    def args(node) -> list:
        n = len(built)
        for i in node[1:]:
            if type(i) is not int or not 0 <= i < n:  # only nodes written before this one
                raise SerialError("bad argument index")
        return [built[i] for i in node[1:]]

    try:
        for node in nodes:
            if type(node) is not list or not node:
                raise SerialError("bad node")
            tag = node[0]
            if tag == "Mul":
                e = mul(args(node))
            elif tag == "Add":
                e = add(args(node))
            elif tag == "S":
                e = symbols[node[1]]
            elif tag == "I":
                e = sp.Integer(_int(node[1]))
            elif tag == "Q":
                e = sp.Rational(_int(node[1]), _int(node[2]))
            elif tag == "Pow":
                b, x = args(node)
                e = sp.Pow(b, x, evaluate=False)
            elif tag == "C":
                e = _CONSTANTS[node[1]]
            elif tag == "F":
                sign, man, exp, bc, prec = node[1:]
                if not all(isinstance(v, int) for v in (sign, bc, prec)) or not 1 <= prec <= 10_000:
                    raise SerialError("bad float")
                e = sp.Float._new((sign, _int(man), _int(exp), bc), prec)
            else:
                e = FUNCTIONS[tag](*args(node), evaluate=False)
            built.append(e)
        return args([None, *roots])
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        if isinstance(exc, SerialError):
            raise
        raise SerialError(f"damaged serial form ({type(exc).__name__})") from None

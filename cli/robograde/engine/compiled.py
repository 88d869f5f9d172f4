"""One compiled kernel per robot: tau, M, V and G from the compact Newton-Euler program.

    tau = M(q) qdd + V(q, qd) + G(q)                   Kernel.tau (one call per batch)
    M(q), V(q, qd), G(q)                               Kernel.dynamics (one call per batch)

The kernel is built from exact straight-line programs of the engine's Newton-Euler recursion
(Craig eqs. 6.45-6.53, every vector component named once, as in
:func:`.newton_euler.dynamics_program`): one program for tau, one for M (row-major), V
and G. Before compiling:

- constants are folded exactly: the programs are sympy expressions, so products with 0,
  1 or -1, sums with 0, cos(-pi/2) and the like are gone before any float is made
  (the numpy recursion of :mod:`.numeric` computes cos(-pi/2) = 6.1e-17 instead);
- assignments that no output uses are dropped, and common subexpressions are shared
  (the program's own names, then symengine's CSE or, for numpy, one name per sin/cos).

Backends (``BACKENDS``), chosen on measurement (``make bench``, section ``kernel``):

- ``"llvm"``: symengine's ``Lambdify(..., backend="llvm", cse=True)``, native code
  through LLVM's JIT. The default when symengine has LLVM support.
- ``"numpy"``: one generated Python function over arrays (columns of samples), or over
  Python floats for one sample. The fallback when symengine is not installed.

Reproducibility. Neither backend uses fast-math: symengine creates its LLVM builder
with empty fast-math flags and emits separate multiplies and adds (no ``fmuladd``), and
LLVM's default floating-point fusion contracts only ``fmuladd``, so every operation is an
IEEE-754 double operation in an order fixed by the program and the symengine version
(the same values in processes with different hash seeds: tests/test_compiled_kernel.py).
sin and cos come from the C library, as ``math.cos`` does in the numpy recursion's
one-sample path; a C library may round them differently on another CPU, as numpy's
vectorised sin and cos may. The two backends agree to about 1e-15 relative, not to the
last bit. Verdicts do not hang on those bits: a numeric question's correct values are
computed at 30 digits elsewhere, the reference answers are evaluated from their exact
expressions, and where the comparison uses this kernel (the "expressed in another frame"
check of a Cartesian question) values are matched with tolerances far above rounding.

Cost. Building the programs and compiling them takes about 0.1 s (2 DOF) to 1 s (6 DOF)
per robot and process, so the kernel pays where a robot is evaluated at many points;
one evaluation (``solve --at``) is cheaper with the numpy recursion of :mod:`.numeric`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from ..errors import EngineError
from ..spec import Robot
from .chain import ZERO
from .newton_euler import Interner, Program, newton_euler_tau
from .numeric import MissingValues

__all__ = ["BACKENDS", "Kernel", "BoundKernel", "compile_kernel", "dynamics_kernel", "default_backend", "tau_program", "mvg_program"]

BACKENDS = ("llvm", "numpy")


def tau_program(robot: Robot) -> Program:
    """tau(q, qd, qdd) of ``robot`` (gravity included) as one compact Program with N outputs."""
    names = Interner()
    tau = newton_euler_tau(robot, robot.qd, robot.qdd, gravity=True, intern=names)
    return Program(tuple(names.assignments), tuple(tau))


def mvg_program(robot: Robot) -> Program:
    """M (row-major; column j is tau for qdd = e_j, qd = 0, no gravity), V (qdd = 0, no gravity)
    and G (qd = qdd = 0) of ``robot`` as one compact Program with N N + 2 N outputs."""
    n, names = robot.dof, Interner()
    zeros = [ZERO] * n
    columns = []
    for j in range(n):
        unit = [ZERO] * n
        unit[j] = sp.Integer(1)
        columns.append(newton_euler_tau(robot, zeros, unit, gravity=False, intern=names))
    V = newton_euler_tau(robot, robot.qd, zeros, gravity=False, intern=names)
    G = newton_euler_tau(robot, zeros, zeros, gravity=True, intern=names)
    M = [columns[c][r] for r in range(n) for c in range(n)]
    return Program(tuple(names.assignments), tuple(M) + tuple(V) + tuple(G))


def _live(program: Program) -> Program:
    """``program`` without the assignments that no output needs (the recursion names whole vectors)."""
    needed: set = set()
    for e in program.outputs:
        needed |= e.free_symbols
    kept = []
    for symbol, expr in reversed(program.assignments):
        if symbol in needed:
            kept.append((symbol, expr))
            needed |= expr.free_symbols
    return Program(tuple(reversed(kept)), program.outputs)


@lru_cache(maxsize=32)
def _program(robot: Robot, which: str) -> tuple[tuple[sp.Symbol, ...], Program]:
    """(inputs, live program) of ``robot``'s tau (``which="tau"``) or M, V, G (``"mvg"``), shared by the backends.

    Raises EngineError when the dynamics use a symbol that is neither a joint variable, a
    rate nor a parameter (a prescribed trajectory is substituted after, not here).
    """
    parameters = tuple(p.symbol for p in robot.parameters)
    q, qd, qdd = tuple(robot.q), tuple(robot.qd), tuple(robot.qdd)
    if which == "tau":
        args, program = q + qd + qdd + parameters, _live(tau_program(robot))
    else:
        args, program = q + qd + parameters, _live(mvg_program(robot))
    free = set().union(*(e.free_symbols for _, e in program.assignments), *(e.free_symbols for e in program.outputs))
    extra = free - set(args) - {symbol for symbol, _ in program.assignments}
    if extra:
        raise EngineError(f"the dynamics depend on {', '.join(sorted(s.name for s in extra))}, "
                          "which is neither a joint variable nor a parameter")
    return args, program


@lru_cache(maxsize=1)
def _symengine():
    """The symengine module if it is installed and has LLVM, else None."""
    try:
        import symengine
    except ImportError:
        return None
    return symengine if getattr(symengine, "have_llvm", False) else None


def default_backend() -> str:
    """``"llvm"`` when symengine with LLVM is installed, ``"numpy"`` otherwise."""
    return "llvm" if _symengine() is not None else "numpy"


# --------------------------------------------------------------------------- numpy backend


_FUNCTIONS = {"sin": (math.sin, np.sin), "cos": (math.cos, np.cos), "tan": (math.tan, np.tan),
              "exp": (math.exp, np.exp), "log": (math.log, np.log), "sqrt": (math.sqrt, np.sqrt),
              "Abs": (abs, np.abs), "atan2": (math.atan2, np.arctan2)}


class _Steps:
    """A program as numbered steps over registers, evaluated in order (no generated source, no exec).

    Registers 0 .. len(args) - 1 hold the inputs; each step writes the next register. Numbers
    become doubles once (``float`` of the exact rational, correctly rounded); integer powers
    become products; every call of sin, cos, ... is one step, made once. A step is
    ``(op, operands)``: ``("const", value)``, ``("add", regs)``, ``("mul", regs)`` (left to
    right), ``("inv", reg)`` (1 / x), ``("neg", reg)``, ``("pow", (base, exponent))``,
    ``("call", (name, regs))``.
    """

    def __init__(self, args: Sequence[sp.Symbol]):
        self.regs = {s: k for k, s in enumerate(args)}  # symbol -> register
        self.width = len(args)
        self.steps: list[tuple] = []
        self.calls: dict[sp.Expr, int] = {}

    def _emit(self, op: str, operands) -> int:
        self.steps.append((op, operands))
        return self.width + len(self.steps) - 1

    def __call__(self, e: sp.Expr) -> int:
        """The register that holds ``e`` (its steps appended)."""
        if e.is_Symbol:
            if e not in self.regs:
                raise EngineError(f"the compiled kernel has no value for {e}")
            return self.regs[e]
        if e.is_Number or e.is_NumberSymbol:
            value = float(e)
            if not math.isfinite(value):
                raise EngineError(f"the compiled kernel cannot use the constant {e}")
            return self._emit("const", value)
        if e.is_Add:
            return self._emit("add", tuple(self(t) for t in e.args))
        if e.is_Mul:
            coeff, factors = e.as_coeff_mul()
            body = self._emit("mul", tuple(self(f) for f in factors))
            if coeff == 1:
                return body
            if coeff == -1:
                return self._emit("neg", body)
            return self._emit("mul", (self(coeff), body))
        if e.is_Pow:
            base, exp = e.args
            if exp.is_Integer and 0 < exp <= 8:
                return self._emit("mul", (self(base),) * int(exp))
            if exp.is_Integer and -8 <= exp < 0:
                return self._emit("inv", self._emit("mul", (self(base),) * int(-exp)))
            if exp == sp.S.Half:
                return self._call("sqrt", (base,), e)
            return self._emit("pow", (self(base), self(exp)))
        name = type(e).__name__
        if name in _FUNCTIONS:
            return self._call(name, e.args, e)
        raise EngineError(f"the compiled kernel cannot evaluate {name}")

    def _call(self, fn: str, args: Sequence[sp.Expr], key: sp.Expr) -> int:
        if key not in self.calls:
            self.calls[key] = self._emit("call", (fn, tuple(self(a) for a in args)))
        return self.calls[key]

    def assign(self, symbol: sp.Symbol, e: sp.Expr) -> None:
        self.regs[symbol] = self(e)


def _run_steps(steps: Sequence[tuple], outputs: Sequence[int], inputs: Sequence, functions: Mapping[str, Callable]) -> list:
    """The outputs of ``steps`` (see :class:`_Steps`) from ``inputs``: floats with ``math``'s
    functions, arrays with numpy's."""
    regs = list(inputs)
    put = regs.append
    for op, x in steps:
        if op == "add" or op == "mul":
            value = regs[x[0]]
            if op == "add":
                for k in x[1:]:
                    value = value + regs[k]
            else:
                for k in x[1:]:
                    value = value * regs[k]
            put(value)
        elif op == "const":
            put(x)
        elif op == "call":
            put(functions[x[0]](*(regs[k] for k in x[1])))
        elif op == "neg":
            put(-regs[x])
        elif op == "inv":
            put(1.0 / regs[x])
        else:  # pow
            put(regs[x[0]] ** regs[x[1]])
    return [regs[k] for k in outputs]


def _numpy_function(args: Sequence[sp.Symbol], program: Program) -> Callable[[np.ndarray], np.ndarray]:
    """inputs (B, len(args)) -> outputs (B, n_outputs), by running the program's steps."""
    compiled = _Steps(args)
    for symbol, expr in program.assignments:
        compiled.assign(symbol, expr)
    outputs = tuple(compiled(e) for e in program.outputs)
    steps = tuple(compiled.steps)
    scalar = {name: fns[0] for name, fns in _FUNCTIONS.items()}
    array = {name: fns[1] for name, fns in _FUNCTIONS.items()}
    width = len(outputs)

    def one_row(row: np.ndarray) -> np.ndarray:
        try:
            return np.array([_run_steps(steps, outputs, row.tolist(), scalar)], dtype=float).reshape(1, width)
        except (ArithmeticError, ValueError):  # math's domain errors: numpy's inf and nan instead
            return many_rows(row[None])

    def many_rows(x: np.ndarray) -> np.ndarray:
        out = np.empty((x.shape[0], width))
        with np.errstate(all="ignore"):
            for k, column in enumerate(_run_steps(steps, outputs, list(np.ascontiguousarray(x.T)), array)):
                out[:, k] = column
        return out

    def evaluate(x: np.ndarray) -> np.ndarray:
        return one_row(x[0]) if x.shape[0] == 1 else many_rows(x)

    evaluate.one = one_row  # type: ignore[attr-defined]
    evaluate.steps = steps  # type: ignore[attr-defined]
    evaluate.inputs = len(args)  # type: ignore[attr-defined]
    return evaluate


# --------------------------------------------------------------------------- llvm backend


def _symengine_function(args: Sequence[sp.Symbol], program: Program, backend: str = "llvm") -> Callable[[np.ndarray], np.ndarray]:
    """inputs (B, len(args)) -> outputs (B, n_outputs), by symengine's Lambdify (LLVM, or its
    interpreted ``"lambda"`` backend, which ``make bench`` measures for comparison)."""
    se = _symengine()
    if se is None:
        raise EngineError("the llvm backend needs symengine with LLVM support (pip install symengine)")
    # symengine's converter for sympy objects (it refuses text, unlike sympify)
    from symengine.lib.symengine_wrapper import sympy2symengine

    values: dict = {}  # symengine knows symbols by name only: the program's names are %x0, %x1, ...
    for symbol, expr in program.assignments:
        values[se.Symbol(symbol.name)] = sympy2symengine(expr, True).xreplace(values)
    outputs = [sympy2symengine(e, True).xreplace(values) for e in program.outputs]
    fn = se.Lambdify([se.Symbol(s.name) for s in args], outputs, backend=backend, cse=True, real=True)
    width = len(outputs)

    def one(row: np.ndarray) -> np.ndarray:
        """One sample, a contiguous float row: straight into the compiled function."""
        out = np.empty((1, width))
        fn.unsafe_real(row, out[0])
        return out

    def evaluate(x: np.ndarray) -> np.ndarray:
        if x.shape[0] == 1:
            return one(np.ascontiguousarray(x[0]))
        return np.asarray(fn(np.ascontiguousarray(x)), dtype=float).reshape(x.shape[0], width)

    evaluate.one = one  # type: ignore[attr-defined]
    return evaluate


#: the backends by name; "lambda" (symengine's interpreter) only for measuring, never the default
_BUILDERS = {"llvm": _symengine_function, "numpy": _numpy_function,
             "lambda": lambda args, program: _symengine_function(args, program, "lambda")}


# --------------------------------------------------------------------------- the kernel


@dataclass(frozen=True, eq=False)
class Kernel:
    """The compiled tau and M, V, G of one robot, its parameters taken as inputs.

    Inputs, per sample: q, qd, qdd (tau) or q, qd (M, V, G), then the values of
    ``parameters`` (names, in this order). Built by :func:`compile_kernel`.
    """

    robot: Robot
    backend: str

    @cached_property
    def n(self) -> int:
        return self.robot.dof

    @cached_property
    def parameters(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.robot.parameters)

    @cached_property
    def tau_function(self) -> Callable[[np.ndarray], np.ndarray]:
        """(B, 3N + P) -> (B, N): tau; compiled on first use."""
        return _BUILDERS[self.backend](*_program(self.robot, "tau"))

    @cached_property
    def mvg_function(self) -> Callable[[np.ndarray], np.ndarray]:
        """(B, 2N + P) -> (B, N N + 2 N): M row-major, V, G; compiled on first use."""
        return _BUILDERS[self.backend](*_program(self.robot, "mvg"))

    def bind(self, values: Mapping[str, float] | None = None) -> "BoundKernel":
        """This kernel with its parameters held at ``values`` (by name); MissingValues names any left out."""
        values = values or {}
        missing = [p for p in self.parameters if p not in values]
        if missing:
            raise MissingValues(f"the dynamics need values for: {', '.join(sorted(missing))}")
        return BoundKernel(self, np.array([float(values[p]) for p in self.parameters], dtype=float))

    def dynamics_at(self, values: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M (K, N, N), V (K, N, 1), G (K, N, 1)) at K points given by name (q, qd and parameters)."""
        names = tuple(s.name for s in self.robot.q + self.robot.qd) + self.parameters
        k = max((np.size(values[name]) for name in names), default=1)
        x = np.empty((k, len(names)))
        for col, name in enumerate(names):
            x[:, col] = values[name]
        return _split(self.mvg_function(x), self.n, column=True)


def _split(out: np.ndarray, n: int, column: bool = False):
    B = out.shape[0]
    M = out[:, : n * n].reshape(B, n, n)
    V, G = out[:, n * n : n * n + n], out[:, n * n + n :]
    if column:
        V, G = V[..., None], G[..., None]
    return M, V, G


@dataclass(frozen=True, eq=False)
class BoundKernel:
    """A :class:`Kernel` with numbers for its parameters: the interface of :class:`.numeric.NumericRobot`."""

    kernel: Kernel
    parameter_values: np.ndarray

    @property
    def n(self) -> int:
        return self.kernel.n

    def _row(self, arrays: Sequence) -> np.ndarray | None:
        """One sample's inputs as one contiguous float row, when ``arrays`` are arrays of one shape,
        (N,) or (1, N) (the common case: no broadcasting); None otherwise (the general path)."""
        try:
            shape = arrays[0].shape
            if shape != (self.kernel.n,) and shape != (1, self.kernel.n):
                return None
            for a in arrays:
                if a.shape != shape:
                    return None
            if len(shape) == 1:
                return np.concatenate((*arrays, self.parameter_values), dtype=float)
            return np.concatenate((*arrays, self.parameter_values[None]), axis=1, dtype=float)[0]
        except (AttributeError, TypeError, ValueError):  # not arrays, or not real numbers
            return None

    def _inputs(self, arrays: Sequence) -> np.ndarray:
        """One row per sample: the arrays side by side (broadcast), then the parameter values."""
        n = self.kernel.n
        parts = [np.asarray(a, dtype=float) for a in arrays]
        rows = max(1 if p.ndim < 2 else p.shape[0] for p in parts)
        x = np.empty((rows, n * len(parts) + len(self.parameter_values)))
        for k, p in enumerate(parts):
            x[:, k * n : (k + 1) * n] = p
        x[:, n * len(parts) :] = self.parameter_values
        return x

    def tau(self, q, qd, qdd) -> np.ndarray:
        """Joint torques/forces for q, qd, qdd of shape (N,) (one sample) or (B, N); returns (B, N)."""
        row = self._row((q, qd, qdd))
        if row is not None:
            return self.kernel.tau_function.one(row)
        return self.kernel.tau_function(self._inputs((q, qd, qdd)))

    def dynamics(self, q, qd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M (B, N, N), V (B, N), G (B, N)) at q, qd of shape (N,) or (B, N), in one call."""
        row = self._row((q, qd))
        out = self.kernel.mvg_function.one(row) if row is not None else self.kernel.mvg_function(self._inputs((q, qd)))
        return _split(out, self.kernel.n)


def compile_kernel(robot: Robot, backend: str | None = None) -> Kernel:
    """The compiled kernel of ``robot`` (cached per robot and backend; the default backend if None).

    tau and M, V, G are each compiled when first evaluated; EngineError then for a robot whose
    dynamics use a symbol that is neither a joint variable, a rate nor a parameter.
    """
    backend = backend or default_backend()
    if backend in ("llvm", "lambda") and _symengine() is None:
        raise EngineError("the llvm backend needs symengine with LLVM support (pip install symengine)")
    if backend not in _BUILDERS:
        raise EngineError(f"unknown kernel backend {backend!r}; known: {', '.join(_BUILDERS)}")
    return _compile(robot, backend)


@lru_cache(maxsize=32)
def _compile(robot: Robot, backend: str) -> Kernel:
    return Kernel(robot, backend)


def dynamics_kernel(robot: Robot, values: Mapping[str, float] | None = None, backend: str | None = None) -> BoundKernel:
    """The compiled kernel of ``robot`` with its parameters at ``values`` (by name), like
    :func:`.numeric.compile_robot`: ``.tau(q, qd, qdd)`` and ``.dynamics(q, qd)``."""
    return compile_kernel(robot, backend).bind(values)


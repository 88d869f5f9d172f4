"""The LaTeX vocabulary of the answer reader (:mod:`robograde.texinput`): the commands it reads.

Tables only, no logic:

- the function commands and the whitelisted function each one is read as (``\\arcsin`` -> ``asin``,
  ``\\ln`` -> ``log``), and the words accepted as a function inside ``\\operatorname{...}`` or
  ``\\mathrm{...}`` (``atan2``, ``Abs``, ``sgn`` -> ``sign``, ...);
- the Greek letters, by the name the plain syntax reads (``\\vartheta`` is ``theta``, ``\\ell`` is
  ``l``, ``\\lambda`` is spelled ``λ``, since ``lambda`` is a Python keyword);
- the text commands (``\\mathrm``, ``\\text``, ``\\operatorname``, ...), the fractions, the bracket
  sizes (``\\big`` ... ``\\Biggr``), the operator commands (``\\cdot``, ``\\times``, ``\\div``), the
  commands that print nothing (``\\displaystyle``), the matrix environments and the brackets;
- for each command that is known but refused, the one hint its message gives (``\\log`` is
  ambiguous, ``\\int`` is not evaluated, ``\\def`` and ``\\input`` are never run, ...);
- :data:`_KNOWN`, every command named here, for spotting LaTeX whose backslash a double-quoted
  YAML string ate.
"""

from __future__ import annotations

#: LaTeX function commands -> the whitelisted function.
_FUNCS = {
    "sin": "sin", "cos": "cos", "tan": "tan", "sec": "sec", "csc": "csc", "cot": "cot",
    "arcsin": "asin", "arccos": "acos", "arctan": "atan", "sinh": "sinh", "cosh": "cosh",
    "tanh": "tanh", "exp": "exp", "ln": "log",
}
#: Words accepted inside \operatorname{...} / \mathrm{...} as a function.
_FUNC_WORDS = {
    **{f: f for f in ("sin", "cos", "tan", "sec", "csc", "cot", "asin", "acos", "atan", "sinh",
                      "cosh", "tanh", "exp", "sqrt", "Abs", "sign", "atan2")},
    "arcsin": "asin", "arccos": "acos", "arctan": "atan", "arctan2": "atan2", "ln": "log",
    "sgn": "sign", "abs": "Abs",
}
_GREEK = {
    **{g: g for g in ("alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota",
                      "kappa", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi",
                      "chi", "psi", "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi",
                      "Sigma", "Upsilon", "Phi", "Psi", "Omega")},
    "varepsilon": "epsilon", "vartheta": "theta", "varrho": "rho", "varsigma": "sigma",
    "varphi": "phi", "ell": "l",
    "lambda": "\u03bb",  # 'lambda' is a Python keyword; the resolver spells λ out itself
}
_TEXT_CMDS = frozenset({"mathrm", "text", "textrm", "mathit", "mathsf", "operatorname", "rm"})
_FRACS = frozenset({"frac", "tfrac", "dfrac", "cfrac"})
_SIZES = frozenset(f"{size}{side}" for size in ("big", "Big", "bigg", "Bigg") for side in ("", "l", "r", "m"))
_TIMES = {"cdot": "*", "times": "*", "ast": "*", "div": "/"}
_NOOPS = frozenset({"displaystyle", "textstyle", "scriptstyle"})
_MATRICES = frozenset({"matrix", "bmatrix", "pmatrix", "Bmatrix", "smallmatrix", "array"})
_OPENERS = {"(": ")", "[": "]", "\\{": "\\}"}
_CLOSERS = frozenset(_OPENERS.values())

_HINTS = {cmd: hint for cmds, hint in (
    (("log", "lg"), "it is ambiguous (base 10 or e); write \\ln for the natural logarithm"),
    (("int", "iint", "iiint", "oint", "sum", "prod", "lim", "partial", "nabla", "infty",
      "max", "min", "sup", "inf", "det"),
     "integrals, sums, limits and derivatives are not evaluated; write the result as an expression"),
    (("input", "include", "def", "edef", "gdef", "xdef", "let", "newcommand", "renewcommand",
      "providecommand", "DeclareMathOperator", "csname", "endcsname", "catcode", "write", "read",
      "openin", "openout", "immediate", "usepackage", "documentclass", "makeatletter", "expandafter",
      "futurelet", "special", "directlua", "write18", "jobname", "loop", "repeat", "if", "else", "fi"),
     "commands that define macros or read or write files are never run; an answer is a formula"),
    (("pm", "mp"), "\u00b1 stands for two answers; write + or -"),
    (("hat", "bar", "vec", "tilde", "mathbf", "boldsymbol", "bm", "overline", "underline", "widehat",
      "dddot", "prime"),
     "decorated symbols are not names of the problem; write the plain symbol (rates as \\dot\\theta_1)"),
    (("ldots", "cdots", "dots", "vdots", "ddots"), "'...' is not a value; write every term"),
    (("eq", "ne", "neq", "le", "leq", "ge", "geq", "approx", "equiv", "sim", "to", "rightarrow",
      "Rightarrow"), "write only the expression, without '=' or a comparison"),
    (("mid", "vert", "lvert", "rvert", "Vert", "lVert", "rVert"),
     "absolute values and norms: write \\operatorname{Abs}(x)"),
    (("circ", "degree"), "degrees follow a number, as in 30^\\circ"),
    (("begin", "end"), ("a matrix must be the whole answer, one string: \\begin{bmatrix} a & b \\\\ c & d "
                        "\\end{bmatrix}")),
) for cmd in cmds}
#: Every command the LaTeX reader knows (for spotting LaTeX mangled by YAML's double-quoted escapes).
_KNOWN = (frozenset(_FUNCS) | frozenset(_GREEK) | _TEXT_CMDS | _FRACS | _SIZES | frozenset(_TIMES)
          | _NOOPS | frozenset(_HINTS) | {"sqrt", "dot", "ddot", "left", "right", "quad", "qquad"})

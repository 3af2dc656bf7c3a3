"""Jinja2 templates and the SymPy → CasADi printer that feeds them.

One backend = printer + environment + templates (the SymForce layout): StrictUndefined,
trim_blocks, lstrip_blocks, and no user string ever reaches a template unchecked — every name
is validated as an identifier in :mod:`flexsym.derive.config`, and internal names are prefixed.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import jinja2
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

TEMPLATE_DIR = Path(__file__).resolve().parent


class CasadiPrinter(PythonCodePrinter):
    """Prints SymPy expressions as Python building CasADi SX (``ca.sin``, ``ca.exp``, ...)."""

    _casadi_functions = ("sin", "cos", "tan", "exp", "log", "sinh", "cosh", "tanh", "atan",
                         "asin", "acos", "atan2")

    def __init__(self):
        super().__init__({"fully_qualified_modules": True, "standard": "python3"})
        self.known_functions = {f: "ca." + f for f in self._casadi_functions}
        self.known_functions["Abs"] = "ca.fabs"

    def _print_sign(self, expr):
        return f"ca.sign({self._print(expr.args[0])})"

    def _print_Pi(self, expr):
        return "ca.pi"

    def _print_Float(self, expr):
        return repr(float(expr))  # shortest round-trip repr: deterministic, exact in double

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Pow(self, expr, rational=False):
        if expr.exp == sp.S.Half:
            return f"ca.sqrt({self._print(expr.base)})"
        if expr.exp == -sp.S.Half:
            return f"(1.0/ca.sqrt({self._print(expr.base)}))"
        return super()._print_Pow(expr, rational)


def _one_line(text) -> str:
    """``text`` on one line of printable characters (controls, incl. newlines, become spaces)."""
    return "".join(" " if (ord(c) < 32 or ord(c) == 127 or c in "\u2028\u2029\x85") else c
                   for c in str(text))


def c_comment(text) -> str:
    """Text safe inside a C ``/* ... */`` comment (and a ``//`` one): one line, no comment
    delimiters, no trailing backslash (line splice), no trigraphs."""
    out, before = _one_line(text), None
    while out != before:
        before = out
        out = out.replace("*/", "* /").replace("/*", "/ *").replace("??", "? ?")
    return out.rstrip("\\ ")


def c_str(text) -> str:
    """The body of a C string literal (ASCII; quotes, backslashes, controls and ``??`` escaped)."""
    out = []
    for ch in str(text):
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "?":
            out.append("\\?")
        elif 32 <= ord(ch) < 127:
            out.append(ch)
        else:
            out.extend(f"\\{b:03o}" for b in ch.encode("utf-8"))
    return "".join(out)


def py_str(text) -> str:
    """A complete Python string literal (ASCII, double quotes) holding ``text``."""
    return json.dumps(str(text), ensure_ascii=True)


def py_doc(text) -> str:
    """Text safe inside a triple-quoted Python docstring: one line, backslashes and quotes
    escaped."""
    return _one_line(text).replace("\\", "\\\\").replace('"', '\\"')


def make_text(text) -> str:
    """Text safe in a Makefile comment or recipe word: one line, ``$`` doubled, ``#``, ``;``,
    backquotes and backslashes escaped away."""
    out = _one_line(text).replace("$", "$$").replace("\\", "/")
    for ch in "#;`|&<>":
        out = out.replace(ch, " ")
    return out.rstrip()


def md(text) -> str:
    """Text safe as inline Markdown: one line, Markdown and HTML punctuation backslash-escaped."""
    return re.sub(r"([\\`*_{}\[\]()#+\-.!|<>~])", r"\\\1", _one_line(text))


FILTERS = {"c_comment": c_comment, "c_str": c_str, "py_str": py_str, "py_doc": py_doc,
           "make_text": make_text, "md": md}


def environment() -> jinja2.Environment:
    """The Jinja environment on templates/ (StrictUndefined, trimmed blocks, the text filters for
    configuration text)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True, autoescape=False)
    env.filters.update(FILTERS)   # for every text from a configuration that lands in code
    return env


def render(template: str, **context) -> str:
    """Render one template with a context."""
    return environment().get_template(template).render(**context)


def function_block(spec, prefix: str) -> dict:
    """A FunctionSpec as the template's data: common subexpressions and dense outputs.

    No user text reaches the code: the symbols of input k are renamed ``_a<k>_<i>`` (element
    i), common subexpressions are ``_c<n>``, inputs ``_in<k>`` — a namespace no parameter name
    (an identifier starting with a letter) can enter."""
    printer = CasadiPrinter()
    rename = {}
    inputs = []
    for k, (name, symbols) in enumerate(spec.inputs):
        var = f"_in{k}"
        unpack = []
        for i, s in enumerate(symbols):
            local = f"_a{k}_{i}"
            rename[s] = sp.Symbol(local)
            unpack.append((local, i))
        inputs.append({"name": name, "var": var, "size": len(symbols), "unpack": unpack})
    flat, shapes = [], []
    for name, mat in spec.outputs:
        mat = sp.Matrix(mat)
        shapes.append((name, mat.shape))
        flat.extend(e.xreplace(rename) for e in mat)
    replacements, reduced = sp.cse(flat, symbols=sp.numbered_symbols("_c"),
                                   optimizations=None, order="canonical")
    assignments = [(str(lhs), printer.doprint(rhs)) for lhs, rhs in replacements]
    ops = sum(sp.count_ops(rhs) for _, rhs in replacements) + sum(sp.count_ops(e) for e in reduced)
    outputs, k = [], 0
    for name, (rows, cols) in shapes:
        entries = []
        for i in range(rows):
            for j in range(cols):
                e = reduced[k + i * cols + j]
                if e != 0:
                    entries.append((i, j, printer.doprint(e)))
        k += rows * cols
        outputs.append({"name": name, "rows": rows, "cols": cols, "entries": entries})
    names = [n for n, _ in spec.inputs]
    # wrt a scalar: the derivative in the shape of the output; else the Jacobian of vec(output)
    jac = [{"name": n, "of": of, "wrt": f"_in{names.index(wrt)}",
            "scalar": len(spec.inputs[names.index(wrt)][1]) == 1}
           for n, of, wrt in spec.jacobians]
    return {"name": spec.name, "full_name": f"{prefix}_{spec.name}", "doc": spec.doc,
            "inputs": inputs, "assignments": assignments, "outputs": outputs,
            "jacobians": jac, "ops": int(ops)}

"""C99 statements for one generated function, in ``zk_real`` (float or double at compile time).

The statements come from the same compact form the CasADi code is generated from
(:func:`.compact.compact_function`): shared subexpressions as ``const zk_real zk_N = ...;``,
then one assignment per output element. Math goes through the ``ZK_SIN``... macros and every
constant through ``ZK_C(...)``, so a float build calls sinf/cosf/sqrtf and promotes nothing
to double (the macros are in util.jinja's ``real_prelude``).
"""
from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter

from .compact import compact_function

_MATH = {"sin": "ZK_SIN", "cos": "ZK_COS", "tan": "ZK_TAN", "asin": "ZK_ASIN", "acos": "ZK_ACOS",
         "atan": "ZK_ATAN", "exp": "ZK_EXP", "log": "ZK_LOG", "Abs": "ZK_FABS", "sinh": "ZK_SINH",
         "cosh": "ZK_COSH", "tanh": "ZK_TANH"}


class EmitError(ValueError):
    """A function that cannot be written as typed C (named in the message)."""


class _Printer(C99CodePrinter):
    """C99 with every constant and math call in zk_real; names from ``names``."""

    def __init__(self, names, calls=None):
        super().__init__({"strict": True, "math_macros": {}})  # no M_PI_2...: not C99
        self._names = names
        self._calls = calls or {}  # {sin/cos call: the C name of its value}

    def _print_Symbol(self, expr):
        return self._names.get(expr, expr.name)

    _print_Dummy = _print_Symbol

    def _print_Integer(self, expr):
        return f"ZK_C({float(expr)!r})"

    _print_Rational = _print_Float = _print_Integer
    _print_NegativeOne = _print_One = _print_Zero = _print_Half = _print_Integer

    def _print_NumberSymbol(self, expr):  # pi, E, ...: a literal (C99 has no M_PI), not a declared double
        return f"ZK_C({float(expr)!r})"

    def _print_Pow(self, expr):
        base, exp = expr.args
        b = self.parenthesize(base, 100)  # always in parentheses: the product below is flat
        if exp == sp.Rational(1, 2):
            return f"ZK_SQRT({self._print(base)})"
        if exp.is_Integer and exp > 0:
            return "(" + "*".join([b] * int(exp)) + ")"
        if exp.is_Integer and exp < 0:  # the divisor in parentheses: it may be a sum
            return f"(ZK_C(1.0)/({self._print(base ** -exp)}))"
        raise EmitError(f"no typed C for the power {expr}")

    def _print_Function(self, expr):
        if expr in self._calls:
            return self._calls[expr]
        name = type(expr).__name__
        if name not in _MATH:
            raise EmitError(f"no typed C for the function {name} in {expr}")
        return f"{_MATH[name]}({', '.join(self._print(a) for a in expr.args)})"

    def _print_Min(self, expr):
        return self._fold("ZK_FMIN", expr.args)

    def _print_Max(self, expr):
        return self._fold("ZK_FMAX", expr.args)

    def _fold(self, fn, args):
        out = self._print(args[0])
        for a in args[1:]:
            out = f"{fn}({out}, {self._print(a)})"
        return out


# C99CodePrinter prints these functions itself, in double (sin, atan2, floor, tgamma ...): each goes
# through _print_Function instead, as ZK_ macro or, with none (not in _MATH), refused by name.
# Piecewise stays C99's: a conditional whose operands are printed here, in zk_real.
for _name in [n.removeprefix("_print_") for n in dir(C99CodePrinter) if n.startswith("_print_")]:
    _function = getattr(sp, _name, None)
    if isinstance(_function, type) and issubclass(_function, sp.Function) and _name != "Piecewise":  # _MATH's too
        setattr(_Printer, f"_print_{_name}", _Printer._print_Function)


TRIG_ARRAY = "zk_t"  # the values of a function's sin/cos calls, in model.c.jinja
STATE_TRIG = "sc"  # the sin/cos of a state's angles (NAME_state_trig), in model.c.jinja
RESERVED = {TRIG_ARRAY, STATE_TRIG, "zk_k0", "zk_end", "k", "n", "arg", "res", "stride", "sum"}  # the batch loop's own names


def function_body(spec, form=None, angles=None):
    """{"trig": [C expressions], "trig_at": [C expressions], "locals": [C statements],
    "assignments": [C statements]} computing ``spec``'s outputs from its inputs, ports addressed
    by name (``q[0]``, ``delta[0]``); from ``form`` (replacements, outputs) if given, else from
    :func:`.compact.compact_function`. Every sin/cos call is one of ``trig``, written in the
    inputs alone, and read by the locals and assignments as ``zk_t[j]``: the batch loop makes
    the calls for a block of points in one pass and the arithmetic in another. ``trig_at`` is
    ``trig`` with every sin/cos of an angle read from the state's table instead: ``sc[j]``, for
    ``angles`` {symbol: (j of its sin, j of its cos)}; the other calls as in ``trig``."""
    names = [p.name for p in spec.inputs + spec.outputs]
    if len(set(names)) != len(names) or RESERVED & set(names):
        raise EmitError(f"{spec.name}: port names {names} must differ, and differ from {sorted(RESERVED)}, "
                        "to be C parameters")
    symbols = {s: f"{port.name}[{i}]" for port in spec.inputs for i, s in enumerate(port.symbols)}
    replacements, exprs = form or compact_function([e for port in spec.outputs for e in port.symbols])
    calls, index = _trig_calls(replacements, exprs)
    trig = [_Printer(symbols).doprint(c) for c in calls]
    trig_at = [_state_trig(c, angles) or t for c, t in zip(calls, trig)]
    # the calls are named where they are printed, not substituted: the expressions, and so the
    # order of their operations and their rounding, stay what they were
    printer = _Printer(symbols, {call: f"{TRIG_ARRAY}[{j}]" for call, j in index.items()})
    local = [f"const zk_real {s.name} = {printer.doprint(e)};" for s, e in _read(replacements, exprs, index)]
    targets = [f"{port.name}[{i}]" for port in spec.outputs for i in range(port.size)]
    return {"trig": trig, "trig_at": trig_at, "locals": local,
            "assignments": [f"{t} = {printer.doprint(e)};" for t, e in zip(targets, exprs)]}


_TRIG = (sp.sin, sp.cos)


def _read(replacements, exprs, calls):
    """The replacements an output reads, itself or through another, once each of ``calls`` is
    read from ``zk_t``. A subexpression that only a sin/cos argument used (a relative angle's
    ``phi + kappa``) is computed inside that call's argument instead: declared, it would be an
    unused variable, an error under -Wall -Wextra -Werror."""
    def reads(expr):
        return expr.xreplace({c: sp.Dummy() for c in expr.atoms(*_TRIG) if c in calls}).free_symbols

    needed = set().union(*map(reads, exprs))
    kept = []
    for symbol, expr in reversed(replacements):
        if symbol in needed:
            needed |= reads(expr)
            kept.append((symbol, expr))
    return kept[::-1]


def _state_trig(call, angles):
    """``sc[j]`` if ``call`` is the sin or cos of one of ``angles``, else None."""
    at = (angles or {}).get(call.args[0])
    return None if at is None else f"{STATE_TRIG}[{at[call.func is sp.cos]}]"


def _trig_calls(replacements, exprs):
    """(calls, index): the distinct sin/cos calls of a form in order of first use, their
    arguments written in the inputs alone (the replacements substituted back), and for every
    call as it occurs in the form, its position in ``calls``."""
    definition, whole, calls, index = dict(replacements), {}, [], {}

    def in_inputs(expr):  # only arguments of sin/cos are expanded: small, unlike a whole form
        if expr not in whole:
            whole[expr] = expr.xreplace({s: in_inputs(definition[s]) for s in expr.free_symbols if s in definition})
        return whole[expr]

    for expr in [e for _, e in replacements] + list(exprs):
        for call in sorted(expr.atoms(*_TRIG), key=sp.default_sort_key):
            if call not in index:
                full = call.func(in_inputs(call.args[0]))
                if full not in calls:
                    calls.append(full)
                index[call] = calls.index(full)
    return calls, index

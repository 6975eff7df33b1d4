"""d expr / d symbol, the same expression ``sympy.diff`` gives, faster on long expressions.

``sympy.diff`` builds a ``Derivative`` for every subexpression; each asks SymPy's assumptions
whether its result is zero and walks the result for leftover derivatives. On the bipeds' long
expressions that is most of the time of a derivative. :func:`derivative` applies the same rules
as SymPy's ``_eval_derivative`` methods for the classes the derivation meets (sums, products,
powers, sin, cos; the Leibniz rule as ``Mul`` applies it), with shared subexpressions
differentiated once, so the result is the very expression ``sympy.diff`` returns; anything else
goes to ``sympy.diff`` itself.

>>> import sympy as sp
>>> x, y = sp.symbols("x y", real=True)
>>> e = sp.sin(x * y) ** 2 / (1 + x) + sp.cos(x) * y
>>> derivative(e, x) == sp.diff(e, x)
True
"""
import sympy as sp


def derivative(expr, symbol):
    """``sympy.diff(expr, symbol)`` for a Symbol ``symbol``."""
    memo = {}

    def d(e):
        out = memo.get(e)
        if out is not None:
            return out
        if symbol not in e.free_symbols:
            out = sp.S.Zero
        elif e == symbol:
            out = sp.S.One
        elif e.is_Add:
            out = sp.Add(*[d(a) for a in e.args])
        elif e.is_Mul:  # Mul._eval_derivative_n_times at n = 1: one term per factor differentiated
            args = e.args
            out = sp.Add(*[sp.Mul(*[d(a) if j == i else a for j, a in enumerate(args)]) for i in range(len(args))])
        elif e.is_Pow and symbol not in e.exp.free_symbols:  # Pow._eval_derivative with d exp = 0
            out = e * (d(e.base) * e.exp / e.base)
        elif isinstance(e, (sp.sin, sp.cos)):  # Function._eval_derivative: fdiff(1) * d arg
            da = d(e.args[0])
            out = sp.S.Zero if da.is_zero else (sp.cos(e.args[0]) if isinstance(e, sp.sin) else -sp.sin(e.args[0])) * da
        else:
            out = sp.diff(e, symbol)
        memo[e] = out
        return out

    return d(sp.sympify(expr))

"""Fit parameters without lmfit: :class:`Parameters` and :class:`Parameter`.

``import lmfit`` costs 1.5-2.5 s (it imports scipy.stats, whose docstring
processing is slow, pandas and matplotlib), more than the rest of ``ematk
update``'s imports together (issue 14 item 8).  The identification path
(:class:`~ematk.update.isolator.IsolatorBuilder`, :func:`ematk.update.update`)
needs only a named set of bounded values, so this module provides that set
with the part of :class:`lmfit.Parameters`' interface ematk uses:
``add``, ``[name]``, ``items()``, ``copy()``, ``valuesdict()``,
``update_constraints()``, ``dumps()``, and per parameter ``value`` (clipped
to ``[min, max]`` as lmfit does), ``min``, ``max``, ``vary``, ``expr``,
``stderr``, ``correl``, ``init_value`` and ``set()``.  :func:`ematk.update.update`
accepts either kind (duck typing); :meth:`Parameters.to_lmfit` converts.

Constraint expressions (``expr``) are arithmetic over other parameters'
names (numbers, ``+ - * / **``, unary minus, ``sqrt exp log sin cos tan
abs``), evaluated by a small :mod:`ast` walker (never ``eval``).
"""

from __future__ import annotations

import ast
import copy
import math
from collections.abc import Iterable, Mapping
from typing import Any

from ..errors import UpdateError

__all__ = ["Parameter", "Parameters", "is_lmfit_parameters"]

_FUNCS = {"sqrt": math.sqrt, "exp": math.exp, "log": math.log, "sin": math.sin, "cos": math.cos,
          "tan": math.tan, "abs": abs}
_BINOPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
           ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a**b}


def _compile_expr(expr: str, name: str) -> ast.AST:
    try:
        tree = ast.parse(expr, mode="eval")
    except SyntaxError as exc:
        raise UpdateError(f"parameter {name!r}: expression {expr!r} is not valid: {exc.msg}") from exc
    for node in ast.walk(tree):
        ok = isinstance(node, (ast.Expression, ast.BinOp, ast.UnaryOp, ast.USub, ast.UAdd, ast.Name, ast.Load,
                               ast.Constant, ast.Call, *_BINOPS))
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id in _FUNCS
                                               and not node.keywords):
            ok = False
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
            ok = False
        if not ok:
            raise UpdateError(f"parameter {name!r}: expression {expr!r} uses {type(node).__name__}; allowed are "
                              "numbers, parameter names, + - * / **, and " + ", ".join(sorted(_FUNCS)))
    return tree


def _eval(node: ast.AST, values: Mapping[str, float], name: str) -> float:
    if isinstance(node, ast.Expression):
        return _eval(node.body, values, name)
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        if node.id not in values:
            raise UpdateError(f"parameter {name!r}: expression names unknown parameter {node.id!r}")
        return float(values[node.id])
    if isinstance(node, ast.UnaryOp):
        v = _eval(node.operand, values, name)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp):
        return float(_BINOPS[type(node.op)](_eval(node.left, values, name), _eval(node.right, values, name)))
    if isinstance(node, ast.Call):
        return float(_FUNCS[node.func.id](*[_eval(a, values, name) for a in node.args]))
    raise UpdateError(f"parameter {name!r}: cannot evaluate {type(node).__name__}")  # pragma: no cover


class Parameter:
    """One fit parameter: value clipped to ``[min, max]``, ``vary``, optional constraint ``expr``.

    Parameters
    ----------
    name : str
    value : float, optional
        Initial value (clipped into the bounds; default ``-inf`` clipped, as lmfit).
    vary : bool
        Varied by the fit (False when ``expr`` is given).
    min, max : float
        Bounds (swapped when ``min > max``).
    expr : str, optional
        Constraint expression over other parameters (see the module notes).
    """

    __slots__ = ("name", "min", "max", "_vary", "_expr", "_ast", "_val", "stderr", "correl", "init_value",
                 "brute_step", "user_data")

    def __init__(self, name: str, value: float | None = None, vary: bool = True, min: float = -math.inf,
                 max: float = math.inf, expr: str | None = None, brute_step: float | None = None,
                 user_data: Any = None) -> None:
        self.name = str(name)
        lo = -math.inf if min is None else float(min)
        hi = math.inf if max is None else float(max)
        if lo > hi:
            lo, hi = hi, lo
        if math.isclose(lo, hi, abs_tol=1e-13, rel_tol=1e-13):
            raise UpdateError(f"parameter {self.name!r} has min == max ({lo!r})")
        self.min, self.max = lo, hi
        self._val = -math.inf if value is None else float(value)
        self._clip()
        self._vary = bool(vary)
        self._expr: str | None = None
        self._ast = None
        self.stderr: float | None = None
        self.correl: dict[str, float] | None = None
        self.init_value: float | None = self._val
        self.brute_step = brute_step
        self.user_data = user_data
        if expr:
            self.expr = expr

    def _clip(self) -> None:
        if self._val > self.max:
            self._val = self.max
        elif self._val < self.min:
            self._val = self.min

    @property
    def value(self) -> float:
        """The value [parameter's unit], within ``[min, max]``."""
        self._clip()
        return self._val

    @value.setter
    def value(self, val: float) -> None:
        self._val = float(val)
        self._clip()

    @property
    def vary(self) -> bool:
        """Whether the fit varies the parameter (setting True drops ``expr``)."""
        return self._vary

    @vary.setter
    def vary(self, val: bool) -> None:
        self._vary = bool(val)
        if val:
            self._expr, self._ast = None, None

    @property
    def expr(self) -> str | None:
        """Constraint expression (None: none)."""
        return self._expr

    @expr.setter
    def expr(self, val: str | None) -> None:
        if val is None or str(val).strip() == "":
            self._expr, self._ast = None, None
            return
        self._ast = _compile_expr(str(val), self.name)
        self._expr = str(val)
        self._vary = False

    def set(self, value: float | None = None, vary: bool | None = None, min: float | None = None,
            max: float | None = None, expr: str | None = None, brute_step: float | None = None,
            is_init_value: bool = True) -> None:
        """Change attributes (as :meth:`lmfit.Parameter.set`; ``expr=""`` removes a constraint)."""
        if min is not None:
            self.min = float(min)
        if max is not None:
            self.max = float(max)
        if self.min > self.max:
            self.min, self.max = self.max, self.min
        if vary is not None:
            self.vary = vary
        if expr is not None:
            self.expr = expr
        if value is not None:
            self.value = value
            if is_init_value:
                self.init_value = self.value
        if brute_step is not None:
            self.brute_step = brute_step
        self._clip()

    def __repr__(self) -> str:
        extra = " (fixed)" if not self._vary and self._expr is None else (
            f" +/- {self.stderr:.3g}" if self.stderr is not None else "")
        bounds = f"bounds=[{self.min}:{self.max}]"
        e = f", expr='{self._expr}'" if self._expr else ""
        return f"<Parameter '{self.name}', value={self.value!r}{extra}, {bounds}{e}>"


class Parameters(dict):
    """Ordered ``{name: Parameter}`` (the subset of :class:`lmfit.Parameters` ematk uses)."""

    def add(self, name: str, value: float | None = None, vary: bool = True, min: float = -math.inf,
            max: float = math.inf, expr: str | None = None, brute_step: float | None = None,
            user_data: Any = None) -> None:
        """Add (or replace) a parameter (arguments as :class:`Parameter`)."""
        if isinstance(name, Parameter):
            self[name.name] = name
            return
        self[str(name)] = Parameter(name, value=value, vary=True if vary is None else vary, min=min, max=max,
                                    expr=expr, brute_step=brute_step, user_data=user_data)
        if expr:
            try:  # the value of the expression now, when the names it uses are already there (as lmfit)
                self.update_constraints()
            except UpdateError:
                pass

    def add_many(self, *pars: Parameter | Iterable[Any]) -> None:
        """Add several parameters (``Parameter`` objects or ``(name, value, vary, min, max, expr)`` tuples)."""
        for p in pars:
            if isinstance(p, Parameter):
                self[p.name] = p
            else:
                self.add(*p)

    def copy(self) -> "Parameters":
        """An independent deep copy."""
        return copy.deepcopy(self)

    def __deepcopy__(self, memo: dict) -> "Parameters":
        out = Parameters()
        for n, p in self.items():
            q = Parameter.__new__(Parameter)
            for s in Parameter.__slots__:
                setattr(q, s, copy.copy(getattr(p, s)))
            dict.__setitem__(out, n, q)
        return out

    def __reduce__(self):
        return (_rebuild, ([(n, {s: getattr(p, s) for s in Parameter.__slots__ if s != "_ast"})
                            for n, p in self.items()],))

    def valuesdict(self) -> dict[str, float]:
        """``{name: value}`` of every parameter (constraint expressions evaluated first)."""
        self.update_constraints()
        return {n: p.value for n, p in self.items()}

    def update_constraints(self) -> None:
        """Re-evaluate the constraint expressions (in dependency order)."""
        pending = [p for p in self.values() if p._ast is not None]
        for _ in range(len(pending) + 1):
            if not pending:
                return
            vals = {n: p._val for n, p in self.items()}
            later = []
            for p in pending:
                names = {n.id for n in ast.walk(p._ast) if isinstance(n, ast.Name)} - set(_FUNCS)
                if names & {q.name for q in pending if q is not p}:
                    later.append(p)
                    continue
                p.value = _eval(p._ast, vals, p.name)
                vals[p.name] = p._val
            if len(later) == len(pending):
                raise UpdateError("circular parameter expressions: " + ", ".join(p.name for p in later))
            pending = later

    def to_lmfit(self):
        """The same set as an :class:`lmfit.Parameters` (imports lmfit)."""
        import lmfit

        out = lmfit.Parameters()
        for n, p in self.items():
            out.add(n, value=p.value, vary=p.vary and p.expr is None, min=p.min, max=p.max, expr=p.expr,
                    brute_step=p.brute_step)
            out[n].stderr = p.stderr
            out[n].correl = None if p.correl is None else dict(p.correl)
            out[n].init_value = p.init_value
        return out

    def dumps(self, **kws: Any) -> str:
        """JSON of :meth:`lmfit.Parameters.dumps` (for the HDF5 store; imports lmfit)."""
        return self.to_lmfit().dumps(**kws)

    def pretty_repr(self) -> str:
        """One line per parameter."""
        return "\n".join(repr(p) for p in self.values())


def _rebuild(items):
    out = Parameters()
    for n, state in items:
        p = Parameter.__new__(Parameter)
        for s, v in state.items():
            setattr(p, s, v)
        p._ast = None if p._expr is None else _compile_expr(p._expr, p.name)
        dict.__setitem__(out, n, p)
    return out


def is_lmfit_parameters(params: Any) -> bool:
    """Whether ``params`` is an :class:`lmfit.Parameters` (without importing lmfit)."""
    return type(params).__module__.startswith("lmfit")

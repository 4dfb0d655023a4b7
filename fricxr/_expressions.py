"""Stored constraint expressions (``tau0 = '2*b + 1'``) checked and evaluated without ``eval``.

An expression read from an archive is parsed by :mod:`ast` and accepted only when
every node is plain arithmetic (``+ - * / // % **``, unary signs), a number, a
parameter name, one of :data:`CONSTANTS` or a call of one of :data:`FUNCTIONS`;
it is at most :data:`MAX_LENGTH` characters long and nested at most
:data:`MAX_DEPTH` levels.  :func:`evaluate` walks the tree itself in floating
point, so that ``9**9**9**9`` overflows at once instead of building a huge
integer, and refuses exponents beyond :data:`MAX_EXPONENT` (lmfit's evaluator
refuses them later otherwise), division by zero, domain errors and results that
are not finite.  :func:`order` puts constraints after the parameters they use and
refuses a constraint that uses itself, directly or through others.
"""

from __future__ import annotations

import ast
import math
import operator

MAX_LENGTH = 500
MAX_DEPTH = 32
MAX_EXPONENT = 1000

#: functions allowed in an expression and their floating-point implementations
FUNCTIONS = {
    "sqrt": math.sqrt, "exp": math.exp, "log": math.log, "log10": math.log10, "sin": math.sin, "cos": math.cos,
    "tan": math.tan, "arcsin": math.asin, "arccos": math.acos, "arctan": math.atan, "arctan2": math.atan2,
    "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh, "abs": abs, "fabs": math.fabs, "min": min,
    "max": max, "pow": None, "hypot": math.hypot,
}
_ARITY = {"arctan2": (2, 2), "pow": (2, 2), "hypot": (2, 2), "min": (1, 16), "max": (1, 16)}
CONSTANTS = {"pi": math.pi, "e": math.e, "inf": math.inf, "nan": math.nan}

_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


class ExpressionError(ValueError):
    """An expression that is not plain arithmetic, or that does not give a finite number."""


def parse(expr, names) -> ast.Expression:
    """The syntax tree of ``expr`` if it is plain arithmetic of ``names`` (else :class:`ExpressionError`)."""
    if not isinstance(expr, str) or len(expr) > MAX_LENGTH:
        raise ExpressionError(f"not a string of at most {MAX_LENGTH} characters")
    try:
        tree = ast.parse(expr, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise ExpressionError("not a Python expression") from None
    allowed = set(names) | set(CONSTANTS)
    _check(tree.body, allowed, 1)
    return tree


def _check(node, allowed, depth):
    if depth > MAX_DEPTH:
        raise ExpressionError(f"nested deeper than {MAX_DEPTH} levels")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise ExpressionError(f"the constant {node.value!r} is not a number")
    elif isinstance(node, ast.Name):
        if node.id not in allowed:
            raise ExpressionError(f"the name {node.id!r} is neither a parameter nor a known constant")
    elif isinstance(node, ast.BinOp) and (type(node.op) in _BINARY or isinstance(node.op, ast.Pow)):
        _check(node.left, allowed, depth + 1)
        _check(node.right, allowed, depth + 1)
    elif isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        _check(node.operand, allowed, depth + 1)
    elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        lo, hi = _ARITY.get(node.func.id, (1, 1))
        if node.keywords or not lo <= len(node.args) <= hi or any(isinstance(a, ast.Starred) for a in node.args):
            raise ExpressionError(f"{node.func.id}() takes {lo}" + (f" to {hi}" if hi > lo else "") + " arguments")
        for arg in node.args:
            _check(arg, allowed, depth + 1)
    else:
        raise ExpressionError(f"{type(node).__name__} is not allowed (only arithmetic, numbers, names and "
                              f"the functions {sorted(FUNCTIONS)})")


def names_used(tree: ast.Expression) -> set:
    """The names an expression refers to (parameters and constants; not the functions it calls)."""
    callees = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and id(n) not in callees}


def evaluate(tree: ast.Expression, values: dict) -> float:
    """The value of a checked expression for the given parameter ``values`` (a finite float).

    Raises :class:`ExpressionError` for an exponent beyond :data:`MAX_EXPONENT`, division
    by zero, a domain or range error, or a result that is not finite.
    """
    try:
        result = _eval(tree.body, values)
    except ZeroDivisionError:
        raise ExpressionError("division by zero") from None
    except OverflowError:
        raise ExpressionError("a number too large for floating point") from None
    except (ValueError, TypeError) as exc:
        if isinstance(exc, ExpressionError):
            raise
        raise ExpressionError(f"a math error ({exc})") from None
    if not math.isfinite(result):
        raise ExpressionError(f"the result {result} is not a finite number")
    return result


def _eval(node, values) -> float:
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name):
        return float(values[node.id]) if node.id in values else CONSTANTS[node.id]
    if isinstance(node, ast.UnaryOp):
        return _UNARY[type(node.op)](_eval(node.operand, values))
    if isinstance(node, ast.BinOp):
        left, right = _eval(node.left, values), _eval(node.right, values)
        if isinstance(node.op, ast.Pow):
            return _power(left, right)
        return _BINARY[type(node.op)](left, right)
    args = [_eval(a, values) for a in node.args]
    if node.func.id == "pow":
        return _power(*args)
    return float(FUNCTIONS[node.func.id](*args))


def _power(base: float, exponent: float) -> float:
    if abs(exponent) > MAX_EXPONENT:
        raise ExpressionError(f"the exponent {exponent:g} exceeds {MAX_EXPONENT}")
    result = base ** exponent
    if isinstance(result, complex):
        raise ExpressionError(f"{base:g} ** {exponent:g} is not a real number")
    return result


def order(exprs: dict, trees: dict) -> list:
    """Constraint names ordered so that each comes after the constraints it uses.

    ``exprs`` maps a parameter to its expression text, ``trees`` to its parsed tree.
    Raises :class:`ExpressionError` naming the loop when a constraint uses itself,
    directly (``b = 'b+b+b'``) or through others (``b = 'tau0'``, ``tau0 = 'b+1'``).
    """
    uses = {name: names_used(tree) & set(trees) for name, tree in trees.items()}
    waiting = {name: len(deps) for name, deps in uses.items()}
    users = {name: [] for name in trees}
    for name, deps in uses.items():
        for dep in deps:
            users[dep].append(name)
    ready = [name for name, n in waiting.items() if n == 0]
    out = []
    while ready:  # Kahn's algorithm: what is left at the end lies on or behind a loop
        name = ready.pop()
        out.append(name)
        for user in users[name]:
            waiting[user] -= 1
            if waiting[user] == 0:
                ready.append(user)
    if len(out) < len(trees):
        raise ExpressionError(_loop(uses, exprs, [n for n in trees if waiting[n] > 0]))
    return out


def _loop(uses, exprs, left) -> str:
    """A message naming one loop among the constraints ``left`` over (each uses another of them)."""
    path, name, pending = [], left[0], set(left)
    while name not in path:
        path.append(name)
        name = sorted(uses[name] & pending)[0]
    loop = path[path.index(name):]
    text = " -> ".join(f"{n} = {exprs[n]!r}" for n in loop) + f" -> {name}"
    return text + (": the constraint uses itself" if len(loop) == 1 else ": the constraints form a loop")

"""Stored constraint expressions are walked by fricxr's own interpreter: nothing in them ever runs as code."""

from __future__ import annotations

import ast
import inspect

import pytest

from fricxr import _expressions as E

HOSTILE = [
    "__import__('os').system('touch pwned')",       # a call of a builtin that is not a maths function
    "().__class__.__bases__[0].__subclasses__()",   # attribute access and subscripts
    "b.__class__", "b[0]", "(lambda: 1)()", "[b for b in (1, 2)]", "f'{b}'", "(x := 3)",
    "open('x')", "eval('1')", "exec('1')", "compile('1', 'x', 'eval')", "getattr(b, 'real')",
    "sqrt(x=4)", "max(*b)", "1 if b else 2", "b < 1", "b and 1", "{1: 2}", "'text'", "1j", "True",
    "-" * 40 + "1", "(" * 300 + "1" + ")" * 300,
]


@pytest.mark.parametrize("expr", HOSTILE)
def test_anything_but_arithmetic_is_refused_before_anything_runs(expr, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(E.ExpressionError):
        E.parse(expr, ["b", "tau0"])        # parsing builds a syntax tree; only evaluate() walks one
    assert list(tmp_path.iterdir()) == []


def test_the_interpreter_uses_no_python_evaluator():
    source = inspect.getsource(E)
    called = {n.func.id for n in ast.walk(ast.parse(source)) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    assert not called & {"eval", "exec", "compile", "__import__", "getattr"}


@pytest.mark.parametrize("expr, value", [("2*b + 1", 7.0), ("sqrt(tau0) - b", 0.0), ("b**2 / tau0", 1.0),
                                         ("max(b, tau0) % 4", 1.0), ("-b + pi - pi", -3.0), ("hypot(b, 4)", 5.0)])
def test_arithmetic_is_evaluated_exactly(expr, value):
    assert E.evaluate(E.parse(expr, ["b", "tau0"]), {"b": 3.0, "tau0": 9.0}) == pytest.approx(value, abs=1e-12)


@pytest.mark.parametrize("expr", ["9**9**9**9", "b**1001", "1/0", "b % 0", "log(-1)", "exp(1e4)", "inf - inf",
                                  "1" + "0" * 400])
def test_results_that_are_not_finite_numbers_are_refused(expr):
    with pytest.raises(E.ExpressionError):
        E.evaluate(E.parse(expr, ["b"]), {"b": 3.0})

"""The expression language: what parses, what it means, and what is refused."""
import math

import pytest
import sympy as sp

from mptsc_gen.expr import ExpressionError, parse_expression

x, y = sp.symbols("x y", real=True)
NAMES = {"x": x, "y": y}


def ev(text, xv=0.7, yv=-0.4):
    return float(parse_expression(text, NAMES, "x, y").subs({x: xv, y: yv}).evalf(30))


@pytest.mark.parametrize("text,value", [
    ("sin(x) + cos(y)", math.sin(0.7) + math.cos(-0.4)),
    ("tan(x)*tanh(y)", math.tan(0.7) * math.tanh(-0.4)),
    ("exp(x) - log(x)", math.exp(0.7) - math.log(0.7)),
    ("sqrt(x) + abs(y) + Abs(y)", math.sqrt(0.7) + 0.8),
    ("sign(y) + sign(x)", 0.0),
    ("min(x, y, 0) + max(x, y)", -0.4 + 0.7),
    ("atan(x) + atan2(y, x)", math.atan(0.7) + math.atan2(-0.4, 0.7)),
    ("pow(x, 3) + x**2 - x/2", 0.7 ** 3 + 0.49 - 0.35),
    ("asin(x) + acos(y) + sinh(x) + cosh(y)", math.asin(0.7) + math.acos(-0.4) + math.sinh(0.7) + math.cosh(-0.4)),
    ("-(x - 1)*+y + pi", -(0.7 - 1) * -0.4 + math.pi),
    ("1e-3*x + 2.5E2", 0.0007 + 250.0),
])
def test_allowed_functions_mean_what_they_say(text, value):
    assert ev(text) == pytest.approx(value, rel=1e-14, abs=1e-14)


def test_numbers_are_exact_decimals():
    e = parse_expression("0.1*x", NAMES, "x")
    assert e == sp.Rational(1, 10) * x


@pytest.mark.parametrize("text,fragment", [
    ("__import__('os').system('echo hi')", "attribute access '.system'"),
    ("x.real", "attribute access"),
    ("x[0]", "indexing"),
    ("(lambda: 1)()", "a lambda"),
    ("'abc'", "a string"),
    ("x ^ 2", "write '**'"),
    ("x < y", "a comparison"),
    ("x if y else 1", "a conditional"),
    ("[x, y]", "a list"),
    ("sin(x=1)", "keyword arguments"),
    ("foo(x)", "unknown function 'foo'"),
    ("z + 1", "undeclared name 'z'"),
    ("x % 2", "'%'"),
    ("True", "True"),
    ("(x := 3)", "an assignment"),
    ("x +", "invalid syntax"),
    ("max(x)", "at least 2"),
    ("1j*x", "1j"),
    ("eval('1')", "unknown function 'eval'"),
    ("globals()", "unknown function 'globals'"),
])
def test_refused_with_a_reason(text, fragment):
    with pytest.raises(ExpressionError) as info:
        parse_expression(text, NAMES, "x, y")
    assert fragment in str(info.value)


def test_deep_nesting_is_an_error_not_a_crash():
    with pytest.raises(ExpressionError):
        parse_expression("(" * 5000 + "x" + ")" * 5000, NAMES, "x")


def test_nothing_is_executed(tmp_path):
    marker = tmp_path / "ran"
    for text in [f"__import__('os').system('touch {marker}')",
                 f"open('{marker}', 'w')",
                 f"(lambda: __import__('os').system('touch {marker}'))()"]:
        with pytest.raises(ExpressionError):
            parse_expression(text, NAMES, "x")
    assert not marker.exists()

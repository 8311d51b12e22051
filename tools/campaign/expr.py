"""Small, safe expressions of a campaign file: run classes and derived sweep settings.

An expression is Python syntax restricted to numbers, strings, ``true``/``false``, names
(summary keys such as ``spun_up``, setting keys such as ``control.pc``, sweep axis names),
``+ - * / **``, unary minus, comparisons (chains too), ``and``/``or``/``not`` and
``abs min max``. Nothing else parses (no attribute access on objects, no calls beyond those
three, no subscripts), so a campaign file cannot run code. Names are checked when the file
is loaded (:func:`names`), evaluated against a mapping of values (:func:`evaluate`).

A name whose value is missing (None, or a float NaN: e.g. ``fault_detect_ms`` of a fault
nothing detected) raises :class:`MissingValue` where it is read, so an expression that reads
one has no value, however it is negated (``not (fault_detect_ms > 10)`` is not true of an
undetected fault); ``a or b`` with ``a`` true does not read ``b``. Arithmetic is on numbers
only (a text operand is a TypeError: ``"x" * 10**9`` would build a gigabyte), and an integer
power whose result would have more than :data:`MAX_POW_BITS` bits is an OverflowError (Python's
integers are unbounded: ``9 ** 9 ** 9`` would run for minutes).
"""

from __future__ import annotations

import ast
import math
import operator

_BIN = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow}
_CMP = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
        ast.Eq: operator.eq, ast.NotEq: operator.ne}
_FUNCS = {"abs": abs, "min": min, "max": max}
_CONST = {"true": True, "false": False}
#: most bits of an integer power's result ([C] chosen: a float holds at most 2**1024; nothing a
#: campaign classifies or derives needs a larger integer)
MAX_POW_BITS = 1024


class ExprError(ValueError):
    """An expression that does not parse or uses something outside the allowed subset."""


class MissingValue(KeyError):
    """A name whose value is missing (None or NaN) for this evaluation."""


def _dotted(node: ast.AST) -> str | None:
    """``control.pc`` parses as Attribute(Name(control), pc): the dotted key, else None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        head = _dotted(node.value)
        return f"{head}.{node.attr}" if head is not None else None
    return None


def parse(text: str) -> ast.Expression:
    """The checked syntax tree of ``text``; :class:`ExprError` (one line) when not allowed."""
    try:
        tree = ast.parse(str(text).strip(), mode="eval")
    except SyntaxError as exc:
        raise ExprError(f"expression {text!r} does not parse: {exc.msg}") from None
    for node in ast.walk(tree):
        if isinstance(node, (ast.Expression, ast.Load, ast.BoolOp, ast.And, ast.Or, ast.UnaryOp,
                             ast.USub, ast.UAdd, ast.Not, ast.BinOp, ast.Compare, ast.Constant,
                             ast.Name, ast.Attribute, *_BIN, *_CMP)):
            if isinstance(node, ast.Attribute) and _dotted(node) is None:
                raise ExprError(f"expression {text!r}: only dotted setting keys may use '.'")
            if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float, str)):
                raise ExprError(f"expression {text!r}: constant {node.value!r} not allowed")
            continue
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS \
                and not node.keywords:
            continue
        raise ExprError(f"expression {text!r}: {type(node).__name__} is not allowed "
                        "(numbers, keys, + - * / **, comparisons, and/or/not, abs/min/max)")
    return tree


def names(tree: ast.Expression) -> set[str]:
    """The keys an expression reads, as written (``control.pc`` counts once, as its dotted key)."""
    out: set[str] = set()
    calls = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}

    def visit(node: ast.AST) -> None:
        key = _dotted(node) if isinstance(node, (ast.Name, ast.Attribute)) else None
        if key is not None:
            if id(node) not in calls and key not in _CONST:
                out.add(key)
            return
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return out


def evaluate(tree: ast.Expression, values: dict):
    """The value of ``tree`` with names taken from ``values`` (a KeyError names a key it lacks,
    :class:`MissingValue` one without a value; module docstring)."""
    return _eval(tree.body, values)


def _eval(node: ast.AST, v: dict):
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, (ast.Name, ast.Attribute)):
        key = _dotted(node)
        if key in _CONST:
            return _CONST[key]
        value = v[key]
        if value is None or (isinstance(value, float) and math.isnan(value)):
            raise MissingValue(key)
        return value
    if isinstance(node, ast.UnaryOp):
        x = _eval(node.operand, v)
        return (not x) if isinstance(node.op, ast.Not) else (-x if isinstance(node.op, ast.USub) else +x)
    if isinstance(node, ast.BinOp):
        left, right = _eval(node.left, v), _eval(node.right, v)
        if isinstance(left, str) or isinstance(right, str):
            raise TypeError(f"arithmetic on text: {left!r}, {right!r}")
        if isinstance(node.op, ast.Pow) and isinstance(left, int) and isinstance(right, int) and right > 0 \
                and abs(left) > 1 and right * (abs(left).bit_length() - 1) > MAX_POW_BITS:
            raise OverflowError(f"{left} ** {right} has more than {MAX_POW_BITS} bits")
        return _BIN[type(node.op)](left, right)
    if isinstance(node, ast.BoolOp):
        if isinstance(node.op, ast.And):
            return all(_eval(x, v) for x in node.values)
        return any(_eval(x, v) for x in node.values)
    if isinstance(node, ast.Compare):
        left = _eval(node.left, v)
        for op, comp in zip(node.ops, node.comparators):
            right = _eval(comp, v)
            if not _CMP[type(op)](left, right):
                return False
            left = right
        return True
    if isinstance(node, ast.Call):
        return _FUNCS[node.func.id](*(_eval(a, v) for a in node.args))
    raise ExprError(f"cannot evaluate {type(node).__name__}")  # parse() let nothing else through

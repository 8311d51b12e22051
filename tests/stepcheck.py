"""Shared proofs that a step function is integer-only and allocation-free.

Two independent checks, used by the tests of every law and filter:

* :func:`assert_step_source_is_pure` walks the AST of a step function and refuses float
  literals, ``float()``/``round()``/``divmod()`` calls, true division ``/``, floor division and
  modulo by a non-constant, container displays and comprehensions, f-strings and string
  formatting, ``try`` blocks, imports, lambdas and calls to constructors (names that start with
  a capital letter).
* :func:`assert_no_allocation` runs a step many times after a warm-up and checks that
  ``sys.getallocatedblocks()`` does not grow: every buffer the step writes was made at init.
"""

from __future__ import annotations

import ast
import gc
import inspect
import sys
import textwrap

_FORBIDDEN_CALLS = {"float", "round", "divmod", "list", "dict", "set", "tuple", "str",
                    "format", "print", "repr", "sorted", "bytes", "bytearray", "complex",
                    "sum", "map", "filter", "zip", "enumerate", "range", "open", "getattr"}
_FORBIDDEN_NODES = (ast.List, ast.Dict, ast.Set, ast.Tuple, ast.ListComp, ast.DictComp,
                    ast.SetComp, ast.GeneratorExp, ast.JoinedStr, ast.Lambda, ast.Try,
                    ast.Import, ast.ImportFrom, ast.Yield, ast.YieldFrom, ast.Await,
                    ast.Raise, ast.With, ast.Global, ast.Nonlocal)


def step_violations(func) -> list[str]:
    """List what in ``func``'s source breaks the integer-only, allocation-free rules."""
    source = textwrap.dedent(inspect.getsource(func))
    tree = ast.parse(source)
    problems: list[str] = []
    fn = tree.body[0]
    for node in ast.walk(fn):
        where = f"{func.__qualname__} line {getattr(node, 'lineno', '?')}"
        if isinstance(node, ast.Constant) and isinstance(node.value, (float, complex, str, bytes)):
            if isinstance(node.value, str) and node is _docstring_node(fn):
                continue
            problems.append(f"{where}: literal {node.value!r}")
        elif isinstance(node, _FORBIDDEN_NODES):
            # a tuple as an assignment target (a, b = ...) builds nothing if the value is not one
            if isinstance(node, ast.Tuple) and isinstance(node.ctx, ast.Store):
                continue
            problems.append(f"{where}: {type(node).__name__}")
        elif isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            problems.append(f"{where}: true division")
        elif isinstance(node, ast.BinOp) and isinstance(node.op, (ast.FloorDiv, ast.Mod)) \
                and not isinstance(node.right, ast.Constant):
            problems.append(f"{where}: division by a variable")
        elif isinstance(node, ast.Call):
            name = node.func.id if isinstance(node.func, ast.Name) else (
                node.func.attr if isinstance(node.func, ast.Attribute) else "")
            if name in _FORBIDDEN_CALLS or name[:1].isupper():
                problems.append(f"{where}: call to {name}()")
    return problems


def _docstring_node(fn):
    if fn.body and isinstance(fn.body[0], ast.Expr) and isinstance(fn.body[0].value, ast.Constant):
        return fn.body[0].value
    return None


def assert_step_source_is_pure(func) -> None:
    problems = step_violations(func)
    assert not problems, "step is not integer-only/allocation-free:\n" + "\n".join(problems)


def assert_no_allocation(step, n: int = 10_000, warmup: int = 1_000) -> None:
    """Call ``step()`` ``warmup`` then ``n`` times; allocated blocks must not grow."""
    for _ in range(warmup):
        step()
    gc.collect()
    gc.disable()
    try:
        before = sys.getallocatedblocks()
        for _ in range(n):
            step()
        after = sys.getallocatedblocks()
    finally:
        gc.enable()
    # a handful of blocks of slack for the interpreter's own caches (not proportional to n)
    assert after - before <= 8, f"allocated blocks grew by {after - before} over {n} steps"

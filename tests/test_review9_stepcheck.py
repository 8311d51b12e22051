"""Review of issue 9 (sceptical): laws that cheat the step proofs of tests/stepcheck.py.

Each class below breaks a rule of the style guide ("no division in step (precomputed
reciprocals), no float") in a way that the tracer + AST check of ``assert_traced_pure`` does not
see today. Each test asserts that the proof refuses the cheat, so each FAILS on the current code
(reproduced 2026-12-15 on 0bbe9dc).

Measured with ``objects_left_per_call`` (warm-up 1 call, 3 counted): the three float mutants
leave 1 object per call (the float parked in its free list), so where a step is also under the
allocation count the float is caught as an allocation, not as a float; ``DivideInPlace`` leaves
0 and ``TrueDivideOnRareBranch`` 0 on the ticks that do not reach its branch: those two pass
every proof of tests/stepcheck.py.
"""

from __future__ import annotations

import functools
import operator

import pytest

from tests.stepcheck import assert_traced_pure, step_violations


class DivideInPlace:
    """An integer law that divides by a run-time variable with ``//=`` (augmented assignment).

    ``step_violations`` looks for ``ast.BinOp`` with ``FloorDiv``; ``x //= n`` is an
    ``ast.AugAssign`` and the tracer lets BINARY_OP ``//=`` through, so a division by a
    variable in the step passes both checks."""

    __slots__ = ("n", "s")

    def __init__(self) -> None:
        self.n = 7
        self.s = 0

    def step(self, x: int) -> int:
        acc = x
        acc //= self.n
        self.s = acc
        return acc


class TrueDivideOnRareBranch:
    """True division ``/=`` on a branch the test input does not reach.

    The README says the AST check "covers the branches the input did not reach"; it checks
    ``ast.BinOp`` only, not ``ast.AugAssign``, so ``acc /= self.n`` (a float) there is missed."""

    __slots__ = ("n", "s")

    def __init__(self) -> None:
        self.n = 3
        self.s = 0

    def step(self, x: int) -> int:
        acc = x
        if x > 1_000_000:
            acc /= self.n
        self.s = acc
        return acc


class FloatDeepInTable:
    """A float gain four lists deep in a preallocated table, used only on the stack in a compare.

    ``value_problem`` stops looking into lists beyond depth 2 and the tracer does not check
    BINARY_SUBSCR results, so the float multiply never shows up as a value."""

    __slots__ = ("tab", "s")

    def __init__(self) -> None:
        self.tab = [[[[0.37]]]]
        self.s = 0

    def step(self, x: int) -> int:
        if x * self.tab[0][0][0][0] > 10:
            self.s = x
        else:
            self.s = 0
        return self.s


class Table(list):
    """A preallocated table as a list subclass (a project class to the tracer)."""

    __slots__ = ()


class FloatInListSubclass:
    """Float gains in a list subclass: ``value_problem`` checks the elements of exact ``list``
    and ``tuple`` only; a subclass is "an object of a user class", its elements never looked
    at, and the subscript result (a float) lives on the stack only."""

    __slots__ = ("tab", "s")

    def __init__(self) -> None:
        self.tab = Table([0.37, 1.5])
        self.s = 0

    def step(self, x: int) -> int:
        if x * self.tab[x & 1] > 10:
            self.s = x
        else:
            self.s = 0
        return self.s


class FloatViaPartial:
    """Float arithmetic done by a C callable that is not a builtin function: a
    ``functools.partial`` held in a slot. The tracer takes any object whose type is not from
    ``builtins`` as "an object of a user class"; calling it raises no ``c_call`` profile event
    (only built-in functions do), and the float it returns is compared on the stack."""

    __slots__ = ("scale", "s")

    def __init__(self) -> None:
        self.scale = functools.partial(operator.mul, 0.37)
        self.s = 0

    def step(self, x: int) -> int:
        scale = self.scale
        if scale(x) > 10:
            self.s = x
        else:
            self.s = 0
        return self.s


def test_static_check_refuses_floor_division_by_a_variable_in_place():
    # STYLE.md: no division in step. The same code written `acc = acc // self.n` is refused.
    assert step_violations(DivideInPlace.step), "acc //= self.n passed the AST check"


def test_static_check_refuses_true_division_in_place_on_an_unreached_branch():
    assert step_violations(TrueDivideOnRareBranch.step), "acc /= self.n passed the AST check"


@pytest.mark.parametrize("law", [DivideInPlace, TrueDivideOnRareBranch, FloatDeepInTable,
                                 FloatInListSubclass, FloatViaPartial])
def test_traced_proof_refuses_the_cheat(law):
    obj = law()
    with pytest.raises(AssertionError):
        assert_traced_pure(obj.step, [(x,) for x in (5, 40, 123)])

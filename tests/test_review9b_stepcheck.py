"""Second review of issue 9: cheats on branches the input does not reach, in a helper called by name and in a C function called through a module; assert_traced_pure must refuse both."""
import math

import pytest

from tests.stepcheck import assert_traced_pure


def _helper(x):
    return x / 3          # true division: a float


class FloatInUnreachedCallee:
    """A float-producing helper called only on a branch the input does not reach: the tracer
    never enters it, the static check walks only functions the tracer saw, and `_helper(x)` /
    `math.sqrt(x)` are lowercase calls the AST check allows."""
    __module__ = "tests.review9b"  # a project class to the tracer (tests.* is in STATE_PACKAGES)
    __slots__ = ("s",)

    def __init__(self):
        self.s = 0

    def step(self, x):
        acc = x
        if x > 1_000_000:
            acc = _helper(x)
        self.s = acc
        return acc


class SqrtOnUnreachedBranch:
    __module__ = "tests.review9b"  # a project class to the tracer (tests.* is in STATE_PACKAGES)
    __slots__ = ("s",)

    def __init__(self):
        self.s = 0

    def step(self, x):
        acc = x
        if x > 1_000_000:
            acc = math.sqrt(x)
        self.s = acc
        return acc


@pytest.mark.parametrize("law", [FloatInUnreachedCallee, SqrtOnUnreachedBranch])
def test_traced_proof_refuses(law):
    obj = law()
    with pytest.raises(AssertionError):
        assert_traced_pure(obj.step, [(x,) for x in (5, 40, 123)])

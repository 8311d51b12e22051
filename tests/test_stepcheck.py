"""The checks of tests/stepcheck.py catch what they claim to: each mutant below breaks one rule
in a way the older checks (the AST walk of the step alone, net growth of
``sys.getallocatedblocks``) let through, and the new ones fail it; a clean law passes all."""

from __future__ import annotations

import math

import pytest

from tests.stepcheck import (assert_no_allocation, assert_no_new_objects, objects_left_per_call,
                             step_violations, trace_calls)

BIG = 1 << 40   # values outside the small-int cache, so every int result is a fresh object


class Clean:
    """A first-order integer filter, the shape of the project's laws."""

    __slots__ = ("k", "s", "table", "out")

    def __init__(self) -> None:
        self.k = 3
        self.s = 0
        self.table = (5, -7, 11)
        self.out = 0

    def _gain(self, x: int) -> int:
        return (self.k * x + self.table[x & 1]) >> 2

    def step(self, x: int) -> int:
        self.s = (self.s + self._gain(x) + 1) >> 1
        self.out = self.s if self.s < BIG else BIG
        return self.out


class DictEachTick(Clean):
    """Builds and drops a dict every tick: no net growth, so the old check passed it."""

    __slots__ = ()

    def step(self, x: int) -> int:
        scratch = {"x": x}
        self.s = (self.s + scratch["x"]) >> 1
        return self.s


class FloatInAttribute(Clean):
    """A float gain held in an attribute, read by a helper; the step itself looks pure."""

    __slots__ = ("gain",)

    def __init__(self) -> None:
        super().__init__()
        self.gain = 0.75

    def _gain(self, x: int) -> int:
        return x if self.gain > 0.5 else -x

    def step(self, x: int) -> int:
        self.s = (self.s + self._gain(x)) >> 1
        return self.s


class TupleHelper(Clean):
    """A helper returns two values as a tuple (a new one every tick)."""

    __slots__ = ()

    def _split(self, x: int):
        return x >> 3, x & 7

    def step(self, x: int) -> int:
        hi, lo = self._split(x)
        self.s = hi + lo
        return self.s


class StringOnABranch(Clean):
    """Formats a message on a rare branch (x divisible by 97), which the input reaches."""

    __slots__ = ("last",)

    def __init__(self) -> None:
        super().__init__()
        self.last = 0

    def _note(self, x: int) -> int:
        if x % 97 == 0:
            return len(f"x={x}")
        return 0

    def step(self, x: int) -> int:
        self.last = self._note(x)
        self.s = x
        return x


INPUTS = [(BIG + 13 * k,) for k in range(200)]   # 13 k covers every residue mod 97


def test_inputs_reach_the_rare_branch():
    assert any(x % 97 == 0 for (x,) in INPUTS)


def test_clean_law_passes_everything():
    law = Clean()
    rec = trace_calls(law.step, INPUTS)
    assert rec.violations == []
    assert rec.functions == {"Clean.step", "Clean._gain"}   # the helper was followed
    assert step_violations(Clean.step) == [] and step_violations(Clean._gain) == []
    assert_no_new_objects(law.step, INPUTS, [law], warmup=INPUTS[:20])


@pytest.mark.parametrize("cls", [DictEachTick, FloatInAttribute, TupleHelper, StringOnABranch])
def test_old_checks_let_the_mutants_through(cls):
    """Why the checks had to change: the AST walk of the step alone and net block growth."""
    law = cls()
    assert step_violations(cls.step) == [] or cls is DictEachTick
    it = iter(INPUTS * 100)
    assert_no_allocation(lambda: law.step(next(it)[0]), n=5_000, warmup=1_000)


def _violations(cls):
    return trace_calls(cls().step, INPUTS).violations


def test_tracer_catches_the_dict():
    v = _violations(DictEachTick)
    assert any("BUILD_MAP" in x for x in v) and any("local scratch: dict" in x for x in v)


def test_tracer_catches_the_float_attribute_read_by_the_helper():
    v = _violations(FloatInAttribute)
    assert any("FloatInAttribute._gain" in x and "attribute .gain: float" in x for x in v)
    assert any("constant 0.5" in x for x in v)


def test_tracer_catches_the_tuple_built_by_the_helper():
    v = _violations(TupleHelper)
    assert any("TupleHelper._split" in x and "BUILD_TUPLE" in x for x in v)
    assert any("returns tuple" in x for x in v)


def test_tracer_catches_the_string_on_the_rare_branch():
    v = _violations(StringOnABranch)
    assert any("FORMAT_VALUE" in x for x in v) and any("BUILD_STRING" in x for x in v)
    # and only where the branch was taken: the common path is clean
    assert not trace_calls(StringOnABranch().step, [(BIG + 1,)]).violations


def test_tracer_refuses_classes_bound_methods_and_argument_tuples():
    class Sneaky(Clean):
        __slots__ = ()

        def step(self, x):
            g = self._gain              # a bound method object
            self.s = max(x, 0) + g(x)   # max() builds its argument tuple in CPython 3.11
            return self.s

        def build(self, x):
            return Clean().step(x)      # a new object
    v = trace_calls(Sneaky().step, INPUTS[:3]).violations
    assert any("bound method" in x for x in v) and any("builtins.max" in x for x in v)
    v = trace_calls(Sneaky().build, INPUTS[:3]).violations
    assert any("class Clean" in x for x in v) and any("constructs an object" in x for x in v)


@pytest.mark.parametrize("cls,sites", [(DictEachTick, 2), (FloatInAttribute, 1), (TupleHelper, 1)])
def test_allocation_count_catches_the_mutants(cls, sites):
    """tracemalloc with the free lists emptied: the dict (and its keys table) and the tuple
    made and dropped every tick are counted, every tick."""
    law = cls()
    got = objects_left_per_call(law.step, INPUTS[20:60], [law], warmup=INPUTS[:20])
    if cls is FloatInAttribute:
        # reading a float attribute and comparing it allocates nothing: only the tracer sees it
        assert got.objects == [0] * 40
        return
    assert got.objects == [sites] * 40, got.sites
    with pytest.raises(AssertionError, match="left objects"):
        assert_no_new_objects(law.step, INPUTS[20:60], [law])


def test_allocation_count_does_not_see_a_dropped_string():
    """str has no free list: a string made and dropped is freed at once, and the count cannot
    see it (the tracer does, above). Stated here so the limit is known."""
    law = StringOnABranch()
    got = objects_left_per_call(law.step, INPUTS, [law], warmup=INPUTS[:5])
    assert sum(got.objects) == 0


def test_ints_stored_in_the_state_are_not_counted():
    """Every int result outside -5..256 is a new object; the ones the step stores in its state
    are subtracted, so an int-only law counts zero even while its state changes every tick."""
    law = Clean()
    got = objects_left_per_call(law.step, INPUTS[20:80], [law], warmup=INPUTS[:20])
    assert got.objects == [0] * 60
    assert min(got.peak_bytes) > 0                # ints were allocated meanwhile


class SlotWrapperCalls(Clean):
    """Builds objects through calls the profiler does not report: an explicit slot wrapper
    (``list.__add__`` makes a new list, ``int.__add__`` a method-wrapper) and a C method of a
    built-in type (``list.copy``), reached by LOAD_METHOD."""

    __slots__ = ("buf",)

    def __init__(self) -> None:
        super().__init__()
        self.buf = [0, 1, 2, 3]

    def concat(self, x: int) -> int:
        self.s = len(self.buf.__add__(self.buf)) + x
        return self.s

    def dunder_int(self, x: int) -> int:
        self.s = x.__add__(1)
        return self.s

    def copy(self, x: int) -> int:
        self.s = len(self.buf.copy()) + x
        return self.s


@pytest.mark.parametrize("method,what", [("concat", "special attribute .__add__"),
                                         ("dunder_int", "special attribute .__add__"),
                                         ("copy", "method list.copy of a built-in type")])
def test_tracer_catches_slot_wrappers_and_builtin_methods(method, what):
    """Before the LOAD_METHOD check, ``concat`` and ``dunder_int`` passed the tracer (a
    method-wrapper call raises no ``c_call`` profile event)."""
    v = trace_calls(getattr(SlotWrapperCalls(), method), INPUTS[:3]).violations
    assert any(what in x for x in v), v


class SquareRoots(Clean):
    """An integer square root (``math.isqrt``: int in, int out, one argument, as the seed 003
    wn schedule uses) and a float one (``math.sqrt``)."""

    __slots__ = ()

    def int_root(self, x: int) -> int:
        self.s = math.isqrt(x)
        return self.s

    def float_root(self, x: int) -> int:
        self.s = x if math.sqrt(x) > 0 else 0
        return self.s


def test_integer_square_root_is_allowed_and_the_float_one_is_not():
    assert not trace_calls(SquareRoots().int_root, INPUTS[:5]).violations
    v = trace_calls(SquareRoots().float_root, INPUTS[:5]).violations
    assert any("math.sqrt" in x for x in v)


class StoresInATable(Clean):
    """Writes a fresh int into a list of its state every call (a table it should only read)."""

    __slots__ = ("buf",)

    def __init__(self) -> None:
        super().__init__()
        self.buf = [0] * 4

    def step(self, x: int) -> int:
        self.buf[x & 3] = x + 1
        return 0


def test_skipping_a_table_only_makes_the_count_stricter():
    # objects_left_per_call(..., skip=): the skipped object is not walked for the ints the
    # call stored, so an int stored there counts as an object left (1 per call) instead of
    # being subtracted as the state's
    law = StoresInATable()
    walked = objects_left_per_call(law.step, INPUTS[20:40], [law], warmup=INPUTS[:20])
    skipped = objects_left_per_call(law.step, INPUTS[20:40], [law], warmup=INPUTS[:20], skip=(law.buf,))
    assert walked.objects == [0] * 20 and skipped.objects == [1] * 20

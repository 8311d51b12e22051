"""Shared proofs that a step function is integer-only and allocation-free.

Three independent checks, used by the tests of every law, filter, app task and the executive:

* :func:`trace_calls` (the main proof) runs the step under ``sys.settrace`` with opcode
  events and ``sys.setprofile``: every Python function the step calls, however indirectly, is
  followed, and every instruction executed in the step's dynamic extent must be in an
  allow-list that constructs nothing (no ``BUILD_*``, f-string, closure, ``*args`` call,
  ``with``/``try``/``raise``, import or generator; no true division or power). Every value
  the step can see is checked: the constants and globals it loads, the attributes it reads and
  writes (resolved through the runtime objects), every local at every line, every return
  value and every C function it calls (an allow-list of int-only builtins that build no
  argument tuple: ``min``/``max`` do in CPython 3.11). Values must be ints, bools or None,
  objects of user classes, or lists/tuples of those (preallocated tables and buffers, read
  in place); floats anywhere are a violation. Loading a class or a bound method is one too
  (it constructs). The functions it saw also pass the static check below, so branches the
  input did not reach are covered too.
* :func:`step_violations` / :func:`assert_step_source_is_pure` walk a function's AST and
  refuse float literals, ``float()``/``round()``/``divmod()`` calls, true division ``/``, floor
  division and modulo by a non-constant, container displays and comprehensions, f-strings and
  string formatting, ``try`` blocks, imports, lambdas and calls to constructors (names that
  start with a capital letter).
* :func:`objects_left_per_call` (``tracemalloc``) counts, for each call, the objects it created
  that were not plain ints: CPython keeps freed dicts, dict keys, lists, tuples and floats in
  free lists and reuses them without calling the allocator, so before each call those free
  lists are emptied (objects taken out of them and held), ``tracemalloc`` is started, and
  what the call allocated and did not return to the allocator is counted, less the int
  objects it stored in the state. A step that builds and drops one dict per tick leaves one
  dict in the free list and counts 1. :func:`assert_no_allocation` (``sys.getallocatedblocks``
  net growth over many steps) is the older, weaker check, kept for the kernels' tests.

What none of them counts, because it is the interpreter's and not the step's: int objects
(CPython boxes every int outside -5..256), the iterator of a ``for`` loop over a preallocated
list or tuple, and call frames.
"""

from __future__ import annotations

import array
import ast
import builtins
import dis
import gc
import inspect
import sys
import textwrap
import tracemalloc
import types
from dataclasses import dataclass, field

# ---- static check (AST) ---------------------------------------------------------------------

_FORBIDDEN_CALLS = {"float", "round", "divmod", "list", "dict", "set", "tuple", "str",
                    "format", "print", "repr", "sorted", "bytes", "bytearray", "complex",
                    "sum", "map", "filter", "zip", "enumerate", "range", "open", "getattr",
                    "min", "max", "bool", "int", "iter", "next", "join"}
_FORBIDDEN_NODES = (ast.List, ast.Dict, ast.Set, ast.Tuple, ast.ListComp, ast.DictComp,
                    ast.SetComp, ast.GeneratorExp, ast.JoinedStr, ast.Lambda, ast.Try,
                    ast.Import, ast.ImportFrom, ast.Yield, ast.YieldFrom, ast.Await,
                    ast.Raise, ast.With, ast.Global, ast.Nonlocal)
#: relaxations a caller may name, each for a stated reason at the call site
STATIC_RELAXATIONS = frozenset({"str", "modulo"})


def step_violations(func, allow: frozenset[str] | set[str] = frozenset()) -> list[str]:
    """List what in ``func``'s source breaks the integer-only, allocation-free rules.

    ``allow`` relaxes: ``"str"`` string literals (frame and signal names used as keys of the
    decoded frames; building strings is still refused), ``"modulo"`` ``%`` by a variable (the
    executive's schedule test; exact in integers)."""
    unknown = set(allow) - STATIC_RELAXATIONS
    assert not unknown, f"unknown relaxations {unknown}"
    source = textwrap.dedent(inspect.getsource(func))
    tree = ast.parse(source)
    problems: list[str] = []
    fn = tree.body[0]
    for a in ast.walk(fn.args):   # annotations (dict[str, int]) are not executed
        if isinstance(a, ast.arg):
            a.annotation = None
    fn.returns = None
    # a, b = x, y (2 or 3 names each side): CPython 3.11 compiles it to stack swaps, no tuple
    swapped = {id(n.value) for n in ast.walk(fn) if isinstance(n, ast.Assign) and len(n.targets) == 1
               and isinstance(n.targets[0], ast.Tuple) and isinstance(n.value, ast.Tuple)
               and len(n.targets[0].elts) == len(n.value.elts) <= 3
               and not any(isinstance(e, ast.Starred) for e in n.value.elts + n.targets[0].elts)}
    for node in ast.walk(fn):
        where = f"{func.__qualname__} line {getattr(node, 'lineno', '?')}"
        if isinstance(node, ast.Constant) and isinstance(node.value, (float, complex, str, bytes)):
            if isinstance(node.value, str) and (node is _docstring_node(fn) or "str" in allow):
                continue
            problems.append(f"{where}: literal {node.value!r}")
        elif isinstance(node, _FORBIDDEN_NODES):
            # a tuple as an assignment target (a, b = ...) builds nothing if the value is not one
            if isinstance(node, ast.Tuple) and (isinstance(node.ctx, ast.Store) or id(node) in swapped):
                continue
            problems.append(f"{where}: {type(node).__name__}")
        elif isinstance(node, (ast.BinOp, ast.AugAssign)) and isinstance(node.op, (ast.Div, ast.Pow)):
            problems.append(f"{where}: {'true division' if isinstance(node.op, ast.Div) else 'power'}")
        elif isinstance(node, (ast.BinOp, ast.AugAssign)) and isinstance(node.op, (ast.FloorDiv, ast.Mod)) \
                and not isinstance(node.right if isinstance(node, ast.BinOp) else node.value, ast.Constant) \
                and not (isinstance(node.op, ast.Mod) and "modulo" in allow):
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


def assert_step_source_is_pure(func, allow: frozenset[str] | set[str] = frozenset()) -> None:
    problems = step_violations(func, allow)
    assert not problems, "step is not integer-only/allocation-free:\n" + "\n".join(problems)


# ---- runtime check (tracer) -----------------------------------------------------------------

#: instructions (CPython 3.11) that construct nothing and compute only on what they are given
_ALLOWED_OPS = frozenset({
    "NOP", "RESUME", "CACHE", "EXTENDED_ARG", "POP_TOP", "PUSH_NULL", "COPY", "SWAP",
    "LOAD_FAST", "STORE_FAST", "LOAD_CONST", "LOAD_GLOBAL", "LOAD_ATTR", "STORE_ATTR",
    "LOAD_METHOD", "PRECALL", "CALL", "KW_NAMES", "BINARY_OP", "COMPARE_OP", "IS_OP",
    "CONTAINS_OP", "UNARY_NEGATIVE", "UNARY_INVERT", "UNARY_NOT", "UNARY_POSITIVE",
    "BINARY_SUBSCR", "STORE_SUBSCR", "RETURN_VALUE", "GET_ITER", "FOR_ITER", "UNPACK_SEQUENCE",
    "JUMP_FORWARD", "JUMP_BACKWARD", "JUMP_BACKWARD_NO_INTERRUPT", "POP_JUMP_FORWARD_IF_FALSE",
    "POP_JUMP_FORWARD_IF_TRUE", "POP_JUMP_BACKWARD_IF_FALSE", "POP_JUMP_BACKWARD_IF_TRUE",
    "POP_JUMP_FORWARD_IF_NONE", "POP_JUMP_FORWARD_IF_NOT_NONE", "POP_JUMP_BACKWARD_IF_NONE",
    "POP_JUMP_BACKWARD_IF_NOT_NONE", "JUMP_IF_FALSE_OR_POP", "JUMP_IF_TRUE_OR_POP",
})
#: BINARY_OP operators that leave the integers (true division, power: 2 ** -1 is a float)
_FLOAT_OPS = frozenset({"/", "/=", "**", "**=", "@", "@="})
#: C functions a step may call: int in, int out, no argument tuple built (METH_O/FASTCALL/NOARGS)
_ALLOWED_C = frozenset({("builtins", "abs"), ("builtins", "len"), ("builtins", "isinstance"),
                        ("time", "perf_counter_ns"), ("time", "monotonic_ns"), ("int", "bit_length"),
                        ("math", "isqrt")})   # integer square root: int in, int out, exact
_SCALARS = (int, bool, type(None))
#: nesting of preallocated lists and tuples whose elements are checked (tables of tables ...)
_MAX_DEPTH = 8
_INT_TYPECODES = frozenset("bBhHiIlLqQ")
_CALLABLES = (types.FunctionType, types.MethodType, types.BuiltinFunctionType, types.ModuleType)
_UNRESOLVED = object()


@dataclass
class StepTrace:
    """What one or more traced calls did: the violations (``where: what``), the functions
    they ran (code objects) and the lines executed in each."""

    violations: list[str] = field(default_factory=list)
    lines: dict[types.CodeType, set[int]] = field(default_factory=dict)
    calls: int = 0

    @property
    def functions(self) -> set[str]:
        return {c.co_qualname for c in self.lines}


class _Tracer:
    def __init__(self, extra_types: tuple[type, ...], record: StepTrace) -> None:
        self.extra = tuple(extra_types)
        self.out = record
        self._instr: dict[types.CodeType, tuple[dict, list]] = {}  # code -> (plan, instructions)
        self._ok_seq: dict[int, tuple[object, bool]] = {}

    # -- values
    def value_problem(self, v, depth: int = 0) -> str | None:
        t = type(v)
        if t in _SCALARS:
            return None
        if self.extra and isinstance(v, self.extra):
            return None
        if isinstance(v, (float, complex)):
            return f"{t.__name__} value"     # subclasses too (a class Q(float) threshold)
        if isinstance(v, (str, bytes, bytearray, dict, set, frozenset)) and not (self.extra and isinstance(v, self.extra)):
            return f"{t.__name__} value"     # subclasses of builtins are not objects of ours
        if isinstance(v, (list, tuple)):      # subclasses too: their elements are what is read
            key = id(v)
            hit = self._ok_seq.get(key)
            if hit is not None and hit[0] is v and t is tuple:
                return None if hit[1] else f"{t.__name__} holding a non-integer"
            if depth > _MAX_DEPTH:
                return None
            bad = next((p for p in (self.value_problem(e, depth + 1) for e in v) if p), None)
            self._ok_seq[key] = (v, bad is None)
            return None if bad is None else f"{t.__name__} holding a {bad}"
        if isinstance(v, type):
            return f"class {v.__qualname__} (constructs)"
        if isinstance(v, _CALLABLES):
            return None
        if t.__module__ == "builtins":
            return f"{t.__name__} value"
        if isinstance(v, array.array):
            return None if v.typecode in _INT_TYPECODES else f"array of {v.typecode!r} (not integer)"
        if t.__module__.split(".")[0] not in STATE_PACKAGES:
            # another library's object (functools.partial, a numpy scalar): its calls and
            # values are C code the tracer does not see
            return f"{t.__module__}.{t.__qualname__} object"
        return None  # an object of a project class: its attributes are checked when read

    def flag(self, frame, what: str) -> None:
        code = frame.f_code
        self.out.violations.append(f"{code.co_qualname} ({code.co_filename.rsplit('/', 2)[-1]}"
                                   f":{frame.f_lineno}): {what}")

    # -- instructions
    def resolve(self, frame, seq, i):
        """The value the instruction ``seq[i]`` leaves on the stack, when it is a plain load
        chain (local, global or constant, then attributes); else ``_UNRESOLVED``."""
        ins = seq[i]
        op = ins.opname
        if op == "LOAD_FAST" or op == "LOAD_DEREF":
            return frame.f_locals.get(ins.argval, _UNRESOLVED)
        if op == "LOAD_CONST":
            return ins.argval
        if op == "LOAD_GLOBAL":
            return self.global_value(frame, ins.argval)
        if op == "COPY" and ins.arg == 1 and i > 0 and not ins.is_jump_target:
            return self.resolve(frame, seq, i - 1)      # obj.x += ...: the receiver, copied
        if op == "LOAD_ATTR" and i > 0 and not ins.is_jump_target:
            obj = self.resolve(frame, seq, i - 1)
            return _UNRESOLVED if obj is _UNRESOLVED else _static_attr(obj, ins.argval)
        return _UNRESOLVED

    @staticmethod
    def store_receiver(seq, i) -> int | None:
        """Index of the instruction that loaded the receiver of the STORE_ATTR ``seq[i]``:
        the one before it, or for ``obj.x op= v`` (COPY 1, LOAD_ATTR x, ..., SWAP 2) the one
        before the COPY."""
        if i == 0 or seq[i].is_jump_target:
            return None
        if seq[i - 1].opname != "SWAP":
            return i - 1
        for j in range(i - 2, 0, -1):
            if seq[j].opname == "LOAD_ATTR" and seq[j].argval == seq[i].argval \
                    and seq[j - 1].opname == "COPY" and seq[j - 1].arg == 1:
                return j - 2 if j >= 2 else None
            if seq[j].is_jump_target:
                return None
        return None

    @staticmethod
    def global_value(frame, name):
        g = frame.f_globals
        if name in g:
            return g[name]
        return getattr(builtins, name, _UNRESOLVED)

    def plan(self, code):
        """Per instruction offset, what executing it needs checked (absent: nothing)."""
        got = self._instr.get(code)
        if got is not None:
            return got
        seq = list(dis.get_instructions(code))
        plan = {}
        for i, ins in enumerate(seq):
            op = ins.opname
            if op not in _ALLOWED_OPS:
                plan[ins.offset] = (i, "flag", f"instruction {op}{' ' + ins.argrepr if ins.argrepr else ''}")
            elif op == "LOAD_CONST":
                p = self.value_problem(ins.argval)
                if p:
                    plan[ins.offset] = (i, "flag", f"constant {ins.argval!r}: {p}")
            elif op == "BINARY_OP" and ins.argrepr in _FLOAT_OPS:
                plan[ins.offset] = (i, "flag", f"operator {ins.argrepr} (not integer)")
            elif op == "BINARY_OP" and ins.argrepr in ("//", "//=") and not (
                    i > 0 and seq[i - 1].opname == "LOAD_CONST" and not ins.is_jump_target):
                plan[ins.offset] = (i, "flag", f"operator {ins.argrepr} by a variable (no division in step)")
            elif op in ("LOAD_ATTR", "LOAD_METHOD") and _is_dunder(ins.argval):
                # x.__add__(y), self.__class__: a slot wrapper called this way builds a
                # method-wrapper and is no C call the profiler reports; a step has no use for it
                plan[ins.offset] = (i, "flag", f"special attribute .{ins.argval}")
            elif op in ("LOAD_GLOBAL", "LOAD_ATTR", "LOAD_METHOD", "STORE_ATTR", "GET_ITER"):
                plan[ins.offset] = (i, op, None)
        got = self._instr[code] = (plan, seq)
        return got

    def on_opcode(self, frame, seq, step):
        """Check the instruction about to run; returns a store to check after it, if any."""
        i, kind, text = step
        if kind == "flag":
            self.flag(frame, text)
            return None
        ins = seq[i]
        if kind == "LOAD_GLOBAL":
            v = self.global_value(frame, ins.argval)
            p = None if v is _UNRESOLVED else self.value_problem(v)
            if p:
                self.flag(frame, f"global {ins.argval}: {p}")
        elif kind == "LOAD_ATTR":
            v = self.resolve(frame, seq, i)
            if v is _UNRESOLVED:
                self.flag(frame, f"attribute .{ins.argval} of an object the check cannot name")
            elif isinstance(v, _MethodOnClass):
                self.flag(frame, f"attribute .{ins.argval} is a method: loading it builds a bound method")
            else:
                p = self.value_problem(v)
                if p:
                    self.flag(frame, f"attribute .{ins.argval}: {p}")
        elif kind == "LOAD_METHOD":
            p = self.method_problem(self.resolve(frame, seq, i - 1) if i > 0 and not ins.is_jump_target
                                    else _UNRESOLVED, ins.argval)
            if p:
                self.flag(frame, p)
        elif kind == "STORE_ATTR":
            j = self.store_receiver(seq, i)
            if j is not None:
                return (j, ins.argval)
        elif kind == "GET_ITER":
            v = self.resolve(frame, seq, i - 1) if i > 0 and not ins.is_jump_target else _UNRESOLVED
            if type(v) not in (list, tuple):
                self.flag(frame, "for loop over something other than a preallocated list or tuple")
        return None

    def method_problem(self, obj, name: str) -> str | None:
        """What is wrong with calling ``obj.name(...)``: a method of a built-in type that is
        not in :data:`_ALLOWED_C` (found on the type, before any call is made; a receiver the
        check cannot name is left to the profiler, which reports every C function called)."""
        if obj is _UNRESOLVED or isinstance(obj, types.ModuleType):
            return None       # a module's function: the value is checked by the call itself
        v = _static_attr(obj, name)
        if v is _METHOD or isinstance(v, _CALLABLES) or (v is _UNRESOLVED and not isinstance(obj, _BUILTIN_VALUES)):
            return None       # a Python method (traced when called) or a stored callable
        owner = obj.__name__ if isinstance(obj, type) else type(obj).__name__
        if (owner, name) in _ALLOWED_C or (isinstance(obj, dict) and dict in self.extra and name == "get"):
            return None
        return f"method {owner}.{name} of a built-in type"

    def check_store(self, frame, seq, j, name) -> None:
        obj = self.resolve(frame, seq, j)
        if obj is _UNRESOLVED:
            return
        v = _static_attr(obj, name)
        p = None if v is _UNRESOLVED else self.value_problem(v)
        if p:
            self.flag(frame, f"stores .{name}: {p}")

    # -- events
    def global_trace(self, frame, event, arg):
        if event != "call":
            return None
        code = frame.f_code
        lines = self.out.lines.setdefault(code, set())
        if code.co_flags & (inspect.CO_GENERATOR | inspect.CO_COROUTINE | inspect.CO_ASYNC_GENERATOR):
            self.flag(frame, "generator or coroutine (constructs)")
        if code.co_name in ("__init__", "__new__", "__post_init__", "__init_subclass__"):
            self.flag(frame, f"constructs an object ({code.co_qualname})")
        plan, seq = self.plan(code)
        pending = None

        def local_trace(frame, event, arg):
            nonlocal pending
            if event == "opcode":
                if pending is not None:
                    self.check_store(frame, seq, *pending)
                    pending = None
                step = plan.get(frame.f_lasti)
                if step is not None:
                    pending = self.on_opcode(frame, seq, step)
            elif event == "line":
                lines.add(frame.f_lineno)
                for name, v in frame.f_locals.items():
                    if type(v) not in _SCALARS:
                        p = self.value_problem(v)
                        if p:
                            self.flag(frame, f"local {name}: {p}")
            elif event == "return":
                if pending is not None:
                    self.check_store(frame, seq, *pending)
                    pending = None
                p = self.value_problem(arg)
                if p is None and type(arg) in (list, tuple) and not isinstance(arg, self.extra):
                    p = f"{type(arg).__name__} (a step returns scalars)"
                if p:
                    self.flag(frame, f"returns {p}")
            elif event == "exception":
                self.flag(frame, f"raises {arg[0].__name__}")
            return local_trace

        frame.f_trace_opcodes = True
        return local_trace

    def profile(self, frame, event, arg):
        if event == "c_call" and frame.f_code in self.out.lines:
            owner = getattr(arg, "__self__", None)
            owner_name = owner.__name__ if isinstance(owner, types.ModuleType) else type(owner).__name__
            if (owner_name, arg.__name__) not in _ALLOWED_C and not (
                    isinstance(owner, dict) and dict in self.extra and arg.__name__ == "get"):
                self.flag(frame, f"calls C function {owner_name}.{arg.__name__}")


def _is_dunder(name: str) -> bool:
    return len(name) > 4 and name.startswith("__") and name.endswith("__")


#: receivers whose methods are C code (a method found on them is not a Python function)
_BUILTIN_VALUES = (int, bool, float, complex, str, bytes, bytearray, list, tuple, dict, set, frozenset)


class _MethodOnClass:
    __slots__ = ()


_METHOD = _MethodOnClass()


def _static_attr(obj, name):
    """``obj.name`` as stored (instance dict, slot, module dict, class attribute) without
    running any code; a function found on the class gives ``_METHOD``; a property or
    other descriptor ``_UNRESOLVED`` (its getter, if called, is traced itself)."""
    if isinstance(obj, types.ModuleType):
        return obj.__dict__.get(name, _UNRESOLVED)
    try:
        d = object.__getattribute__(obj, "__dict__")
    except AttributeError:
        d = None
    mro = obj.__mro__ if isinstance(obj, type) else type(obj).__mro__
    for cls in mro:
        if name in cls.__dict__:
            attr = cls.__dict__[name]
            if isinstance(attr, types.MemberDescriptorType):
                try:
                    return attr.__get__(obj, type(obj))
                except AttributeError:
                    return _UNRESOLVED
            if isinstance(attr, (types.FunctionType, classmethod)) and not isinstance(obj, type):
                if d is not None and name in d:
                    return d[name]
                return _METHOD
            if isinstance(attr, (property, types.GetSetDescriptorType, staticmethod)):
                return _UNRESOLVED
            if d is not None and name in d:
                return d[name]
            return attr
    if d is not None and name in d:
        return d[name]
    return _UNRESOLVED


def trace_calls(func, calls, extra_types: tuple[type, ...] = (), record: StepTrace | None = None) -> StepTrace:
    """Call ``func(*args)`` for each ``args`` in ``calls`` under the tracer; return (or add to
    ``record``) what it saw. ``extra_types`` are types the step may hold and pass on (the
    decoded frame dict and name strings of ``on_input``, the preallocated frame dicts and
    tuple of ``tx_frames``); it still may not construct any."""
    record = StepTrace() if record is None else record
    tracer = _Tracer(extra_types, record)
    old_trace, old_profile = sys.gettrace(), sys.getprofile()
    gc_was_on = gc.isenabled()
    for args in calls:
        gc.disable()        # a collection (and its callbacks) is the interpreter's, not the step's
        sys.settrace(tracer.global_trace)
        sys.setprofile(tracer.profile)
        try:
            func(*args)
        finally:
            sys.setprofile(old_profile)
            sys.settrace(old_trace)
            if gc_was_on:
                gc.enable()
        record.calls += 1
    return record


def unreached_callees(functions) -> tuple[list, list[str]]:
    """The functions the given ones call by a plain name or through a module (``helper(x)``,
    ``mod.helper(x)``) that are not among them, followed transitively (a call on a branch the
    test input did not reach), and the C functions called through a module that are not on
    the int-only allow-list (``math.sqrt(x)``). Calls through ``self`` or other objects are not
    resolved statically: the tracer sees those it reaches."""
    seen = set(functions)
    todo, found, c_calls = list(functions), [], []
    while todo:
        fn = todo.pop()
        tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
        for node in ast.walk(tree):
            if not isinstance(node, ast.Call):
                continue
            target = None
            if isinstance(node.func, ast.Name):
                target = fn.__globals__.get(node.func.id)
            elif isinstance(node.func, ast.Attribute) and isinstance(node.func.value, ast.Name):
                mod = fn.__globals__.get(node.func.value.id)
                if isinstance(mod, types.ModuleType):
                    target = getattr(mod, node.func.attr, None)
                    if isinstance(target, types.BuiltinFunctionType) and \
                            (mod.__name__, node.func.attr) not in _ALLOWED_C:
                        c_calls.append(f"{fn.__qualname__}: calls C function {mod.__name__}.{node.func.attr}")
            if isinstance(target, types.FunctionType) and target not in seen:
                seen.add(target)
                found.append(target)
                todo.append(target)
    return found, c_calls


def assert_traced_pure(func, calls, extra_types: tuple[type, ...] = (),
                       static_allow: dict | None = None) -> StepTrace:
    """No violation in any call, and every function seen passes :func:`step_violations`, and
    so does every function they call by name on branches the calls did not reach
    (:func:`unreached_callees`; ``static_allow`` maps a function's qualified name to the
    relaxations it needs)."""
    rec = trace_calls(func, calls, extra_types)
    assert not rec.violations, "step is not integer-only/allocation-free:\n" + "\n".join(
        sorted(set(rec.violations)))
    problems = []
    seen = [function_of(code) for code in rec.lines]
    extra, c_calls = unreached_callees(seen)
    problems += c_calls
    for fn in seen + extra:
        allow = (static_allow or {}).get(fn.__qualname__, frozenset())
        problems += step_violations(fn, allow)
    assert not problems, "functions the step called are not pure:\n" + "\n".join(problems)
    return rec


def function_of(code):
    for obj in gc.get_referrers(code):
        if isinstance(obj, types.FunctionType) and obj.__code__ is code:
            return obj
    raise LookupError(code.co_qualname)


# ---- allocation count (tracemalloc, free lists emptied) -------------------------------------

#: CPython 3.11 keeps free lists of tuples of 1..19 items; emptied here for 1..8 (a step's
#: tuple of 9..19 items made and dropped would escape this count, not the tracer)
_TUPLE_SIZES = range(1, 9)
_TUPLE_KEEP, _SMALL_KEEP = 2001, 101  # its free lists hold at most 2000 tuples, 80-100 others


def _empty_free_lists() -> list:
    """Take every object out of CPython's free lists (and hold it), so that the next
    tuple, list, dict, dict keys or float made is a fresh allocation that ``tracemalloc`` sees,
    and one made and dropped stays in a free list, still traced."""
    hold = []
    for n in _TUPLE_SIZES:
        src = list(range(n))
        hold.append([tuple(src) for _ in range(_TUPLE_KEEP)])
    hold.append([[] for _ in range(_SMALL_KEEP)])
    hold.append([{"k": i} for i in range(_SMALL_KEEP)])
    hold.append([i + 0.5 for i in range(_SMALL_KEEP)])
    return hold


#: packages whose objects hold a step's state (objects of other libraries are not walked)
STATE_PACKAGES = ("fsw", "interfaces", "tests")


def _large_ints(roots, skip=()) -> list[int]:
    """Every distinct int object outside CPython's small-int cache reachable from ``roots``
    through attributes, slots and containers of objects of :data:`STATE_PACKAGES` (not
    through modules, classes, functions or other libraries' objects, nor into ``skip``)."""
    seen: set[int] = {id(o) for o in skip}
    found: list[int] = []
    stack = list(roots)
    while stack:
        o = stack.pop()
        if id(o) in seen:
            continue
        seen.add(id(o))
        t = type(o)
        if t is int:
            if not -5 <= o <= 256:
                found.append(o)
            continue
        if t in (bool, float, str, bytes, type(None)) or isinstance(
                o, (type, types.ModuleType, types.FunctionType, types.BuiltinFunctionType, types.CodeType)):
            continue
        if t in (list, tuple, set, frozenset):
            stack.extend(o)
        elif t is dict:
            stack.extend(o.keys())
            stack.extend(o.values())
        elif t is types.MethodType:
            stack.append(o.__self__)
        elif t.__module__.split(".")[0] in STATE_PACKAGES:
            try:
                stack.extend(object.__getattribute__(o, "__dict__").values())
            except AttributeError:
                pass
            for cls in t.__mro__:
                for s in cls.__dict__.get("__slots__", ()):
                    try:
                        stack.append(object.__getattribute__(o, s))
                    except AttributeError:
                        pass
    return found


@dataclass
class CallAllocations:
    """Per call: objects left (non-int blocks the call allocated that were not freed: parked
    in a free list or kept), where they were allocated, and the peak of traced memory (bytes,
    ints included)."""

    objects: list[int] = field(default_factory=list)
    peak_bytes: list[int] = field(default_factory=list)
    sites: dict[str, int] = field(default_factory=dict)


def objects_left_per_call(func, calls, roots, warmup=(), skip=()) -> CallAllocations:
    """For each ``args`` in ``calls`` (after calling ``func`` on every ``warmup`` args): the
    number of non-int objects that ``func(*args)`` allocated and did not free, measured with
    ``tracemalloc`` with CPython's free lists emptied (see the module docstring). ``roots``
    are the objects holding the step's state (the int objects the call stored there are
    subtracted: ints are the interpreter's, not the step's). ``skip``: read-only objects
    (large coefficient tables) not walked for those ints; an int a call stored in one would
    count as an object left, so skipping can only make the count stricter."""
    for args in warmup:
        func(*args)
    out = CallAllocations()
    was_tracing = tracemalloc.is_tracing()
    assert not was_tracing, "tracemalloc already running"
    gc.collect()
    gc.disable()
    try:
        for args in calls:
            hold = _empty_free_lists()
            tracemalloc.start(1)
            try:
                func(*args)
                snap = tracemalloc.take_snapshot()
                peak = tracemalloc.get_traced_memory()[1]
                new_ints = [i for i in _large_ints(roots, skip) if tracemalloc.get_object_traceback(i) is not None]
                int_sites = {}
                for i in new_ints:
                    f = tracemalloc.get_object_traceback(i)[0]
                    key = (f.filename, f.lineno)  # (an int's block may be larger than its value)
                    int_sites[key] = int_sites.get(key, 0) + 1
            finally:
                tracemalloc.stop()
            del hold
            left = 0
            for tr in snap.traces:
                f = tr.traceback[0]
                if f.filename == tracemalloc.__file__:
                    continue
                key = (f.filename, f.lineno)
                if int_sites.get(key, 0) > 0:
                    int_sites[key] -= 1
                    continue
                left += 1
                site = f"{f.filename.rsplit('/', 2)[-1]}:{f.lineno} ({tr.size} B)"
                out.sites[site] = out.sites.get(site, 0) + 1
            out.objects.append(left)
            out.peak_bytes.append(peak)
    finally:
        gc.enable()
    return out


def assert_no_new_objects(func, calls, roots, warmup=()) -> CallAllocations:
    """:func:`objects_left_per_call` is zero for every call."""
    got = objects_left_per_call(func, calls, roots, warmup)
    bad = [k for k, n in enumerate(got.objects) if n]
    assert not bad, (f"{len(bad)} of {len(got.objects)} calls left objects (first: call {bad[0]}, "
                     f"{got.objects[bad[0]]}); allocated at {got.sites}")
    return got


# ---- net growth (sys.getallocatedblocks) ----------------------------------------------------

def assert_no_allocation(step, n: int = 10_000, warmup: int = 1_000) -> None:
    """Call ``step()`` ``warmup`` then ``n`` times; allocated blocks must not grow. (Net only:
    an object made and freed each call passes; see :func:`objects_left_per_call`.)"""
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

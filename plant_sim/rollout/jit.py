"""Compiled arithmetic for the roll-out plant's per-tick code: numba's ``njit``, cached on disk.

The plant's step (RK4 on the vehicle, the brakes' sub-steps) is plain float arithmetic written
out in Python; :func:`compiled` compiles such a function to machine code the first time it is
called (``cache=True``: the machine code is kept in ``__pycache__`` and loaded, not recompiled,
by the next process, so a campaign of many runs compiles once). ``fastmath`` stays off and the
error model is Python's, so the compiled function does each IEEE-754 operation the interpreter
would do, in the same order, and raises on a division by zero as it would: the trajectory is
the same bit for bit (``tests/plant_sim/rollout/test_compiled.py``). The interpreted original
stays reachable as ``fn.py_func``, and ``NUMBA_DISABLE_JIT=1`` runs every one interpreted.

numba keys its disk cache on the source file of each compiled function, not on this module:
after a change of the options below, remove ``plant_sim/rollout/__pycache__/*.nb[ic]``.
"""

from __future__ import annotations

from numba import njit

#: decorator of the plant's compiled functions (see the module docstring)
compiled = njit(cache=True)

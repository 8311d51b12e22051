#!/usr/bin/env bash
# Create .venv (if missing) and install the project with its test dependencies into it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip >/dev/null 2>&1 || true
.venv/bin/python -m pip install --quiet -e '.[test,gcs]'
# atheris for scripts/fuzz_atheris.py (the extra "fuzz"); a platform without its wheel and no
# clang to build it gets a warning, not a failed setup (the hypothesis fuzz tests need nothing)
.venv/bin/python -m pip install --quiet -e '.[fuzz]' \
  || echo "setup.sh: atheris not installed (scripts/fuzz_atheris.py needs it: pip install -e '.[fuzz]')" >&2
# MAVProxy, headless (the interop test; README "MAVLink 2 signing"): without its GUI/3-D extras
.venv/bin/python -m pip install --quiet --no-deps 'MAVProxy==1.8.75'
# Compile the roll-out plant's numba kernels once (plant_sim/rollout/jit.py: cached in its
# __pycache__), so that the first run or test does not pay the compile time.
.venv/bin/python -c "from plant_sim.rollout.model import RolloutPlant; RolloutPlant().step(0.0, 0.0, 0.0, 0.0)"

#!/usr/bin/env bash
# Quick start 2: set up, then run the whole test suite (unit, property, two-process integration).
# HIL_HYPOTHESIS_PROFILE=campaign runs many more hypothesis examples. Extra args go to pytest.
set -uo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh || exit 1
.venv/bin/python -m pytest -q "$@"
status=$?
if [ "$status" -eq 5 ]; then
  echo "pytest collected no tests: that is a failure" >&2
  exit 1
fi
exit "$status"

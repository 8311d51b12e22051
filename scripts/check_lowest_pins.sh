#!/usr/bin/env bash
# The lower bounds in pyproject.toml are a promise: install exactly them (every "NAME>=X" as
# "NAME==X", runtime and test dependencies) into a throwaway venv and run a short smoke test
# there: one two-process run of rv_roll_const_q and the fsw and interfaces unit tests.
# Used by .ci/run before the full suite; bounded by HIL_PINS_TIMEOUT seconds (default 175: about
# 2.5 min here, most of it pip downloading and installing).
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
LIMIT=${HIL_PINS_TIMEOUT:-175}
work=$(mktemp -d "${TMPDIR:-/tmp}/hil-lowest-pins.XXXXXX")
trap 'rm -rf "$work"' EXIT

"$PY" - "$work/lowest.txt" <<'EOF' || exit 1
import re, sys, tomllib
data = tomllib.load(open("pyproject.toml", "rb"))["project"]
reqs = list(data["dependencies"]) + list(data["optional-dependencies"]["test"])
out = []
for req in reqs:
    m = re.fullmatch(r"\s*([A-Za-z0-9_.\-\[\]]+)\s*>=\s*([0-9][0-9A-Za-z.]*)\s*", req)
    if not m:
        sys.exit(f"check_lowest_pins: {req!r} is not NAME>=VERSION")
    out.append(f"{m.group(1)}=={m.group(2)}")
open(sys.argv[1], "w").write("\n".join(out) + "\n")
EOF

run() {
  "$PY" -m venv "$work/venv" || return 1
  "$work/venv/bin/python" -m pip install --quiet -r "$work/lowest.txt" || return 1
  "$work/venv/bin/python" -m pip install --quiet --no-deps -e . || return 1
  echo "lowest pins installed: $(tr '\n' ' ' < "$work/lowest.txt")"
  "$work/venv/bin/hil" run rv_roll_const_q --duration 0.5 --out "$work/run" --mavlink none || return 1
  "$work/venv/bin/python" -m pytest -q -p no:cacheprovider tests/fsw tests/interfaces || return 1
}
export work PY
if ! timeout "$LIMIT" bash -c "$(declare -f run); run"; then
  echo "check_lowest_pins: FAILED (the lowest versions pyproject.toml allows do not work, or took over ${LIMIT} s)" >&2
  exit 1
fi
echo "check_lowest_pins: ok"

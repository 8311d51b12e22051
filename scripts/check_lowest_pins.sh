#!/usr/bin/env bash
# The lower bounds in pyproject.toml are a promise: install exactly them (every "NAME>=X" as
# "NAME==X", runtime and test dependencies) into a venv of their own and run a short smoke test
# there: one two-process run of rv_roll_const_q and the fsw and interfaces unit tests.
#
# The venv is made once per set of pins (and Python version) under $HIL_PINS_CACHE (default
# ~/.cache/hilbench) and reused while the pins stay the same; HIL_PINS_FRESH=1 makes a throwaway
# one instead. Used by .ci/run before the full suite; bounded by HIL_PINS_TIMEOUT seconds
# (default 1200; making the venv takes about 2 min here, a run with it made 3-10 min, more under load).
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
LIMIT=${HIL_PINS_TIMEOUT:-1200}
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

key=$( { "$PY" -VV; cat "$work/lowest.txt"; } | sha256sum | cut -c1-16)
if [ "${HIL_PINS_FRESH:-0}" = 1 ]; then
  venv="$work/venv"
else
  cache=${HIL_PINS_CACHE:-$HOME/.cache/hilbench}
  mkdir -p "$cache" || exit 1
  venv="$cache/lowest-pins-$key"
fi
export work PY venv

run() {
  if [ ! -e "$venv/.pins-installed" ]; then  # new, or left half-made by an interrupted run
    rm -rf "$venv"
    "$PY" -m venv "$venv" || return 1
    "$venv/bin/python" -m pip install --quiet -r "$work/lowest.txt" "setuptools>=68" wheel || return 1
    touch "$venv/.pins-installed"
  fi
  "$venv/bin/python" -m pip install --quiet --no-deps --no-build-isolation -e . || return 1
  echo "lowest pins: $(tr '\n' ' ' < "$work/lowest.txt")"
  "$venv/bin/python" -m tools.cli run rv_roll_const_q --duration 0.5 --out "$work/run" --mavlink none \
    || return 1
  "$venv/bin/python" -m pytest -q -p no:cacheprovider tests/fsw tests/interfaces || return 1
}
if ! timeout "$LIMIT" bash -c "$(declare -f run); run"; then
  echo "check_lowest_pins: FAILED (the lowest versions pyproject.toml allows do not work, or took over ${LIMIT} s)" >&2
  exit 1
fi
echo "check_lowest_pins: ok"

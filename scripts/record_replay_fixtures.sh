#!/usr/bin/env bash
# Record the small reference runs that `hil replay` checks every build against (CI:
# tests/tools/test_replay_cmd.py). Re-record ONLY after a deliberate change of a law's output,
# and say so in the commit message: the replay check exists to catch the undeliberate ones.
set -euo pipefail
cd "$(dirname "$0")/.."
for spec in "rv_roll rv_roll_const_q 0.4" "rollout rollout_normal 2.3"; do
  set -- $spec
  out="tests/data/replay/$1"
  rm -rf "$out"
  .venv/bin/hil run "$2" --duration "$3" --no-plots --mavlink none --out "$out" >/dev/null || true
  # keep only what replay reads
  find "$out" -type f ! -name can.log ! -name summary.json ! -name fsw_stats.json ! -name coefficients.py -delete
  echo "recorded $out ($(du -sh "$out" | cut -f1))"
done

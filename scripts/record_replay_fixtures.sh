#!/usr/bin/env bash
# Record the small reference runs that `hil replay` checks every build against (CI:
# tests/tools/test_replay_cmd.py), one per app: `scripts/record_replay_fixtures.sh [APP ...]`
# (default: every app). Re-record ONLY after a deliberate change of a law's output, and say so
# in the commit message: the replay check exists to catch the undeliberate ones.
# Durations: short (small files in the repo), long enough to cross a mode change where the app
# has one early (rollout: touchdown to nose-wheel steering at 2.3 s).
set -euo pipefail
cd "$(dirname "$0")/.."
declare -A SPEC=([rv_roll]="rv_roll_const_q 0.4" [rollout]="rollout_normal 2.3" [spin]="spin_2hz 0.4"
                 [mrv]="mrv_nominal 0.4")
apps=("$@")
[ ${#apps[@]} -gt 0 ] || apps=(rv_roll rollout spin mrv)
for app in "${apps[@]}"; do
  [ -n "${SPEC[$app]:-}" ] || { echo "record_replay_fixtures: no reference run for app $app" >&2; exit 2; }
  set -- ${SPEC[$app]}
  out="tests/data/replay/$app"
  rm -rf "$out"
  .venv/bin/hil run "$1" --duration "$2" --no-plots --mavlink none --out "$out" >/dev/null || true
  # keep only what replay reads
  find "$out" -type f ! -name can.log ! -name summary.json ! -name fsw_stats.json ! -name coefficients.py -delete
  echo "recorded $out ($(du -sh "$out" | cut -f1))"
done

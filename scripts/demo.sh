#!/usr/bin/env bash
# Quick start 1: set up, then fly Figure 22 closed-loop over the default transport
# (two processes on localbus, telemetry to udpout:127.0.0.1:14550). Extra args go to `hil run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/hil run rv_roll_fig22 --out runs/quickstart-fig22 "$@"

#!/usr/bin/env bash
# The main job behind `make run`: the whole twin on the fp6 default, then the comparison report.
#   tools/run_twin.sh [RUN_DIR] [DURATION_S]
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
RUN_DIR="${1:-runs/fp6}"
DURATION="${2:-20}"
TWIN="$REPO/.venv/bin/roadheader-twin"
mkdir -p "$RUN_DIR"
"$TWIN" simulate --condition fp6 --duration "$DURATION" --seed 1 --out "$RUN_DIR"

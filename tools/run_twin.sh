#!/usr/bin/env bash
# The main job behind `make run`: the whole twin on the fp6 default over real DDS, recorded, then compared.
#   tools/run_twin.sh [RUN_DIR] [DURATION_S]
# 1. `roadheader-twin up --mode fast --record RUN_DIR`: load_generator, rotor_simulator and
#    virtual_accelerometer as separate processes (lock-step, nothing lost) and the recorder -> RUN_DIR/bag/
# 2. `roadheader-twin compare RUN_DIR/bag --reference paper` -> RUN_DIR/report/report.html and stats.json
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
RUN_DIR="${1:-runs/fp6}"
DURATION="${2:-20}"
TWIN="$REPO/.venv/bin/roadheader-twin"
if [[ -e "$RUN_DIR/bag" ]]; then
  stamp="$(date +%Y%m%d-%H%M%S)"
  echo "run_twin.sh: $RUN_DIR/bag exists; keeping it as $RUN_DIR/bag.$stamp" >&2
  mv "$RUN_DIR/bag" "$RUN_DIR/bag.$stamp"
fi
mkdir -p "$RUN_DIR"
"$TWIN" up --condition fp6 --duration "$DURATION" --seed 1 --mode fast --record "$RUN_DIR"
"$TWIN" compare "$RUN_DIR/bag" --reference paper --out "$RUN_DIR/report"
echo "run_twin.sh: bag $RUN_DIR/bag, report $RUN_DIR/report/report.html" >&2

#!/usr/bin/env bash
# The main job behind `make run`: the twin of the measured machine over real DDS, recorded, then compared.
#   tools/run_twin.sh [RUN_DIR] [DURATION_S] [CONDITION]
# CONDITION defaults to fp6_paper (config/fp6_paper.yaml: fp6 with the shell and the impact loads calibrated
# to the paper's Table 2; its provenance block says how); `fp6` runs the MODEL.md default instead.
# 1. `roadheader-twin up --mode fast --record RUN_DIR`: load_generator, rotor_simulator and
#    virtual_accelerometer as separate processes (lock-step, nothing lost) and the recorder -> RUN_DIR/bag/
# 2. `roadheader-twin compare RUN_DIR/bag --reference paper` -> RUN_DIR/report/report.html and stats.json:
#    the shell channels against Table 2/3, the condition and how it was made
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
RUN_DIR="${1:-runs/fp6_paper}"
DURATION="${2:-20}"
CONDITION="${3:-fp6_paper}"
TWIN="$REPO/.venv/bin/roadheader-twin"
if [[ -e "$RUN_DIR/bag" ]]; then
  stamp="$(date +%Y%m%d-%H%M%S)"
  echo "run_twin.sh: $RUN_DIR/bag exists; keeping it as $RUN_DIR/bag.$stamp" >&2
  mv "$RUN_DIR/bag" "$RUN_DIR/bag.$stamp"
fi
mkdir -p "$RUN_DIR"
"$TWIN" up --condition "$CONDITION" --duration "$DURATION" --seed 1 --mode fast --record "$RUN_DIR"
"$TWIN" compare "$RUN_DIR/bag" --reference paper --out "$RUN_DIR/report"
echo "run_twin.sh: bag $RUN_DIR/bag, report $RUN_DIR/report/report.html" >&2

#!/usr/bin/env bash
# Set up everything the twin needs, from scratch or incrementally (idempotent; a second run takes seconds):
#   1. .venv/ at the repository root (python3 -m venv),
#   2. every pinned Python dependency of requirements.txt (ROS 2 Kilted as ros-* wheels included),
#   3. the roadheader_twin_msgs interface package built with CMake into the venv (tools/build_interfaces.sh),
#   4. roadheader_twin itself, editable, with its console scripts and the ament layout
#      (share/ament_index, share/roadheader_twin, lib/roadheader_twin/<node>) linked into the venv,
#   5. the dashboard page's plotting library (uPlot, from the npm registry: tools/vendor_uplot.sh) and, for its
#      browser test, Chromium from Debian when no chromium is on PATH (apt-get, as root; skipped otherwise).
# env: PYTHON (interpreter for the venv, default python3)
set -euo pipefail

PROG=setup_env.sh
die() { echo "$PROG: error: $*" >&2; exit 1; }
say() { echo "$PROG: $*" >&2; }

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$REPO/.venv"
PY="${PYTHON:-python3}"
cd "$REPO"

command -v "$PY" >/dev/null || die "$PY not found: install Python 3.11"
"$PY" -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)' \
  || die "$PY is $("$PY" -V 2>&1); the ROS 2 Kilted wheels need Python 3.11"
command -v cmake >/dev/null || die "cmake not found (apt-get install cmake); needed to build msg_defs/"
command -v c++ >/dev/null || die "a C++ compiler is needed to build msg_defs/ (apt-get install g++)"

if [[ ! -x "$VENV/bin/python" ]]; then
  say "creating $VENV"
  "$PY" -m venv "$VENV"
fi

stamp_of() { cat "$@" 2>/dev/null | sha256sum | cut -c1-16; }

REQ_STAMP="$VENV/.requirements.sha"
want=$(stamp_of requirements.txt)
if [[ "$(cat "$REQ_STAMP" 2>/dev/null)" != "$want" ]]; then
  say "installing requirements.txt into $VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade "pip==26.0.1" \
    || "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements.txt
  echo "$want" > "$REQ_STAMP"
else
  say "requirements up to date"
fi

bash tools/build_interfaces.sh

PKG_STAMP="$VENV/.roadheader_twin.sha"
want=$(stamp_of setup.py setup.cfg package.xml)
if [[ "$(cat "$PKG_STAMP" 2>/dev/null)" != "$want" ]] || [[ ! -x "$VENV/bin/roadheader-twin" ]]; then
  say "installing roadheader_twin (editable) into $VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
  echo "$want" > "$PKG_STAMP"
fi
"$VENV/bin/python" tools/link_ament_layout.py "$VENV" >/dev/null
bash tools/vendor_uplot.sh
if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null; then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    say "installing chromium (Debian) for the dashboard page test"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null \
      || say "warning: apt-get install chromium failed; the page test will be skipped"
  else
    say "no chromium on PATH and not root: the dashboard page test will be skipped"
  fi
fi
# warm numba's cache (__pycache__/*.nbi, *.nbc) for every kernel variant (default and shell) so a fresh clone's
# first run does not compile in a node (docs/BENCHMARKS.md: a few seconds for the default, more for the shell)
"$VENV/bin/python" -c 'from roadheader_twin.core.model.warmup import compile_all_kernels as k; k()'
say "ready: $VENV (roadheader-twin $("$VENV/bin/python" -c 'import roadheader_twin; print(roadheader_twin.__version__)'))"

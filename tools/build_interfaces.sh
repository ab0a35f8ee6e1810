#!/usr/bin/env bash
# Build the ROS 2 interface package msg_defs/ (roadheader_twin_msgs) with plain CMake and install it into
# the project's venv, which holds ROS 2 Kilted from PyPI wheels. After this,
# `from roadheader_twin_msgs.msg import AccelerationBlock` works in the venv's python.
#
# usage: tools/build_interfaces.sh [--force] [--clean] [--uninstall]
#   --force      rebuild and reinstall even if the installed package is up to date
#   --clean      remove the build dir first (a from-scratch build; implies --force)
#   --uninstall  remove the installed files listed in the build dir's install_manifest.txt, then exit
# env: ROADHEADER_VENV  the venv / install prefix (default: <repo>/.venv)
#
# Does nothing (one line, exit 0) when the install stamp is newer than every input: msg_defs/msg/*.msg,
# msg_defs/package.xml, msg_defs/CMakeLists.txt, this script and tools/rosidl_wheel_include_fix.cmake.
# In a real ROS 2 install, build msg_defs/ with `colcon build` instead; see docs/interfaces.md.
set -euo pipefail

PROG=build_interfaces.sh
die() { echo "$PROG: error: $*" >&2; exit 1; }

FORCE=0
CLEAN=0
UNINSTALL=0
for arg in "$@"; do
  case "$arg" in
    --force) FORCE=1 ;;
    --clean) CLEAN=1; FORCE=1 ;;
    --uninstall) UNINSTALL=1 ;;
    -h|--help) sed -n '2,13s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) die "unknown argument '$arg' (try --help)" ;;
  esac
done

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SCRIPT="$REPO/tools/build_interfaces.sh"
FIX_CMAKE="$REPO/tools/rosidl_wheel_include_fix.cmake"
PKG=roadheader_twin_msgs
SRC="$REPO/msg_defs"
BUILD="$REPO/.build/$PKG"
VENV="${ROADHEADER_VENV:-$REPO/.venv}"
PYTHON="$VENV/bin/python3"
STAMP="$VENV/share/$PKG/build_interfaces.stamp"
INDEX_ENTRY="$VENV/share/ament_index/resource_index/packages/$PKG"

[[ -x "$PYTHON" ]] || die "no python at $PYTHON (create the venv with tools/setup_env.sh or set ROADHEADER_VENV)"
[[ -f "$SRC/CMakeLists.txt" && -f "$SRC/package.xml" ]] || die "$SRC is not a package (CMakeLists.txt/package.xml missing)"
[[ -f "$FIX_CMAKE" ]] || die "missing $FIX_CMAKE"
[[ -d "$VENV/share/rosidl_default_generators" ]] || die "rosidl_default_generators not in $VENV (pip install -r requirements.txt)"
command -v cmake >/dev/null || die "cmake not found on PATH"

mkdir -p "$BUILD"

# One build at a time: tests and engineers may call this concurrently.
exec 9>"$REPO/.build/$PKG.lock"
flock 9 || die "cannot lock $REPO/.build/$PKG.lock"

if (( UNINSTALL )); then
  [[ -f "$BUILD/install_manifest.txt" ]] || die "nothing to uninstall: no $BUILD/install_manifest.txt"
  n=0
  while IFS= read -r f || [[ -n "$f" ]]; do
    if [[ -e "$f" || -L "$f" ]]; then rm -f -- "$f"; n=$((n + 1)); fi
  done < "$BUILD/install_manifest.txt"
  rm -f "$STAMP"
  rm -rf "$VENV/lib/python3."*/site-packages/"$PKG" "$VENV/lib/python3."*/site-packages/"$PKG"-*.egg-info
  for d in "$VENV/share/$PKG" "$VENV/include/$PKG"; do
    if [[ -d "$d" ]]; then find "$d" -depth -type d -empty -delete; fi
  done
  echo "$PROG: removed $n installed files of $PKG from $VENV"
  exit 0
fi

inputs=("$SRC"/msg/*.msg "$SRC/package.xml" "$SRC/CMakeLists.txt" "$SCRIPT" "$FIX_CMAKE")

up_to_date() {
  [[ -f "$STAMP" && -f "$INDEX_ENTRY" ]] || return 1
  compgen -G "$VENV/lib/python3.*/site-packages/$PKG/msg/__init__.py" >/dev/null || return 1
  local f
  for f in "${inputs[@]}"; do
    [[ "$f" -nt "$STAMP" ]] && return 1
  done
  return 0
}

if (( ! FORCE )) && up_to_date; then
  echo "$PROG: $PKG is up to date in $VENV"
  exit 0
fi

if (( CLEAN )); then
  rm -rf "$BUILD"
  mkdir -p "$BUILD"
fi

LOG="$BUILD/build_interfaces.log"
: > "$LOG"
fail() {
  echo "--- last lines of $LOG:" >&2
  tail -n 25 "$LOG" >&2
  die "$1 failed (full log: $LOG)"
}

GENERATOR=()
if [[ ! -f "$BUILD/CMakeCache.txt" ]] && command -v ninja >/dev/null; then
  GENERATOR=(-G Ninja)
fi

# Only the venv: no /opt/ros underlay may leak in.
export AMENT_PREFIX_PATH="$VENV"
export CMAKE_PREFIX_PATH="$VENV"
export PATH="$VENV/bin:$PATH"

start=$SECONDS
cmake -S "$SRC" -B "$BUILD" "${GENERATOR[@]}" \
  -DCMAKE_BUILD_TYPE=Release \
  -DBUILD_TESTING=OFF \
  -DCMAKE_INSTALL_PREFIX="$VENV" \
  -DCMAKE_PREFIX_PATH="$VENV" \
  -DPython3_EXECUTABLE="$PYTHON" \
  -DCMAKE_PROJECT_INCLUDE="$FIX_CMAKE" >>"$LOG" 2>&1 || fail "cmake configure"
cmake --build "$BUILD" --parallel "$(nproc 2>/dev/null || echo 2)" >>"$LOG" 2>&1 || fail "cmake build"
cmake --install "$BUILD" >>"$LOG" 2>&1 || fail "cmake install"

[[ -f "$INDEX_ENTRY" ]] || die "installed, but the ament index entry $INDEX_ENTRY is missing"
"$PYTHON" -c "
from roadheader_twin_msgs.msg import AccelerationBlock, ChannelInfo, CuttingLoad, RotorState
AccelerationBlock(channels=[ChannelInfo(name='x')], data=[0.0])
" >>"$LOG" 2>&1 || fail "import check of the installed $PKG"

touch "$STAMP"
echo "$PROG: built and installed $PKG into $VENV in $((SECONDS - start)) s"

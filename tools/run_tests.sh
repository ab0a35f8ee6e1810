#!/usr/bin/env bash
# The test command behind `make test` (and .ci/run): lint, type-check, then the whole suite.
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO"
VENV="$REPO/.venv"
echo "== ruff"
"$VENV/bin/ruff" check .
echo "== mypy (strict on the core)"
"$VENV/bin/mypy"
echo "== pytest"
"$VENV/bin/python" -m pytest -q -p no:cacheprovider "$@"

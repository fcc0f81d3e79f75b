#!/usr/bin/env bash
# Install ISANA console with its dev extra, then run ruff, mypy and the default (fast) test suite.
# Extra arguments go to pytest (e.g. `-m slow` for the long soaks and fuzz runs).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --dev
echo "== ruff check" >&2
.venv/bin/ruff check .
echo "== mypy" >&2
.venv/bin/mypy isana isana_tui
echo "== pytest" >&2
set +e
.venv/bin/python -m pytest "$@"
status=$?
set -e
if [ "$status" -eq 5 ]; then
  echo "run-tests: pytest collected no tests; that is a failure" >&2
  exit 1
fi
exit "$status"

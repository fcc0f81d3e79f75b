#!/usr/bin/env bash
# Install ISANA console and open the trainer on the embedded demo building.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec .venv/bin/isana "$@"

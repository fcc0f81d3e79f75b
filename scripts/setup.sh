#!/usr/bin/env bash
# Install what ISANA console needs on a fresh Debian machine with Python 3.11:
# system packages (espeak-ng, sox, pulseaudio, speech-dispatcher, tmux, the Fenrir screen reader for
# the accessibility tests, a CJK font for map rendering; flite for the voice tests with --dev) when missing, then a virtual environment
# in .venv with the project (and its dev extra with --dev). A second run installs nothing unless
# pyproject.toml (or this script) changed: a stamp in .venv records what was installed.
set -euo pipefail
cd "$(dirname "$0")/.."

want_dev=0
[ "${1:-}" = "--dev" ] && want_dev=1

packages=(espeak-ng sox pulseaudio speech-dispatcher speech-dispatcher-espeak-ng tmux fenrir fonts-wqy-zenhei)
# the voice tests also speak with flite's voices (diphone and statistical voices made from
# recordings of people), a second synthesizer beside espeak-ng's formant voices
[ "$want_dev" -eq 1 ] && packages+=(flite)
missing=()
for pkg in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup: installing system packages: ${missing[*]}" >&2
  $sudo_cmd apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

python=${PYTHON:-python3.11}
command -v "$python" >/dev/null 2>&1 || python=python3
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $($python --version)" >&2
  "$python" -m venv .venv
fi
stamp_file=.venv/.isana-install-stamp
want_stamp="dev=$want_dev $(cat pyproject.toml scripts/setup.sh | sha256sum | cut -d' ' -f1)"
have_stamp=$(cat "$stamp_file" 2>/dev/null || true)
# a dev install also serves the demo; a plain one does not serve the tests
if [ "$have_stamp" = "$want_stamp" ] || { [ "$want_dev" -eq 0 ] && [ "$have_stamp" = "dev=1 ${want_stamp#dev=0 }" ]; }; then
  exit 0
fi
echo "setup: installing the project into .venv (pyproject.toml changed or first run)" >&2
.venv/bin/python -m pip install -q --upgrade pip >/dev/null 2>&1 || true
if [ "$want_dev" -eq 1 ]; then
  .venv/bin/python -m pip install -q -e '.[dev]'
else
  .venv/bin/python -m pip install -q -e .
fi
echo "$want_stamp" > "$stamp_file"

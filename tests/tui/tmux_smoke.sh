#!/usr/bin/env bash
# A manual smoke test of the app in a real terminal through tmux: start, press w, read the
# screen, quit. Prints the screen after each step; exits non-zero when something is missing.
set -euo pipefail
cd "$(dirname "$0")/../.."
isana=${ISANA:-.venv/bin/isana}
session=isana-smoke-$$
tmux new-session -d -s "$session" -x 100 -y 40 "$isana --no-speech; echo EXIT=\$?; sleep 5"
trap 'tmux kill-session -t "$session" 2>/dev/null || true' EXIT
for _ in $(seq 1 60); do
  tmux capture-pane -p -t "$session" | grep -q "Mode: Idle" && break
  sleep 0.5
done
tmux capture-pane -p -t "$session"
tmux send-keys -t "$session" w
sleep 1.5
screen=$(tmux capture-pane -p -t "$session")
echo "$screen"
echo "$screen" | grep -q "Said: You are" || { echo "smoke: no 'You are' answer" >&2; exit 1; }
tmux send-keys -t "$session" C-q
sleep 2
tmux capture-pane -p -t "$session" | grep -q "EXIT=0" || { echo "smoke: ctrl+q did not exit 0" >&2; exit 1; }
echo "smoke: ok"

#!/usr/bin/env bash
# Start the Dexter suite: every node console script that is installed in the venv
# (dexter_driver, dexter_planner, dexter_controller), each in the background. Runs until
# Ctrl-C (or SIGTERM), or until one node exits; then stops all of them.
#
#   VENV=/path/to/.venv scripts/run_suite.sh [extra ROS args passed to every node...]
#
# Extra arguments are passed to every node, e.g. `--ros-args -p mode:=fast`.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${VENV:-$here/.venv}"
NODES=(dexter_driver dexter_planner dexter_controller)
STOP_TIMEOUT="${STOP_TIMEOUT:-5}"   # s to wait after SIGTERM before SIGKILL

# DDS traffic stays on loopback unless the user says otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

pids=()
names=()
for n in "${NODES[@]}"; do
  exe="$VENV/bin/$n"
  if [[ -x "$exe" ]]; then
    "$exe" "$@" &
    pids+=("$!")
    names+=("$n")
    echo "run_suite: started $n (pid $!)"
  else
    echo "run_suite: $n not installed, skipped"
  fi
done

if [[ ${#pids[@]} -eq 0 ]]; then
  echo "run_suite: no node console script found in $VENV/bin" >&2
  exit 1
fi

stopping=0
stop_all() {
  [[ $stopping -eq 1 ]] && return
  stopping=1
  # Background jobs of a non-interactive shell ignore SIGINT, so send SIGTERM
  # (rclpy shuts down cleanly on it), then SIGKILL whatever is left.
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  local deadline=$((SECONDS + STOP_TIMEOUT))
  for p in "${pids[@]}"; do
    while kill -0 "$p" 2>/dev/null && [[ $SECONDS -lt $deadline ]]; do sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  wait 2>/dev/null || true
}

trap 'echo "run_suite: stopping"; stop_all; exit 130' INT
trap 'echo "run_suite: stopping"; stop_all; exit 143' TERM
trap 'stop_all' EXIT

echo "run_suite: ${names[*]} running; Ctrl-C stops all"
rc=0
wait -n "${pids[@]}" || rc=$?
for i in "${!pids[@]}"; do
  if ! kill -0 "${pids[$i]}" 2>/dev/null; then
    echo "run_suite: ${names[$i]} exited (status $rc); stopping the others" >&2
  fi
done
stop_all
exit "$rc"

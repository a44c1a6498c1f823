#!/usr/bin/env bash
# Install what is missing, then run the whole test suite. Extra arguments go to pytest instead.
#
# The whole suite runs in two passes: tests/unit and tests/node on two pytest-xdist workers (a
# file's tests stay on one worker; each worker has a DDS domain of its own, tests/conftest.py),
# then tests/graph alone, because the two-robot graph needs both cores to keep its real-time
# factor. Both passes run; the exit status is the first failing one's. Ctrl-C or SIGTERM stops
# the pass under way as a Ctrl-C in its terminal would (pytest tears its tests down) and skips
# the rest.
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$top/scripts/bootstrap.sh"
cd "$top"

# Job control: pytest runs in a process group of its own, which gets exactly one SIGINT from
# the traps below, whoever the signal came from.
set -m
child=""
stopped=""
trap 'stopped=130; [ -z "$child" ] || kill -INT -- "-$child" 2>/dev/null || true' INT
trap 'stopped=143; [ -z "$child" ] || kill -INT -- "-$child" 2>/dev/null || true' TERM

pass() {
  [ -z "$stopped" ] || return "$stopped"
  .venv/bin/python -m pytest "$@" &
  child=$!
  local s=0
  # wait returns early when a trapped signal arrives; wait again until pytest has ended.
  while :; do
    wait "$child" && { s=0; break; } || s=$?
    kill -0 "$child" 2>/dev/null || break
  done
  child=""
  return "$s"
}

status=0
if [ $# -gt 0 ]; then
  pass "$@" || status=$?
else
  pass -n "${PLAYMATES_TEST_WORKERS:-2}" --dist loadfile tests/unit tests/node || status=$?
  pass tests/graph || { s=$?; [ "$status" -ne 0 ] || status=$s; }
fi
[ -z "$stopped" ] || exit "$stopped"
exit "$status"

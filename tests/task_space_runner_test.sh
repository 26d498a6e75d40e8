#!/usr/bin/env bash
# The 3-D example end to end, short (issue 16): tools/runner/task_space_runner.py writes CSV
# demonstrations of the two 3-D tasks, imports them with ilogmr-recorder --task-space, runs
# ilogmr-sim3d and ilogmr-controller in lockstep on a udpm port of its own (7792), reproduces 3
# in-area runs per task and must print the table with at least 2 of 3 successes per task
# (the full figure: --runs 10, README / tools/runner/README.md).
set -euo pipefail
: "${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
T=$(mktemp -d /tmp/ilogmr-task-space-runner.XXXXXX)
trap 'rm -rf "$T"' EXIT
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/runner/task_space_runner.py" --build "$ILOGMR_BUILD" --runs 3 --port 7792 \
  --out "$T" --min-success 0.66 | tee "$T/table.txt"
grep -q "^| reach (hand-cup) |" "$T/table.txt"
grep -q "^| circle (hand-start) |" "$T/table.txt"

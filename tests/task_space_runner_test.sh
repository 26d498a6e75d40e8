#!/usr/bin/env bash
# The 3-D example end to end, short (issue 16): tools/runner/task_space_runner.py writes CSV
# demonstrations of the two 3-D tasks, imports them with ilogmr-recorder --task-space, runs
# ilogmr-sim3d and ilogmr-controller in lockstep on a udpm port of its own (7792), reproduces 3
# in-area runs per task and must print the table with the circle done 3 of 3 times (lockstep: the
# same trajectories on any machine) and the reach at least 2 of 3 (seed 1, 10 demonstrations per task:
# 9 of 10 over --runs 10, one of these 3 plunging below the "from above" line: tools/runner/EXPERIMENTS.md
# 2026-12-23, the stable end). The framing weights are not asserted: the runner averages them over
# statuses sampled on the wall clock.
set -euo pipefail
: "${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
T=$(mktemp -d /tmp/ilogmr-task-space-runner.XXXXXX)
trap 'rm -rf "$T"' EXIT
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/runner/task_space_runner.py" --build "$ILOGMR_BUILD" --runs 3 --port 7792 \
  --out "$T" | tee "$T/table.txt"
grep -q "^| reach (hand-cup) | [23] / 3 " "$T/table.txt"
grep -q "^| circle (hand-start) | 3 / 3 " "$T/table.txt"
# The two-object scene through the same processes (2-D, sim3d --task-space two_objects.json), port
# 7793: both reaches 2 of 2 (with the stable end every seed measured gives 90-100 % over 10 runs).
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/runner/task_space_runner.py" --build "$ILOGMR_BUILD" --scene two_objects \
  --runs 2 --port 7793 --out "$T/two" | tee "$T/two.txt"
grep -q "^| reach_a (hand-a) | 2 / 2 " "$T/two.txt"
grep -q "^| reach_b (hand-b) | 2 / 2 " "$T/two.txt"

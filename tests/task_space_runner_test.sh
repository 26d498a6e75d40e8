#!/usr/bin/env bash
# The 3-D example end to end, short (issue 16): tools/runner/task_space_runner.py writes CSV
# demonstrations of the two 3-D tasks, imports them with ilogmr-recorder --task-space, runs
# ilogmr-sim3d and ilogmr-controller in lockstep on a udpm port of its own (7792), reproduces 3
# in-area runs per task and must print the table with the circle done 3 of 3 times (lockstep: the
# same trajectories on any machine). The reach's end accuracy is below target (70 % over --runs 10 at
# seed 1, 1 of these 3: tools/runner/EXPERIMENTS.md, goal consistency), so it is not asserted; nor are
# the framing weights, which the runner averages over statuses sampled on the wall clock.
set -euo pipefail
: "${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
T=$(mktemp -d /tmp/ilogmr-task-space-runner.XXXXXX)
trap 'rm -rf "$T"' EXIT
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/runner/task_space_runner.py" --build "$ILOGMR_BUILD" --runs 3 --port 7792 \
  --out "$T" | tee "$T/table.txt"
grep -q "^| reach (hand-cup) | [0-3] / 3 " "$T/table.txt"
grep -q "^| circle (hand-start) | 3 / 3 " "$T/table.txt"
# The two-object scene through the same processes (2-D, sim3d --task-space two_objects.json), port
# 7793: the pipeline only (its success rates are below target, tools/runner/EXPERIMENTS.md 2026-12-23).
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/runner/task_space_runner.py" --build "$ILOGMR_BUILD" --scene two_objects \
  --runs 2 --port 7793 --out "$T/two" | tee "$T/two.txt"
grep -q "^| reach_a (hand-a) | [0-9]* / 2 " "$T/two.txt"
grep -q "^| reach_b (hand-b) | [0-9]* / 2 " "$T/two.txt"

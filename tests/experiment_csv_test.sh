#!/usr/bin/env bash
# Teaching from someone else's CSV: the test writes its own demonstrations (not produced by the
# teacher: its own reach paths, 50 Hz, labels and a time offset of its own), runs
# ilogmr-experiment --demos on them, and checks that the controller reproduces the task.
set -euo pipefail
: "${ILOGMR_BIN:?}" "${ILOGMR_SOURCE:?}" "${ILOGMR_PYTHON:?}"
"$ILOGMR_SOURCE/tools/lib/multicast-route" || true
out=$(mktemp -d /tmp/ilogmr-experiment-csv.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$ILOGMR_PYTHON" - "$out/mouse.csv" <<'PY'
import math, random, sys
# Five "move the hand to the object" demonstrations, object in the upper-left task square
# (centre (-0.30, 1.05), half-size 0.06), start in the central square (centre (0, 0.75), half 0.08).
rnd = random.Random(11)
rows = ["# recorded with a mouse by someone else", "demo,t,hand_x,hand_y,object_x,object_y"]
for k in range(5):
    sx, sy = rnd.uniform(-0.07, 0.07), 0.75 + rnd.uniform(-0.07, 0.07)
    ox, oy = -0.30 + rnd.uniform(-0.05, 0.05), 1.05 + rnd.uniform(-0.05, 0.05)
    T = rnd.uniform(1.6, 2.2)                     # [s] movement, then a 0.4 s hold
    bow = rnd.uniform(-0.04, 0.04)                # a slight curve
    t0 = 12.5 + 10 * k                            # the recorder's clock, not zero-based
    n = int((T + 0.4) * 50)
    for i in range(n + 1):
        t = i / 50.0
        s = min(t / T, 1.0)
        m = 10 * s**3 - 15 * s**4 + 6 * s**5      # minimum jerk
        px = sx + (ox - sx) * m - bow * math.sin(math.pi * m) * (oy - sy)
        py = sy + (oy - sy) * m + bow * math.sin(math.pi * m) * (ox - sx)
        rows.append("mouse-%c,%.4f,%.6f,%.6f,%.6f,%.6f" % ("ABCDE"[k], t0 + t, px, py, ox, oy))
open(sys.argv[1], "w").write("\n".join(rows) + "\n")
PY
"$ILOGMR_BIN/ilogmr-experiment" --demos "$out/mouse.csv" --quick --in-area-runs 4 --out "$out/res" --seed 5 --no-plots
"$ILOGMR_PYTHON" - "$out/res" <<'PY'
import csv, json, math, sys
out = sys.argv[1]
r = json.load(open(out + "/results.json"))
assert r["demonstrations"]["count"] == 5, r["demonstrations"]
assert list(r["demonstrations"]["per_task"].keys()) == ["1"]
demos = list(csv.DictReader(open(out + "/demonstrations.csv")))
assert len({d["run"] for d in demos}) == 5
assert all(d["task"] == "1" for d in demos)
ia = r["in_area"]["1"]
assert ia["runs"] == 4, ia
runs = [x for x in csv.DictReader(open(out + "/runs.csv")) if x["condition"] == "in_area"]
reached = 0
for x in runs:
    assert int(x["commands_valid"]) >= 0.9 * int(x["steps"]), x   # the controller drove every run
    d0 = math.hypot(float(x["start_x"]) - float(x["object_x"]), float(x["start_y"]) - float(x["object_y"]))
    reached += float(x["final_distance"]) < d0 / 2   # at most half of the initial distance left
# The controller reproduces the CSV's task: most runs end nearer the object than half the way.
# (The task's success rate is the experiment's result, reported, not asserted here.)
assert reached >= len(runs) / 2, (reached, len(runs))
print("experiment csv test: ok, %d of %d runs reached the object, in-area success %.0f %%" % (
    reached, len(runs), 100 * ia["success_rate"]))
PY

#!/usr/bin/env bash
# End-to-end: ilogmr-experiment --quick with the real processes over udpm; checks that every
# output is written and that the results are those of working reproductions.
set -euo pipefail
: "${ILOGMR_BIN:?}" "${ILOGMR_SOURCE:?}" "${ILOGMR_PYTHON:?}"
"$ILOGMR_SOURCE/tools/lib/multicast-route" || true
out=$(mktemp -d /tmp/ilogmr-experiment-quick.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$ILOGMR_BIN/ilogmr-experiment" --quick --out "$out" --seed 3 --jobs 2 --python "$ILOGMR_PYTHON"
for f in results.json results.md demonstrations.csv reproductions.csv runs.csv weights.csv \
         fig05_demonstrations.png fig06_degradation.png fig07_task1.png fig08_task2.png fig09_task3.png \
         fig10_task4.png fig11_framings_vs_none.png fig12_two_demos.png framing_weights.png; do
  [[ -s "$out/$f" ]] || { echo "missing or empty: $f"; exit 1; }
done
"$ILOGMR_PYTHON" - "$out" <<'PY'
# Checks of the plumbing and of task-relevant behaviour. The paper's targets are not asserted here:
# they are the experiment's result (results.md), not a property of the code.
import csv, json, math, sys
from collections import defaultdict
import numpy as np
out = sys.argv[1]
r = json.load(open(out + "/results.json"))
header = "run,condition,task,step,t,hand_x,hand_y,start_x,start_y,object_x,object_y"
for name in ("demonstrations.csv", "reproductions.csv"):
    assert open(f"{out}/{name}").readline().strip() == header, name

def trajectories(name):
    tr = defaultdict(lambda: {"hand": [], "t": [], "start": None, "object": None, "task": 0, "condition": ""})
    for row in csv.DictReader(open(f"{out}/{name}")):
        t = tr[int(row["run"])]
        t["hand"].append((float(row["hand_x"]), float(row["hand_y"])))
        t["t"].append(float(row["t"]))
        t["start"] = np.array((float(row["start_x"]), float(row["start_y"])))
        t["object"] = np.array((float(row["object_x"]), float(row["object_y"])))
        t["task"], t["condition"] = int(row["task"]), row["condition"]
    for t in tr.values():
        t["hand"], t["t"] = np.array(t["hand"]), np.array(t["t"])
    return tr

demos, repro = trajectories("demonstrations.csv"), trajectories("reproductions.csv")
assert len(demos) == 20 and sorted({d["task"] for d in demos.values()}) == [1, 2, 3, 4]
assert r["demonstrations"]["count"] == 20
per_task = r["demonstrations"]["per_task"]
for task in "1234":
    ia = r["in_area"][task]
    assert ia["runs"] == 3 and len(ia["mean_framing_weights"]) == 3, ia
    assert abs(sum(ia["mean_framing_weights"]) - 1) < 1e-3, ia
    assert r["outside"][task]["runs"] == 2
    assert len(r["degradation"][task]["levels"]) == 2          # only this task, all four
runs = list(csv.DictReader(open(out + "/runs.csv")))
assert len(runs) == len(repro) == 3 * 4 + 2 * 4 + 2 * 4 + 2 * 2 + 2 * 2
for x in runs:
    t = repro[int(x["run"])]
    steps = per_task[x["task"]]["reproduction_steps"]
    assert int(x["steps"]) == steps == len(t["hand"]), x          # the fixed duration, every state kept
    assert int(x["commands_valid"]) >= 0.9 * steps, x              # the controller drove the run
    assert np.linalg.norm(t["hand"][0] - t["start"]) < 0.01, x     # the scene reset applied
    assert np.sum(np.linalg.norm(np.diff(t["hand"], axis=0), axis=1)) > 0.05, x  # the hand moved
    # The reversals (runs.csv) recounted from the path: ticks whose step turns back on the previous
    # one (cos < -0.5, both at least 0.03 m/s).
    s, dt = np.diff(t["hand"], axis=0), np.diff(t["t"])
    n = np.linalg.norm(s, axis=1)
    fast = (n[1:] >= 0.03 * dt[1:]) & (n[:-1] >= 0.03 * dt[:-1])
    back = np.sum(s[1:] * s[:-1], axis=1) < -0.5 * n[1:] * n[:-1]
    assert abs(int(x["reversals"]) - int(np.sum(fast & back))) <= 1, x  # the CSV rounds to 1 um
    assert int(x["reversals"]) < 10, x                             # no command flipping tick by tick

# Task-relevant: in-area reproductions are closer to the demonstrations (the experiment's error)
# than a hand that stays at its start would be.
frame = {1: "object", 2: "start", 3: "object", 4: "robot"}
def rel(t, f):
    return t["hand"] - (t[f] if f != "robot" else 0)
def frozen_error(t):
    task = t["task"]
    f = frame[task]
    p = rel({"hand": t["start"][None, :], "start": t["start"], "object": t["object"]}, f)[0]
    best = min(np.mean(np.linalg.norm(rel(d, f) - p, axis=1)) for d in demos.values() if d["task"] == task)
    return best / per_task[str(task)]["size_m"]
ia_runs = [x for x in runs if x["condition"] == "in_area"]
errors = [float(x["error"]) for x in ia_runs]
frozen = [frozen_error(repro[int(x["run"])]) for x in ia_runs]
assert np.median(errors) < 0.5 * np.median(frozen), (np.median(errors), np.median(frozen))
assert sum(int(x["success"]) for x in ia_runs) >= 3, "fewer than 3 of 12 in-area reproductions succeeded"
assert r["framings_vs_none"]["framings"]["runs"] == 2 and r["framings_vs_none"]["no_framings"]["runs"] == 2
assert r["fig12"]["alike"]["reproduction"]["runs"] == 2 and r["fig12"]["distinct"]["reproduction"]["runs"] == 2
assert r["timing"]["bus_round_trip_us"]["samples"] > 1000
# Each run's worst tick in the controller's thread CPU time (from its statuses: 0 for a run too short
# to get one on a fast machine), and the experiment's figure is their max.
cpu = [float(x["tick_cpu_max_us"]) for x in runs]
assert max(cpu) > 0 and min(cpu) >= 0, cpu
three = max(float(x["tick_cpu_max_us"]) for x in runs if x["condition"] != "no_framings")
assert abs(three - r["timing"]["controller_tick_us"]["cpu_episode_max"]) < 1, (three, r["timing"]["controller_tick_us"])
print("experiment quick test: ok; in-area median error %.3f vs %.3f for a hand that stays at its start" % (
    np.median(errors), np.median(frozen)))
PY

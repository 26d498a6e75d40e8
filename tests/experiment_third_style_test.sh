#!/usr/bin/env bash
# Teaching from a third, independent demonstrator: tests/experiment_third_style_demos.py draws
# its own shapes of the six tasks (not the teacher's), 3 demonstrations each, shuffled, 100 Hz.
# The test checks the CSV itself, runs ilogmr-experiment --demos on it and checks that every
# demonstration was learnt, that the six tasks were inferred from the objects' positions alone and
# that every reproduction ran and was evaluated. (Success rates are the experiment's result,
# measured separately, not asserted here.)
set -euo pipefail
: "${ILOGMR_BIN:?}" "${ILOGMR_SOURCE:?}" "${ILOGMR_PYTHON:?}"
"$ILOGMR_SOURCE/tools/lib/multicast-route" || true
out=$(mktemp -d /tmp/ilogmr-experiment-third.XXXXXX)
trap 'rm -rf "$out"' EXIT
csv="$out/third.csv"
"$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tests/experiment_third_style_demos.py" --seed 21 --demos-per-task 3 --out "$csv" \
  --tasks 1,2,3,4,5,6

# The CSV itself: format, scene, speeds, workspace, and the senses of the loop and the encircle.
"$ILOGMR_PYTHON" - "$csv" <<'PY'
import csv, math, sys
from collections import defaultdict
import numpy as np
# scene.hpp: start square (0, 0.75) half 0.08; object squares half 0.06; workspace box.
regions = {1: (-0.30, 1.05), 2: (0.30, 1.05), 3: (-0.30, 0.45), 4: (0.30, 0.45), 5: (0.0, 1.05), 6: (0.0, 0.45)}
lines = [l for l in open(sys.argv[1]) if not l.startswith("#")]
assert lines[0].strip() == "demo,t,hand_x,hand_y,object_x,object_y", lines[0]
rows = defaultdict(list)
order = []
for r in csv.DictReader(lines):
    if r["demo"] not in rows:
        assert not order or order[-1] != r["demo"]
        order.append(r["demo"])
    assert order[-1] == r["demo"], "rows of a demonstration are not contiguous: " + r["demo"]
    rows[r["demo"]].append([float(r[k]) for k in ("t", "hand_x", "hand_y", "object_x", "object_y")])
assert len(rows) == 18, len(rows)

def swept_deg(rel, min_radius):
    keep = np.linalg.norm(rel, axis=1) > min_radius
    a = np.unwrap(np.arctan2(rel[keep, 1], rel[keep, 0]))
    return math.degrees(a[-1] - a[0])

per_region = defaultdict(int)
tasks_in_order = []
for label in order:
    a = np.array(rows[label])
    t, hand, obj = a[:, 0], a[:, 1:3], a[:, 3:5]
    assert t[0] == 0 and np.all(np.diff(t) > 0), label
    assert np.allclose(np.diff(t), 0.01, atol=1e-6), (label, "not 100 Hz")
    assert np.all(obj == obj[0]), (label, "the object moved")
    o, s = obj[0], hand[0]
    task = min(regions, key=lambda k: math.dist(regions[k], o))
    tasks_in_order.append(task)
    per_region[task] += 1
    assert max(abs(o - regions[task])) <= 0.06 + 1e-6, (label, o)
    assert max(abs(s - (0.0, 0.75))) <= 0.08 + 1e-6, (label, s)
    speed = np.linalg.norm(np.diff(hand, axis=0), axis=1) / np.diff(t)
    assert speed.max() <= 0.5, (label, speed.max())
    assert speed[0] > 0.005, (label, "starts from exact rest", speed[0])
    assert np.all(hand[:, 0] >= -0.75) and np.all(hand[:, 0] <= 0.75), (label, "outside the workspace in x")
    assert np.all(hand[:, 1] >= 0.15) and np.all(hand[:, 1] <= 1.30), (label, "outside the workspace in y")
    if task == 1:   # reach: ends at rest on the object
        assert np.linalg.norm(hand[-1] - o) < 0.01 and speed[-1] < 1e-3, label
    if task == 3:   # encircle: counter-clockwise around the object, at its radius, still moving
        assert swept_deg(hand - o, 0.02) >= 360, (label, swept_deg(hand - o, 0.02))
        r = np.median(np.linalg.norm(hand[len(hand) // 2:] - o, axis=1))
        assert 0.07 <= r <= 0.15 and speed[-1] > 0.05, (label, r, speed[-1])
    if task == 5:   # loop: clockwise around its own start, first motion upward, still moving
        assert swept_deg(hand - s, 0.02) <= -360, (label, swept_deg(hand - s, 0.02))
        first = hand[10] - s
        assert first[1] > 2 * abs(first[0]), (label, "first motion not upward", first)
        assert speed[-1] > 0.05, label
    if task == 6:   # around: clockwise past the object's right side, at rest below it
        assert swept_deg(hand - o, 0.02) <= -140 and hand[:, 0].max() > o[0] + 0.07, label
        assert hand[-1][1] < o[1] - 0.06 and speed[-1] < 1e-3, label
assert dict(per_region) == {k: 3 for k in regions}, dict(per_region)
assert tasks_in_order != sorted(tasks_in_order), "the demonstrations are not shuffled"
PY

"$ILOGMR_BIN/ilogmr-experiment" --demos "$csv" --quick --no-plots --out "$out/res" --seed 5 --jobs 2 \
  --bin-dir "$ILOGMR_BIN" >"$out/run.log" 2>&1 || { tail -40 "$out/run.log"; exit 1; }

"$ILOGMR_PYTHON" - "$csv" "$out/res" <<'PY'
import csv, json, math, sys
from collections import defaultdict
src, res = sys.argv[1], sys.argv[2]
regions = {1: (-0.30, 1.05), 2: (0.30, 1.05), 3: (-0.30, 0.45), 4: (0.30, 0.45), 5: (0.0, 1.05), 6: (0.0, 0.45)}
# The task of each of our demonstrations, by its object (what the experiment must infer on its own).
ours = {}
for r in csv.DictReader(l for l in open(src) if not l.startswith("#")):
    o = (round(float(r["object_x"]), 6), round(float(r["object_y"]), 6))
    ours[o] = min(regions, key=lambda k: math.dist(regions[k], o))
assert len(ours) == 18

r = json.load(open(res + "/results.json"))
assert r["demonstrations"]["count"] == 18, r["demonstrations"]      # every demonstration learnt
per_task = r["demonstrations"]["per_task"]
assert sorted(per_task, key=int) == ["1", "2", "3", "4", "5", "6"], list(per_task)
for task, d in per_task.items():
    assert d["count"] == 3, (task, d)                                # one task per region, 3 each
    assert d["reproduction_steps"] > 0 and d["size_m"] > 0, (task, d)

def task_of(row):  # the column is being renamed corner -> task
    return int(row["task"] if "task" in row else row["corner"])

demos = defaultdict(list)
for row in csv.DictReader(open(res + "/demonstrations.csv")):
    demos[int(row["run"])].append(row)
assert len(demos) == 18, len(demos)
for run, rs in demos.items():
    o = (round(float(rs[0]["object_x"]), 6), round(float(rs[0]["object_y"]), 6))
    match = [k for k in ours if math.dist(k, o) < 1e-4]
    assert len(match) == 1, (run, o)
    assert task_of(rs[0]) == ours[match[0]], (run, task_of(rs[0]), ours[match[0]])

# Every reproduction ran to its length and was evaluated with a finite error.
for task in per_task:
    ia, os_ = r["in_area"][task], r["outside"][task]
    assert ia["runs"] == 3 and os_["runs"] == 2, (task, ia["runs"], os_["runs"])
    assert math.isfinite(ia["mean_error"]) and math.isfinite(os_["mean_error"]), (task, ia, os_)
runs = list(csv.DictReader(open(res + "/runs.csv")))
ids = sorted(int(x["run"]) for x in runs)
assert ids == list(range(len(ids))) and len(ids) >= 6 * (3 + 2), ids
lengths = defaultdict(int)
for row in csv.DictReader(open(res + "/reproductions.csv")):
    lengths[int(row["run"])] += 1
conditions = defaultdict(int)
for x in runs:
    task = task_of(x)
    steps = per_task[str(task)]["reproduction_steps"]
    assert int(x["steps"]) == steps == lengths[int(x["run"])], x          # ran to its fixed length
    assert int(x["commands_valid"]) >= 0.9 * steps, x                   # the controller drove it
    assert math.isfinite(float(x["error"])) and float(x["error"]) >= 0, x
    conditions[x["condition"]] += 1
assert conditions["in_area"] == 18 and conditions["outside"] == 12, dict(conditions)
print("experiment third-style test: ok, 18 demonstrations of 6 tasks learnt, %d reproductions (%s), "
      "in-area mean errors %s" % (len(runs), ", ".join("%s %d" % kv for kv in sorted(conditions.items())),
                                  " ".join("%s:%.3f" % (t, r["in_area"][t]["mean_error"]) for t in sorted(per_task))))
PY

#!/usr/bin/env bash
# ilogmr-experiment --start-scale / --object-scale: the scripted teacher's demonstrations and the
# reproductions' scenes come from the scaled squares (start x 0.5, objects x 2), over the real
# processes (--quick). Fails if either program ignores a scale.
set -euo pipefail
: "${ILOGMR_BIN:?}" "${ILOGMR_SOURCE:?}" "${ILOGMR_PYTHON:?}"
"$ILOGMR_SOURCE/tools/lib/multicast-route" || true
out=$(mktemp -d /tmp/ilogmr-experiment-scale.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$ILOGMR_BIN/ilogmr-experiment" --quick --no-plots --out "$out" --seed 2 --jobs 2 \
  --start-scale 0.5 --object-scale 2 >"$out/run.log" 2>&1 || { tail -30 "$out/run.log"; exit 1; }
"$ILOGMR_PYTHON" - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
r = json.load(open(out + "/results.json"))
assert r["config"]["start_scale"] == 0.5 and r["config"]["object_scale"] == 2, r["config"]
assert "start x 0.50, objects x 2.00" in open(out + "/results.md").read()
# scene.hpp: centre (0, 0.75), start half 0.08, outside half 0.18, task offset 0.30, half 0.06.
cx, cy, start_half, outside_half, corner_half = 0.0, 0.75, 0.08, 0.18, 0.06
def cheb(x, y, ax, ay): return max(abs(x - ax), abs(y - ay))
def region_center(c): return (cx + (-0.30 if c in (1, 3) else 0.30), cy + (0.30 if c in (1, 2) else -0.30))
def scenes(name):
    seen = {}
    for row in csv.DictReader(open(f"{out}/{name}")):
        seen[int(row["run"])] = (row["condition"], int(row["task"]), float(row["start_x"]), float(row["start_y"]),
                                 float(row["object_x"]), float(row["object_y"]))
    return list(seen.values())
eps = 1e-6
for name in ("demonstrations.csv", "reproductions.csv"):
    rows = scenes(name)
    assert rows, name
    obj = [cheb(ox, oy, *region_center(c)) for _, c, _, _, ox, oy in rows]
    assert max(obj) <= 2 * corner_half + eps, (name, max(obj))
    starts_in = [cheb(sx, sy, cx, cy) for cond, _, sx, sy, _, _ in rows if cond not in ("outside",)]
    assert max(starts_in) <= 0.5 * start_half + eps, (name, max(starts_in))
    for cond in sorted({row[0] for row in rows}):
        o = [cheb(ox, oy, *region_center(c)) for cd, c, _, _, ox, oy in rows if cd == cond]
        if len(o) >= 6:  # P(all inside the unscaled half of the scaled square) <= 0.25^6
            assert max(o) > corner_half, (name, cond, "no object beyond the unscaled square: --object-scale ignored")
    if name != "demonstrations.csv":
        out_starts = [cheb(sx, sy, cx, cy) for cond, _, sx, sy, _, _ in rows if cond == "outside"]
        assert out_starts and min(out_starts) > 0.5 * start_half - eps and max(out_starts) <= 0.5 * outside_half + eps, out_starts
print("experiment scene scale test: ok (%d demonstrations, objects up to %.3f m from their task)" % (
    len(scenes("demonstrations.csv")), max(cheb(ox, oy, *region_center(c)) for _, c, _, _, ox, oy in scenes("demonstrations.csv"))))
PY

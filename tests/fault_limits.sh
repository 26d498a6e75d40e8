#!/usr/bin/env bash
# Speed and workspace limits, end to end: a store whose demonstrations move at 2-3 m/s (the limit
# is 0.6 m/s) and run out of the workspace (x up to 1.2 m; the box ends at 0.75 m). Reproduced
# by ilogmr-controller against ilogmr-sim in lockstep, every published command is at most the
# maximum speed, the hand never leaves the box, commands beyond the limits are flagged CLAMPED
# and the controller's clamped counter equals the number of flagged commands. A control run with
# the limits widened shows the same store does command beyond them (so the check can fail).
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_limits 7818
db=$T/fast.db
"$ILOGMR_PYTHON" - "$T/fast.csv" <<'PY'
import sys
with open(sys.argv[1], "w") as f:
    f.write("demo,t,hand_x,hand_y,object_x,object_y\n")
    for k in range(6):
        x, y = -0.02 + 0.008 * k, 0.74 + 0.006 * k
        vx, vy = 2.0 + 0.2 * k, 0.4 + 0.05 * k        # [m/s], far above 0.6
        for i in range(60):                            # 0.6 s: x reaches ~1.2 m
            f.write(f"{k},{0.01 * i:.2f},{x + vx * 0.01 * i:.6f},{y + vy * 0.01 * i:.6f},0.30,1.05\n")
PY
"$BIN/ilogmr-recorder" --url "$URL" --store "$db" import --csv "$T/fast.csv" --no-publish >"$T/import.log" 2>&1 \
  || fail "import failed: $(cat "$T/import.log")"
STEPS=400

run() {  # <tag> <controller args...>: lockstep segment; commands and states -> $T/<tag>.jsonl
  local tag=$1
  shift
  # --max-sample-speed-factor 6: learn these 2-3 m/s demonstrations (by default samples faster than
  # 3 x the 0.6 m/s limit are left out), so that the limits, not the sample bound, are what is tested.
  start_bg "ctl_$tag" "$BIN/ilogmr-controller" --url "$URL" --store "$db" --lockstep --mode reproduce \
    --max-sample-speed-factor 6 "$@"
  local cpid=$LAST_PID
  lcmf wait --url "$URL" --cond "demos == 6" --timeout 60 >/dev/null || fail "$tag: the controller did not load the store"
  start_bg "log_$tag" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND,ILOGMR_STATE --out "$T/$tag.jsonl" --ready "$T/$tag.ready"
  local lpid=$LAST_PID
  wait_file "$T/$tag.ready" 60 || fail "$tag: the listener did not start"
  # The simulator waits for each command (a slow tick is answered, not timed out).
  "$BIN/ilogmr-sim" --url "$URL" --lockstep --lockstep-timeout-ms 10000 --max-steps "$STEPS" --object=0.30,1.05 \
    --start=0.0,0.75 --quiet >"$T/sim_$tag.log" 2>&1 || fail "$tag: ilogmr-sim failed"
  stop_pid "$cpid" TERM || fail "$tag: the controller did not exit 0"
  # Its final zero command (FLAG_SHUTDOWN) is published after every other: the listener has them all.
  wait_bus "$T/$tag.jsonl" 60 "any(c['flags'] & 32 for c in cmds)" || fail "$tag: no final command on the bus"
  stop_pid "$lpid" TERM || true
}

run limited
clamped_summary=$(sed -n 's/.*), clamped \([0-9]*\)$/\1/p' "$T/ctl_limited.log")
[[ -n $clamped_summary ]] || fail "no clamped count in the controller's summary: $(grep clamped "$T/ctl_limited.log")"
run wide --max-speed 10 --workspace -5 -5 5 5

"$ILOGMR_PYTHON" - "$T/limited.jsonl" "$T/wide.jsonl" "$clamped_summary" <<'PY'
import json, math, sys
def load(p):
    recs = [json.loads(l) for l in open(p)]
    cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and r["state_seq"] >= 0]
    states = [r for r in recs if r["channel"] == "ILOGMR_STATE"]
    return cmds, states
CLAMPED = 4
cmds, states = load(sys.argv[1])
assert len(cmds) >= 350, f"only {len(cmds)} commands"
speeds = [math.hypot(*c["velocity"]) for c in cmds]
assert max(speeds) <= 0.6 + 1e-9, f"a command of {max(speeds)} m/s"
flagged = sum(1 for c in cmds if c["flags"] & CLAMPED)
assert flagged > 0.3 * len(cmds), f"only {flagged} clamped commands"
assert flagged == int(sys.argv[3]), f"{flagged} commands flagged CLAMPED, the controller counted {sys.argv[3]}"
xmax = max(s["hand"][0] for s in states)
ymax = max(s["hand"][1] for s in states)
assert xmax <= 0.75 + 2e-3 and ymax <= 1.30 + 2e-3, f"the hand left the workspace: x {xmax}, y {ymax}"
at_speed = sum(1 for v in speeds if v > 0.6 - 1e-6)
print(f"  limited: {len(cmds)} commands, max speed {max(speeds):.6f} m/s ({at_speed} at the limit), "
      f"{flagged} flagged CLAMPED = counter; hand x <= {xmax:.4f} m (box 0.75)")
wcmds, wstates = load(sys.argv[2])
wmax = max(math.hypot(*c["velocity"]) for c in wcmds)
wx = max(s["hand"][0] for s in wstates)
assert wmax > 1.0 and wx > 0.8, f"control run: the store does not exceed the limits (max {wmax} m/s, x {wx} m)"
print(f"  control run with wide limits: max speed {wmax:.2f} m/s, hand x up to {wx:.3f} m")
PY
echo "fault_limits: OK"

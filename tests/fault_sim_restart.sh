#!/usr/bin/env bash
# The simulator killed (kill -9) in the middle of a reproduction and restarted: the controller
# (100 Hz, real time) goes stale within a bounded time and commands exactly zero (FLAG_STALE),
# its status says stale, and when the restarted simulator's new state stream (sequence numbers
# from 0 again) arrives it resumes predicting. Every command stays finite and within the limits.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_sim_restart 7814
db=$T/demos.db
make_store "$db" 1,2,3,4 2 31
scene=(--object=-0.30,1.03 --start=0.02,0.76)

start_bg ctl "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce
CTL=$LAST_PID
lcmf wait --url "$URL" --cond "demos == 8" --timeout 60 >/dev/null || fail "the controller did not load the store"
start_bg listen "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
  --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/bus.jsonl" --ready "$T/listen.ready"
LISTEN=$LAST_PID
wait_file "$T/listen.ready" 10 || fail "the listener did not start"

start_bg sim1 "$BIN/ilogmr-sim" --url "$URL" "${scene[@]}" --progress-s 0
SIM=$LAST_PID
sleep 3
t_kill=$(date +%s.%N)
kill -KILL "$SIM"
wait "$SIM" 2>/dev/null || true
sleep 1.5
t_restart=$(date +%s.%N)
start_bg sim2 "$BIN/ilogmr-sim" --url "$URL" "${scene[@]}" --progress-s 0
SIM=$LAST_PID
sleep 3
t_end=$(date +%s.%N)
stop_pid "$SIM" TERM || true
sleep 0.2
stop_pid "$LISTEN" TERM || true
stop_pid "$CTL" TERM || fail "the controller did not exit 0 on SIGTERM"
grep -q "source restarts followed 1" "$T/ctl.log" || fail "the controller did not report following the restarted source: $(grep 'source restarts' "$T/ctl.log")"

"$ILOGMR_PYTHON" - "$T/bus.jsonl" "$t_kill" "$t_restart" "$t_end" <<'PY'
import json, math, os, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
t_kill, t_restart, t_end = map(float, sys.argv[2:5])
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable")]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
VALID, STALE = 1, 2
for c in cmds:
    v = c["velocity"]
    assert all(isinstance(x, float) and math.isfinite(x) for x in v), c
    assert math.hypot(*v) <= 0.6 + 1e-9, c
def window(lst, a, b):
    return [r for r in lst if a <= r["wall"] < b]
before = window(cmds, t_kill - 2.0, t_kill)
# 200 at 100 Hz; sanitized daemons on a loaded machine miss ticks, so they need only 30 there.
min_before = 30 if os.environ.get("ILOGMR_SANITIZED") else 100
assert len(before) > min_before, f"only {len(before)} commands in the 2 s before the kill"
valid_before = sum(1 for c in before if c["flags"] & VALID and math.hypot(*c["velocity"]) > 1e-4)
assert valid_before > 0.9 * len(before), f"{valid_before}/{len(before)} moving predictions before the kill"
# Stale within a bounded time: first FLAG_STALE command after the kill.
stale = [c for c in cmds if c["wall"] >= t_kill and c["flags"] & STALE]
assert stale, "no stale command after the kill"
latency = stale[0]["wall"] - t_kill
assert latency < 0.25, f"stale only {latency:.3f} s after the kill"
# From 0.25 s after the kill until the restart: every command is exactly zero and stale.
gap = window(cmds, t_kill + 0.25, t_restart)
assert len(gap) > 50, f"only {len(gap)} commands while the simulator was down"
bad = [c for c in gap if not (c["flags"] & STALE) or c["velocity"] != [0.0, 0.0]]
assert not bad, f"{len(bad)} non-zero or non-stale commands while the simulator was down: {bad[:2]}"
gap_status = window(status, t_kill + 0.25, t_restart)
assert gap_status and all(s["stale"] for s in gap_status), "status does not say stale while the simulator is down"
# Resumes: moving predictions again within 1 s of the restart, status fresh.
after = window(cmds, t_restart + 1.0, t_end)
valid_after = sum(1 for c in after if c["flags"] & VALID and math.hypot(*c["velocity"]) > 1e-4)
assert len(after) > 100 and valid_after > 0.9 * len(after), f"{valid_after}/{len(after)} moving predictions after the restart"
first_valid = next(c for c in cmds if c["wall"] > t_restart and c["flags"] & VALID)
after_status = window(status, t_restart + 1.0, t_end)
assert after_status and not any(s["stale"] for s in after_status), "status still stale after the restart"
print(f"  stale {latency * 1000:.0f} ms after kill -9; {len(gap)} zero commands while down; "
      f"predictions again {first_valid['wall'] - t_restart:.2f} s after the restart (incl. sim start-up)")
PY
echo "fault_sim_restart: OK"

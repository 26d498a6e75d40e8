#!/usr/bin/env bash
# The simulator killed (kill -9) in the middle of a reproduction and restarted: the controller
# (100 Hz, real time) goes stale within its watchdog window and commands exactly zero
# (FLAG_STALE), its status says stale, and when the restarted simulator's new state stream
# (sequence numbers from 0 again) arrives it resumes predicting. Every command stays finite and
# within the limits. Each phase waits for its condition (a ceiling of 60 s, for a hung process),
# never for a guessed time; how long each phase took is printed.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_sim_restart 7814
db=$T/demos.db
make_store "$db" 1,2,3,4 2 31
scene=(--object=-0.30,1.03 --start=0.02,0.76)
bus=$T/bus.jsonl
VALID=1 STALE=2
# Moving predictions answering a state (a stale command answers none: state_seq -1).
moving='(c["flags"] & 1 and c["state_seq"] >= 0 and math.hypot(*c["velocity"]) > 1e-4)'

start_bg ctl "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce
CTL=$LAST_PID
lcmf wait --url "$URL" --cond "demos == 8" --timeout 60 >/dev/null || fail "the controller did not load the store"
start_bg listen "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
  --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$bus" --ready "$T/listen.ready"
LISTEN=$LAST_PID
wait_file "$T/listen.ready" 60 || fail "the listener did not start"

t_start=$(date +%s.%N)
start_bg sim1 "$BIN/ilogmr-sim" --url "$URL" "${scene[@]}" --progress-s 0
SIM=$LAST_PID
wait_bus "$bus" 60 "sum(1 for c in cmds if $moving) >= 100" "$t_start" \
  || fail "no 100 moving predictions from the first simulator's states"
t_kill=$(date +%s.%N)
kill -KILL "$SIM"
wait "$SIM" 2>/dev/null || true
# Down: the watchdog fires, then a while of zero commands and stale statuses.
wait_bus "$bus" 60 "sum(1 for c in cmds if c['flags'] & $STALE) >= 60 and any(s['stale'] for s in status)" "$t_kill" \
  || fail "the controller did not go stale after the kill"
t_restart=$(date +%s.%N)
start_bg sim2 "$BIN/ilogmr-sim" --url "$URL" "${scene[@]}" --progress-s 0
SIM=$LAST_PID
# Up again: the status fresh, and moving predictions from the new stream.
wait_bus "$bus" 60 "sum(1 for c in cmds if $moving) >= 100 and any(not s['stale'] for s in status)" "$t_restart" \
  || fail "the controller did not resume after the restart"
t_end=$(date +%s.%N)
stop_pid "$SIM" TERM || true
sleep 0.2  # the listener takes the last messages in flight
stop_pid "$LISTEN" TERM || true
stop_pid "$CTL" TERM || fail "the controller did not exit 0 on SIGTERM"
grep -q "source restarts followed 1" "$T/ctl.log" || fail "the controller did not report following the restarted source: $(grep 'source restarts' "$T/ctl.log")"

"$ILOGMR_PYTHON" - "$bus" "$t_start" "$t_kill" "$t_restart" "$t_end" <<'PY' \
  || fail "the bus does not show a clean stale-and-resume"
import json, math, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
t_start, t_kill, t_restart, t_end = map(float, sys.argv[2:6])
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable")]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
VALID, STALE = 1, 2
for c in cmds:
    v = c["velocity"]
    assert all(isinstance(x, float) and math.isfinite(x) for x in v), c
    assert math.hypot(*v) <= 0.6 + 1e-9, c
def window(lst, a, b):
    return [r for r in lst if a <= r["wall"] < b]
def moving(c):
    return c["flags"] & VALID and math.hypot(*c["velocity"]) > 1e-4
# Before the kill: every command that answers a state is a moving prediction (stale ticks while a
# busy machine holds the simulator answer none, and are not counted).
before = [c for c in window(cmds, t_start, t_kill) if c["state_seq"] >= 0]
assert sum(map(moving, before)) > 0.9 * len(before), \
    f"{sum(map(moving, before))}/{len(before)} moving predictions before the kill"
# The watchdog: after the last state of the first simulator, its answer and at most the ticks of
# the 3-period window predict from it; then stale.
stale = [c for c in cmds if c["wall"] >= t_kill and c["flags"] & STALE]
assert stale, "no stale command after the kill"
first_stale = stale[0]["wall"]
last_seq = max(c["state_seq"] for c in window(cmds, t_start, first_stale))
repeats = [c for c in window(cmds, t_start, first_stale) if c["state_seq"] == last_seq]
assert len(repeats) <= 5, f"{len(repeats)} commands answer the last state {last_seq} before the watchdog fires"
# From the first stale command until the restart: every command is exactly zero and stale, every
# status stale.
gap = window(cmds, first_stale, t_restart)
bad = [c for c in gap if not (c["flags"] & STALE) or c["velocity"] != [0.0, 0.0]]
assert not bad, f"{len(bad)} non-zero or non-stale commands while the simulator was down: {bad[:2]}"
first_stale_status = next(s["wall"] for s in status if s["wall"] >= t_kill and s["stale"])
gap_status = window(status, first_stale_status, t_restart)
assert gap_status and all(s["stale"] for s in gap_status), "status does not stay stale while the simulator is down"
# Resumed: the new stream's states (sequence numbers from 0 again, followed: see the grep above)
# are answered by moving predictions.
after = [c for c in window(cmds, t_restart, t_end + 1) if c["state_seq"] >= 0]
assert sum(map(moving, after)) > 0.9 * len(after), \
    f"{sum(map(moving, after))}/{len(after)} moving predictions after the restart"
first_valid = next(c["wall"] for c in after if c["flags"] & VALID)
first_fresh = next(s["wall"] for s in status if s["wall"] >= t_restart and not s["stale"])
print(f"  (times printed, not asserted) stale {1000 * (first_stale - t_kill):.0f} ms after kill -9, "
      f"{len(repeats) - 1} tick(s) repeating the last state; {len(gap)} zero commands while down; "
      f"predictions again {first_valid - t_restart:.2f} s and status fresh {first_fresh - t_restart:.2f} s after the "
      f"restart (incl. sim start-up)")
PY
echo "fault_sim_restart: OK"

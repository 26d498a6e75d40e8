#!/usr/bin/env bash
# kill -9 of ilogmr-controller and restart: the restarted controller reloads every stored
# demonstration (status: demos and samples equal to the store's, counted with sqlite3) and
# commands exactly as before: the same deterministic lockstep segment (ilogmr-sim --lockstep from
# a fixed scene) gives the same commands, compared message by message (seq, velocity, flags).
# While the controller is dead the simulator holds still (lockstep timeouts, zero velocity).
# Each phase waits for its condition (ceilings of 60 s, for a hung process), not for a guessed time.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_controller_restart 7813
db=$T/demos.db
make_store "$db" 1,2,3,4 2 21
n_demos=$(sql_count "$db")
n_samples=$(sqlite3 "$db" 'SELECT sum(num_samples) FROM demos')
[[ $n_demos -eq 8 ]] || fail "store holds $n_demos demonstrations, expected 8"
STEPS=${FAULT_RESTART_STEPS:-250}
# The watchdog is widened: in lockstep a wall-clock gap of more than 3 periods (a busy machine, a
# sanitizer build) makes a stale tick, which restarts EM cold and changes later commands; that
# would make this comparison depend on timing rather than on what was reloaded.
ctl_args=(--url "$URL" --store "$db" --lockstep --mode reproduce --watchdog-ms 2000)

start_controller() {  # <tag>
  start_bg "$1" "$BIN/ilogmr-controller" "${ctl_args[@]}"
  CTL=$LAST_PID
  lcmf wait --url "$URL" --cond "demos == $n_demos and store_size == $n_samples" --timeout 60 >"$T/$1.status" \
    || fail "$1: the controller did not report $n_demos demonstrations / $n_samples samples"
}

segment() {  # <tag>: one lockstep segment from a fixed scene; commands -> $T/<tag>.jsonl
  local tag=$1 attempt rc
  for attempt in 1 2 3; do
    rm -f "$T/$tag.ready"
    start_bg "listen_$tag" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
      --channels ILOGMR_COMMAND --out "$T/$tag.jsonl" --ready "$T/$tag.ready"
    local lpid=$LAST_PID
    wait_file "$T/$tag.ready" 60 || fail "$tag: the listener did not start"
    rc=0
    # A generous lockstep timeout: only a lost datagram (not a slow tick under a sanitizer or
    # a loaded machine) makes the simulator step without a command.
    "$BIN/ilogmr-sim" --url "$URL" --lockstep --lockstep-timeout-ms 10000 --max-steps "$STEPS" \
      --object=0.28,1.03 --start=0.03,0.74 --quiet >"$T/sim_$tag.log" 2>&1 || rc=$?
    [[ $rc -eq 0 ]] || fail "$tag: ilogmr-sim failed: $(cat "$T/sim_$tag.log")"
    local timeouts
    timeouts=$(sed -n 's/.*lockstep timeouts \([0-9]*\).*/\1/p' "$T/sim_$tag.log")
    if [[ $timeouts -eq 0 ]]; then
      # Every state the simulator waited for was answered; the listener has them all (or the
      # comparison below says which are missing).
      wait_bus "$T/$tag.jsonl" 60 "len({c['state_seq'] for c in cmds if 0 <= c['state_seq'] < $STEPS}) >= $STEPS" || true
      stop_pid "$lpid" TERM || true
      return 0
    fi
    stop_pid "$lpid" TERM || true
    echo "  $tag: $timeouts lockstep timeout(s) (a datagram lost on the bus); segment repeated"
    # The controller must see a fresh stream: wait past its resync timeout (the watchdog, 2 s).
    sleep 2.5
  done
  fail "$tag: lockstep timeouts in every attempt"
}

start_controller ctl1
segment run1

# kill -9 in the middle of a reproduction: the simulator then steps with zero commands.
# Lockstep timeout 1 s: long enough that a slow answer (a sanitizer build, a loaded machine) is still
# applied before the kill, short enough that the steps without a controller come within seconds.
start_bg sim_kill "$BIN/ilogmr-sim" --url "$URL" --lockstep --lockstep-timeout-ms 1000 --max-steps 100000 \
  --object=0.28,1.03 --start=0.03,0.74 --progress-s 0
spid=$LAST_PID
# A new simulator restarts its seq at 0: the controller follows it only after the resync
# timeout (the widened 2 s watchdog) has passed since the previous segment's last state. Killed
# once it has answered 20 of the new simulator's states.
lcmf wait --url "$URL" --channel ILOGMR_COMMAND --cond "flags & 1 and state_seq >= 20" --timeout 60 >/dev/null \
  || fail "the controller did not command the new simulator"
kill -KILL "$CTL"
wait "$CTL" 2>/dev/null || true
# The simulator then steps on its lockstep timeouts: 5 more states without a controller.
first=$(lcmf wait --url "$URL" --channel ILOGMR_STATE --timeout 60) || fail "the simulator stopped publishing"
seq0=$("$ILOGMR_PYTHON" -c 'import json, sys; print(json.loads(sys.argv[1])["seq"])' "$first")
lcmf wait --url "$URL" --channel ILOGMR_STATE --cond "seq >= $((seq0 + 5))" --timeout 60 >/dev/null \
  || fail "the simulator did not step on without the controller"
stop_pid "$spid" TERM || true
timeouts=$(sed -n 's/.*lockstep timeouts \([0-9]*\).*/\1/p' "$T/sim_kill.log")
applied=$(sed -n 's/.*commands applied \([0-9]*\).*/\1/p' "$T/sim_kill.log")
[[ ${applied:-0} -gt 0 ]] || fail "the controller did not command the simulator before the kill"
[[ ${timeouts:-0} -ge 5 ]] || fail "the simulator did not notice the dead controller (lockstep timeouts: ${timeouts:-none})"
echo "  kill -9 during reproduction: sim applied $applied commands, then held still for $timeouts steps"

sleep 0.5  # past the resync timeout of the fresh controller's state gate
start_controller ctl2
echo "  restarted: $("$ILOGMR_PYTHON" -c 'import json,sys; s=json.load(open(sys.argv[1])); print(s["demos"], "demonstrations,", s["store_size"], "samples reloaded")' "$T/ctl2.status")"
segment run2
stop_pid "$CTL" TERM || fail "the restarted controller did not exit 0 on SIGTERM"

"$ILOGMR_PYTHON" - "$T/run1.jsonl" "$T/run2.jsonl" "$STEPS" <<'PY'
import json, math, sys
steps = int(sys.argv[3])
def load(p):  # the answers to the states the simulator waited for (not its last, unanswered one)
    return [r for r in map(json.loads, open(p)) if 0 <= r.get("state_seq", -1) < steps]
a, b = load(sys.argv[1]), load(sys.argv[2])
assert len(a) >= steps, f"run 1: {len(a)} commands for {steps} steps"
assert len(a) == len(b), f"{len(a)} commands before the restart, {len(b)} after"
worst = 0.0
valid = 0
for x, y in zip(a, b):
    assert x["state_seq"] == y["state_seq"], (x["state_seq"], y["state_seq"])
    assert x["flags"] == y["flags"], (x["state_seq"], x["flags"], y["flags"])
    for i in range(2):
        assert math.isfinite(x["velocity"][i])
        worst = max(worst, abs(x["velocity"][i] - y["velocity"][i]))
    valid += x["flags"] & 1
assert valid > 0.9 * len(a), f"only {valid} of {len(a)} commands are predictions"
moving = sum(1 for x in a if math.hypot(*x["velocity"]) > 1e-3)
assert moving > 0.5 * len(a), f"only {moving} commands move the hand"
assert worst <= 1e-12, f"commands differ after the restart by up to {worst} m/s"
print(f"  {len(a)} commands compared: identical seq and flags, max |dv| = {worst:.3g} m/s ({valid} predictions)")
PY
echo "fault_controller_restart: OK"

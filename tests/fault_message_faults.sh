#!/usr/bin/env bash
# Message loss, duplication and reordering between the simulator and the controller (a relay
# process between two udpm ports drops 20 %, duplicates 10 % and reorders 10 % of the states),
# plus a stream of bad messages on the controller's bus (garbage, truncated and extended
# datagrams, NaN/Inf, wrong sizes, absurd counts, invalid modes). The controller keeps
# commanding: every command is finite and within the speed limit, the hand stays in the
# workspace, and every fault is counted by reason in its status. Each phase waits for its
# condition (ceilings of 60 s, for a hung process), not for a guessed time.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_message_faults 7815
URL_SIM=$URL
URL_CTL="udpm://239.255.76.67:7816?ttl=0"
db=$T/demos.db
make_store "$db" 1,2,3,4 2 41
SECS=${FAULT_MESSAGE_SECS:-8}

start_bg ctl "$BIN/ilogmr-controller" --url "$URL_CTL" --store "$db" --mode reproduce
CTL=$LAST_PID
lcmf wait --url "$URL_CTL" --cond "demos == 8" --timeout 60 >/dev/null || fail "the controller did not load the store"
start_bg listen_ctl "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL_CTL" \
  --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/ctl.jsonl" --ready "$T/l1.ready"
L1=$LAST_PID
start_bg listen_sim "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL_SIM" \
  --channels ILOGMR_STATE --out "$T/sim.jsonl" --ready "$T/l2.ready"
L2=$LAST_PID
start_bg relay "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" relay --url "$URL_SIM" --to "$URL_CTL" \
  --loss 0.2 --dup 0.1 --reorder 0.1 --seed 7 --stats "$T/relay.json" --ready "$T/relay.ready"
RELAY=$LAST_PID
wait_file "$T/l1.ready" 60 && wait_file "$T/l2.ready" 60 && wait_file "$T/relay.ready" 60 || fail "helpers did not start"

start_bg sim "$BIN/ilogmr-sim" --url "$URL_SIM" --object=0.31,1.06 --start=-0.02,0.74 --progress-s 0
SIM=$LAST_PID
# Commands answering a state (a stale one answers none: state_seq -1).
answers='sum(1 for c in cmds if c["state_seq"] >= 0)'
wait_bus "$T/ctl.jsonl" 60 "$answers >= 20" || fail "the controller did not command through the relay"
n_inject=$((SECS * 150))
lcmf inject --url "$URL_CTL" --count "$n_inject" --rate 200 --seed 3 2>"$T/inject.log" \
  || fail "the injector failed: $(cat "$T/inject.log")"
wait_bus "$T/ctl.jsonl" 60 "$answers >= 300" || fail "fewer than 300 commands answered a state"
stop_pid "$SIM" TERM || true
sleep 0.3  # the relay forwards the last states in flight
stop_pid "$RELAY" TERM || true
# The status counts every fault once the controller has read it: wait for the counts the checks
# below need (or for the ceiling; the checks then say which one is short).
expect=$("$ILOGMR_PYTHON" - "$T/relay.json" "$T/inject.log" <<'PY'
import json, sys
relay = json.load(open(sys.argv[1]))
inject = json.loads(open(sys.argv[2]).read().split("lcm_fault inject: ", 1)[1])
n = lambda *k: sum(inject.get(x, 0) for x in k)
print(f"status and status[-1]['rejected_repeated'] >= {0.7 * relay['duplicated']} and "
      f"status[-1]['rejected_out_of_order'] >= {0.5 * relay['reordered']} and "
      f"status[-1]['rejected_decode'] >= {0.7 * n('garbage', 'truncated', 'extended')} and "
      f"status[-1]['rejected_nonfinite'] >= {0.7 * n('nan', 'inf', 'nan_sample')} and "
      f"status[-1]['rejected_size'] >= {0.7 * n('badsize', 'huge_count', 'bad_mode')}")
PY
) || fail "no relay or injector counts"
wait_bus "$T/ctl.jsonl" 60 "$expect" || true
stop_pid "$L1" TERM || true
stop_pid "$L2" TERM || true
kill -0 "$CTL" 2>/dev/null || fail "the controller died"
stop_pid "$CTL" TERM || fail "the controller did not exit 0 on SIGTERM"

"$ILOGMR_PYTHON" - "$T/ctl.jsonl" "$T/sim.jsonl" "$T/relay.json" "$T/inject.log" <<'PY'
import json, math, sys
ctl = [json.loads(l) for l in open(sys.argv[1])]
states = [json.loads(l) for l in open(sys.argv[2])]
relay = json.load(open(sys.argv[3]))
inject = json.loads(open(sys.argv[4]).read().split("lcm_fault inject: ", 1)[1])
cmds = [r for r in ctl if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable")]
status = [r for r in ctl if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
answers = [c for c in cmds if c["state_seq"] >= 0]
assert len(answers) >= 300, f"only {len(answers)} commands answer a state"
for c in cmds:
    v = c["velocity"]
    assert all(isinstance(x, float) and math.isfinite(x) for x in v + c["covariance"]), c
    assert math.hypot(*v) <= 0.6 + 1e-9, f"command above the speed limit: {c}"
# Stale ticks (the relay held by a busy machine, or its losses) answer no state and are not counted.
moving = sum(1 for c in answers if c["flags"] & 1 and math.hypot(*c["velocity"]) > 1e-4)
assert moving > 0.5 * len(answers), f"only {moving} of {len(answers)} commands answering a state are moving predictions"
lo, hi = (-0.75, 0.15), (0.75, 1.30)
for s in states:
    h = s["hand"]
    assert all(math.isfinite(x) for x in h), s
    assert lo[0] - 0.01 <= h[0] <= hi[0] + 0.01 and lo[1] - 0.01 <= h[1] <= hi[1] + 0.01, f"hand left the workspace: {h}"
st = status[-1]
print("  relay:", relay)
print("  injected:", inject)
print("  controller rejected: decode {rejected_decode}, nonfinite {rejected_nonfinite}, size {rejected_size}, "
      "out_of_order {rejected_out_of_order}, repeated {rejected_repeated}, samples {rejected_samples}; "
      "commands {commands}, clamped {clamped}".format(**st))
assert st["stale"] in (0, 1)
# Every fault class shows up under its reason (UDP on loopback may itself drop a few).
assert st["rejected_repeated"] >= 0.7 * relay["duplicated"] > 0, "duplicates not counted as repeated"
assert st["rejected_out_of_order"] >= 0.5 * relay["reordered"] > 0, "reordering not counted as out of order"
dec = inject.get("garbage", 0) + inject.get("truncated", 0) + inject.get("extended", 0)
assert st["rejected_decode"] >= 0.7 * dec > 0, "garbage not counted as decode failures"
assert st["rejected_nonfinite"] >= 0.7 * (inject.get("nan", 0) + inject.get("inf", 0) + inject.get("nan_sample", 0)) > 0
assert st["rejected_size"] >= 0.7 * (inject.get("badsize", 0) + inject.get("huge_count", 0) + inject.get("bad_mode", 0)) > 0
print(f"  {len(cmds)} commands all finite and <= 0.6 m/s ({moving} moving predictions); {len(states)} states, hand inside the workspace")
PY
echo "fault_message_faults: OK"

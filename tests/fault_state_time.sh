#!/usr/bin/env bash
# States out of their stream's order (issue 13, items 12 and 13), among 200 real states at 100 Hz
# (seq 0, 2, 4, ...; a 10 ms clock step), injected over udpm:
#  - 10 with an increasing seq but a clock that goes back, stands still or is negative (12);
#  - 10 leaps: a seq of 2^62 + k, or a clock 2 h ahead (13).
# The rule (protocol/stream_order.hpp, the recorder's too): none of them is answered, each is
# counted once as rejected_out_of_order (exit summary; the status too where this Python decodes
# it), and no real state is refused after a leap: in lockstep every real state is answered,
# at fixed rate every real state is admitted. Against the controller before issue 13: the bad
# states are answered, and after a leap the real states are refused until the resync timeout.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_state_time 7843
db=$T/demos.db
make_store "$db" 1,2,3,4 2 31

inject() {  # <out json>: publishes the states, writes the seqs of the real and the bad ones
  "$ILOGMR_PYTHON" - "$URL" "$1" <<'PY'
import json, sys, time
import lcm
from ilogmr import arm_state_t
url, out = sys.argv[1:3]
lc = lcm.LCM(url)
start, obj = (0.02, 0.76), (-0.30, 1.03)
def state(seq, utime, k):
    s = arm_state_t()
    s.utime, s.seq, s.episode_id = utime, seq, 1
    f = 0.8 * k / 200
    s.hand = [start[0] + f * (obj[0] - start[0]), start[1] + f * (obj[1] - start[1])]
    s.hand_velocity = [0.0, 0.0]
    s.start, s.object = list(start), list(obj)
    s.num_joints = 3
    s.joint_angle = [1.2, -0.6, -0.4]
    s.joint_velocity = [0.0, 0.0, 0.0]
    return s
real, bad = [], []
t0 = time.monotonic()
for k in range(200):
    utime = 1_000_000 + 10_000 * k
    lc.publish("ILOGMR_STATE", state(2 * k, utime, k).encode())
    real.append(2 * k)
    time.sleep(0.001)
    if k % 20 == 10:  # seq increases, the clock does not
        u = [utime - 5_000, utime, -1, -(1 << 63), utime - 1][(k // 20) % 5]
        lc.publish("ILOGMR_STATE", state(2 * k + 1, u, k).encode())
        bad.append(2 * k + 1)
    if k % 20 == 15:  # a leap: of the seq, or (every third) of the clock
        if (k // 20) % 3 == 2:
            seq, u = 2 * k + 1, utime + 7_200_000_000
        else:
            seq, u = (1 << 62) + k, utime + 5_000
        lc.publish("ILOGMR_STATE", state(seq, u, k).encode())
        bad.append(seq)
    d = t0 + 0.01 * (k + 1) - time.monotonic()
    if d > 0:
        time.sleep(d)
json.dump({"real": real, "bad": bad}, open(out, "w"))
PY
}

summary_count() { sed -n "s/.*$2 \([0-9]*\).*/\1/p" "$1" | tail -n 1; }

for mode in lockstep fixed; do
  flags=(--mode reproduce)
  [[ $mode == lockstep ]] && flags+=(--lockstep)
  start_bg "ctl-$mode" "$BIN/ilogmr-controller" --url "$URL" --store "$db" "${flags[@]}"
  CTL=$LAST_PID
  wait_line "$T/ctl-$mode.log" "running:" 60 || fail "the controller ($mode) did not start"
  start_bg "listen-$mode" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/bus-$mode.jsonl" --ready "$T/listen-$mode.ready"
  LISTEN=$LAST_PID
  wait_file "$T/listen-$mode.ready" 60 || fail "the listener did not start"
  inject "$T/sent-$mode.json" || fail "the injector failed"
  # The last answers and two statuses after the last state (or, where this Python cannot decode
  # the status, 300 more commands), then the exit summary.
  wait_bus "$T/bus-$mode.jsonl" 60 "len(status) >= 2 or len(cmds) >= 300" "$(date +%s.%N)" \
    || fail "$mode: nothing published after the last state"
  stop_pid "$LISTEN" TERM || true
  stop_pid "$CTL" TERM || fail "the controller ($mode) did not exit 0 on SIGTERM"
  log=$T/ctl-$mode.log
  "$ILOGMR_PYTHON" - "$mode" "$T/sent-$mode.json" "$T/bus-$mode.jsonl" "$(summary_count "$log" out_of_order)" \
    "$(summary_count "$log" "states admitted")" "$(summary_count "$log" repeated)" <<'PY' \
    || fail "$mode: states out of their stream's order were answered, or real ones refused"
import json, sys
mode, sent, bus = sys.argv[1:4]
out_of_order, admitted, repeated = map(int, sys.argv[4:7])
s = json.load(open(sent))
real, bad = set(s["real"]), set(s["bad"])
recs = [json.loads(l) for l in open(bus)]
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable")]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
answered = {c["state_seq"] for c in cmds if c["state_seq"] >= 0}
wrong = sorted(answered & bad)
print(f"  {mode}: {len(real)} real and {len(bad)} bad states sent; {len(answered)} states answered, "
      f"{len(wrong)} of them bad; admitted {admitted}, out_of_order {out_of_order}, repeated {repeated}")
assert not wrong, f"bad states answered: {wrong[:5]}"
assert answered <= real, f"answers to states never sent: {sorted(answered - real)[:5]}"
assert admitted == len(real), f"{admitted} states admitted, {len(real)} real ones sent (real states refused)"
assert out_of_order == len(bad), f"out_of_order {out_of_order}, {len(bad)} bad states sent"
assert repeated == 0, f"repeated {repeated}"
if mode == "lockstep":  # every admitted state is answered: none of the real ones may be missing
    missing = sorted(real - answered)
    assert not missing, f"{len(missing)} real states not answered, first {missing[:5]}"
if status and "rejected_out_of_order" in status[-1]:
    assert status[-1]["rejected_out_of_order"] == len(bad), f"status rejected_out_of_order {status[-1]['rejected_out_of_order']}"
    print(f"  {mode}: status rejected_out_of_order {status[-1]['rejected_out_of_order']}")
else:
    print(f"  {mode}: (no status decoded by this Python's types: the exit summary's count is the check)")
PY
done
echo "fault_state_time: OK"

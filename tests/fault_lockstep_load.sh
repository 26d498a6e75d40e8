#!/usr/bin/env bash
# Lockstep is deterministic on a loaded machine (issue 13, item 9). With stress-ng busy on every
# core for the whole test:
#  1. Paced stream: one lockstep controller (default watchdog: 3 periods = 30 ms) gets the same
#     120 states twice, as two episodes, from an injector that waits for each answer; the second
#     time with a pause of 120 ms (4 watchdog timeouts) before every 10th state. The answers of
#     the two episodes must be bit-identical (velocities compared as hex doubles): a pause in a
#     lockstep stream must not reset the model's memory (warm start, framing-error memory), only
#     the new episode does. The controller before issue 13 reset it on every watchdog tick.
#  2. Closed loop: two runs of ilogmr-sim --lockstep (same scene, 300 steps) against a fresh
#     controller each: the command streams (every answer, by state seq) are bit-identical.
# Each phase waits for its condition with a ceiling (a hung process), never for a guessed time.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_lockstep_load 7842
command -v stress-ng >/dev/null || { echo "fault_lockstep_load: SKIPPED (no stress-ng)"; exit 0; }
db=$T/demos.db
make_store "$db" 1,2,3,4 2 31
scene=(--object=-0.30,1.03 --start=0.02,0.76)

start_bg stress stress-ng --cpu 4 --timeout 900s
STRESS=$LAST_PID

# ---- 1. the same states twice, the second time with pauses longer than the watchdog
start_bg ctl1 "$BIN/ilogmr-controller" --url "$URL" --lockstep --store "$db" --mode reproduce
CTL=$LAST_PID
wait_line "$T/ctl1.log" "running:" 60 || fail "the controller did not start"
"$ILOGMR_PYTHON" - "$URL" "$T/paced.json" <<'PY' || fail "the paced injector failed"
import json, select, sys, time
import lcm
from ilogmr import arm_state_t, velocity_command_t
url, out = sys.argv[1:3]
lc = lcm.LCM(url)
answers = {}
stale = [0]
def on_command(_, data):
    c = velocity_command_t.decode(data)
    if c.state_seq >= 0:
        answers[c.state_seq] = [v.hex() for v in c.velocity] + [bool(c.flags & 1)]
    elif c.flags & 2:
        stale[0] += 1
lc.subscribe("ILOGMR_COMMAND", on_command)
start, obj = (0.02, 0.76), (-0.30, 1.03)
N = 120
def state(seq, episode, k):
    s = arm_state_t()
    s.utime = 1_000_000 + 10_000 * seq  # the source's clock: 10 ms a step
    s.seq = seq
    s.episode_id = episode
    f = 0.8 * k / N
    s.hand = [start[0] + f * (obj[0] - start[0]), start[1] + f * (obj[1] - start[1])]
    s.hand_velocity = [0.0, 0.0]
    s.start = list(start)
    s.object = list(obj)
    s.num_joints = 3
    s.joint_angle = [1.2, -0.6, -0.4]
    s.joint_velocity = [0.0, 0.0, 0.0]
    return s
def wait_answer(seq):
    end = time.monotonic() + 60
    while seq not in answers:
        if time.monotonic() > end:
            sys.exit(f"no answer to state {seq} within 60 s")
        if select.select([lc.fileno()], [], [], 0.05)[0]:
            lc.handle()
def drain(seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if select.select([lc.fileno()], [], [], max(0.0, end - time.monotonic()))[0]:
            lc.handle()
result = {}
for episode, pause in ((1, 0.0), (2, 0.12)):
    stale_before = stale[0]
    seqs = []
    for k in range(N):
        seq = (episode - 1) * N + k
        if pause and k % 10 == 5:
            drain(pause)  # the controller's watchdog fires in here (stale zero commands)
        lc.publish("ILOGMR_STATE", state(seq, episode, k).encode())
        wait_answer(seq)
        seqs.append(seq)
    result[f"episode{episode}"] = [answers[s] for s in seqs]
    result[f"stale{episode}"] = stale[0] - stale_before
json.dump(result, open(out, "w"))
PY
stop_pid "$CTL" TERM || fail "the controller did not exit 0 on SIGTERM"
"$ILOGMR_PYTHON" - "$T/paced.json" <<'PY' || fail "a pause in the lockstep stream changed the answers"
import json, sys
r = json.load(open(sys.argv[1]))
a, b = r["episode1"], r["episode2"]
assert len(a) == len(b) == 120
valid = sum(1 for x in a if x[2])
assert valid > 100, f"only {valid} of 120 answers are valid predictions"
diff = [k for k in range(len(a)) if a[k] != b[k]]
print(f"  paced: {valid}/120 valid answers; watchdog stale commands during the pauses: {r['stale2']} "
      f"(without pauses: {r['stale1']}); answers that differ: {len(diff)}")
if diff:
    k = diff[0]
    sys.exit(f"{len(diff)} of 120 answers differ between the paced and the unpaced episode; first at step {k}: "
             f"{[float.fromhex(v) for v in a[k][:2]]} vs {[float.fromhex(v) for v in b[k][:2]]}")
PY

# ---- 2. two closed-loop lockstep runs, each with a fresh controller
for run in 1 2; do
  start_bg "ctl-run$run" "$BIN/ilogmr-controller" --url "$URL" --lockstep --store "$db" --mode reproduce
  CTL=$LAST_PID
  wait_line "$T/ctl-run$run.log" "running:" 60 || fail "the controller of run $run did not start"
  start_bg "listen$run" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND --out "$T/run$run.jsonl" --ready "$T/listen$run.ready"
  LISTEN=$LAST_PID
  wait_file "$T/listen$run.ready" 60 || fail "the listener did not start"
  # The simulator waits up to 60 s for each answer: a slow one is waited for, never replaced by a
  # zero step (that would change the run's input, not test the controller).
  start_bg "sim$run" "$BIN/ilogmr-sim" --url "$URL" --lockstep --lockstep-timeout-ms 60000 --max-steps 300 \
    "${scene[@]}" --progress-s 0
  SIM=$LAST_PID
  for _ in $(seq 6000); do kill -0 "$SIM" 2>/dev/null || break; sleep 0.1; done
  stop_pid "$SIM" TERM || fail "the simulator of run $run failed"
  sleep 0.2  # the listener takes the last messages in flight
  stop_pid "$LISTEN" TERM || true
  stop_pid "$CTL" TERM || fail "the controller of run $run did not exit 0 on SIGTERM"
  grep -q "lockstep timeouts 0" "$T/sim$run.log" || fail "run $run: the simulator timed out waiting for an answer"
done
"$ILOGMR_PYTHON" - "$T/run1.jsonl" "$T/run2.jsonl" <<'PY' || fail "two lockstep runs of the same scene differ"
import json, sys
def answers(path):
    out = {}
    for line in open(path):
        r = json.loads(line)
        if r.get("undecodable") or r["state_seq"] < 0:
            continue
        out[r["state_seq"]] = [float(v).hex() for v in r["velocity"]]
    return out
a, b = answers(sys.argv[1]), answers(sys.argv[2])
assert len(a) >= 300 and len(b) >= 300, f"{len(a)} and {len(b)} answers (300 steps)"
assert sorted(a) == sorted(b), "the runs answered different states"
diff = [s for s in sorted(a) if a[s] != b[s]]
print(f"  closed loop: {len(a)} answers per run, {len(diff)} differ")
assert not diff, f"first difference at state {diff[0]}: {a[diff[0]]} vs {b[diff[0]]}"
PY
stop_pid "$STRESS" TERM || true
echo "fault_lockstep_load: OK"

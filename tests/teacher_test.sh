#!/usr/bin/env bash
# ilogmr-teacher against the real ilogmr-sim (lockstep) and ilogmr-recorder, as separate processes
# over udpm on this host: scripted demonstrations of all four tasks, teaching from a CSV this
# script writes, a demonstration given again when no recorder confirms it, and the teacher's
# error when no simulator runs.
set -euo pipefail
bin=${ILOGMR_BIN:?ILOGMR_BIN not set}
src=${ILOGMR_SOURCE:?ILOGMR_SOURCE not set}
"$src/tools/lib/multicast-route" || true
tmp=$(mktemp -d /tmp/ilogmr_teacher_test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; for f in "$tmp"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }

# A private group and port per run, so concurrent runs and other tests do not hear each other.
# 7700-7799 holds no other test's fixed port (7683, 7692, 7811-7820, 7830); on Linux a socket
# bound to a port hears every group joined on it, so the group alone would not separate them.
port=$((7700 + $$ % 100))
url="udpm://239.255.76.$((100 + $$ % 100)):$port?ttl=0"
db="$tmp/demos.db"

"$bin/ilogmr-sim" --url "$url" --lockstep --progress-s 0 >"$tmp/sim.log" 2>&1 &
pids+=($!)
"$bin/ilogmr-recorder" --url "$url" --store "$db" >"$tmp/recorder.log" 2>&1 &
pids+=($!)
# Both print their start line once subscribed (a ceiling of 60 s, for a hung start).
for _ in $(seq 600); do
  grep -q "ilogmr-sim: lockstep" "$tmp/sim.log" && grep -q "recording into" "$tmp/recorder.log" && break
  sleep 0.1
done

# 1. Scripted: two demonstrations of each task, shuffled.
timeout 120 "$bin/ilogmr-teacher" --url "$url" --demos-per-task 2 --seed 5 >"$tmp/teacher.log" 2>&1 ||
  fail "teacher exited with $?"
grep -q "teacher: 8 demonstration(s) given" "$tmp/teacher.log" || fail "teacher did not give 8 demonstrations"
[[ $(grep -c "recorded as demonstration" "$tmp/teacher.log") -eq 8 ]] || fail "not every demonstration was recorded"
for t in 1 2 3 4; do
  [[ $(grep -c "task $t (" "$tmp/teacher.log") -eq 2 ]] || fail "task $t not demonstrated twice"
done
# Tracking error stays small (the sim follows the teacher's commands).
awk '/tracking error max/ { for (i = 1; i <= NF; ++i) if ($i == "max") { v = $(i + 1) + 0; if (v > 10) bad = 1 } }
     END { exit bad }' "$tmp/teacher.log" || fail "tracking error above 10 mm"

# 2. From someone else's CSV: 30 Hz rows, only the required columns, a reach from each start.
csv="$tmp/theirs.csv"
{
  echo "demo,t,hand_x,hand_y,object_x,object_y"
  awk 'BEGIN { for (d = 0; d < 2; ++d) for (k = 0; k <= 45; ++k) {
         t = k / 30; x = t / 1.5; s = x * x * x * (10 - 15 * x + 6 * x * x);
         sx = -0.02 + 0.04 * d; sy = 0.72; ox = -0.32 + 0.05 * d; oy = 1.02;
         printf "theirs%d,%.5f,%.6f,%.6f,%.3f,%.3f\n", d, t, sx + (ox - sx) * s, sy + (oy - sy) * s, ox, oy } }'
} >"$csv"
timeout 60 "$bin/ilogmr-teacher" --url "$url" --csv "$csv" >"$tmp/teacher_csv.log" 2>&1 || fail "CSV teacher exited with $?"
[[ $(grep -c "recorded as demonstration" "$tmp/teacher_csv.log") -eq 2 ]] || fail "CSV demonstrations not recorded"

# The store holds all ten, verified; the CSV ones end at their objects.
"$bin/ilogmr-recorder" --store "$db" list >"$tmp/list.log" 2>&1 || fail "list reports a failure"
grep -q "10 demonstration(s) in" "$tmp/list.log" || fail "expected 10 stored demonstrations"
"$bin/ilogmr-recorder" --store "$db" export --csv "$tmp/export.csv" --id 9 --id 10 >/dev/null || fail "export"
awk -F, 'NR > 1 { last[$1] = $0 } END {
           n = 0; for (d in last) { split(last[d], f, ","); dx = f[3] - f[5]; dy = f[4] - f[6];
             if (dx * dx + dy * dy > 0.005 * 0.005) exit 1; ++n }
           exit n != 2 }' "$tmp/export.csv" || fail "CSV demonstrations do not end at their objects"

# 3. A demonstration no recorder confirms is given again. The real recorder stops; a stand-in
#    ignores the first END (as if its datagram were lost; it only republishes a sample of an earlier
#    demonstration, a new id with an earlier state's time, which confirms nothing) and confirms the
#    second one.
kill "${pids[1]}"
wait "${pids[1]}" 2>/dev/null || true
"${ILOGMR_PYTHON:-python3}" - "$url" "$tmp/fake.ready" >"$tmp/fake_recorder.log" 2>&1 <<'PY' &
import sys, lcm
from ilogmr import arm_state_t, demo_event_t, demo_sample_t
url, ready = sys.argv[1:3]
lc = lcm.LCM(url)
ends = begins = 0
first = last = 0  # utime of the first state and of the newest
def on_state(_, data):
    global first, last
    last = arm_state_t.decode(data).utime
    first = first or last
def on_event(_, data):
    global ends, begins
    e = demo_event_t.decode(data)
    if e.type == demo_event_t.BEGIN:
        begins += 1
    elif e.type == demo_event_t.END:
        ends += 1
        m = demo_sample_t()
        m.index, m.count = 0, 1
        # the first END: an earlier demonstration's sample (a state before this one began); the
        # second: confirmed like the recorder, a sample of a new demonstration id at a state of it
        m.demo_id, m.utime = (76, first) if ends == 1 else (77, last)
        lc.publish("ILOGMR_SAMPLE", m.encode())
    print(f"begins {begins} ends {ends}", flush=True)
lc.subscribe("ILOGMR_STATE", on_state)
lc.subscribe("ILOGMR_DEMO_EVENT", on_event)
open(ready, "w").close()
while ends < 2 or begins < 2:
    lc.handle_timeout(100)
PY
pids+=($!)
for _ in $(seq 100); do [[ -e $tmp/fake.ready ]] && break; sleep 0.05; done
timeout 60 "$bin/ilogmr-teacher" --url "$url" --count 1 --seed 3 --recorder-timeout 2 >"$tmp/teacher_retry.log" 2>&1 ||
  fail "teacher with an unconfirmed demonstration exited with $?"
grep -q "was not confirmed by a recorder; giving it again (1/2)" "$tmp/teacher_retry.log" || fail "the unconfirmed demonstration was not given again"
grep -q "recorded as demonstration 77" "$tmp/teacher_retry.log" || fail "the repeated demonstration was not confirmed"
grep -q "1 demonstration(s) given (1 given again" "$tmp/teacher_retry.log" || fail "the teacher's summary does not count the repetition"
grep -q "begins 2 ends 2" "$tmp/fake_recorder.log" || fail "the stand-in recorder did not see two demonstrations"

# 4. Without a simulator the teacher fails clearly.
kill "${pids[0]}"
wait "${pids[0]}" 2>/dev/null || true
set +e
timeout 30 "$bin/ilogmr-teacher" --url "$url" --count 1 --timeout 1 >"$tmp/nosim.log" 2>&1
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "teacher without a simulator exited with $rc"
grep -q "no state on ILOGMR_STATE" "$tmp/nosim.log" || fail "no clear error without a simulator"
echo "teacher_test: ok"

#!/usr/bin/env bash
# kill -9 of ilogmr-recorder (1) in the middle of a demonstration and (2) right after a commit,
# while its samples are being published. Afterwards every committed demonstration is in the store
# and verifies (checksum, sample count), the killed demonstration left nothing behind, the
# recorder restarts on the same store and keeps committing with fresh ids. Checked with
# `ilogmr-recorder list` and, independently, with sqlite3.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_recorder_kill 7812
db=$T/demos.db

check_store() {  # <expected count> <what>
  local n
  n=$(sql_count "$db")
  [[ $n -eq $1 ]] || fail "$2: sqlite3 counts $n demonstrations, expected $1"
  [[ $(sqlite3 "$db" 'PRAGMA integrity_check') == ok ]] || fail "$2: sqlite3 integrity_check failed"
  "$BIN/ilogmr-recorder" --url "$URL" --store "$db" list >"$T/list.log" 2>&1 || fail "$2: 'ilogmr-recorder list' fails: $(cat "$T/list.log")"
  grep -q "^$1 demonstration(s) in" "$T/list.log" || fail "$2: 'ilogmr-recorder list' does not report $1: $(tail -1 "$T/list.log")"
  # Every row's sample count agrees with its blob (88 bytes per sample): nothing partial.
  local bad
  bad=$(sqlite3 "$db" 'SELECT count(*) FROM demos WHERE length(samples) != 88 * num_samples OR num_samples < 1')
  [[ $bad -eq 0 ]] || fail "$2: $bad partial demonstration(s) in the store"
}

start_recorder() {  # <tag>
  start_bg "$1" "$BIN/ilogmr-recorder" --url "$URL" --store "$db" record --publish-rate 1000
  REC=$LAST_PID
  wait_line "$T/$1.log" "recording into" 60 || fail "the recorder did not start"
}

start_bg sim "$BIN/ilogmr-sim" --url "$URL" --progress-s 0
start_recorder rec1
start_bg events "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
  --channels ILOGMR_DEMO_EVENT,ILOGMR_SAMPLE --out "$T/events.jsonl" --ready "$T/events.ready"
wait_file "$T/events.ready" 60 || fail "the listener did not start"

# 1. Two demonstrations committed normally.
"$BIN/ilogmr-teacher" --url "$URL" --tasks 1 --demos-per-task 2 --seed 1 --quiet >"$T/teacher1.log" 2>&1 \
  || fail "the teacher failed: $(cat "$T/teacher1.log")"
check_store 2 "after two demonstrations"
echo "  2 demonstrations committed"

# 2. kill -9 in the middle of the third demonstration.
begins=$(grep -c '"type": 1' "$T/events.jsonl" || true)
start_bg teacher2 "$BIN/ilogmr-teacher" --url "$URL" --tasks 2 --count 1 --seed 2 --no-wait-recorder --quiet
tpid=$LAST_PID
for _ in $(seq 400); do
  [[ $(grep -c '"type": 1' "$T/events.jsonl" || true) -gt $begins ]] && break
  sleep 0.05
done
[[ $(grep -c '"type": 1' "$T/events.jsonl" || true) -gt $begins ]] || fail "no BEGIN from the teacher"
sleep 1.0
ends_before=$(grep -c '"type": 2' "$T/events.jsonl" || true)
kill -KILL "$REC"
wait "$REC" 2>/dev/null || true
[[ $(grep -c '"type": 2' "$T/events.jsonl" || true) -eq $ends_before ]] || fail "the demonstration ended before the kill: not mid-demonstration"
[[ $ends_before -eq 2 ]] || fail "unexpected END count $ends_before"
wait "$tpid" || fail "the teacher failed: $(cat "$T/teacher2.log")"
check_store 2 "after kill -9 mid-demonstration"
echo "  kill -9 mid-demonstration: store holds the 2 committed demonstrations, nothing partial"

# 3. Restart; a demonstration commits; kill -9 as soon as its first sample is published.
start_recorder rec2
samples_before=$(grep -c '"channel": "ILOGMR_SAMPLE"' "$T/events.jsonl" || true)
start_bg teacher3 "$BIN/ilogmr-teacher" --url "$URL" --tasks 3 --count 1 --seed 3 --no-wait-recorder --quiet
tpid=$LAST_PID
for _ in $(seq 600); do
  [[ $(grep -c '"channel": "ILOGMR_SAMPLE"' "$T/events.jsonl" || true) -gt $samples_before ]] && break
  sleep 0.01
done
kill -KILL "$REC"
wait "$REC" 2>/dev/null || true
first=$(grep '"channel": "ILOGMR_SAMPLE"' "$T/events.jsonl" | sed -n "$((samples_before + 1))p")
[[ -n $first ]] || fail "no sample was published after the third commit"
read -r demo_id count < <("$ILOGMR_PYTHON" -c 'import json,sys; m=json.loads(sys.argv[1]); print(m["demo_id"], m["count"])' "$first")
published=$(grep '"channel": "ILOGMR_SAMPLE"' "$T/events.jsonl" | grep -c "\"demo_id\": $demo_id," || true)
[[ $published -lt $count ]] || echo "  (note: all $count samples were published before the kill landed)"
grep -q "demonstration $demo_id committed" "$T/rec2.log" && echo "  (note: the commit was logged before the kill landed)"
wait "$tpid" || fail "the teacher failed: $(cat "$T/teacher3.log")"
check_store 3 "after kill -9 right after a commit"
n=$(sqlite3 "$db" "SELECT num_samples FROM demos WHERE id=$demo_id")
[[ $n -eq $count ]] || fail "demonstration $demo_id holds $n samples, its published count is $count"
echo "  kill -9 right after commit (while publishing sample $published of $count): demonstration $demo_id kept, $n samples"

# 4. The recorder restarts on the store and commits again, with a fresh id.
start_recorder rec3
"$BIN/ilogmr-teacher" --url "$URL" --tasks 4 --count 1 --seed 4 --quiet >"$T/teacher4.log" 2>&1 \
  || fail "the teacher failed after the restarts: $(cat "$T/teacher4.log")"
check_store 4 "after the restarts"
ids=$(sqlite3 "$db" 'SELECT group_concat(id) FROM demos ORDER BY id')
last=$(sqlite3 "$db" 'SELECT max(id) FROM demos')
[[ $last -gt $demo_id ]] || fail "the new demonstration reused an id ($ids)"
stop_pid "$REC" TERM || fail "the recorder did not exit 0 on SIGTERM"
echo "fault_recorder_kill: OK (ids $ids; no committed demonstration lost, no partial one visible)"

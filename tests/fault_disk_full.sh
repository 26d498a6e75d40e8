#!/usr/bin/env bash
# A full disk: the store lives on a small tmpfs (mounted here; SKIPPED with a message when
# mounting is not permitted). The teacher gives demonstrations until a commit fails. The recorder
# reports the failure (naming the store and "full"), keeps running, and loses nothing already
# committed (sqlite3 count = commits logged, integrity ok, `ilogmr-recorder list` verifies); an
# import into the full store fails with an error naming the file; once space is freed the next
# demonstration commits again.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_disk_full 7817
mkdir "$T/disk"
if [[ $(id -u) -ne 0 ]] || ! mount -t tmpfs -o size=320k,mode=0755 tmpfs "$T/disk" 2>"$T/mount.err"; then
  echo "fault_disk_full: SKIPPED (cannot mount a tmpfs here: $(cat "$T/mount.err" 2>/dev/null || echo 'not root'))"
  exit 0
fi
db=$T/disk/demos.db
head -c 65536 /dev/zero >"$T/disk/filler"   # freed later to give the recorder room again

start_bg sim "$BIN/ilogmr-sim" --url "$URL" --lockstep --progress-s 0
start_bg rec "$BIN/ilogmr-recorder" --url "$URL" --store "$db" record --publish-rate 0
REC=$LAST_PID
wait_line "$T/rec.log" "recording into" 60 || fail "the recorder did not start"

commits() { grep -c "committed:" "$T/rec.log" || true; }
failures() { grep -c "NOT stored" "$T/rec.log" || true; }
full=0
for i in $(seq 1 40); do
  verdicts=$(( $(commits) + $(failures) ))
  # The teacher's wait for the recorder's confirmation is not a check (none comes when the commit
  # fails); the recorder's verdict on this demonstration is waited for (a ceiling of 60 s).
  "$BIN/ilogmr-teacher" --url "$URL" --tasks 4 --count 1 --seed "$i" --recorder-timeout 3 --quiet \
    >"$T/teacher_$i.log" 2>&1 || true
  for _ in $(seq 600); do [[ $(( $(commits) + $(failures) )) -gt $verdicts ]] && break; sleep 0.1; done
  [[ $(( $(commits) + $(failures) )) -gt $verdicts ]] || fail "no verdict from the recorder on demonstration $i"
  if [[ $(failures) -gt 0 ]]; then full=$i; break; fi
done
[[ $full -gt 0 ]] || fail "the disk never filled after 40 demonstrations ($(commits) committed; df: $(df -k "$T/disk" | tail -1))"
n_commits=$(commits)
[[ $n_commits -ge 1 ]] || fail "nothing was committed before the disk was full"
msg=$(grep "NOT stored" "$T/rec.log" | head -1)
[[ $msg == *"$db"* && $msg == *full* ]] || fail "the recorder's report does not name the store and a full disk: $msg"
kill -0 "$REC" 2>/dev/null || fail "the recorder died on the full disk"
echo "  disk full at demonstration $full after $n_commits commits: $msg"

check_store() {  # <expected count> <what>
  local n
  n=$(sql_count "$db")
  [[ $n -eq $1 ]] || fail "$2: sqlite3 counts $n demonstrations, the recorder committed $1"
  [[ $(sqlite3 "file:$db?mode=ro" 'PRAGMA integrity_check') == ok ]] || fail "$2: integrity_check failed"
  "$BIN/ilogmr-recorder" --url "$URL" --store "$db" list >"$T/list.log" 2>&1 || fail "$2: list fails: $(cat "$T/list.log")"
}
check_store "$n_commits" "on the full disk"

# An import into the full store fails cleanly and changes nothing.
"$BIN/ilogmr-teacher" --plan "$T/plan.csv" --tasks 4 --demos-per-task 3 --seed 99 >/dev/null
rc=0
"$BIN/ilogmr-recorder" --url "$URL" --store "$db" import --csv "$T/plan.csv" --no-publish >"$T/import.log" 2>&1 || rc=$?
if [[ $rc -eq 0 ]]; then
  echo "  (the import of 3 demonstrations still fitted)"
  n_commits=$((n_commits + 3))
else
  grep -qF "$db" "$T/import.log" || fail "the failed import does not name the store: $(cat "$T/import.log")"
  echo "  import into the full store: exit $rc, $(grep -F "$db" "$T/import.log" | head -1)"
fi
check_store "$n_commits" "after the import"

# Space again: the same recorder process commits the next demonstration.
rm -f "$T/disk/filler"
before=$(commits)
"$BIN/ilogmr-teacher" --url "$URL" --tasks 1 --count 1 --seed 77 --recorder-timeout 60 --quiet >"$T/teacher_after.log" 2>&1 \
  || fail "no commit after space was freed: $(tail -3 "$T/rec.log")"
# The teacher returns on the first published sample; the recorder's log line may follow it.
for _ in $(seq 600); do [[ $(commits) -ge $((before + 1)) ]] && break; sleep 0.1; done
[[ $(commits) -eq $((before + 1)) ]] || fail "the recorder did not commit after space was freed"
check_store "$((n_commits + 1))" "after space was freed"
stop_pid "$REC" TERM || fail "the recorder did not exit 0 on SIGTERM"
echo "fault_disk_full: OK ($((n_commits + 1)) demonstrations intact; the full disk was reported and survived)"

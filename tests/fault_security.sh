#!/usr/bin/env bash
# Security properties of the processes:
#  1. the default LCM URL keeps traffic on the host (udpm ttl=0), in the source and in every
#     program's --help;
#  2. a non-default URL is printed at start by the controller, recorder, simulator and teacher;
#  3. no message makes a process allocate without bound: a demonstration of 100 000 states against
#     a recorder capped at 200 samples, and floods of samples (absurd counts, more than the model
#     holds) and deletions against the controller leave their resident memory flat;
#  4. nothing is written outside the store path: under strace, the recorder (recording, garbage on
#     its channels, import, delete, export to a named file) and the controller open for writing
#     only the store's own files (and the export file given on the command line).
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_security 7819
DEFAULT="udpm://239.255.76.67:7667?ttl=0"

# 1. The default URL.
grep -q "kDefaultUrl = \"$DEFAULT\"" "$ILOGMR_SOURCE/src/protocol/channels.hpp" \
  || fail "src/protocol/channels.hpp: the default URL is not $DEFAULT"
for p in ilogmr-controller ilogmr-recorder ilogmr-sim ilogmr-teacher; do
  "$BIN/$p" --help >"$T/help_$p.txt" 2>&1 || fail "$p --help failed"
  grep -qF "$DEFAULT" "$T/help_$p.txt" || fail "$p --help does not show the default URL $DEFAULT"
  if grep -E -o 'udpm://[^ ]*' "$T/help_$p.txt" | grep -v 'ttl=0' | grep -q .; then
    fail "$p --help shows a udpm URL without ttl=0"
  fi
done
echo "  1. default URL $DEFAULT (ttl=0: packets never leave the host) in channels.hpp and every --help"

# 2. A non-default URL is printed at start.
starts() {  # <tag> <seconds> cmd...: runs cmd until it prints $URL (at most 10 s), then SIGINT
  local tag=$1 secs=$2 pid
  shift 2
  "$@" >"$T/start_$tag.log" 2>&1 &
  pid=$!
  # at least <seconds>, so a program that prints the URL late is still running when it does;
  # a slow start (sanitizers, a loaded machine) gets up to 60 s
  sleep "$secs"
  for _ in $(seq 600); do grep -qF "$URL" "$T/start_$tag.log" && break; sleep 0.1; done
  kill -INT "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  grep -qF "$URL" "$T/start_$tag.log" || fail "$tag does not print the non-default URL $URL at start: $(head -3 "$T/start_$tag.log")"
}
starts controller 1.5 "$BIN/ilogmr-controller" --url "$URL" --no-store
starts controller_quiet 1.5 "$BIN/ilogmr-controller" --url "$URL" --no-store --quiet
starts recorder 1.5 "$BIN/ilogmr-recorder" --url "$URL" --store "$T/url.db" record
starts sim 1.5 "$BIN/ilogmr-sim" --url "$URL"
starts sim_quiet 1.5 "$BIN/ilogmr-sim" --url "$URL" --quiet
starts teacher 3 "$BIN/ilogmr-teacher" --url "$URL" --count 1 --timeout 1
starts teacher_quiet 3 "$BIN/ilogmr-teacher" --url "$URL" --count 1 --timeout 1 --quiet
echo "  2. controller, sim and teacher (also with --quiet) and the recorder print the non-default URL at start"

rss_kb() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB/\1/p' "/proc/$1/status"; }

# 3a. Recorder: a demonstration far beyond --max-samples is refused, not buffered.
start_bg rec "$BIN/ilogmr-recorder" --url "$URL" --store "$T/cap.db" record --max-samples 200
REC=$LAST_PID
wait_line "$T/rec.log" "recording into" 60 || fail "the recorder did not start"
lcmf events --url "$URL" --states 2000 --first-seq 1 --rate 0   # warm-up: sockets, allocator
sleep 0.5
r0=$(rss_kb "$REC")
lcmf events --url "$URL" --states 100000 --first-seq 10000 --rate 20000
sleep 1
r1=$(rss_kb "$REC")
stop_pid "$REC" TERM || fail "the recorder did not exit 0"
states=$(sed -n 's/.*; \([0-9]*\) states;.*/\1/p' "$T/rec.log")
grep -q "longer than 200 samples" "$T/rec.log" || fail "the recorder did not refuse the long demonstration"
[[ ${states:-0} -gt 50000 ]] || fail "only ${states:-0} of 100000 states reached the recorder"
[[ $(sql_count "$T/cap.db") -eq 0 ]] || fail "a refused demonstration was stored"
# Under sanitizers (tools/sanitize sets ILOGMR_SANITIZED) the allocator's quarantine makes RSS
# meaningless; the refusals are still checked.
if [[ -z ${ILOGMR_SANITIZED:-} ]]; then
  [[ $((r1 - r0)) -lt 3072 ]] || fail "the recorder's RSS grew by $((r1 - r0)) kB over a refused demonstration"
fi
echo "  3a. recorder --max-samples 200: $states states of one demonstration received, refused; RSS $r0 -> $r1 kB"

# 3b. Controller: floods of samples and deletions.
start_bg ctl "$BIN/ilogmr-controller" --url "$URL" --no-store --capacity 2000 --max-pending-samples 1000 \
  --max-demo-samples 1000 --mode reproduce
CTL=$LAST_PID
lcmf wait --url "$URL" --cond "True" --timeout 20 >/dev/null || fail "the controller did not start"
"$ILOGMR_PYTHON" - "$URL" 2000 <<'PY'
import sys, lcm
from ilogmr import demo_sample_t
lc = lcm.LCM(sys.argv[1])
for i in range(int(sys.argv[2])):
    m = demo_sample_t(); m.utime = i; m.demo_id = 1000000 + i // 100; m.index = i % 100; m.count = 100
    m.state = [0.001 * (i % 97), 0.0, 0.0, 0.75, 0.3, -0.3, -0.3, 1.05]; m.velocity = [0.1, 0.0]
    lc.publish("ILOGMR_SAMPLE", m.encode())
PY
sleep 1
r0=$(rss_kb "$CTL")
"$ILOGMR_PYTHON" - "$URL" 100000 <<'PY'
import sys, time, lcm
from ilogmr import demo_sample_t, demo_event_t
lc = lcm.LCM(sys.argv[1])
n = int(sys.argv[2])
for i in range(n):
    m = demo_sample_t(); m.utime = i; m.demo_id = i; m.index = 0
    m.count = 2_000_000_000 if i % 3 == 0 else 50        # absurd counts, and many small demonstrations
    m.state = [0.001 * (i % 1000), 0.0, 0.0, 0.75, 0.3, -0.3, -0.3, 1.05]; m.velocity = [0.1, 0.0]
    lc.publish("ILOGMR_SAMPLE", m.encode())
    if i % 2 == 0:
        e = demo_event_t(); e.utime = i; e.type = demo_event_t.DELETED; e.demo_id = 5_000_000 + i
        lc.publish("ILOGMR_DEMO_EVENT", e.encode())
    if i % 1000 == 0:
        time.sleep(0.02)
PY
sleep 2
r1=$(rss_kb "$CTL")
status=$(lcmf wait --url "$URL" --cond "True" --timeout 60) || fail "no status from the controller after the flood"
stop_pid "$CTL" TERM || fail "the controller did not exit 0 after the flood"
"$ILOGMR_PYTHON" -c '
import json, sys
s = json.loads(sys.argv[1])
assert s["store_size"] <= 2000, s
assert s["rejected_size"] > 3000, s      # 33334 sent with count 2e9 (UDP may drop some under load)
assert s["rejected_samples"] > 3000, s   # 98000 sent beyond the capacity
print("  3b. controller --capacity 2000: store_size {store_size}, rejected_size {rejected_size}, rejected_samples {rejected_samples}".format(**s))
' "$status"
if [[ -z ${ILOGMR_SANITIZED:-} ]]; then
  [[ $((r1 - r0)) -lt 8192 ]] || fail "the controller's RSS grew by $((r1 - r0)) kB under the flood"
fi
echo "      controller RSS $r0 -> $r1 kB over 100000 samples and 50000 deletions"

# 4. Nothing written outside the store path.
mkdir -p "$T/work" "$T/store"
db=$T/store/s.db
"$BIN/ilogmr-teacher" --plan "$T/plan.csv" --tasks 1 --demos-per-task 2 --seed 5 >/dev/null
writes() {  # <strace file>: paths opened for writing/creating, renamed, unlinked or made
  "$ILOGMR_PYTHON" - "$1" <<'PY'
import re, sys
for line in open(sys.argv[1]):
    m = re.search(r'(openat|open|creat)\((?:AT_FDCWD, )?"([^"]*)", ([A-Z_|]+)', line)
    if m and re.search(r'O_WRONLY|O_RDWR|O_CREAT|O_TRUNC', m.group(3)) and "= -1" not in line:
        print(m.group(2))
    for call in ("rename", "renameat", "renameat2", "unlink", "unlinkat", "mkdir", "mkdirat", "truncate", "link", "symlink"):
        m = re.search(r'\b%s\((?:AT_FDCWD, |\d+, )?"([^"]*)"' % call, line)
        if m and "= -1" not in line:
            print(m.group(1))
PY
}
cd "$T/work"
# LeakSanitizer cannot run under ptrace: in a sanitizer build the traced runs skip the leak check.
export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0
tr() {  # <tag> cmd...: runs cmd under strace into $T/strace_<tag>.txt
  strace -f -qq -e trace=open,openat,creat,rename,renameat,renameat2,unlink,unlinkat,mkdir,mkdirat,truncate,link,symlink -o "$T/strace_$1.txt" "${@:2}"
}
start_bg rec_s strace -f -qq -e trace=open,openat,creat,rename,renameat,renameat2,unlink,unlinkat,mkdir,mkdirat,truncate,link,symlink \
  -o "$T/strace_record.txt" "$BIN/ilogmr-recorder" --url "$URL" --store "$db" record
RS=$LAST_PID
wait_line "$T/rec_s.log" "recording into" 20 || fail "the traced recorder did not start"
# strace detaches on SIGTERM and leaves its tracee running: the recorder is stopped itself
# (and is in the cleanup list should the test fail before that).
REC_TRACED=$(pgrep -P "$RS" -x ilogmr-recorder || true)
[[ -n $REC_TRACED ]] || fail "no recorder process under strace"
PIDS+=("$REC_TRACED")
lcmf events --url "$URL" --states 300 --first-seq 1 --rate 0
lcmf inject --url "$URL" --count 300 --rate 0 --seed 9 2>/dev/null
sleep 1
kill -TERM "$REC_TRACED" 2>/dev/null || true
stop_pid "$RS" TERM || true  # strace exits with its tracee
kill -0 "$REC_TRACED" 2>/dev/null && fail "the traced recorder is still running after SIGTERM"
tr import "$BIN/ilogmr-recorder" --url "$URL" --store "$db" import --csv "$T/plan.csv" >/dev/null 2>&1 || fail "traced import failed"
tr export "$BIN/ilogmr-recorder" --url "$URL" --store "$db" export --csv "$T/out.csv" >/dev/null 2>&1 || fail "traced export failed"
tr delete "$BIN/ilogmr-recorder" --url "$URL" --store "$db" delete 1 >/dev/null 2>&1 || fail "traced delete failed"
timeout -s INT 3 strace -f -qq -e trace=open,openat,creat,rename,renameat,renameat2,unlink,unlinkat,mkdir,mkdirat,truncate,link,symlink \
  -o "$T/strace_controller.txt" "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce >/dev/null 2>&1 || true
cd "$T"
allowed="^($db|$db-wal|$db-shm|$db-journal|/dev/.*|/proc/self/.*)\$"
for f in record import export delete controller; do
  bad=$(writes "$T/strace_$f.txt" | grep -Ev "$allowed" | { [[ $f == export ]] && grep -vxF "$T/out.csv" || cat; } || true)
  [[ -z $bad ]] || fail "$f wrote outside the store path: $bad"
done
[[ -s $T/out.csv ]] || fail "the traced export wrote nothing"
[[ -z $(ls -A "$T/work") ]] || fail "files appeared in the working directory: $(ls -A "$T/work")"
ctl_writes=$(writes "$T/strace_controller.txt" | grep -Ev '^(/dev/.*)$' || true)
echo "  4. recorder (record + garbage, import, export, delete) and controller write only $db{,-wal,-shm}${ctl_writes:+ (controller: $(echo $ctl_writes))}"
echo "fault_security: OK"

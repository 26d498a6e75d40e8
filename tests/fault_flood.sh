#!/usr/bin/env bash
# A flood of garbage (issue 13, item 15): 20,000 messages/s on ILOGMR_STATE and as many on
# ILOGMR_SAMPLE for 10 s (random bytes, the right size with a wrong fingerprint, a good message cut
# or lengthened, the other channel's type), with the machine busy (stress-ng, 4 CPU workers a core), while
# good states come at 50 Hz to a controller at 100 Hz in REPRODUCE. Bounded: at most 200,000
# messages a channel, 10 s, loopback only (ttl=0). Run without and with --sched-fifo 50.
# Asserted (ratios, not speeds):
#  - no garbage is answered (every answered seq is a good state's);
#  - every garbage message is accounted for: the controller's decode rejections plus the datagrams
#    the kernel dropped on its sockets (read here from /proc, not from the controller) cover what
#    was sent, and no message is counted twice (rejections <= garbage sent);
#  - with --sched-fifo 50 (where permitted): >= 95 % of the good states are answered, and the
#    commands on the bus during the flood are >= 0.9 x rate x its duration.
# The figures of both runs are printed. Against the controller before issue 13 the I/O thread
# falls behind: commands are late or lost and good states go unanswered.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_flood 7891
command -v stress-ng >/dev/null || { echo "fault_flood: SKIPPED (stress-ng is not installed)"; exit 0; }
db=$T/demos.db
make_store "$db" 1,2,3,4 2 31
RATE=100
FLOOD_S=10

RT=()  # the test's own instruments (listener, good states) run SCHED_FIFO 40 where permitted
FLOOD_RT=()  # and the flood SCHED_FIFO 30, so that both runs get the same flood
if chrt -f 40 true 2>/dev/null; then RT=(chrt -f 40) FLOOD_RT=(chrt -f 30); fi

summary_count() { sed -n "s/.*$2 \([0-9]*\).*/\1/p" "$1" | tail -n 1; }

kernel_drops() {  # <pid>: datagrams the kernel dropped on the process's UDP sockets
  "$ILOGMR_PYTHON" - "$1" <<'PY'
import os, sys
pid = sys.argv[1]
inodes = set()
for fd in os.listdir(f"/proc/{pid}/fd"):
    try:
        l = os.readlink(f"/proc/{pid}/fd/{fd}")
    except OSError:
        continue
    if l.startswith("socket:["):
        inodes.add(l[8:-1])
drops = 0
for table in ("udp", "udp6"):
    try:
        lines = open(f"/proc/{pid}/net/{table}").read().splitlines()[1:]
    except OSError:
        continue
    for line in lines:
        f = line.split()
        if len(f) >= 13 and f[9] in inodes:
            drops += int(f[12])
print(drops)
PY
}

fail_any=0
for fifo in 0 50; do
  tag=fifo$fifo
  flags=(--mode reproduce --rate "$RATE")
  if [[ $fifo -gt 0 ]]; then
    if ! chrt -f 1 true 2>/dev/null; then
      echo "  $tag: not permitted to use SCHED_FIFO here: the run with --sched-fifo is skipped"
      continue
    fi
    flags+=(--sched-fifo "$fifo")
  fi
  start_bg "ctl-$tag" "$BIN/ilogmr-controller" --url "$URL" --store "$db" "${flags[@]}"
  CTL=$LAST_PID
  wait_line "$T/ctl-$tag.log" "running:" 60 || fail "the controller ($tag) did not start"
  start_bg "listen-$tag" "${RT[@]}" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/bus-$tag.jsonl" --ready "$T/listen-$tag.ready"
  LISTEN=$LAST_PID
  wait_file "$T/listen-$tag.ready" 60 || fail "the listener did not start"
  # (A status this Python cannot decode, an older controller's, is not waited for: commands are.)
  wait_bus "$T/bus-$tag.jsonl" 60 "len(status) >= 1 or len(cmds) >= 50" || fail "$tag: nothing from the controller"
  drops0=$(kernel_drops "$CTL")
  start_bg "stress-$tag" stress-ng --cpu "$((4 * $(nproc)))" --timeout $((FLOOD_S + 5))s --quiet
  STRESS=$LAST_PID
  sleep 1
  t0=$(date +%s.%N)
  start_bg "flood-$tag" "${FLOOD_RT[@]}" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" flood --url "$URL" \
    --rate 20000 --seconds "$FLOOD_S" --count 200000 --stats "$T/flood-$tag.json"
  FLOOD=$LAST_PID
  "${RT[@]}" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" states --url "$URL" --rate 50 \
    --seconds "$FLOOD_S" --first-seq 1 2>"$T/states-$tag.log" || fail "$tag: the state publisher failed"
  wait "$FLOOD" || fail "$tag: the flood failed"
  t1=$(date +%s.%N)
  stop_pid "$STRESS" TERM || true
  # Answers to the last states, then two statuses (or 200 commands) after the flood before stopping.
  wait_bus "$T/bus-$tag.jsonl" 60 "len(status) >= 2 or len(cmds) >= 200" "$(date +%s.%N)" \
    || fail "$tag: nothing published after the flood"
  drops=$(($(kernel_drops "$CTL") - drops0))
  stop_pid "$LISTEN" TERM || true
  stop_pid "$CTL" TERM || fail "the controller ($tag) did not exit 0 on SIGTERM"
  log=$T/ctl-$tag.log
  grep -E "^ilogmr-controller: input:" "$log" | sed 's/^/  /' || true
  "$ILOGMR_PYTHON" - "$tag" "$fifo" "$RATE" "$t0" "$t1" "$T/flood-$tag.json" "$T/states-$tag.log" \
    "$T/bus-$tag.jsonl" "$(summary_count "$log" "states admitted")" "$(summary_count "$log" "rejected: decode")" \
    "$(summary_count "$log" "commands published")" "$drops" <<'PY' || fail_any=1
import json, re, sys
tag, fifo, rate, t0, t1, flood, states, bus = sys.argv[1:9]
fifo, rate, t0, t1 = int(fifo), float(rate), float(t0), float(t1)
admitted, decode, published, drops = map(int, sys.argv[9:13])
sent = json.load(open(flood))["sent"]
garbage = sum(sent.values())
st = json.loads(re.search(r"lcm_fault states: (\{.*\})", open(states).read()).group(1))
good = set(range(st["first_seq"], st["first_seq"] + st["published"]))
recs = [json.loads(l) for l in open(bus)]
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable")]
answered = {c["state_seq"] for c in cmds if c["state_seq"] >= 0}
during = [c for c in cmds if t0 <= c["wall"] <= t1]
share = len(answered & good) / len(good)
cps = len(during) / (t1 - t0)
print(f"  {tag}: flood {garbage} garbage messages in {t1 - t0:.1f} s ({sent}); good states {len(good)}, "
      f"answered {len(answered & good)} ({100 * share:.1f} %); commands on the bus during the flood {len(during)} "
      f"({cps:.1f}/s, rate {rate:.0f}); controller: commands published {published}, states admitted {admitted}, "
      f"decode rejections {decode}; kernel drops on its sockets {drops}")
ok = True
def check(cond, msg):
    global ok
    if not cond:
        print(f"  {tag}: FAILED: {msg}")
        ok = False
check(answered <= good, f"answers to states never sent (garbage answered): {sorted(answered - good)[:5]}")
check(decode <= garbage, f"{decode} decode rejections for {garbage} garbage messages (counted twice)")
check(admitted <= len(good), f"{admitted} states admitted, {len(good)} good ones sent")
check(decode + admitted + drops >= garbage + len(good),
      f"unaccounted messages: {garbage} garbage + {len(good)} good sent, {decode} rejected + {admitted} admitted "
      f"+ {drops} dropped by the kernel")
if fifo:
    check(share >= 0.95, f"only {100 * share:.1f} % of the good states answered (>= 95 % required)")
    check(len(during) >= 0.9 * rate * (t1 - t0),
          f"{len(during)} commands during {t1 - t0:.1f} s of flood (>= 0.9 x {rate:.0f}/s required)")
sys.exit(0 if ok else 1)
PY
done
[[ $fail_any -eq 0 ]] || fail "see the FAILED lines above"
echo "fault_flood: OK"

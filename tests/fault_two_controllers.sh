#!/usr/bin/env bash
# Two controllers on one URL (issue 13, item 6). Each announces a random 64-bit instance id in its
# status; one that hears another's status in REPRODUCE while it reproduces, with a larger id, stops commanding (one
# zero command, then silence, mode IDLE) and says why (stderr, stop_reason, other_instance_id).
# Two controllers in reproduce mode: within a bounded number of status periods (a 60 s ceiling for a
# hung process) no state is answered by two commands any more, exactly one controller (the larger
# instance id) goes on answering every state, and the reason is visible. (The
# zero command at the stop is not checked here: commands do not name their controller.)
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_two_controllers 7862
db=$T/demos.db
make_store "$db" 1,2 2 63
start_bg listen "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
  --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/bus.jsonl" --ready "$T/l.ready"
wait_file "$T/l.ready" 60 || fail "the listener did not start"
start_bg states "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" states --url "$URL" --rate 100 --seconds 600
start_bg ctl_a "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce
start_bg ctl_b "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce
# Both answered states at first (or one was still loading); then: no state answered twice for 100 states.
wait_bus "$T/bus.jsonl" 60 'sum(1 for c in cmds if c["state_seq"] >= 0) >= 20' || fail "nobody commanded"
t_conflict=$(date +%s.%N)
"$ILOGMR_PYTHON" - "$T/bus.jsonl" <<'PY' || fail "two controllers still answer the same states after 60 s"
import json, sys, time, collections
end = time.monotonic() + 60
while time.monotonic() < end:
    cmds = [json.loads(l) for l in open(sys.argv[1]) if '"ILOGMR_COMMAND"' in l]
    cmds = [c for c in cmds if not c.get("undecodable")]
    seqs = [c["state_seq"] for c in cmds if c["state_seq"] >= 0]
    last = seqs[-1] if seqs else -1
    # the states of the last second answered once each, or not at all
    recent = collections.Counter(s for s in seqs if s > last - 100)
    t_last = cmds[-1]["wall"] if cmds else 0
    # exactly one controller goes on: the states keep being answered, each once
    if recent and max(recent.values()) == 1 and len(recent) >= 50 and time.time() - t_last < 0.5:
        sys.exit(0)
    time.sleep(0.2)
sys.exit(1)
PY
stat=$("$ILOGMR_PYTHON" - "$T/bus.jsonl" <<'PY'
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
st = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
last = {}
for s in st:
    if s.get("instance_id", 0) != 0 or "instance_id" not in s:
        last[s.get("instance_id", 0)] = s
stopped = [s for s in last.values() if s.get("stop_reason", 0) == 1]
print(f"{len(last)} {len(stopped)} " + " ".join(f'{s["instance_id"]}:{s["mode"]}:{s.get("other_instance_id", 0)}' for s in last.values()))
PY
)
read -r n_ids n_stopped _ <<<"$stat"
[[ $n_ids -eq 2 ]] || fail "the statuses do not show two instance ids: $stat"
[[ $n_stopped -eq 1 ]] || fail "not exactly one controller stopped for the other: $stat"
grep -q "another controller" "$T/ctl_a.log" "$T/ctl_b.log" || fail "no controller said why on stderr"
echo "  two controllers on one URL: statuses (instance:mode:other) $stat"
stop_pid "${PIDS[1]}" TERM || true
echo "fault_two_controllers: OK"

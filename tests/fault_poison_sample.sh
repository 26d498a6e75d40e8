#!/usr/bin/env bash
# One poisoned sample in the store (issue 13, item 1): a demonstration row whose sample carries a
# finite but absurd coordinate (hand x = 1e300 m), written directly with sqlite3 and a valid FNV-1a
# checksum, so only the value check can catch it. Before, that one value spoilt the standardization
# of every sample: every prediction failed (0 valid commands) and no status field said so.
#  1. the controller (reproduce, lockstep, states injected) answers most states with valid
#     commands (FLAG_VALID), finite and within the speed limit;
#  2. its status counts the refused sample (rejected_implausible >= 1) and its start-up warning
#     names the demonstration and the sample;
#     no prediction failed (prediction_failures 0);
#  3. a prediction that fails is visible in the status at once: a stored sample at an ordinary
#     position whose velocity is 1e250 m/s, with the sample speed bound lifted
#     (--max-sample-speed-factor 1e300), makes every prediction fail (numerical failure); each command is then exactly zero without
#     FLAG_VALID, prediction_failures counts them and last_failure / last_prediction_status say
#     PREDICTION_NUMERICAL_FAILURE. (A store whose samples are all one point, or states 900 m from
#     every sample, give valid commands: no failure there.)
#  4. at the default bound (3 x --max-speed) that sample is left out, counted and named at start-up,
#     and the predictions are valid.
# Every wait has a ceiling of 60 s (a hung process), not a guess of the time.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_poison_sample 7881
good=$T/good.db
make_store "$good" 1,2 2 71
sqlite3 "$good" 'PRAGMA wal_checkpoint(TRUNCATE);' >/dev/null
n_good=$(sql_count "$good")
[[ $n_good -eq 4 ]] || fail "the good store holds $n_good demonstrations, expected 4"

# <src db> <dst db> <what>: poison = a copy of demonstration 2 added as a new row with sample 5's
# hand x = 1e300.
edit_store() {
  cp "$1" "$2"
  "$ILOGMR_PYTHON" - "$2" "$3" <<'PY'
import os, sqlite3, struct, sys
path, what = sys.argv[1], sys.argv[2]
db = sqlite3.connect(path)
sys.path.insert(0, os.environ["ILOGMR_SOURCE"] + "/tools/py")
from demo_store import checksum as fnv  # the store's FNV-1a checksum
REC = 88  # int64 utime, float64 state[8], float64 velocity[2]
if what == "poison":
    created, n, source, blob = db.execute(
        "SELECT created_utime, num_samples, source, samples FROM demos ORDER BY id LIMIT 1 OFFSET 1").fetchone()
    blob = bytearray(blob)
    blob[5 * REC + 8: 5 * REC + 16] = struct.pack("<d", 1e300)  # sample 5, state[0] (hand x)
    # Its velocity as an import differentiating the positions gives it (1e300 m / 10 ms).
    blob[5 * REC + 72: 5 * REC + 80] = struct.pack("<d", 1e302)
    db.execute("INSERT INTO demos(created_utime, num_samples, source, checksum, samples) VALUES(?,?,?,?,?)",
               (created, n, source, fnv(blob), bytes(blob)))
elif what == "fast":
    # Demonstration 2's sample 4 with a hand velocity of 1e250 m/s, its position ordinary.
    demo_id, blob = db.execute("SELECT id, samples FROM demos ORDER BY id LIMIT 1 OFFSET 1").fetchone()
    blob = bytearray(blob)
    blob[4 * REC + 72: 4 * REC + 80] = struct.pack("<d", 1e250)
    db.execute("UPDATE demos SET samples=?, checksum=? WHERE id=?", (bytes(blob), fnv(blob), demo_id))
db.commit()
db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
db.close()
PY
}

# <tag> <db>: a lockstep controller in reproduce mode on the store, 300 states injected at 100 Hz
# (hand near the start of task 1); the bus in $T/<tag>.jsonl, the controller's log in $T/ctl_<tag>.log.
run_states() {
  local tag=$1 db=$2 n_demos=$3 hand=${4:-0.02,0.76}
  start_bg "listen_$tag" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/$tag.jsonl" --ready "$T/$tag.ready"
  local lpid=$LAST_PID
  wait_file "$T/$tag.ready" 60 || fail "the listener did not start"
  start_bg "ctl_$tag" "$BIN/ilogmr-controller" --url "$URL" --store "$db" --lockstep --mode reproduce ${CTL_ARGS:-}
  local cpid=$LAST_PID
  lcmf wait --url "$URL" --cond "demos == $n_demos" --timeout 60 >/dev/null \
    || fail "$tag: the controller did not report $n_demos demonstrations"
  lcmf states --url "$URL" --hand "$hand" --rate 100 --seconds 3 --first-seq 1 2>/dev/null
  local t_end
  t_end=$(date +%s.%N)
  # Answers to the states, then three statuses (10 Hz) after the last state before stopping.
  wait_bus "$T/$tag.jsonl" 60 "sum(1 for c in cmds if c['state_seq'] >= 0) >= 100" \
    || fail "$tag: the controller did not answer the injected states"
  wait_bus "$T/$tag.jsonl" 60 "len(status) >= 3" "$t_end" || fail "$tag: no status after the states"
  stop_pid "$cpid" TERM || fail "$tag: the controller did not exit 0 on SIGTERM"
  stop_pid "$lpid" TERM || true
}

# 1 and 2: the poisoned store.
poison=$T/poison.db
edit_store "$good" "$poison" poison
[[ $(sql_count "$poison") -eq 5 ]] || fail "the poisoned store does not hold 5 demonstrations"
poison_id=$(sqlite3 "file:$poison?mode=ro" 'SELECT max(id) FROM demos')
# The poisoned demonstration keeps its other samples: the model holds 5 demonstrations.
run_states poison "$poison" 5
"$ILOGMR_PYTHON" - "$T/poison.jsonl" <<'PY' || fail "the poisoned sample still spoils the predictions"
import json, math, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable") and r["state_seq"] >= 0]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
for c in cmds:
    assert all(isinstance(x, float) and math.isfinite(x) for x in c["velocity"]), c
    assert math.hypot(*c["velocity"]) <= 0.6 + 1e-9, c
valid = sum(1 for c in cmds if c["flags"] & 1)
print(f"  poisoned store: {valid}/{len(cmds)} commands valid (FLAG_VALID)")
assert valid > 0.9 * len(cmds), f"only {valid}/{len(cmds)} commands valid"
last = status[-1]
assert "rejected_implausible" in last, "the status has no rejected_implausible field"
assert last["rejected_implausible"] >= 1, f"rejected_implausible {last['rejected_implausible']}"
assert last["prediction_failures"] == 0, f"prediction_failures {last['prediction_failures']}"
print(f"  status: rejected_implausible {last['rejected_implausible']}, rejected_samples {last['rejected_samples']}, "
      f"prediction_failures {last['prediction_failures']}, store_size {last['store_size']}")
PY
warn=$(grep -E "demonstration $poison_id sample 5 left out" "$T/ctl_poison.log" | head -1 || true)
[[ -n $warn ]] || fail "the start-up warning does not name demonstration $poison_id sample 5: $(head -20 "$T/ctl_poison.log")"
echo "  warning: $warn"

# 3: a sample whose velocity is absurd (1e250 m/s) at an ordinary position. By default it is left out
# (4: below); with the speed bound lifted it reaches the model and every prediction fails.
fast=$T/fast.db
edit_store "$good" "$fast" fast
CTL_ARGS="--max-sample-speed-factor 1e300" run_states fast "$fast" 4
"$ILOGMR_PYTHON" - "$T/fast.jsonl" <<'PY' || fail "failing predictions are not visible in the status"
import json, math, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable") and r["state_seq"] >= 0]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
valid = sum(1 for c in cmds if c["flags"] & 1)
last = status[-1]
print(f"  fast sample: {valid}/{len(cmds)} commands valid; status " +
      str({k: last.get(k) for k in ("prediction_failures", "last_prediction_status", "last_failure", "rejected_samples")}))
assert "prediction_failures" in last, "the status has no prediction_failures field"
# Every command that is not a valid prediction is exactly zero, and each such failure is counted.
assert all(c["velocity"] == [0.0, 0.0] for c in cmds if not c["flags"] & 1), "a failed prediction commanded motion"
assert last["prediction_failures"] >= len(cmds) - valid > 0, (last["prediction_failures"], len(cmds), valid)
NUMERICAL_FAILURE, OK = 4, 0
assert last["last_failure"] == NUMERICAL_FAILURE, f"last_failure {last['last_failure']}"
assert last["last_prediction_status"] != OK, f"last_prediction_status {last['last_prediction_status']}"
# At once: the first status after the first failed command counts it.
first_bad = next(c["wall"] for c in cmds if not c["flags"] & 1)
after = [s for s in status if s["wall"] > first_bad + 0.15]
assert after and after[0]["prediction_failures"] > 0, "the status did not count the failure within a status period"
PY
# 4: the same store at the default speed bound (3 x --max-speed): the sample is left out and counted,
# and the predictions are valid.
run_states fast_default "$fast" 4
"$ILOGMR_PYTHON" - "$T/fast_default.jsonl" <<'PY' || fail "a stored 1e250 m/s sample still spoils the predictions"
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1])]
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable") and r["state_seq"] >= 0]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
valid = sum(1 for c in cmds if c["flags"] & 1)
print(f"  fast sample, default bound: {valid}/{len(cmds)} commands valid, rejected_implausible "
      f"{status[-1]['rejected_implausible']}, prediction_failures {status[-1]['prediction_failures']}")
assert valid > 0.9 * len(cmds) and status[-1]["rejected_implausible"] >= 1 and status[-1]["prediction_failures"] == 0
PY
grep -q "sample 4 left out: a speed beyond" "$T/ctl_fast_default.log" \
  || fail "no start-up warning names the fast sample: $(head -20 "$T/ctl_fast_default.log")"

echo "fault_poison_sample: OK (one 1e300 sample left out and counted, the predictions valid; failing predictions counted in the status)"

#!/usr/bin/env bash
# A large store: the capacity is checked up front and the bus is kept informed while the model is
# built. On a store of FAULT_LOAD_DEMOS x FAULT_LOAD_SAMPLES samples (default 60 x 2000 = 120k):
#  1. with --capacity below its sample count, the controller exits 3 with an error naming the
#     store, the count and the capacity, from the demonstrations' records: the store's last
#     demonstration is also damaged (a flipped byte), and the capacity is what is reported, so no
#     sample was read; nothing is published;
#  2. loading it in reproduce mode, the controller's first status has mode LOADING, and until its
#     last LOADING status every command it publishes is a zero command (FLAG_NO_DATA, answering no
#     state), and every one until its first status in reproduce mode is zero; then it reports
#     every sample;
#  3. a SIGTERM while loading ends with the final FLAG_SHUTDOWN zero command and exit 0.
# The load's duration and the messages published meanwhile are printed, not asserted.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_store_load 7872
DEMOS=${FAULT_LOAD_DEMOS:-60}
SAMPLES=${FAULT_LOAD_SAMPLES:-2000}
TOTAL=$((DEMOS * SAMPLES))
big=$T/big.db

# The store, written with Python's sqlite3 in the store's documented layout (src/store/demo_store.cpp).
"$ILOGMR_PYTHON" - "$big" "$DEMOS" "$SAMPLES" <<'PY'
import os, random, sqlite3, struct, sys
path, demos, samples = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
sys.path.insert(0, os.environ["ILOGMR_SOURCE"] + "/tools/py")
from demo_store import checksum as fnv  # the store's FNV-1a checksum
db = sqlite3.connect(path)
db.execute("PRAGMA journal_mode=WAL")
db.executescript("""
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT INTO meta VALUES('format','ilogmr demonstration store');
CREATE TABLE demos(id INTEGER PRIMARY KEY AUTOINCREMENT, created_utime INTEGER NOT NULL,
  num_samples INTEGER NOT NULL, source TEXT NOT NULL, checksum INTEGER NOT NULL, samples BLOB NOT NULL);
PRAGMA application_id=1229737799;
PRAGMA user_version=1;
""")
rng = random.Random(5)
for d in range(demos):
    start = (rng.uniform(-0.5, 0.5), rng.uniform(0.3, 0.9))
    obj = (rng.uniform(-0.5, 0.5), rng.uniform(0.8, 1.2))
    recs = []
    for i in range(samples):
        a = i / samples
        hand = (start[0] + a * (obj[0] - start[0]), start[1] + a * (obj[1] - start[1]))
        state = (hand[0], hand[1], hand[0] - start[0], hand[1] - start[1], hand[0] - obj[0], hand[1] - obj[1],
                 obj[0], obj[1])
        vel = ((obj[0] - start[0]) * 0.5 + rng.gauss(0, 0.01), (obj[1] - start[1]) * 0.5 + rng.gauss(0, 0.01))
        recs.append(struct.pack("<q8d2d", 1000 * (i + 1), *state, *vel))
    blob = b"".join(recs)
    db.execute("INSERT INTO demos(created_utime, num_samples, source, checksum, samples) VALUES(?,?,?,?,?)",
               (1, samples, "fault_store_load", fnv(blob), blob))
db.commit()
db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
db.close()
PY
[[ $(sqlite3 "$big" 'SELECT sum(num_samples) FROM demos') -eq $TOTAL ]] || fail "the store was not written"

listen() {  # <tag>: records ILOGMR_COMMAND and ILOGMR_STATUS to $T/<tag>.jsonl; $LPID
  start_bg "listen_$1" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/$1.jsonl" --ready "$T/$1.ready"
  LPID=$LAST_PID
  wait_file "$T/$1.ready" 60 || fail "the listener did not start"
}

# 1. Capacity, up front.
over=$T/over.db
cp "$big" "$over"
sqlite3 "$over" "UPDATE demos SET samples = CAST(substr(samples, 1, 100) || 'X' || substr(samples, 102) AS BLOB)
                 WHERE id = (SELECT max(id) FROM demos);"
listen capacity
cap=$((TOTAL - 1))
rc=0
timeout 120 "$BIN/ilogmr-controller" --url "$URL" --store "$over" --capacity "$cap" --mode reproduce \
  >"$T/ctl_capacity.log" 2>&1 || rc=$?
sleep 0.5
stop_pid "$LPID" TERM || true
[[ $rc -eq 3 ]] || fail "capacity: exit status $rc, expected 3"
err=$(grep -F "error" "$T/ctl_capacity.log" || true)
for want in "$over" "$TOTAL samples" "capacity of $cap"; do
  [[ $err == *"$want"* ]] || fail "capacity: the error does not say '$want': $(cat "$T/ctl_capacity.log")"
done
[[ $err != *checksum* ]] || fail "capacity: the samples were read before the capacity was checked: $err"
n=$(wc -l <"$T/capacity.jsonl")
[[ $n -eq 0 ]] || fail "capacity: $n messages published before exiting"
echo "  capacity $cap < $TOTAL samples: exit 3 before reading a sample: ${err#*error: }"

# 2. Loading: status LOADING and zero commands until the model is built.
listen load
t0=$(date +%s.%N)
start_bg ctl_load "$BIN/ilogmr-controller" --url "$URL" --store "$big" --mode reproduce
ctl=$LAST_PID
wait_bus "$T/load.jsonl" 600 "any(s['mode'] == 2 and s['store_size'] == $TOTAL for s in status)" \
  || fail "load: the controller did not report $TOTAL samples in reproduce mode"
stop_pid "$ctl" TERM || fail "load: the controller did not exit 0 on SIGTERM"
stop_pid "$LPID" TERM || true
"$ILOGMR_PYTHON" - "$T/load.jsonl" "$t0" <<'PY' || fail "load: $(cat "$T/load.check")"
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
t0 = float(sys.argv[2])
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS"]
first_run = next(i for i, r in enumerate(recs) if r["channel"] == "ILOGMR_STATUS" and r["mode"] == 2)
last_loading = max((i for i, r in enumerate(recs) if r["channel"] == "ILOGMR_STATUS" and r["mode"] == 3), default=-1)
loading = recs[:last_loading + 1]
ls = [r for r in loading if r["channel"] == "ILOGMR_STATUS"]
lc = [r for r in loading if r["channel"] == "ILOGMR_COMMAND"]
msg = open(sys.argv[1].replace("load.jsonl", "load.check"), "w")
def bad(why):
    msg.write(why)
    sys.exit(1)
if not status or status[0]["mode"] != 3:
    bad(f"the first status has mode {status[0]['mode'] if status else None}, not LOADING (3)")
if any(r["mode"] != 3 for r in ls):
    bad("a status during the load has another mode than LOADING")
if not lc:
    bad("no zero command during the load")
for c in lc:
    if c["velocity"] != [0.0, 0.0] or c["flags"] != 8 or c["state_seq"] != -1:
        bad(f"a command during the load is not a FLAG_NO_DATA zero command: {c}")
for c in recs[:first_run]:  # then the running controller's, with no state yet: stale zero commands
    if c["channel"] == "ILOGMR_COMMAND" and c["velocity"] != [0.0, 0.0]:
        bad(f"a command before the first status in reproduce mode is not zero: {c}")
end = recs[first_run]["wall"]
print(f"  load of {status[-1]['store_size']} samples: first LOADING status {ls[0]['wall'] - t0:.2f} s after start, "
      f"model running {end - t0:.2f} s after start; meanwhile {len(ls)} LOADING statuses and {len(lc)} zero "
      f"commands (FLAG_NO_DATA), at most {max((b['wall'] - a['wall'] for a, b in zip(loading, loading[1:])), default=0):.3f} s apart")
PY

# 3. SIGTERM while loading.
listen term
start_bg ctl_term "$BIN/ilogmr-controller" --url "$URL" --store "$big" --mode reproduce
ctl=$LAST_PID
wait_bus "$T/term.jsonl" 120 "any(s['mode'] == 3 for s in status)" || fail "term: no LOADING status"
rc=0
stop_pid "$ctl" TERM || rc=$?
[[ $rc -eq 0 ]] || fail "term: exit status $rc on SIGTERM while loading"
wait_bus "$T/term.jsonl" 10 "any(c['flags'] & 32 and c['velocity'] == [0.0, 0.0] for c in cmds)" \
  || fail "term: no final FLAG_SHUTDOWN zero command"
stop_pid "$LPID" TERM || true
echo "  SIGTERM during the load: exit 0, final zero command ($(grep -o 'SIGTERM[^;]*' "$T/ctl_term.log" | head -1))"
echo "fault_store_load: OK (capacity refused up front; LOADING status and zero commands while loading; SIGTERM then stops with the final zero)"

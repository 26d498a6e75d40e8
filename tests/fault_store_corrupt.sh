#!/usr/bin/env bash
# A truncated or corrupted demonstration store: ilogmr-controller exits non-zero with an error
# naming the file, publishes no command, and leaves the file untouched; `ilogmr-recorder list`
# fails on it too. Cases: truncated file, a page of random bytes, a flipped byte in a sample blob
# (checksum), a NaN with a recomputed checksum, a sample count that disagrees with the blob, a
# newer schema version, a foreign SQLite database, a text file, an empty file, a directory.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_store_corrupt 7811

good=$T/good.db
make_store "$good" 1,2 2 11
sqlite3 "$good" 'PRAGMA wal_checkpoint(TRUNCATE);' >/dev/null
n_good=$(sql_count "$good")
[[ $n_good -eq 4 ]] || fail "the good store holds $n_good demonstrations, expected 4"
size=$(stat -c %s "$good")

# The good store loads (so a failure below is about the damage, not the setup).
start_bg ctl_good "$BIN/ilogmr-controller" --url "$URL" --store "$good" --lockstep --mode reproduce
pid=$LAST_PID
lcmf wait --url "$URL" --cond "demos == $n_good and store_size > 0" --timeout 60 >/dev/null \
  || fail "the controller did not report $n_good demonstrations from the good store"
stop_pid "$pid" TERM || fail "the controller did not exit 0 on SIGTERM"

corrupt() {  # <name> : writes $T/<name>.db
  local name=$1 f=$T/$1.db
  case $name in
    truncated) head -c $((size / 2)) "$good" >"$f" ;;
    random_page)
      cp "$good" "$f"
      # Random bytes over the page after the schema's (page 3 on): b-tree or blob pages.
      dd if=/dev/urandom of="$f" bs=4096 seek=2 count=1 conv=notrunc status=none ;;
    blob_bitflip | nan_sample | count_mismatch | schema_version)
      cp "$good" "$f"
      "$ILOGMR_PYTHON" - "$f" "$name" <<'PY'
import math, os, sqlite3, struct, sys
path, what = sys.argv[1], sys.argv[2]
db = sqlite3.connect(path)
sys.path.insert(0, os.environ["ILOGMR_SOURCE"] + "/tools/py")
from demo_store import checksum as fnv  # the store's FNV-1a checksum
demo_id, blob = db.execute("SELECT id, samples FROM demos ORDER BY id LIMIT 1 OFFSET 1").fetchone()
blob = bytearray(blob)
if what == "blob_bitflip":            # silent corruption of one value: the checksum must catch it
    blob[8 + 3 * 88 + 5] ^= 0x10
    db.execute("UPDATE demos SET samples=? WHERE id=?", (bytes(blob), demo_id))
elif what == "nan_sample":            # a NaN written with a valid checksum: the value check must catch it
    blob[8 + 2 * 88: 16 + 2 * 88] = struct.pack("<d", math.nan)
    db.execute("UPDATE demos SET samples=?, checksum=? WHERE id=?", (bytes(blob), fnv(blob), demo_id))
elif what == "count_mismatch":
    db.execute("UPDATE demos SET num_samples=num_samples+1 WHERE id=?", (demo_id,))
elif what == "schema_version":
    db.execute("PRAGMA user_version=3")  # schema 2 is current since issue 16
db.commit()
db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
db.close()
PY
      ;;
    foreign) sqlite3 "$f" 'CREATE TABLE t(x); INSERT INTO t VALUES(1);' ;;
    text) printf 'demo,t,hand_x\nthis is not a database\n' >"$f" ;;
    empty) : >"$f" ;;
    directory) mkdir "$f" ;;
  esac
}

cases=(truncated random_page blob_bitflip nan_sample count_mismatch schema_version foreign text empty directory)
for c in "${cases[@]}"; do
  corrupt "$c"
  f=$T/$c.db
  before=$( [[ -f $f ]] && sha256sum "$f" | cut -d' ' -f1 || echo dir)
  start_bg "listen_$c" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
    --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/$c.jsonl" --ready "$T/$c.ready"
  lpid=$LAST_PID
  wait_file "$T/$c.ready" 60 || fail "the listener did not start"
  rc=0
  timeout 30 "$BIN/ilogmr-controller" --url "$URL" --store "$f" --lockstep --mode reproduce >"$T/ctl_$c.log" 2>&1 || rc=$?
  sleep 0.3
  stop_pid "$lpid" TERM || true
  [[ $rc -ne 0 ]] || fail "$c: the controller started on a damaged store (exit 0)"
  [[ $rc -ne 124 ]] || fail "$c: the controller kept running on a damaged store"
  err=$(grep -i "error" "$T/ctl_$c.log" | grep -F "$f: " | head -1 || true)
  [[ -n $err ]] || fail "$c: the controller's error does not name $f: $(cat "$T/ctl_$c.log")"
  n_msgs=$(wc -l <"$T/$c.jsonl")
  [[ $n_msgs -eq 0 ]] || fail "$c: the controller published $n_msgs messages before exiting"
  after=$( [[ -f $f ]] && sha256sum "$f" | cut -d' ' -f1 || echo dir)
  [[ $before == "$after" ]] || fail "$c: the controller modified the damaged store"
  rc=0
  "$BIN/ilogmr-recorder" --url "$URL" --store "$f" list >"$T/list_$c.log" 2>&1 || rc=$?
  [[ $rc -ne 0 ]] || fail "$c: 'ilogmr-recorder list' reported a damaged store as fine"
  grep -qF "$f" "$T/list_$c.log" || fail "$c: 'ilogmr-recorder list' does not name $f"
  echo "  $c: $err"
done

# Nothing of the good store was lost along the way.
[[ $(sql_count "$good") -eq $n_good ]] || fail "the good store lost demonstrations"
"$BIN/ilogmr-recorder" --url "$URL" --store "$good" list >"$T/list_good.log" 2>&1 || fail "the good store no longer verifies"
echo "fault_store_corrupt: OK (${#cases[@]} kinds of damage refused with the file named; no command published)"

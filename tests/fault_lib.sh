#!/usr/bin/env bash
# Shared helpers of the fault-injection scripts (tests/fault_*.sh); sourced, not a test itself.
#   fault_init <name> <port>   temp dir $T, URL $URL (udpm on its own port, ttl=0), cleanup trap,
#                              multicast route (or a clear SKIP)
#   start_bg <tag> cmd...      starts a process in the background, log in $T/<tag>.log; $LAST_PID
#   stop_pid <pid> [signal]    signals one process we started and waits for it (KILL after 5 s)
#   fail <message>             prints the message and the tail of every log, exits 1
#   wait_line <file> <regex> <seconds>   waits until a line of the file matches
#   wait_file <file> <seconds>           waits until the file exists
#   wait_bus <jsonl> <seconds> <expr> [since]   waits until a Python expression over the messages an
#                              `lcmf listen` has written so far is true: cmds, status (decoded
#                              ILOGMR_COMMAND / ILOGMR_STATUS records, wall >= since if given), math;
#                              the seconds are a ceiling for a hung process, not the expected time
#   lcmf <args>                tools/py/lcm_fault.py with the venv's python
#   make_store <db> <tasks> <demos per task> <seed>   teacher --plan CSV imported into a store
set -euo pipefail
: "${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}" "${ILOGMR_SOURCE:?ILOGMR_SOURCE must point at the source tree}"
ILOGMR_PYTHON=${ILOGMR_PYTHON:-$ILOGMR_SOURCE/.venv/bin/python}
if [[ -z ${PYTHONPATH:-} && -n ${ILOGMR_BUILD:-} ]]; then export PYTHONPATH=$ILOGMR_BUILD/gen/python; fi
BIN=$ILOGMR_BIN
PIDS=()
FAULT_NAME=fault
T=""

fault_cleanup() {
  local rc=$?
  local p
  for p in "${PIDS[@]}"; do
    if kill -0 "$p" 2>/dev/null; then kill -TERM "$p" 2>/dev/null || true; fi
  done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$p" 2>/dev/null; then kill -KILL "$p" 2>/dev/null || true; fi
  done
  wait 2>/dev/null || true
  if [[ -n $T && -d $T ]]; then
    if [[ $rc -ne 0 && -n ${ILOGMR_KEEP:-} ]]; then
      echo "$FAULT_NAME: kept $T" >&2
    else
      if mountpoint -q "$T/disk" 2>/dev/null; then umount "$T/disk" 2>/dev/null || umount -l "$T/disk" || true; fi
      rm -rf "$T"
    fi
  fi
  exit $rc
}

fault_init() {
  FAULT_NAME=$1
  URL="udpm://239.255.76.67:$2?ttl=0"
  T=$(mktemp -d "/tmp/ilogmr-$FAULT_NAME.XXXXXX")
  trap fault_cleanup EXIT
  trap 'exit 130' INT TERM
  "$ILOGMR_SOURCE/tools/lib/multicast-route" >/dev/null 2>&1 || true
  if ! ip route get 239.255.76.67 >/dev/null 2>&1; then
    echo "$FAULT_NAME: SKIPPED (no multicast route and not permitted to add one; e.g. 'ip route add 224.0.0.0/4 dev lo')"
    exit 0
  fi
  echo "$FAULT_NAME: on $URL, files in $T"
}

start_bg() {
  local tag=$1
  shift
  "$@" >"$T/$tag.log" 2>&1 &
  LAST_PID=$!
  PIDS+=("$LAST_PID")
}

stop_pid() {  # <pid> [signal]; returns the process's exit status
  local p=$1 sig=${2:-TERM} rc=0
  kill -"$sig" "$p" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null
  wait "$p" 2>/dev/null || rc=$?
  return $rc
}

fail() {
  echo "FAIL: $FAULT_NAME: $*" >&2
  local f
  for f in "$T"/*.log; do
    [[ -f $f ]] || continue
    echo "---- $(basename "$f") (last 15 lines)" >&2
    tail -n 15 "$f" >&2
  done
  exit 1
}

wait_line() {  # <file> <extended regex> <seconds>
  local file=$1 re=$2 secs=$3 i
  for ((i = 0; i < secs * 20; i++)); do
    if [[ -f $file ]] && grep -Eq "$re" "$file"; then return 0; fi
    sleep 0.05
  done
  return 1
}

wait_file() {  # <file> <seconds>
  local i
  for ((i = 0; i < $2 * 20; i++)); do
    [[ -e $1 ]] && return 0
    sleep 0.05
  done
  return 1
}

wait_bus() {  # <jsonl> <seconds> <python expression> [since: wall time]
  "$ILOGMR_PYTHON" - "$1" "$2" "$3" "${4:-0}" <<'PY'
import json, math, sys, time
path, secs, expr, since = sys.argv[1], float(sys.argv[2]), sys.argv[3], float(sys.argv[4])
end = time.monotonic() + secs
cmds, status, pos, rest = [], [], 0, ""
while True:
    try:
        with open(path) as f:
            f.seek(pos)
            chunk = f.read()
            pos = f.tell()
    except FileNotFoundError:
        chunk = ""
    *lines, rest = (rest + chunk).split("\n")  # a line still being written waits for the next read
    for r in map(json.loads, filter(None, lines)):
        if r.get("undecodable") or r["wall"] < since:
            continue
        {"ILOGMR_COMMAND": cmds, "ILOGMR_STATUS": status}.get(r["channel"], []).append(r)
    if eval(expr, {"math": math}, {"cmds": cmds, "status": status}):  # expressions come from our scripts
        sys.exit(0)
    if time.monotonic() > end:
        sys.exit(f"wait_bus: not within {secs:.0f} s: {expr}")
    time.sleep(0.05)
PY
}

lcmf() { "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" "$@"; }

make_store() {  # <db> <tasks> <demos per task> <seed>
  local db=$1 tasks=$2 n=$3 seed=$4
  "$BIN/ilogmr-teacher" --plan "$T/plan-$seed.csv" --tasks "$tasks" --demos-per-task "$n" --seed "$seed" >/dev/null
  "$BIN/ilogmr-recorder" --url "$URL" --store "$db" import --csv "$T/plan-$seed.csv" --no-publish >"$T/import-$seed.log" 2>&1 \
    || fail "could not build the store $db: $(cat "$T/import-$seed.log")"
}

# Count of rows of a store's demos table, read with sqlite3 (independent of our code).
sql_count() { sqlite3 "file:$1?mode=ro" 'SELECT count(*) FROM demos' 2>/dev/null; }

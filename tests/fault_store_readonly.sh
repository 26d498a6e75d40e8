#!/usr/bin/env bash
# A store on a read-only filesystem (a read-only bind mount in a private mount namespace): the
# controller, which only reads it, loads it and writes nothing next to it. Cases:
#   clean   a checkpointed store (no -wal, no -shm): opened immutable, every demonstration loaded;
#   live    a copy taken under a writer: the database file, a -wal holding one more committed
#           demonstration, and its -shm: the demonstration in the -wal is loaded too;
#   walonly the same without the -shm: the -wal cannot be read there, so the controller refuses
#           the store (exit 3, naming the -wal) rather than load it without that demonstration.
# Skips with a message where a mount namespace cannot be made (unshare -m, mount as root).
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_store_readonly 7873
ro=$T/ro
mkdir -p "$ro"
if ! unshare -m bash -c 'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1"' _ "$ro" 2>"$T/mount.err"; then
  echo "fault_store_readonly: SKIPPED (cannot make a read-only bind mount: $(head -c 200 "$T/mount.err"))"
  exit 0
fi
# Runs a command with $ro mounted read-only (the command replaces the shell: same pid).
RO=(unshare -m bash -c 'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" && shift && exec "$@"' _ "$ro")

make_store "$ro/clean.db" 1,2 2 31
n_clean=$(sql_count "$ro/clean.db")
s_clean=$(sqlite3 "$ro/clean.db" 'SELECT sum(num_samples) FROM demos')
[[ ! -e $ro/clean.db-wal && ! -e $ro/clean.db-shm ]] || fail "the clean store has WAL files"

# A copy under a writer: one more demonstration committed to the -wal only (no checkpoint).
make_store "$T/src.db" 1 2 32
"$ILOGMR_PYTHON" - "$T/src.db" "$ro/live.db" "$ro/walonly.db" <<'PY'
import shutil, sqlite3, sys
src, live, walonly = sys.argv[1:]
db = sqlite3.connect(src, isolation_level=None)
db.execute("PRAGMA wal_autocheckpoint=0")
db.execute("INSERT INTO demos(created_utime, num_samples, source, checksum, samples) "
           "SELECT created_utime, num_samples, 'copy', checksum, samples FROM demos ORDER BY id LIMIT 1")
for dst, parts in ((live, ("", "-wal", "-shm")), (walonly, ("", "-wal"))):
    for p in parts:
        shutil.copyfile(src + p, dst + p)
db.close()
PY
[[ -s $ro/live.db-wal ]] || fail "the copy has no -wal"
n_live=$(sql_count "$T/src.db")
s_live=$(sqlite3 "$T/src.db" 'SELECT sum(num_samples) FROM demos')
"${RO[@]}" touch "$ro/probe" 2>/dev/null && fail "the bind mount is writable"
listing() { (cd "$ro" && find . -mindepth 1 -printf '%p %s %T@\n' | sort); }
before=$(listing)

for c in clean live; do
  if [[ $c == clean ]]; then n=$n_clean s=$s_clean; else n=$n_live s=$s_live; fi
  start_bg "ctl_$c" "${RO[@]}" "$BIN/ilogmr-controller" --url "$URL" --store "$ro/$c.db" --lockstep --mode reproduce
  pid=$LAST_PID
  lcmf wait --url "$URL" --cond "demos == $n and store_size == $s" --timeout 60 >/dev/null \
    || fail "$c: the controller did not load the read-only store ($n demonstrations, $s samples)"
  stop_pid "$pid" TERM || fail "$c: the controller did not exit 0 on SIGTERM"
  echo "  $c: $n demonstrations, $s samples loaded from the read-only mount"
done
rc=0
timeout 60 "${RO[@]}" "$BIN/ilogmr-controller" --url "$URL" --store "$ro/walonly.db" --lockstep --mode reproduce \
  >"$T/ctl_walonly.log" 2>&1 || rc=$?
[[ $rc -eq 3 ]] || fail "walonly: exit status $rc, expected 3"
grep -qF "$ro/walonly.db-wal" "$T/ctl_walonly.log" || fail "walonly: the error does not name the -wal"
echo "  walonly: refused: $(grep -m1 error "$T/ctl_walonly.log" | sed 's/.*error: //')"
after=$(listing)
[[ $after == "$before" ]] || fail "files changed on the read-only mount's directory: $(diff <(echo "$before") <(echo "$after"))"
echo "fault_store_readonly: OK (a read-only store loads, with its WAL when readable; an unreadable WAL is refused)"

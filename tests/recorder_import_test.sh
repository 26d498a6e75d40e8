#!/usr/bin/env bash
# ilogmr-recorder import is one transaction and applies the live recorder's plausibility bounds:
#  - a CSV whose third demonstration has a finite 1e300 coordinate is refused, naming file:line,
#    and the store keeps exactly what it held (nothing of the file's first two demonstrations);
#  - a CSV whose second demonstration has a denormal time step is refused the same way;
#  - a CSV with two rows 0.4 us apart (the same microsecond once stored) is refused;
#  - a CSV whose hand jumps to x = 999 m (inside the position bound, ~1e5 m/s) is refused;
#  - the valid file then imports whole (every demonstration, once).
set -euo pipefail
: "${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
T=$(mktemp -d /tmp/ilogmr-recorder-import.XXXXXX)
trap 'rm -rf "$T"' EXIT
REC=$ILOGMR_BIN/ilogmr-recorder
fail() { echo "recorder_import_test: FAIL: $*" >&2; exit 1; }
count() { sqlite3 "file:$1?mode=ro" 'SELECT count(*) FROM demos'; }

# Three demonstrations of 4 rows; row r of demonstration d is on line 1 + 4 (d - 1) + r.
write_csv() {  # <file> [<demo> <row> <column> <value>]: one cell replaced
  awk -v D="${2:-0}" -v R="${3:-0}" -v C="${4:-}" -v V="${5:-}" 'BEGIN {
    print "demo,t,hand_x,hand_y,object_x,object_y"
    for (d = 1; d <= 3; ++d) for (r = 1; r <= 4; ++r) {
      t = 0.01 * (r - 1); hx = 0.1 * d + 0.01 * r; hy = 0.6; ox = -0.3; oy = 0.9
      if (d == D && r == R) { if (C == "t") t = V; if (C == "hand_x") hx = V }
      printf "d%d,%s,%s,%s,%s,%s\n", d, t, hx, hy, ox, oy
    }}' >"$1"
}

db=$T/store.db
write_csv "$T/good.csv"
"$REC" --store "$db" import --csv "$T/good.csv" --no-publish >/dev/null || fail "a valid CSV was not imported"
[[ $(count "$db") -eq 3 ]] || fail "the valid CSV gave $(count "$db") demonstrations, expected 3"

expect_refused() {  # <csv> <line> <regex of the message>
  local out rc=0
  out=$("$REC" --store "$db" import --csv "$1" --no-publish 2>&1) || rc=$?
  [[ $rc -ne 0 ]] || fail "$1 was imported (exit 0): $out"
  grep -q "$(basename "$1"):$2:" <<<"$out" || fail "the error does not name $(basename "$1"):$2: $out"
  grep -Eq "$3" <<<"$out" || fail "the error does not say /$3/: $out"
  [[ $(count "$db") -eq 3 ]] || fail "after refusing $1 the store holds $(count "$db") demonstrations, expected 3"
  echo "recorder_import_test: refused as expected: $out"
}

write_csv "$T/huge.csv" 3 2 hand_x 1e300          # demonstration 3, row 2: line 11
expect_refused "$T/huge.csv" 11 "hand position beyond"
write_csv "$T/denormal.csv" 2 2 t 4.9e-324         # demonstration 2, row 2: line 7 (t - 0 is denormal)
expect_refused "$T/denormal.csv" 7 "time step"
write_csv "$T/submicro.csv" 1 2 t 0.0000004        # 0.4 us after row 1: the same stored microsecond
expect_refused "$T/submicro.csv" 3 "time step"
write_csv "$T/fast.csv" 2 3 hand_x 999             # within +-1000 m, but ~1e5 m/s from row 2: line 8
expect_refused "$T/fast.csv" 8 "hand speed .* beyond 10 m/s"

"$REC" --store "$db" import --csv "$T/good.csv" --no-publish >/dev/null || fail "the valid CSV failed the second time"
[[ $(count "$db") -eq 6 ]] || fail "a second valid import gave $(count "$db") demonstrations, expected 6"
echo "recorder_import_test: passed"

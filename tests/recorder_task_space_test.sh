#!/usr/bin/env bash
# ilogmr-recorder --task-space (issue 16): a 3-D CSV (one column per point coordinate) imports into a
# schema-2 store of task_spaces/hand3d.json, lists, exports losslessly (re-imported and exported
# again: the same file), and an arm store is refused naming both task spaces. No LCM (--no-publish).
set -euo pipefail
: "${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
T=$(mktemp -d /tmp/ilogmr-recorder-space.XXXXXX)
trap 'rm -rf "$T"' EXIT
REC=$ILOGMR_BIN/ilogmr-recorder
SPACE=$ILOGMR_SOURCE/src/protocol/task_spaces/hand3d.json
fail() { echo "recorder_task_space_test: FAIL: $*" >&2; exit 1; }

awk 'BEGIN {
  print "demo,t,hand_x,hand_y,hand_z,start_x,start_y,start_z,cup_x,cup_y,cup_z"
  for (d = 1; d <= 2; ++d) for (r = 0; r < 20; ++r)
    printf "d%d,%.2f,%.4f,%.4f,%.4f,0,0,0.6,0.3,%.2f,0.1\n", d, 0.01 * r, 0.01 * r, 0.005 * r * d, 0.6 - 0.01 * r, 0.1 * d
}' >"$T/hand3d.csv"

"$REC" --store "$T/a.db" --task-space "$SPACE" import --csv "$T/hand3d.csv" --no-publish >"$T/import.log" ||
  fail "import: $(cat "$T/import.log")"
[[ $(grep -c "committed: 19 samples" "$T/import.log") -eq 2 ]] || fail "two demonstrations of 19 samples: $(cat "$T/import.log")"
"$REC" --store "$T/a.db" --task-space "$SPACE" list | grep -q "2 demonstration(s).*dim 3; points hand, start, base, cup" ||
  fail "list"
[[ $(sqlite3 "file:$T/a.db?mode=ro" 'PRAGMA user_version') -eq 2 ]] || fail "schema 2"
"$REC" --store "$T/a.db" --task-space "$SPACE" export --csv "$T/out1.csv" >/dev/null || fail "export"
head -1 "$T/out1.csv" | grep -qx "demo,t,hand_x,hand_y,hand_z,start_x,start_y,start_z,base_x,base_y,base_z,cup_x,cup_y,cup_z,vel_x,vel_y,vel_z" ||
  fail "export header: $(head -1 "$T/out1.csv")"
"$REC" --store "$T/b.db" --task-space "$SPACE" import --csv "$T/out1.csv" --no-publish >/dev/null || fail "re-import"
"$REC" --store "$T/b.db" --task-space "$SPACE" export --csv "$T/out2.csv" >/dev/null || fail "re-export"
cmp -s "$T/out1.csv" "$T/out2.csv" || fail "export -> import -> export is not lossless"

# An arm store (schema 2, the arm's space) is refused by a 3-D recorder, naming both spaces.
printf 'demo,t,hand_x,hand_y,object_x,object_y\na,0,0,0.7,0.3,1\na,0.01,0.001,0.7,0.3,1\n' >"$T/arm.csv"
"$REC" --store "$T/arm.db" import --csv "$T/arm.csv" --no-publish >/dev/null || fail "arm import"
if "$REC" --store "$T/arm.db" --task-space "$SPACE" list >"$T/refused.log" 2>&1; then fail "an arm store was listed as 3-D"; fi
grep -q "dim 2; points hand, start, base, object; controlled hand) is not this program's (dim 3; points hand, start, base, cup" "$T/refused.log" ||
  fail "the refusal names both spaces: $(cat "$T/refused.log")"
echo "recorder_task_space_test: ok"

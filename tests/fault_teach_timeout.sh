#!/usr/bin/env bash
# A BEGIN with no END (the demonstrator died; issue 13, item 5). The controller leaves TEACH after
# --teach-timeout-s (back to the mode before the BEGIN, as after a CANCEL; counted in teach_timeouts)
# and the recorder drops the demonstration after its --demo-timeout-s (nothing stored; a late END
# ends nothing). A complete demonstration afterwards is recorded, committed and learned. A build
# without the flags is run with its defaults and given 20 s (the ceilings here are for a hung
# process, not the expected time).
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_teach_timeout 7863
db=$T/demos.db
make_store "$db" 1 2 64
ctl_flags=() rec_flags=()
"$BIN/ilogmr-controller" --help 2>&1 | grep -q -- --teach-timeout-s && ctl_flags=(--teach-timeout-s 2)
"$BIN/ilogmr-recorder" record --help 2>&1 | grep -q -- --demo-timeout-s && rec_flags=(--demo-timeout-s 2)
start_bg ctl "$BIN/ilogmr-controller" --url "$URL" --store "$db" --mode reproduce "${ctl_flags[@]}"
CTL=$LAST_PID
start_bg rec "$BIN/ilogmr-recorder" --url "$URL" --store "$db" record "${rec_flags[@]}"
REC=$LAST_PID
wait_line "$T/rec.log" "recording into" 60 || fail "the recorder did not start"
lcmf wait --url "$URL" --cond "demos == 2 and mode == 2" --timeout 60 >/dev/null || fail "the controller did not start"
# BEGIN, 50 states, and no END.
lcmf events --url "$URL" --states 50 --first-seq 1 --rate 200 --no-end
lcmf wait --url "$URL" --cond "mode == 1" --timeout 60 >/dev/null || fail "BEGIN did not put the controller in TEACH"
status=$(lcmf wait --url "$URL" --cond "mode == 2" --timeout 20) ||
  fail "the controller is still in TEACH 20 s after a BEGIN whose END never came"
lcmf wait --url "$URL" --cond "locals().get('teach_timeouts', 0) == 1" --timeout 60 >/dev/null ||
  fail "the status does not count the teach timeout"
grep -q "no END within" "$T/ctl.log" || fail "the controller did not say why TEACH ended"
wait_line "$T/rec.log" "no END within" 60 || fail "the recorder kept the demonstration without END"
lcmf events --url "$URL" --only end  # too late
sleep 0.5
[[ $(sql_count "$db") -eq 2 ]] || fail "a demonstration without END was stored"
# A complete demonstration now: recorded, committed (COMMITTED + samples) and learned.
lcmf events --url "$URL" --states 40 --first-seq 1000 --rate 200
wait_line "$T/rec.log" "demonstration 3 committed" 60 || fail "the next demonstration was not committed"
lcmf wait --url "$URL" --cond "demos == 3 and mode == 2" --timeout 60 >/dev/null ||
  fail "the controller did not learn the next demonstration"
stop_pid "$REC" TERM || fail "the recorder did not exit 0"
grep -q "1 without END (timed out)" "$T/rec.log" || fail "the recorder's summary does not count the timeout"
stop_pid "$CTL" TERM || fail "the controller did not exit 0"
echo "  BEGIN without END: TEACH ended after 2 s (teach_timeouts 1), the recorder dropped it; the next one learned"
echo "fault_teach_timeout: OK"

#!/usr/bin/env bash
# A udpm port held by a socket that does not share it (another program, or some socket's
# ephemeral port). LCM 1.3.1 opens such a URL without error and never receives; before the
# port check the controller crashed (SIGSEGV), the sim and the recorder ran deaf and the
# experiment's bus hung forever. Every program that subscribes must refuse it at start-up with
# a clear error and a non-zero exit, within seconds; the same programs start on a free port
# (so the refusal is about the port, not the command line).
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_port_in_use 7820
# Hold a port the kernel picks, bound without SO_REUSEADDR, for the whole test.
"$ILOGMR_PYTHON" - "$T/port" <<'PY' &
import os, socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("0.0.0.0", 0))
with open(sys.argv[1] + ".tmp", "w") as f:
    f.write(str(s.getsockname()[1]))
os.rename(sys.argv[1] + ".tmp", sys.argv[1])
time.sleep(120)
PY
PIDS+=($!)
wait_file "$T/port" 60 || fail "the port holder did not start"
port=$(cat "$T/port")
busy="udpm://239.255.76.67:$port?ttl=0"
echo "holding UDP port $port without SO_REUSEADDR"

check_refused() {  # <tag> <command...>: exits non-zero, no signal, names the port, within 15 s
  local tag=$1 rc=0
  shift
  timeout 15 "$@" >"$T/$tag.log" 2>&1 || rc=$?
  [[ $rc -ne 0 ]] || fail "$tag started on the taken port $busy"
  [[ $rc -ne 124 ]] || fail "$tag did not exit within 15 s on the taken port (deaf or hung)"
  [[ $rc -lt 128 ]] || fail "$tag died of signal $((rc - 128)) on the taken port"
  grep -q "UDP port $port cannot be bound for receiving (Address already in use)" "$T/$tag.log" \
    || fail "$tag did not say why it refused the port: $(cat "$T/$tag.log")"
  echo "$tag: refused (exit $rc): $(grep -m1 "UDP port $port" "$T/$tag.log")"
}
check_refused controller "$BIN/ilogmr-controller" --url "$busy" --lockstep --store "$T/c.db" --allow-empty-store
check_refused sim "$BIN/ilogmr-sim" --url "$busy" --lockstep --progress-s 0
check_refused recorder "$BIN/ilogmr-recorder" --url "$busy" --store "$T/r.db" record
check_refused teacher "$BIN/ilogmr-teacher" --url "$busy" --tasks 1 --demos-per-task 1

# Control: the same command lines on this script's own free port start and run until stopped.
for tag in controller sim recorder; do
  case $tag in
    controller) start_bg "$tag-ok" "$BIN/ilogmr-controller" --url "$URL" --lockstep --store "$T/c.db" --allow-empty-store ;;
    sim) start_bg "$tag-ok" "$BIN/ilogmr-sim" --url "$URL" --lockstep --progress-s 0 ;;
    recorder) start_bg "$tag-ok" "$BIN/ilogmr-recorder" --url "$URL" --store "$T/r.db" record ;;
  esac
done
sleep 2
for i in "${!PIDS[@]}"; do
  (( i == 0 )) && continue
  kill -0 "${PIDS[$i]}" 2>/dev/null || fail "a program exited on the free port $URL"
done
echo "fault_port_in_use: PASS (4 programs refuse a taken port; 3 run on a free one)"

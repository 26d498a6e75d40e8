#!/usr/bin/env bash
# Every stopping signal ends with the final zero command, even with stderr's reader gone: a
# controller in reproduce mode whose stderr is a FIFO whose reader has exited (a supervisor's log
# pipe closing) is sent SIGHUP, SIGQUIT, SIGTERM, SIGINT, SIGPIPE (from another process), SIGUSR1
# and SIGRTMIN+1; each time it exits 0 and its FLAG_SHUTDOWN zero command is on the bus. And a
# broken stderr alone does not stop it: past its 10 s progress line (a write that fails with
# EPIPE) it still commands, and a SIGTERM then stops it the same way.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_signals 7871

start_bg listen "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL" \
  --channels ILOGMR_COMMAND,ILOGMR_STATUS --out "$T/bus.jsonl" --ready "$T/listen.ready"
wait_file "$T/listen.ready" 60 || fail "the listener did not start"
SHUTDOWN=32

# Starts the controller with stderr on a FIFO whose reader took one byte and exited; $CTL.
start_broken_stderr() {  # <tag>
  local fifo=$T/$1.fifo
  mkfifo "$fifo"
  head -c 1 "$fifo" >"$T/$1.head" &
  local reader=$!
  "$BIN/ilogmr-controller" --url "$URL" --no-store --mode reproduce >"$T/$1.stdout" 2>"$fifo" &
  CTL=$!
  PIDS+=("$CTL")
  wait "$reader" || true  # the reader is gone: the controller's next write to stderr fails
  [[ -s $T/$1.head ]] || fail "$1: the controller wrote nothing to stderr"
}

# Fails with why the controller is not commanding: dead (of which signal) or silent.
not_commanding() {  # <tag>
  if ! kill -0 "$CTL" 2>/dev/null; then
    RC=0
    wait "$CTL" || RC=$?
    ((RC > 128)) && fail "$1: the controller died of signal $((RC - 128)) ($(kill -l $((RC - 128)))) with its stderr closed"
    fail "$1: the controller exited with status $RC with its stderr closed"
  fi
  fail "$1: the controller does not command"
}

# Waits for the controller to exit (60 s ceiling); its status in $RC.
wait_exit() {  # <pid>
  local i
  for ((i = 0; i < 600; i++)); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$1" 2>/dev/null && fail "the controller did not exit within 60 s"
  RC=0
  wait "$1" || RC=$?
}

check_signal() {  # <signal name as for kill -s> <tag>
  local sig=$1 tag=$2 since
  since=$(date +%s.%N)
  start_broken_stderr "$tag"
  wait_bus "$T/bus.jsonl" 60 "len(cmds) >= 10" "$since" || not_commanding "$tag"
  kill -s "$sig" "$CTL"
  wait_exit "$CTL"
  ((RC <= 128)) || fail "$tag: the controller was killed by $sig (exit status $RC)"
  [[ $RC -eq 0 ]] || fail "$tag: the controller exited with status $RC on $sig"
  wait_bus "$T/bus.jsonl" 10 "any(c['flags'] & $SHUTDOWN for c in cmds)" "$since" \
    || fail "$tag: no final FLAG_SHUTDOWN zero command after $sig"
  wait_bus "$T/bus.jsonl" 1 "all(c['velocity'] == [0.0, 0.0] for c in cmds if c['flags'] & $SHUTDOWN)" "$since" \
    || fail "$tag: the final command is not zero"
  echo "  $sig (stderr closed): exit 0, final FLAG_SHUTDOWN zero command published"
}

for sig in HUP QUIT TERM INT PIPE USR1 RTMIN+1; do check_signal "$sig" "sig_${sig/+/_}"; done

# A broken stderr alone: the progress line at 10 s fails, the controller goes on commanding.
since=$(date +%s.%N)
start_broken_stderr survive
wait_bus "$T/bus.jsonl" 60 "len(status) >= 1 and status[-1]['ticks'] >= 1200 and len(cmds) >= 1200" "$since" \
  || not_commanding survive
kill -0 "$CTL" 2>/dev/null || not_commanding survive
late=$(date +%s.%N)
wait_bus "$T/bus.jsonl" 30 "len(cmds) >= 20" "$late" || fail "no commands after the progress line"
kill -s TERM "$CTL"
wait_exit "$CTL"
[[ $RC -eq 0 ]] || fail "survive: exit status $RC on TERM"
wait_bus "$T/bus.jsonl" 10 "any(c['flags'] & $SHUTDOWN for c in cmds)" "$late" || fail "survive: no final zero command"
echo "  stderr closed for >12 s (progress line written into a closed pipe): still commanding; TERM: exit 0, final zero"
echo "fault_signals: OK (7 signals with stderr closed: exit 0 and the final zero command; a closed stderr is not fatal)"

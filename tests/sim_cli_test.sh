#!/usr/bin/env bash
# ilogmr-sim as a program: --help, argument errors, a bounded run, clean exit on SIGTERM/SIGINT.
set -euo pipefail
BIN="${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
SIM="$BIN/ilogmr-sim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$SIM" --help >"$tmp/help" || fail "--help exited non-zero"
for opt in --url --rate-hz --lockstep --lockstep-timeout-ms --command-timeout-ms --max-steps --object --start --quiet; do
  grep -q -- "$opt" "$tmp/help" || fail "--help does not mention $opt"
done

# Bad arguments: non-zero exit and a message naming the option.
if "$SIM" --object 1 --max-steps 1 >"$tmp/out" 2>&1; then fail "--object 1 accepted"; fi
grep -q -- "--object" "$tmp/out" || fail "no message naming --object: $(cat "$tmp/out")"
if "$SIM" --start nan,1 --max-steps 1 >"$tmp/out" 2>&1; then fail "--start nan,1 accepted"; fi
if "$SIM" --rate-hz 0 --max-steps 1 >"$tmp/out" 2>&1; then fail "--rate-hz 0 accepted"; fi

# A bounded real-time run on memq (no peers): prints the URL, the set-up and the summary.
"$SIM" --url memq:// --rate-hz 1000 --max-steps 50 --start 0.1,0.8 --object -0.3,0.45 >"$tmp/out" 2>&1 \
  || fail "bounded run failed: $(cat "$tmp/out")"
grep -q "LCM URL memq://" "$tmp/out" || fail "non-default URL not printed"
grep -q "hand (0.100, 0.800)" "$tmp/out" || fail "start not applied: $(cat "$tmp/out")"
grep -q "ilogmr-sim: 50 steps" "$tmp/out" || fail "summary missing: $(cat "$tmp/out")"
grep -q "held still 50" "$tmp/out" || fail "without commands every step should hold: $(cat "$tmp/out")"

# Unreachable start: clamped with a message, still runs.
"$SIM" --url memq:// --quiet --max-steps 2 --rate-hz 1000 --start 0.75,1.3 >"$tmp/out" 2>&1 || fail "clamped start run failed"
grep -q "out of reach" "$tmp/out" || fail "unreachable start not reported: $(cat "$tmp/out")"

# Signals end an unbounded run cleanly (exit 0, summary printed), in real time and in lockstep.
for sig in TERM INT; do
  for mode in "" "--lockstep"; do
    "$SIM" --url memq:// --progress-s 0 $mode >"$tmp/out" 2>&1 &
    pid=$!
    # Its start line comes after the signal handlers are installed.
    for _ in $(seq 600); do grep -q "ilogmr-sim: .* Hz" "$tmp/out" && break; sleep 0.1; done
    kill -s "$sig" "$pid"
    rc=0
    wait "$pid" || rc=$?
    [ "$rc" -eq 0 ] || fail "SIG$sig ($mode) exit code $rc: $(cat "$tmp/out")"
    grep -q "ilogmr-sim: .* steps" "$tmp/out" || fail "no summary after SIG$sig ($mode)"
  done
done
echo "sim_cli_test: OK"

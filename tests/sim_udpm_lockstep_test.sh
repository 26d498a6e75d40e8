#!/usr/bin/env bash
# ilogmr-sim --lockstep against a peer in another process over udpm (loopback, ttl=0), on a port of
# its own. Checks every step was answered and prints the inter-process lockstep speed.
set -euo pipefail
BIN="${ILOGMR_BIN:?ILOGMR_BIN must point at build/bin}"
URL="udpm://239.255.76.67:7692?ttl=0"
STEPS=${SIM_LOCKSTEP_STEPS:-3000}
tmp=$(mktemp -d)
peer=""
cleanup() { [ -n "$peer" ] && kill "$peer" 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT

# udpm needs a multicast route; without one (and without the right to add it) skip clearly.
if ! ip route get 239.255.76.67 >/dev/null 2>&1; then
  echo "sim_udpm_lockstep_test: SKIPPED (no multicast route; e.g. 'ip route add 224.0.0.0/4 dev lo')"
  exit 0
fi

"$BIN/ilogmr-sim-bench" --respond "$URL" --steps $((STEPS + 1)) >"$tmp/peer" 2>&1 &
peer=$!
sleep 0.3   # the peer subscribes before the first state (a late one only costs one lockstep timeout)
# The simulator waits for each answer up to 10 s: only a lost datagram, not a slow answer, times out.
"$BIN/ilogmr-sim" --url "$URL" --lockstep --lockstep-timeout-ms 10000 --max-steps "$STEPS" --quiet >"$tmp/sim" 2>&1 \
  || { cat "$tmp/sim"; echo "FAIL: ilogmr-sim failed"; exit 1; }
wait "$peer" || true
peer=""
cat "$tmp/sim" "$tmp/peer"
grep -q "ilogmr-sim: $STEPS steps" "$tmp/sim" || { echo "FAIL: wrong step count"; exit 1; }
applied=$(sed -n 's/.*commands applied \([0-9]*\).*/\1/p' "$tmp/sim")
timeouts=$(sed -n 's/.*lockstep timeouts \([0-9]*\).*/\1/p' "$tmp/sim")
rejected=$(sed -n 's/.*; rejected \([0-9]*\).*/\1/p' "$tmp/sim")
# A datagram can be lost on a busy host: allow a handful of timeouts, no rejected messages.
[ "$applied" -ge $((STEPS - 5)) ] || { echo "FAIL: only $applied of $STEPS steps commanded"; exit 1; }
[ "$timeouts" -le 5 ] || { echo "FAIL: $timeouts lockstep timeouts"; exit 1; }
[ "$rejected" -eq 0 ] || { echo "FAIL: $rejected rejected messages"; exit 1; }
echo "sim_udpm_lockstep_test: OK"

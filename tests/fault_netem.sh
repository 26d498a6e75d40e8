#!/usr/bin/env bash
# Across hosts (issue 13, item 14): the simulator and the controller in two network namespaces
# joined by a veth pair (a private /30 that exists only inside them, a multicast route per
# namespace, udpm with ttl=1), with loss, delay, reordering and an outage on the path. The
# impairment is the kernel's netem (tc qdisc ... netem on both veth ends) where the kernel has
# sch_netem; otherwise tools/lib/lcm-netem does the same in user space inside the simulator's
# namespace (the simulator on a ttl=0 URL there, lcm-netem forwarding its states over the veth
# and the controller's commands back, each delayed, jittered, dropped). Shown:
#  1. a reach (task 1) without impairment, then at 5 % loss and 10 ms delay each way: the hand
#     ends within the runner's success radius (0.15 x the initial hand-object distance);
#  2. a reach with reordering (10 ms +- 8 ms each way, 5 % loss): the commands stay finite;
#  3. an outage of 200 ms (100 % loss): the watchdog fires (stale zero commands, a stale status)
#     and the controller predicts again after it;
#  4. the controller followed the two simulator restarts and took no reordered state for a third;
#  5. every command of the run is finite and within the speed limit, every state's hand inside the
#     workspace box.
# The figures are printed (not asserted: machine speed). Skips only where namespaces cannot be
# created. Every wait has a ceiling of 60 s (a hung process), not a guess of the time.
source "$(dirname "${BASH_SOURCE[0]}")/fault_lib.sh"
fault_init fault_netem 7891
NA=ilogmr-netem-a-$$ NB=ilogmr-netem-b-$$ VA=ilgA$$ VB=ilgB$$
ADDR_A=10.254.213.1 ADDR_B=10.254.213.2
PORT_W=7892 PORT_L=7893
URL_W="udpm://239.255.76.67:$PORT_W?ttl=1"
URL_L="udpm://239.255.76.67:$PORT_L?ttl=0"

netns_cleanup() {
  local p
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
  ip netns del "$NA" 2>/dev/null || true
  ip netns del "$NB" 2>/dev/null || true  # the veth pair goes with its namespaces
}
trap 'rc=$?; netns_cleanup; (exit $rc); fault_cleanup' EXIT

if ! ip netns add "$NA" 2>"$T/netns.err" || ! ip netns add "$NB" 2>>"$T/netns.err"; then
  echo "fault_netem: SKIPPED (cannot create network namespaces: $(head -1 "$T/netns.err"))"
  exit 0
fi
ip link add "$VA" type veth peer name "$VB" || fail "cannot create a veth pair"
ip link set "$VA" netns "$NA" && ip link set "$VB" netns "$NB" || fail "cannot move the veth ends"
for ns in "$NA:$VA:$ADDR_A" "$NB:$VB:$ADDR_B"; do
  IFS=: read -r n dev addr <<<"$ns"
  ip -n "$n" link set lo up
  ip -n "$n" addr add "$addr/30" dev "$dev"
  ip -n "$n" link set "$dev" up
  ip -n "$n" route add 224.0.0.0/4 dev "$dev"
done
if command -v ping >/dev/null; then
  ip netns exec "$NA" ping -c 1 -W 5 "$ADDR_B" >/dev/null 2>&1 || fail "the namespaces do not reach each other"
fi
in_a() { ip netns exec "$NA" "$@"; }
in_b() { ip netns exec "$NB" "$@"; }

if in_a tc qdisc add dev "$VA" root netem delay 0ms 2>/dev/null; then
  KIND=netem
  in_b tc qdisc add dev "$VB" root netem delay 0ms
  SIM_URL=$URL_W
else
  KIND=lcm-netem
  SIM_URL=$URL_L
fi
echo "fault_netem: namespaces $NA ($ADDR_A, the simulator) and $NB ($ADDR_B, the controller), $URL_W;" \
  "impairment by $KIND"
impair() {  # <loss 0..1> <delay ms> <jitter ms>: each way
  if [[ $KIND == netem ]]; then
    local pct
    pct=$("$ILOGMR_PYTHON" -c "print($1 * 100)")
    in_a tc qdisc change dev "$VA" root netem delay "${2}ms" "${3}ms" loss "${pct}%"
    in_b tc qdisc change dev "$VB" root netem delay "${2}ms" "${3}ms" loss "${pct}%"
  else
    printf '{"loss": %s, "delay_ms": %s, "jitter_ms": %s}\n' "$1" "$2" "$3" >"$T/netem.json.tmp"
    mv "$T/netem.json.tmp" "$T/netem.json"
  fi
}
impair 0 0 0
if [[ $KIND == lcm-netem ]]; then
  start_bg netem ip netns exec "$NA" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/lib/lcm-netem" --local "$URL_L" --wide "$URL_W" \
    --control "$T/netem.json" --ready "$T/netem.ready" --stats "$T/netem-stats.json"
  NETEM=$LAST_PID
  wait_file "$T/netem.ready" 60 || fail "lcm-netem did not start"
fi

db=$T/demos.db
make_store "$db" 1,2,3,4 2 91
bus=$T/bus.jsonl
start_bg listen ip netns exec "$NB" "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" listen --url "$URL_W" \
  --channels ILOGMR_COMMAND,ILOGMR_STATUS,ILOGMR_STATE --out "$bus" --ready "$T/listen.ready"
LISTEN=$LAST_PID
wait_file "$T/listen.ready" 60 || fail "the listener did not start"
start_bg ctl ip netns exec "$NB" "$BIN/ilogmr-controller" --url "$URL_W" --store "$db" --mode reproduce
CTL=$LAST_PID
in_b "$ILOGMR_PYTHON" "$ILOGMR_SOURCE/tools/py/lcm_fault.py" wait --url "$URL_W" --cond "demos == 8" --timeout 60 \
  >/dev/null || fail "the controller did not load the store"

OBJECT=-0.30,1.03 START=0.02,0.76
# reach <tag>: a fresh simulator in the first namespace; returns once the hand has moved and then
# rested (under 2 mm in the last second of sim time, states seen in the controller's namespace),
# or after 20 s of sim time (the episode's end then); the final hand-object distance in a JSON file.
reach() {
  local tag=$1 t0
  t0=$(date +%s.%N)
  start_bg "sim_$tag" ip netns exec "$NA" "$BIN/ilogmr-sim" --url "$SIM_URL" --object="$OBJECT" --start="$START" --progress-s 0
  SIM=$LAST_PID
  "$ILOGMR_PYTHON" - "$bus" "$t0" "$T/reach_$tag.json" <<'PY' || fail "$tag: no end of the reach (rest or 20 s of sim time) within 60 s"
import json, math, sys, time
path, t0, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
CAP_S = 20.0  # [s] of sim time: the episode's end if the hand never rests (the runner's is 1.25 x a demo's)
end = time.monotonic() + 60
states = []
while time.monotonic() < end:
    states = []
    for line in open(path):
        if not line.endswith("\n"):
            break
        r = json.loads(line)
        if r["channel"] == "ILOGMR_STATE" and not r.get("undecodable") and r["wall"] >= t0:
            states.append(r)
    if states:
        h0, last = states[0]["hand"], states[-1]
        moved = math.dist(h0, last["hand"]) > 0.05
        sim_s = (last["utime"] - states[0]["utime"]) * 1e-6
        recent = [s for s in states if s["utime"] >= last["utime"] - 1e6]
        rest = sim_s > 2 and max(math.dist(s["hand"], last["hand"]) for s in recent) < 0.002
        if (moved and rest) or sim_s >= CAP_S:
            d0 = math.dist(h0, states[0]["object"])
            d = math.dist(last["hand"], last["object"])
            json.dump({"initial": d0, "final": d, "seconds": sim_s, "ended": "at rest" if rest else "at the cap",
                       "t0": t0, "t1": last["wall"]}, open(out, "w"))
            sys.exit(0)
    time.sleep(0.2)
if states:
    print(f"reach: {len(states)} states over {sim_s:.1f} s of sim time, the hand {math.dist(last['hand'], last['object']):.3f} m "
          f"from the object, moved {moved}", file=sys.stderr)
sys.exit(1)
PY
}
end_sim() { stop_pid "$SIM" TERM || true; }

reach clean
end_sim
impair 0.05 10 0
reach lossy
end_sim
impair 0.05 10 8
reach reorder
# The outage, with the arm at rest after the reach: 100 % loss for 200 ms, then as before.
t_out=$(date +%s.%N)
impair 1 10 8
sleep 0.2
impair 0.05 10 8
t_back=$(date +%s.%N)
wait_bus "$bus" 60 "any(not s['stale'] for s in status) and sum(1 for c in cmds if c['flags'] & 1) >= 50" "$t_back" \
  || fail "the controller did not predict again after the outage"
impair 0 0 0
end_sim
sleep 0.2
stop_pid "$CTL" TERM || fail "the controller did not exit 0 on SIGTERM"
stop_pid "$LISTEN" TERM || true
if [[ $KIND == lcm-netem ]]; then stop_pid "$NETEM" TERM || true; fi
grep -E "states admitted|samples refused|I/O:" "$T/ctl.log" | sed 's/^/  controller: /' || true
# The two simulator restarts were followed, and no reordered state was taken for a third.
grep -q "source restarts followed 2\b" "$T/ctl.log" \
  || fail "the controller did not follow exactly the 2 simulator restarts: $(grep -o 'source restarts followed [0-9]*' "$T/ctl.log")"

"$ILOGMR_PYTHON" - "$bus" "$T" "$t_out" "$t_back" <<'PY' || fail "the run across the namespaces is not clean"
import json, math, os, sys
path, tdir, t_out, t_back = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
recs = [json.loads(l) for l in open(path) if l.endswith("\n")]
cmds = [r for r in recs if r["channel"] == "ILOGMR_COMMAND" and not r.get("undecodable")]
status = [r for r in recs if r["channel"] == "ILOGMR_STATUS" and not r.get("undecodable")]
VALID, STALE = 1, 2
for c in cmds:
    assert all(isinstance(x, float) and math.isfinite(x) for x in c["velocity"]), c
    assert math.hypot(*c["velocity"]) <= 0.6 + 1e-9, c
vmax = max(math.hypot(*c["velocity"]) for c in cmds)
states = [r for r in recs if r["channel"] == "ILOGMR_STATE" and not r.get("undecodable")]
out = [s["hand"] for s in states if not (-0.75 - 0.02 <= s["hand"][0] <= 0.75 + 0.02 and 0.15 - 0.02 <= s["hand"][1] <= 1.30 + 0.02)]
assert not out, f"{len(out)} states with the hand outside the workspace box: {out[:3]}"
print(f"  {len(cmds)} commands seen in the controller's namespace, all finite; max speed {vmax:.3f} m/s (limit 0.6); "
      f"{len(states)} states, the hand inside the workspace box")
reaches = {t: json.load(open(os.path.join(tdir, f"reach_{t}.json"))) for t in ("clean", "lossy", "reorder")}
for t, r in reaches.items():
    w = [c for c in cmds if r["t0"] <= c["wall"] <= r["t1"]]
    valid = sum(1 for c in w if c["flags"] & VALID)
    stale = sum(1 for c in w if c["flags"] & STALE)
    print(f"  reach {t:8s}: final hand-object distance {100 * r['final']:.1f} cm (initial {100 * r['initial']:.1f} cm, "
          f"success <= {15 * r['initial']:.1f} cm), {r['ended']} after {r['seconds']:.1f} s; commands {len(w)}, valid {valid}, stale {stale}")
for t in ("clean", "lossy"):
    r = reaches[t]
    assert r["final"] <= 0.15 * r["initial"], f"{t}: the reach ended {r['final']:.3f} m from the object"
# The outage: stale zero commands and a stale status within it (or the ticks right after it, while
# the first states after it are on their way).
win = [c for c in cmds if t_out <= c["wall"] <= t_back + 0.1]
stale = [c for c in win if c["flags"] & STALE]
assert stale, "the watchdog did not fire during the 200 ms outage"
assert all(c["velocity"] == [0.0, 0.0] for c in stale), "a stale command is not zero"
assert any(s["stale"] for s in status if t_out <= s["wall"] <= t_back + 0.2), "no stale status during the outage"
first_stale = stale[0]["wall"]
last_stale = stale[-1]["wall"]
print(f"  outage 200 ms (100 % loss): {len(stale)} stale zero ticks over {1000 * (last_stale - first_stale):.0f} ms, "
      f"first {1000 * (first_stale - t_out):.0f} ms after it began; {len(win)} commands in it")
last = status[-1]
print(f"  status at the end: out_of_order {last['rejected_out_of_order']}, repeated {last['rejected_repeated']}, "
      f"prediction_failures {last.get('prediction_failures', 'n/a')}, overruns {last['overruns']}")
st = os.path.join(tdir, "netem-stats.json")
if os.path.exists(st):
    print(f"  lcm-netem: {json.load(open(st))}")
PY
echo "fault_netem: OK"

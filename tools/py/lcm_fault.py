#!/usr/bin/env python3
"""Fault injection and observation over LCM for the reliability tests (tests/fault_*.sh).

Subcommands (each takes --url; generated types come from PYTHONPATH, build/gen/python):
  listen   record decoded messages of some channels as JSON lines until killed or --seconds
  relay    forward channels between two URLs with loss, duplication and reordering
  inject   publish bad messages (garbage, NaN, Inf, wrong sizes, repeated/old seq, huge counts)
  mode     publish a controller_mode_t
  wait     wait for a message on a channel whose fields satisfy a Python expression; print it
  events   publish demo_event_t / arm_state_t sequences (a demonstration far longer than allowed)
  samples  publish demo_sample_t's (optionally announced by a COMMITTED event, as a recorder does)
  states   publish arm_state_t's at one hand position at a fixed rate
  logcat   decode an lcm-logger file into JSON lines
  flood    publish garbage on some channels at a high rate, bounded in count and time
Every subcommand exits non-zero with a message on a bad argument or a timeout.
"""
import argparse
import json
import math
import os
import random
import select
import signal
import struct
import sys
import time

import lcm

try:
    from ilogmr import (arm_state_t, controller_mode_t, controller_status_t, demo_event_t, demo_sample_t,
                        scene_reset_t, velocity_command_t)
except ImportError as e:  # pragma: no cover
    sys.exit(f"lcm_fault: cannot import the generated ilogmr types ({e}); set PYTHONPATH to build/gen/python")

TYPES = {
    "ILOGMR_STATE": arm_state_t,
    "ILOGMR_COMMAND": velocity_command_t,
    "ILOGMR_RESET": scene_reset_t,
    "ILOGMR_DEMO_EVENT": demo_event_t,
    "ILOGMR_SAMPLE": demo_sample_t,
    "ILOGMR_MODE": controller_mode_t,
    "ILOGMR_STATUS": controller_status_t,
}
MODES = {"idle": 0, "teach": 1, "reproduce": 2}


def to_dict(msg):
    out = {}
    for name in msg.__slots__:
        v = getattr(msg, name)
        if isinstance(v, (list, tuple)):
            v = [x if not isinstance(x, float) or math.isfinite(x) else repr(x) for x in v]
        elif isinstance(v, float) and not math.isfinite(v):
            v = repr(v)
        elif isinstance(v, bytes):
            v = v.hex()
        out[name] = v
    return out


def decode(channel, data):
    t = TYPES.get(channel)
    if t is None:
        return None
    try:
        return t.decode(data)
    except Exception:  # garbage on the channel
        return None


stop = False


def on_signal(*_):
    global stop
    stop = True


signal.signal(signal.SIGTERM, on_signal)
signal.signal(signal.SIGINT, on_signal)


def serve(lc, seconds):
    """Handles messages until stop or the time is up."""
    end = time.monotonic() + seconds if seconds > 0 else float("inf")
    fd = lc.fileno()
    while not stop and time.monotonic() < end:
        r, _, _ = select.select([fd], [], [], min(0.05, max(0.0, end - time.monotonic())))
        if r:
            lc.handle()


def cmd_listen(a):
    lc = lcm.LCM(a.url)
    out = open(a.out, "w", buffering=1) if a.out != "-" else sys.stdout
    t0 = time.monotonic()
    counts = {}

    def handler(channel, data):
        msg = decode(channel, data)
        counts[channel] = counts.get(channel, 0) + 1
        rec = {"t": round(time.monotonic() - t0, 6), "wall": time.time(), "channel": channel, "bytes": len(data)}
        if msg is None:
            rec["undecodable"] = True
        else:
            rec.update(to_dict(msg))
        out.write(json.dumps(rec) + "\n")

    for ch in a.channels.split(","):
        lc.subscribe(ch, handler)
    if a.ready:
        open(a.ready, "w").close()
    serve(lc, a.seconds)
    out.flush()
    print(f"lcm_fault listen: {json.dumps(counts)}", file=sys.stderr)


def cmd_relay(a):
    """Forwards `--forward` channels from --url to --to with faults, `--back` channels from --to
    to --url unchanged. Faults: each message is dropped with --loss, sent twice with --dup, held
    back and sent after the next one with --reorder."""
    src = lcm.LCM(a.url)
    dst = lcm.LCM(a.to)
    rng = random.Random(a.seed)
    stats = {"in": 0, "out": 0, "dropped": 0, "duplicated": 0, "reordered": 0, "back": 0}
    held = []

    def fwd(channel, data):
        stats["in"] += 1
        if rng.random() < a.loss:
            stats["dropped"] += 1
            return
        if not held and rng.random() < a.reorder:
            held.append((channel, data))  # goes out after the next message
            stats["reordered"] += 1
            return
        dst.publish(channel, data)
        stats["out"] += 1
        if rng.random() < a.dup:
            dst.publish(channel, data)
            stats["out"] += 1
            stats["duplicated"] += 1
        while held:
            dst.publish(*held.pop())
            stats["out"] += 1

    def back(channel, data):
        stats["back"] += 1
        src.publish(channel, data)

    for ch in a.forward.split(","):
        src.subscribe(ch, fwd)
    for ch in filter(None, a.back.split(",")):
        dst.subscribe(ch, back)
    if a.ready:
        open(a.ready, "w").close()
    end = time.monotonic() + a.seconds if a.seconds > 0 else float("inf")
    fds = [src.fileno(), dst.fileno()]
    while not stop and time.monotonic() < end:
        r, _, _ = select.select(fds, [], [], 0.05)
        if src.fileno() in r:
            src.handle()
        if dst.fileno() in r:
            dst.handle()
    print(f"lcm_fault relay: {json.dumps(stats)}", file=sys.stderr)
    if a.stats:
        with open(a.stats, "w") as f:
            json.dump(stats, f)


def state_msg(seq, hand=(0.0, 0.75), utime=None):
    s = arm_state_t()
    s.utime = utime if utime is not None else 1_000_000 + 10_000 * seq
    s.seq = seq
    s.episode_id = 1
    s.hand = list(hand)
    s.hand_velocity = [0.0, 0.0]
    s.start = [0.0, 0.75]
    s.object = [-0.3, 1.05]
    s.num_joints = 3
    s.joint_angle = [1.2, -0.6, -0.4]
    s.joint_velocity = [0.0, 0.0, 0.0]
    return s


def sample_msg(demo_id, index, count):
    m = demo_sample_t()
    m.utime = 1_000_000 + 10_000 * index
    m.demo_id = demo_id
    m.index = index
    m.count = count
    m.state = [0.0, 0.0, 0.0, 0.75, 0.3, -0.3, -0.3, 1.05]
    m.velocity = [0.1, 0.0]
    return m


def bad_messages(kind, i, rng):
    """(channel, bytes) of one bad message of the given kind."""
    if kind == "garbage":
        ch = rng.choice(["ILOGMR_STATE", "ILOGMR_SAMPLE", "ILOGMR_MODE", "ILOGMR_DEMO_EVENT"])
        return ch, bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 300)))
    if kind == "truncated":
        data = state_msg(10_000_000 + i).encode()
        return "ILOGMR_STATE", data[: rng.randint(0, len(data) - 1)]
    if kind == "extended":
        return "ILOGMR_STATE", state_msg(10_000_000 + i).encode() + b"\0\0\0\0"
    if kind in ("nan", "inf"):
        v = float("nan") if kind == "nan" else float("inf")
        s = state_msg(10_000_000 + i)
        field = rng.choice(["hand", "start", "object", "hand_velocity"])
        arr = list(getattr(s, field))
        arr[rng.randint(0, 1)] = v if rng.random() < 0.5 else -v
        setattr(s, field, arr)
        return "ILOGMR_STATE", s.encode()
    if kind == "nan_sample":
        m = sample_msg(900 + i % 3, i % 50, 50)
        m.velocity = [float("nan"), 0.0]
        return "ILOGMR_SAMPLE", m.encode()
    if kind == "badsize":
        s = state_msg(10_000_000 + i)
        s.num_joints = rng.choice([-1, 0, 4, 1 << 30])
        return "ILOGMR_STATE", s.encode()
    if kind == "huge_count":
        return "ILOGMR_SAMPLE", sample_msg(777, i, 2_000_000_000).encode()
    if kind == "bad_mode":
        m = controller_mode_t()
        m.utime = 0
        m.mode = rng.choice([-1, 3, 99])
        return "ILOGMR_MODE", m.encode()
    raise SystemExit(f"lcm_fault inject: unknown kind {kind}")


def cmd_inject(a):
    lc = lcm.LCM(a.url)
    rng = random.Random(a.seed)
    kinds = a.kinds.split(",")
    period = 1.0 / a.rate if a.rate > 0 else 0.0
    next_t = time.monotonic()
    counts = {}
    for i in range(a.count):
        if stop:
            break
        kind = kinds[i % len(kinds)]
        ch, data = bad_messages(kind, i, rng)
        lc.publish(ch, data)
        counts[kind] = counts.get(kind, 0) + 1
        if period > 0:
            next_t += period
            d = next_t - time.monotonic()
            if d > 0:
                time.sleep(d)
    print(f"lcm_fault inject: {json.dumps(counts)}", file=sys.stderr)


def flood_pool(channel, rng, n=256):
    """Garbage for one channel: random bytes of random sizes; the channel type's size with a wrong
    fingerprint; a valid message of the type cut or lengthened; another type's valid message."""
    own = TYPES[channel]
    good = state_msg(1).encode() if own is arm_state_t else sample_msg(1, 0, 10).encode()
    other = sample_msg(1, 0, 10).encode() if own is arm_state_t else state_msg(1).encode()
    pool = []
    for i in range(n):
        k = i % 4
        if k == 0:
            pool.append(bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 300))))
        elif k == 1:
            pool.append(bytes(rng.getrandbits(8) for _ in range(len(good))))
        elif k == 2:
            pool.append(good[: rng.randint(0, len(good) - 1)] if i % 8 < 4 else good + b"\0" * rng.randint(1, 16))
        else:
            pool.append(other)
    return pool


def cmd_flood(a):
    """--rate garbage messages per second on each of --channels for at most --seconds and at most
    --count per channel; writes what it published (per channel, and the seconds) to --stats."""
    lc = lcm.LCM(a.url)
    rng = random.Random(a.seed)
    chans = a.channels.split(",")
    pools = {ch: flood_pool(ch, rng) for ch in chans}
    sent = {ch: 0 for ch in chans}
    batch = max(1, int(a.rate / 200))  # messages per channel per 5 ms
    t0 = time.monotonic()
    k = 0
    while not stop and time.monotonic() - t0 < a.seconds and min(sent.values()) < a.count:
        for ch in chans:
            pool = pools[ch]
            for _ in range(min(batch, a.count - sent[ch])):
                lc.publish(ch, pool[sent[ch] % len(pool)])
                sent[ch] += 1
        k += 1
        d = t0 + k * batch / a.rate - time.monotonic()
        if d > 0:
            time.sleep(d)
    out = {"sent": sent, "seconds": round(time.monotonic() - t0, 3)}
    print(f"lcm_fault flood: {json.dumps(out)}", file=sys.stderr)
    if a.stats:
        with open(a.stats, "w") as f:
            json.dump(out, f)


def cmd_mode(a):
    lc = lcm.LCM(a.url)
    m = controller_mode_t()
    m.utime = int(time.time() * 1e6)
    m.mode = MODES[a.mode]
    for _ in range(a.repeat):
        lc.publish("ILOGMR_MODE", m.encode())
        time.sleep(0.02)


def cmd_wait(a):
    lc = lcm.LCM(a.url)
    found = []

    def handler(channel, data):
        msg = decode(channel, data)
        if msg is None or found:
            return
        d = to_dict(msg)
        if eval(a.cond, {"math": math}, dict(d)):  # test-only helper; expressions come from our scripts
            found.append(d)

    lc.subscribe(a.channel, handler)
    end = time.monotonic() + a.timeout
    while not found and not stop and time.monotonic() < end:
        r, _, _ = select.select([lc.fileno()], [], [], 0.05)
        if r:
            lc.handle()
    if not found:
        sys.exit(f"lcm_fault wait: no {a.channel} message with {a.cond} within {a.timeout} s")
    print(json.dumps(found[0]))


def cmd_events(a):
    """A demonstration of --states states between BEGIN and END (for the recorder's length cap)."""
    lc = lcm.LCM(a.url)
    e = demo_event_t()
    e.utime = 0
    e.demo_id = -1
    if a.only:
        e.type = demo_event_t.END if a.only == "end" else demo_event_t.CANCEL
        lc.publish("ILOGMR_DEMO_EVENT", e.encode())
        return
    e.type = demo_event_t.BEGIN
    lc.publish("ILOGMR_DEMO_EVENT", e.encode())
    time.sleep(0.05)
    t0 = time.monotonic()
    for k in range(a.states):
        lc.publish("ILOGMR_STATE", state_msg(a.first_seq + k, hand=(0.001 * (k % 100), 0.75)).encode())
        if a.rate > 0:
            d = t0 + (k + 1) / a.rate - time.monotonic()
            if d > 0:
                time.sleep(d)
    time.sleep(0.05)
    if a.no_end:  # the demonstrator died
        return
    e.type = demo_event_t.END
    lc.publish("ILOGMR_DEMO_EVENT", e.encode())
    time.sleep(0.05)


def setf(msg, name, value):
    """Sets a field the message type has (an older build's types lack the newer fields)."""
    if name in msg.__slots__:
        setattr(msg, name, value)


def cmd_samples(a):
    """--n samples of demonstration --demo-id (indices from --first-index, count --count), each with
    --state and --velocity; with --announce a COMMITTED event (the recorder's) comes first."""
    lc = lcm.LCM(a.url)
    if a.announce:
        e = demo_event_t()
        e.utime = int(time.time() * 1e6)
        e.type = getattr(demo_event_t, "COMMITTED", 5)
        e.demo_id = a.demo_id
        setf(e, "count", a.count)
        setf(e, "source_id", a.source)
        for _ in range(2):
            lc.publish("ILOGMR_DEMO_EVENT", e.encode())
        time.sleep(0.01)
    state = [float(x) for x in a.state.split(",")]
    velocity = [float(x) for x in a.velocity.split(",")]
    t0 = time.monotonic()
    for k in range(a.n):
        m = sample_msg(a.demo_id + (k // a.count if a.new_id_every_count else 0), (a.first_index + k) % a.count,
                       a.count)
        m.state = list(state)
        m.state[0] += a.spread * (k % 97)
        m.velocity = list(velocity)
        setf(m, "source_id", a.source)
        lc.publish("ILOGMR_SAMPLE", m.encode())
        if a.rate > 0:
            d = t0 + (k + 1) / a.rate - time.monotonic()
            if d > 0:
                time.sleep(d)
    took = time.monotonic() - t0
    print(json.dumps({"published": a.n, "seconds": round(took, 6)}))


def cmd_states(a):
    """States at --hand (object and start as state_msg) at --rate for --seconds, seq from --first-seq."""
    lc = lcm.LCM(a.url)
    hand = tuple(float(x) for x in a.hand.split(","))
    t0 = time.monotonic()
    k = 0
    while not stop and time.monotonic() - t0 < a.seconds:
        lc.publish("ILOGMR_STATE", state_msg(a.first_seq + k, hand=hand).encode())
        k += 1
        d = t0 + k / a.rate - time.monotonic()
        if d > 0:
            time.sleep(d)
    print(f"lcm_fault states: {json.dumps({'published': k, 'first_seq': a.first_seq})}", file=sys.stderr)


def cmd_logcat(a):
    log = lcm.EventLog(a.log, "r")
    out = open(a.out, "w") if a.out != "-" else sys.stdout
    want = set(a.channels.split(",")) if a.channels else None
    for ev in log:
        if want is not None and ev.channel not in want:
            continue
        rec = {"t": ev.timestamp, "channel": ev.channel, "bytes": len(ev.data)}
        msg = decode(ev.channel, ev.data)
        if msg is None:
            rec["undecodable"] = True
        else:
            rec.update(to_dict(msg))
        out.write(json.dumps(rec) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)

    s = sub.add_parser("listen", help="record channels as JSON lines")
    s.add_argument("--url", required=True)
    s.add_argument("--channels", default="ILOGMR_COMMAND,ILOGMR_STATUS")
    s.add_argument("--seconds", type=float, default=0, help="stop after this long (0: until SIGTERM)")
    s.add_argument("--out", default="-")
    s.add_argument("--ready", help="touch this file once subscribed")
    s.set_defaults(func=cmd_listen)

    s = sub.add_parser("relay", help="forward with loss, duplication, reordering")
    s.add_argument("--url", required=True, help="source side (e.g. the sim's)")
    s.add_argument("--to", required=True, help="destination side (e.g. the controller's)")
    s.add_argument("--forward", default="ILOGMR_STATE")
    s.add_argument("--back", default="ILOGMR_COMMAND")
    s.add_argument("--loss", type=float, default=0.0)
    s.add_argument("--dup", type=float, default=0.0)
    s.add_argument("--reorder", type=float, default=0.0)
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--seconds", type=float, default=0)
    s.add_argument("--ready")
    s.add_argument("--stats", help="write the counts as JSON here at exit")
    s.set_defaults(func=cmd_relay)

    s = sub.add_parser("inject", help="publish bad messages")
    s.add_argument("--url", required=True)
    s.add_argument("--kinds", default="garbage,truncated,extended,nan,inf,badsize,nan_sample,huge_count,bad_mode")
    s.add_argument("--count", type=int, default=100)
    s.add_argument("--rate", type=float, default=200.0, help="messages per second (0: as fast as possible)")
    s.add_argument("--seed", type=int, default=1)
    s.set_defaults(func=cmd_inject)

    s = sub.add_parser("flood", help="publish garbage at a high rate (bounded in count and time)")
    s.add_argument("--url", required=True)
    s.add_argument("--channels", default="ILOGMR_STATE,ILOGMR_SAMPLE")
    s.add_argument("--rate", type=float, default=20000.0, help="messages per second on each channel")
    s.add_argument("--seconds", type=float, default=10.0, help="at most this long")
    s.add_argument("--count", type=int, default=200000, help="at most this many per channel")
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--stats", help="write what was published as JSON here")
    s.set_defaults(func=cmd_flood)

    s = sub.add_parser("mode", help="publish a controller mode")
    s.add_argument("--url", required=True)
    s.add_argument("mode", choices=sorted(MODES))
    s.add_argument("--repeat", type=int, default=3)
    s.set_defaults(func=cmd_mode)

    s = sub.add_parser("wait", help="wait for a matching message, print it as JSON")
    s.add_argument("--url", required=True)
    s.add_argument("--channel", default="ILOGMR_STATUS")
    s.add_argument("--cond", default="True", help="Python expression over the message's fields")
    s.add_argument("--timeout", type=float, default=10.0)
    s.set_defaults(func=cmd_wait)

    s = sub.add_parser("events", help="publish BEGIN, --states states, END")
    s.add_argument("--url", required=True)
    s.add_argument("--states", type=int, default=1000)
    s.add_argument("--first-seq", type=int, default=1)
    s.add_argument("--rate", type=float, default=0.0, help="states per second (0: as fast as possible)")
    s.add_argument("--no-end", action="store_true", help="publish BEGIN and the states, never END")
    s.add_argument("--only", choices=["end", "cancel"], help="publish just this event")
    s.set_defaults(func=cmd_events)

    s = sub.add_parser("samples", help="publish demo_sample_t's, optionally announced (COMMITTED)")
    s.add_argument("--url", required=True)
    s.add_argument("--demo-id", type=int, required=True)
    s.add_argument("--count", type=int, default=10, help="the samples' count field (and the COMMITTED's)")
    s.add_argument("--n", type=int, default=10, help="samples to publish")
    s.add_argument("--first-index", type=int, default=0)
    s.add_argument("--new-id-every-count", action="store_true", help="demo id + 1 after each --count samples")
    s.add_argument("--state", default="0.0,0.0,0.0,0.75,0.3,-0.3,-0.3,1.05")
    s.add_argument("--spread", type=float, default=0.0, help="state[0] += spread * (k %% 97)")
    s.add_argument("--velocity", default="0.1,0.0")
    s.add_argument("--announce", action="store_true", help="publish COMMITTED (demo id, count, --source) first")
    s.add_argument("--source", type=int, default=0, help="source_id of the COMMITTED and of the samples")
    s.add_argument("--rate", type=float, default=0.0, help="samples per second (0: as fast as possible)")
    s.set_defaults(func=cmd_samples)

    s = sub.add_parser("states", help="publish states at one hand position")
    s.add_argument("--url", required=True)
    s.add_argument("--hand", default="0.0,0.75")
    s.add_argument("--rate", type=float, default=100.0)
    s.add_argument("--seconds", type=float, default=1.0)
    s.add_argument("--first-seq", type=int, default=1)
    s.set_defaults(func=cmd_states)

    s = sub.add_parser("logcat", help="decode an lcm-logger file into JSON lines")
    s.add_argument("log")
    s.add_argument("--channels", default="")
    s.add_argument("--out", default="-")
    s.set_defaults(func=cmd_logcat)

    a = p.parse_args()
    a.func(a)


if __name__ == "__main__":
    main()

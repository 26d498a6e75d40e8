#!/usr/bin/env python3
"""Replay one arm scene in process from a recorded store: the reproduction the processes ran,
without them, traced tick by tick.

A run that fails through the processes (`ilogmr-experiment`'s runs.csv: start_x, start_y, object_x,
object_y) is taught here from the very samples the controller stored (`ilogmr-recorder --store
OUT/work/all.db export --csv demos.csv`: its demo, hand, object, start and vel columns) with the
arm's options (`ilogmr.arm_options()`, as ilogmr-rollout and ilogmr-bench use them), then reproduced
by Euler-integrating the hand with the model's prediction at 100 Hz, the speed limited to the
controller's 0.6 m/s (like ilogmr-rollout). It prints every --trace-every-th tick: the hand relative
to the object, the command, and per framing its prediction, E_f and weight; then the final hand,
the path length and the mean weights. `--option NAME=VALUE` overrides an Options field for a
what-if (e.g. warm_start=false).

  PYTHONPATH=build/python .venv/bin/python tools/py/replay_scene.py --csv demos.csv \\
      --start -0.155 0.662 --object 0.009 0.416 --steps 397 [--trace-every 10] [--option warm_start=false]
"""
import argparse
import sys

import numpy as np

import ilogmr

MAX_SPEED = 0.6  # [m/s] scene::kMaxHandSpeed, the controller's limit
DT = 0.01  # [s] the controller's 100 Hz
COLUMNS = ("demo", "hand_x", "hand_y", "object_x", "object_y", "start_x", "start_y", "vel_x", "vel_y")


def load_export(path):
    """The recorder's export CSV: {demo id: (states (n, 8), velocities (n, 2))}, in file order."""
    try:
        d = np.genfromtxt(path, delimiter=",", names=True)
    except OSError as e:
        sys.exit(f"replay_scene: {path}: {e}")
    missing = [c for c in COLUMNS if d.dtype.names is None or c not in d.dtype.names]
    if missing:
        sys.exit(f"replay_scene: {path}:1: missing column(s) {', '.join(missing)} (an `ilogmr-recorder export` CSV)")
    d = np.atleast_1d(d)
    values = np.stack([d[c] for c in COLUMNS], 1)
    bad = np.flatnonzero(~np.isfinite(values).all(1))
    if len(bad):
        sys.exit(f"replay_scene: {path}:{bad[0] + 2}: a value that is not a finite number")
    demos = {}
    for demo in dict.fromkeys(d["demo"].astype(np.int64)):
        r = d[d["demo"] == demo]
        states = np.array([ilogmr.arm_state((a["hand_x"], a["hand_y"]), (a["start_x"], a["start_y"]),
                                            (a["object_x"], a["object_y"])) for a in r])
        demos[int(demo)] = (states, np.stack([r["vel_x"], r["vel_y"]], 1))
    return demos


def parse_option(options, text):
    """Sets the Options field NAME of NAME=VALUE, VALUE read as the field's type."""
    name, sep, value = text.partition("=")
    if not sep or name not in ilogmr.Options.fields:
        sys.exit(f"replay_scene: --option {text}: expected NAME=VALUE with NAME one of {', '.join(ilogmr.Options.fields)}")
    current = getattr(options, name)
    if isinstance(current, bool):
        if value.lower() not in ("true", "false", "1", "0"):
            sys.exit(f"replay_scene: --option {text}: {name} is true or false")
        setattr(options, name, value.lower() in ("true", "1"))
    elif isinstance(current, (int, float)):
        try:
            setattr(options, name, type(current)(value))
        except ValueError:
            sys.exit(f"replay_scene: --option {text}: {name} is a number")
    else:
        sys.exit(f"replay_scene: --option {text}: {name} cannot be set from the command line")


def replay(model, start, obj, steps, trace_every, out=sys.stdout):
    """Reproduces from start with the object at obj; returns (final hand, path length, mean weights)."""
    hand = np.array(start, dtype=float)
    model.reset_warm_start()
    weights, path = np.zeros(len(model.framings)), 0.0
    for k in range(steps):
        p = model.predict(ilogmr.arm_state(tuple(hand), tuple(start), tuple(obj)))
        v = np.array(p.mean[:2])
        weights += np.array([f.weight for f in p.framings]) / steps
        if trace_every and k % trace_every == 0:
            frames = " | ".join(f"F{i + 1} {f.prediction[0]:+.3f},{f.prediction[1]:+.3f} E {f.error:.3f} s {f.goal_spread:.2f} "
                                f"pa {f.path_attraction_rate:.1f} se {f.stable_end_rate:.1f} w {f.weight:.2f}"
                                for i, f in enumerate(p.framings))
            print(f"step {k:4d} hand-obj {hand[0] - obj[0]:+.3f},{hand[1] - obj[1]:+.3f} v {v[0]:+.3f},{v[1]:+.3f} | {frames}",
                  file=out)
        speed = float(np.hypot(*v))
        if speed > MAX_SPEED:
            v *= MAX_SPEED / speed
        hand += DT * v
        path += DT * min(speed, MAX_SPEED)
    return hand, path, weights


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--csv", required=True, help="the recorder's export CSV (ilogmr-recorder export --csv)")
    ap.add_argument("--start", type=float, nargs=2, required=True, metavar=("X", "Y"), help="the hand's start [m]")
    ap.add_argument("--object", type=float, nargs=2, required=True, metavar=("X", "Y"), help="the object [m]")
    ap.add_argument("--steps", type=int, default=400, help="ticks to reproduce (runs.csv's steps; default 400)")
    ap.add_argument("--trace-every", type=int, default=10, help="print every this many ticks (0: only the end)")
    ap.add_argument("--option", action="append", default=[], metavar="NAME=VALUE", help="override an Options field")
    ap.add_argument("--version", action="version", version=f"%(prog)s {ilogmr.__version__}")
    a = ap.parse_args(argv)
    if a.steps < 1 or a.trace_every < 0:
        ap.error("--steps must be >= 1 and --trace-every >= 0")
    options = ilogmr.arm_options()
    for text in a.option:
        parse_option(options, text)
    model = ilogmr.Model(options)
    demos = load_export(a.csv)
    for demo, (states, velocities) in demos.items():
        model.insert_batch(states, velocities, demo)
    print(f"taught {len(model)} samples of {len(demos)} demonstrations from {a.csv}")
    hand, path, weights = replay(model, a.start, a.object, a.steps, a.trace_every)
    print(f"final hand-obj {hand[0] - a.object[0]:+.3f},{hand[1] - a.object[1]:+.3f} path {path:.3f} m "
          f"mean weights {' / '.join(f'{w:.2f}' for w in weights)}")


if __name__ == "__main__":
    main()

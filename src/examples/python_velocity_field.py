#!/usr/bin/env python3
"""ILO-GMR from Python, notebook style: demonstrations CSV -> model -> velocity field plot.

  .venv/bin/python src/examples/python_velocity_field.py --csv demos.csv --out field.png

The CSV is the project's demonstrations format (src/store/demo_csv.hpp): columns demo, t, hand_x,
hand_y, object_x, object_y [, start_x, start_y, vel_x, vel_y]; `ilogmr-recorder export --csv` writes
it, `tests/experiment_third_style_demos.py --seed 7 --demos-per-task 5 --out demos.csv` makes one.
The field is drawn for one demonstration's scene (object and start held fixed, hand on a grid).
Needs the bindings in the venv (tools/setup), NumPy and matplotlib (Agg: no display).
"""
import argparse
import csv
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ilogmr  # noqa: E402


# %% The arm's state (src/protocol/arm_features.hpp): hand-start, hand, hand-object, object.
def arm_state(hand, start, obj):
    hand, start, obj = (np.atleast_2d(a) for a in (hand, start, obj))
    return np.hstack([hand - start, hand, hand - obj, np.broadcast_to(obj, hand.shape)])


FRAMINGS = [[0, 1, 6, 7], [2, 3, 6, 7], [4, 5, 6, 7]]  # the paper's F1, F2, F3


# %% Load the demonstrations: rows grouped by `demo`, velocity recorded or by finite differences.
def load_demos(path):
    rows = defaultdict(list)
    with open(path, newline="") as f:
        lines = (line for line in f if line.strip() and not line.startswith("#"))
        for r in csv.DictReader(lines):
            rows[r["demo"]].append({k.lower(): v for k, v in r.items()})
    demos = []
    for label, rs in rows.items():
        t = np.array([float(r["t"]) for r in rs])
        hand = np.array([[float(r["hand_x"]), float(r["hand_y"])] for r in rs])
        obj = np.array([[float(r["object_x"]), float(r["object_y"])] for r in rs])
        start = np.array([float(rs[0].get("start_x") or hand[0, 0]), float(rs[0].get("start_y") or hand[0, 1])])
        if rs[0].get("vel_x"):
            vel = np.array([[float(r["vel_x"]), float(r["vel_y"])] for r in rs])
        else:
            vel = np.gradient(hand, t, axis=0)
        demos.append({"label": label, "hand": hand, "object": obj, "start": start, "vel": vel})
    return demos


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", required=True, help="demonstrations CSV")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--demo", type=int, default=0, help="index of the demonstration whose scene is drawn")
    ap.add_argument("--grid", type=int, default=25, help="grid points per side")
    args = ap.parse_args()

    # %% Fit: every sample of every demonstration, in one call.
    demos = load_demos(args.csv)
    X = np.vstack([arm_state(d["hand"], d["start"], d["object"]) for d in demos])
    Y = np.vstack([d["vel"] for d in demos])
    model = ilogmr.Model(ilogmr.Options(state_dim=8, output_dim=2, framings=FRAMINGS))
    model.insert_batch(X, Y)

    # %% Predict on a grid of hand positions around the chosen scene.
    scene = demos[args.demo]
    obj, start = scene["object"][0], scene["start"]
    gx, gy = np.meshgrid(np.linspace(-0.6, 0.6, args.grid), np.linspace(0.25, 1.25, args.grid))
    hands = np.column_stack([gx.ravel(), gy.ravel()])
    V = model.predict_batch(arm_state(hands, start, obj))
    at_start = model.predict(arm_state(start, start, obj)[0])  # one call: mean, covariance, framings

    # %% Plot: the field, the scene's demonstration, object and start.
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.quiver(hands[:, 0], hands[:, 1], V[:, 0], V[:, 1], np.hypot(V[:, 0], V[:, 1]), cmap="viridis")
    ax.plot(scene["hand"][:, 0], scene["hand"][:, 1], "r-", lw=1.5, label=f"demonstration {scene['label']}")
    ax.plot(*obj, "ks", ms=9, label="object")
    ax.plot(*start, "bo", ms=7, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"ILO-GMR velocity field, {len(model)} samples of {len(demos)} demonstrations")
    ax.legend(loc="lower left", fontsize=8)
    fig.savefig(args.out, dpi=100)
    print(f"{args.out}: {args.grid}x{args.grid} predictions, {len(model)} samples, "
          f"at the start: velocity {np.round(at_start.mean, 3).tolist()}, framing weights "
          f"{[round(f.weight, 3) for f in at_start.framings]}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Figures of the ilogmr experiment (paper section III, figs 5-12), from the files that
build/bin/ilogmr-experiment writes to its --out folder:

  demonstrations.csv, reproductions.csv  run,condition,task,step,t,hand_x,hand_y,start_x,start_y,object_x,object_y
  runs.csv                               one row per reproduction (error, success, mean framing weights)
  weights.csv                            framing weights over time (from the controller's status)
  results.json                           the summary

Writes PNGs into the same folder:
  fig05_demonstrations.png      the demonstrations of each task in the three framings
  fig06_degradation.png         reproductions with 1..n tasks stored
  fig07_task1.png .. fig10_task4.png, task5.png, task6.png  in-area and outside reproductions of each task in the three framings
  fig11_framings_vs_none.png    task 2 from a fixed start, one all-dimensions framing vs the three framings
  fig12_two_demos.png           task 2 taught with two demonstrations: the pairs and their reproductions
  framing_weights.png           the framing weights over time during reproductions (which framing was inferred)
  success_rates.png             success rate per task and condition

Usage: experiment_plots.py --out DIR
"""
import argparse
import csv
import json
import os
import sys
from collections import OrderedDict, defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FRAMES = ["hand-robot", "hand-object", "hand-start"]  # the paper's column order (fig. 5)
FRAME_COLOR = {"hand-robot": "tab:blue", "hand-object": "tab:red", "hand-start": "tab:green"}
RELEVANT = {1: "hand-object", 2: "hand-start", 3: "hand-object", 4: "hand-robot", 5: "hand-start", 6: "hand-object"}
TASK_NAME = {1: "1: reach the object", 2: "2: S from the start", 3: "3: encircle the object",
             4: "4: square around the robot", 5: "5: loop around the start", 6: "6: half circle around the object"}
FRAMING_LABEL = ["F1 hand-start", "F2 hand-robot", "F3 hand-object", "F4"]
FRAMING_COLOR = ["tab:green", "tab:blue", "tab:red", "tab:gray"]


def read_trajectories(path):
    """{run: dict(condition, task, t, hand (n,2), start (2,), object (2,))}, in file order."""
    runs = OrderedDict()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = int(row["run"])
            r = runs.get(key)
            if r is None:
                r = runs[key] = {"condition": row["condition"], "task": int(row["task"]), "t": [], "hand": [],
                                 "start": (float(row["start_x"]), float(row["start_y"])),
                                 "object": (float(row["object_x"]), float(row["object_y"]))}
            r["t"].append(float(row["t"]))
            r["hand"].append((float(row["hand_x"]), float(row["hand_y"])))
    for r in runs.values():
        r["t"] = np.asarray(r["t"])
        r["hand"] = np.asarray(r["hand"])
        r["start"] = np.asarray(r["start"])
        r["object"] = np.asarray(r["object"])
    return runs


def read_rows(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def in_frame(r, frame):
    if frame == "hand-start":
        return r["hand"] - r["start"]
    if frame == "hand-object":
        return r["hand"] - r["object"]
    return r["hand"]


def draw(ax, runs, frame, color, lw=1.0, alpha=0.8, marker_start=True):
    for r in runs:
        p = in_frame(r, frame)
        ax.plot(p[:, 0], p[:, 1], color=color, lw=lw, alpha=alpha)
        if marker_start:
            ax.plot(p[0, 0], p[0, 1], "o", color=color, ms=2.5, alpha=alpha)
    ax.set_aspect("equal", adjustable="datalim")
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, alpha=0.5)


def origin_mark(ax, frame):
    ax.plot(0, 0, "k+", ms=8, mew=1.2)


def by(runs, condition=None, task=None):
    return [r for r in runs.values() if (condition is None or r["condition"] == condition)
            and (task is None or r["task"] == task)]


def fig05(demos, out):
    tasks = sorted({r["task"] for r in demos.values()})
    fig, axes = plt.subplots(len(tasks), 3, figsize=(9, 2.6 * len(tasks)), squeeze=False)
    for i, task in enumerate(tasks):
        for j, frame in enumerate(FRAMES):
            ax = axes[i][j]
            draw(ax, by(demos, task=task), frame, FRAME_COLOR[frame])
            origin_mark(ax, frame)
            title = frame + (" (relevant)" if RELEVANT.get(task) == frame else "")
            ax.set_title(title, fontsize=8)
            if j == 0:
                ax.set_ylabel("task " + TASK_NAME.get(task, str(task)), fontsize=8)
    fig.suptitle("Fig. 5: the demonstrations in the three framings (robot, object, start)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig05_demonstrations.png"), dpi=110)
    plt.close(fig)


def fig06(demos, repro, runs_rows, results, out):
    deg = results.get("degradation", {})
    tasks = sorted(int(t) for t in deg.keys())
    if not tasks:
        return
    levels = max(len(deg[str(t)].get("levels", [])) for t in tasks)
    if levels == 0:
        return
    level_of = {int(r["run"]): int(r["level"]) for r in runs_rows}
    fig, axes = plt.subplots(len(tasks), levels, figsize=(2.6 * levels, 2.6 * len(tasks)), squeeze=False)
    for i, task in enumerate(tasks):
        frame = RELEVANT[task]
        entries = deg[str(task)].get("levels", [])
        n_paired = entries[0]["runs"] if entries else 0
        for j, entry in enumerate(entries):
            ax = axes[i][j]
            level = entry["level"]
            rs = [r for k, r in repro.items() if r["condition"] == "degradation" and r["task"] == task
                  and level_of.get(k) == level]
            if not rs:  # the level with every task stored is the in-area run on the same scenes
                rs = by(repro, "in_area", task)[:n_paired]
            draw(ax, by(demos, task=task), frame, "0.75", lw=0.8, marker_start=False)
            draw(ax, rs, frame, "tab:purple", lw=0.9)
            origin_mark(ax, frame)
            ax.set_title("tasks stored: %s\nerror %.3f, success %.0f%%" % (
                entry["tasks_stored"], entry["mean_error"], 100 * entry["success_rate"]), fontsize=7)
            if j == 0:
                ax.set_ylabel("task %d (%s)" % (task, frame), fontsize=8)
        for j in range(len(entries), levels):
            axes[i][j].axis("off")
    fig.suptitle("Fig. 6: reproductions as other tasks' demonstrations are added (grey: demonstrations)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig06_degradation.png"), dpi=110)
    plt.close(fig)


def fig07_10(demos, repro, results, out):
    for task in sorted({r["task"] for r in demos.values()}):
        conds = [c for c in ("in_area", "outside") if by(repro, c, task)]
        if not conds:
            continue
        fig, axes = plt.subplots(len(conds), 4, figsize=(11, 2.9 * len(conds)), squeeze=False)
        for i, cond in enumerate(conds):
            rs = by(repro, cond, task)
            stats = results.get(cond, {}).get(str(task), {})
            ax = axes[i][0]
            draw(ax, by(demos, task=task), RELEVANT[task], FRAME_COLOR[RELEVANT[task]])
            origin_mark(ax, RELEVANT[task])
            ax.set_title("demonstrations, %s" % RELEVANT[task], fontsize=8)
            ax.set_ylabel("%s (%d runs)\nsuccess %.0f%%, error %.3f" % (
                cond.replace("_", "-"), len(rs), 100 * stats.get("success_rate", 0), stats.get("mean_error", 0)), fontsize=8)
            for j, frame in enumerate(["hand-start", "hand-robot", "hand-object"]):
                ax = axes[i][j + 1]
                draw(ax, rs, frame, "black", lw=0.7, alpha=0.6)
                origin_mark(ax, frame)
                ax.set_title("reproductions, %s%s" % (frame, " (relevant)" if frame == RELEVANT[task] else ""), fontsize=8)
        num = {1: "07", 2: "08", 3: "09", 4: "10"}.get(task)  # the paper's figure; none for tasks 5 and 6
        name = "fig%s_task%d.png" % (num, task) if num else "task%d.png" % task
        fig.suptitle("%stask %s, in-area and outside starts" % ("Fig. %s: " % num if num else "", TASK_NAME[task]),
                     fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)


def fig11(demos, repro, results, out):
    fr, nf = by(repro, "framings", 2), by(repro, "no_framings", 2)
    if not fr or not nf:
        return
    cmp_ = results.get("framings_vs_none", {})
    fig, axes = plt.subplots(2, 2, figsize=(8, 7), squeeze=False)
    for i, (name, rs, key) in enumerate([("one framing over all 8 dimensions", nf, "no_framings"),
                                         ("the three framings", fr, "framings")]):
        stats = cmp_.get(key, {})
        for j, frame in enumerate(["hand-start", "hand-robot"]):
            ax = axes[i][j]
            draw(ax, by(demos, task=2), frame, "0.75", lw=0.8, marker_start=False)
            draw(ax, rs, frame, "black" if key == "no_framings" else "tab:green", lw=0.8)
            origin_mark(ax, frame)
            ax.set_title("%s, %s\nerror %.3f, success %.0f%%" % (name, frame, stats.get("mean_error", 0),
                                                               100 * stats.get("success_rate", 0)), fontsize=8)
    fig.suptitle("Fig. 11: task 2 from a fixed start, without and with framings (grey: demonstrations)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig11_framings_vs_none.png"), dpi=110)
    plt.close(fig)


def fig12(demos, repro, results, out):
    info = results.get("fig12")
    if not info:
        return
    d2 = [r for r in demos.values() if r["task"] == 2]
    fig, axes = plt.subplots(2, 4, figsize=(12, 6), squeeze=False)
    for i, key in enumerate(["alike", "distinct"]):
        e = info.get(key, {})
        idx = e.get("demos", [])
        pair = [d2[k - 1] for k in idx if 0 < k <= len(d2)]
        dist = e.get("pair_distance", {})
        for j, frame in enumerate(["hand-robot", "hand-object", "hand-start"]):
            ax = axes[i][j]
            draw(ax, pair, frame, FRAME_COLOR[frame])
            origin_mark(ax, frame)
            ax.set_title("demos %s in %s\npair DTW %.3f" % (idx, frame, dist.get(frame, float("nan"))), fontsize=8)
        ax = axes[i][3]
        rs = by(repro, "fig12_" + key, 2)
        draw(ax, d2, "hand-start", "0.8", lw=0.7, marker_start=False)
        draw(ax, rs, "hand-start", "black", lw=0.8)
        origin_mark(ax, "hand-start")
        rep = e.get("reproduction", {})
        w = rep.get("mean_framing_weights", [])
        ax.set_title("reproductions (hand-start)\nerror %.3f, winner %s\nweights %s" % (
            rep.get("mean_error", 0), e.get("winning_framing", "?"), " / ".join("%.2f" % x for x in w)), fontsize=7)
        axes[i][0].set_ylabel("pair %s" % key, fontsize=9)
    fig.suptitle("Fig. 12: task 2 taught with two demonstrations: alike in a wrong framing (top) or not (bottom)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig12_two_demos.png"), dpi=110)
    plt.close(fig)


def framing_weights(weights_rows, out):
    if not weights_rows:
        return
    groups = defaultdict(list)  # (condition, task) -> rows
    for row in weights_rows:
        if int(row["num_framings"]) < 2:
            continue
        groups[(row["condition"], int(row["task"]))].append(row)
    panels = [(c, t) for c in ("in_area", "outside", "fig12_alike", "fig12_distinct") for t in (1, 2, 3, 4)
              if (c, t) in groups]
    if not panels:
        return
    cols = 4
    rows_n = (len(panels) + cols - 1) // cols
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.2 * cols, 2.5 * rows_n), squeeze=False)
    for k, (cond, task) in enumerate(panels):
        ax = axes[k // cols][k % cols]
        rows = groups[(cond, task)]
        nf = int(rows[0]["num_framings"])
        t = np.array([float(r["t"]) for r in rows])
        edges = np.linspace(0, max(t.max(), 1e-3), 16)
        centre = 0.5 * (edges[1:] + edges[:-1])
        for f in range(nf):
            w = np.array([float(r["w%d" % (f + 1)]) for r in rows])
            mean = np.full(len(centre), np.nan)
            lo = np.full(len(centre), np.nan)
            hi = np.full(len(centre), np.nan)
            for b in range(len(centre)):
                sel = (t >= edges[b]) & (t <= edges[b + 1])
                if sel.any():
                    mean[b] = w[sel].mean()
                    lo[b], hi[b] = np.percentile(w[sel], [10, 90])
            ax.plot(centre, mean, color=FRAMING_COLOR[f], label=FRAMING_LABEL[f])
            ax.fill_between(centre, lo, hi, color=FRAMING_COLOR[f], alpha=0.15)
        ax.set_ylim(0, 1)
        ax.set_title("%s, task %d (relevant: %s)" % (cond, task, RELEVANT[task]), fontsize=8)
        ax.set_xlabel("t [s]", fontsize=7)
        ax.tick_params(labelsize=7)
        if k == 0:
            ax.legend(fontsize=6)
    for k in range(len(panels), rows_n * cols):
        axes[k // cols][k % cols].axis("off")
    fig.suptitle("Framing weights during reproductions (mean and 10-90 % band over runs)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "framing_weights.png"), dpi=110)
    plt.close(fig)


def success_rates(results, out):
    conds = [c for c in ("in_area", "outside") if results.get(c)]
    if not conds:
        return
    tasks = sorted({int(t) for c in conds for t in results[c].keys()})
    fig, ax = plt.subplots(figsize=(6, 3))
    width = 0.8 / len(conds)
    for i, c in enumerate(conds):
        vals = [results[c].get(str(t), {}).get("success_rate", 0) for t in tasks]
        ax.bar(np.arange(len(tasks)) + i * width, vals, width, label=c.replace("_", "-"))
    ax.axhline(0.95, color="tab:blue", lw=0.7, ls="--")
    ax.axhline(0.80, color="tab:orange", lw=0.7, ls="--")
    ax.set_xticks(np.arange(len(tasks)) + width * (len(conds) - 1) / 2)
    ax.set_xticklabels([TASK_NAME[t] for t in tasks], fontsize=7)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "success_rates.png"), dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out", help="folder written by ilogmr-experiment")
    a = ap.parse_args(argv)
    need = ["demonstrations.csv", "reproductions.csv", "results.json"]
    missing = [n for n in need if not os.path.exists(os.path.join(a.out, n))]
    if missing:
        print("experiment_plots: missing in %s: %s" % (a.out, ", ".join(missing)), file=sys.stderr)
        return 2
    demos = read_trajectories(os.path.join(a.out, "demonstrations.csv"))
    repro = read_trajectories(os.path.join(a.out, "reproductions.csv"))
    with open(os.path.join(a.out, "results.json")) as f:
        results = json.load(f)
    runs_rows = read_rows(os.path.join(a.out, "runs.csv"))
    weights_rows = read_rows(os.path.join(a.out, "weights.csv"))
    fig05(demos, a.out)
    fig06(demos, repro, runs_rows, results, a.out)
    fig07_10(demos, repro, results, a.out)
    fig11(demos, repro, results, a.out)
    fig12(demos, repro, results, a.out)
    framing_weights(weights_rows, a.out)
    success_rates(results, a.out)
    print("experiment_plots: figures written to %s" % a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

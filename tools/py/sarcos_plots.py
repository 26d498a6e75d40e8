#!/usr/bin/env python3
"""Plots of an ilogmr-sarcos run, from its sarcos.json:
  sarcos_nmse.png    nMSE per method and joint, protocol A (like the paper's fig. 1, all 7 joints)
  sarcos_timing.png  time per predict and per insert against store size (protocols B and C)

  sarcos_plots.py --json out/sarcos/sarcos.json --out out/sarcos
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def methods(doc):
    """(label, nMSE per joint) of every method, ilogmr first."""
    rows = []
    for c in doc.get("ilogmr_cv", []):
        frames = f"{c['framings']} framings, " if c.get("framings", 1) > 1 else ""
        rows.append((f"ilogmr {frames}N={c['N']} M={c['M']} ({c['label']})", c["nmse"]))
    peers = doc.get("peers") or {}
    for r in peers.get("results", []):
        if r["method"] == "bindings":  # ilogmr itself, through Python: the same bars as ilogmr's
            continue
        name = "python local-gmr" if r["method"] == "local-gmr" else r["method"]
        label = f"{name} {r['params']}" if r["method"] in ("local-gmr", "gmr", "knn") else name
        rows.append((label, r["nmse"]))
    return rows


def plot_nmse(doc, path):
    rows = methods(doc)
    if not rows:
        return False
    joints = len(rows[0][1])
    fig, axes = plt.subplots(1, joints, figsize=(2.2 * joints + 2, 4.2), sharey=False)
    colors = plt.cm.tab10(np.arange(len(rows)) % 10)
    for j, ax in enumerate(np.atleast_1d(axes)):
        vals = [r[1][j] for r in rows]
        ax.bar(np.arange(len(rows)), vals, color=colors)
        ax.set_title(f"joint {j + 1}")
        ax.set_xticks([])
        ax.set_ylim(0, max(vals) * 1.15 if max(vals) > 0 else 1)
        if j == 0:
            ax.set_ylabel("nMSE (mean over folds)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colors]
    fig.legend(handles, [r[0] for r in rows], loc="lower center", ncol=min(4, len(rows)), fontsize=8)
    folds = doc.get("folds", [])
    fig.suptitle(f"SARCOS protocol A: nMSE per joint ({len(folds)} contiguous folds"
                 f"{', QUICK' if doc.get('quick') else ''})")
    fig.tight_layout(rect=(0, 0.12 + 0.03 * ((len(rows) - 1) // 4), 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def series(bins, key, q):
    x = np.array([b["stored"] for b in bins])
    y = np.array([b[key][q] for b in bins]) / 1e3
    return x, y


def plot_timing(doc, path):
    panels = []
    if doc.get("online"):
        panels.append(("B: online stream (real rows)", doc["online"]["bins"], None))
    if doc.get("scale"):
        s = doc["scale"]
        panels.append((f"C: {s['replicas']}x replicas, {100 * s['jitter']:.0f}% jitter (TIMING ONLY)",
                       s["bins"], s["checkpoints"]))
    if not panels:
        return False
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 4.2), squeeze=False)
    for ax, (title, bins, marks) in zip(axes[0], panels):
        for key, color in (("predict", "tab:blue"), ("insert", "tab:orange"),
                           ("predict_insert", "tab:green")):
            x, p50 = series(bins, key, "p50_us")
            _, p99 = series(bins, key, "p99_us")
            ax.plot(x, p50, "-o", ms=3, color=color, label=f"{key.replace('_', '+')} p50")
            ax.plot(x, p99, "--", color=color, alpha=0.6, label=f"{key.replace('_', '+')} p99")
        if marks:
            for m in marks:
                ax.axvline(m["stored"], color="grey", lw=0.5)
            groups = (doc.get("scale_input_groups") or {}).get("checkpoints") or []
            if groups:  # the input groups' model on the same stream, at the checkpoints only
                x = [c["stored"] for c in groups]
                ax.plot(x, [c["predict_insert"]["p50_us"] / 1e3 for c in groups], "-s", ms=4, color="tab:red",
                        label="input groups: predict+insert p50")
        ax.set_yscale("log")
        ax.set_xlabel("samples stored")
        ax.set_ylabel("time per call [ms]")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    n, m = doc.get("online", doc.get("scale", {})).get("N"), doc.get("online", doc.get("scale", {})).get("M")
    fig.suptitle(f"ilogmr time per predict and per insert (N={n}, M={m})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--json", required=True, help="sarcos.json written by ilogmr-sarcos")
    ap.add_argument("--out", required=True, help="folder for the PNGs")
    a = ap.parse_args()
    with open(a.json) as f:
        doc = json.load(f)
    os.makedirs(a.out, exist_ok=True)
    wrote = []
    for name, fn in (("sarcos_nmse.png", plot_nmse), ("sarcos_timing.png", plot_timing)):
        if fn(doc, os.path.join(a.out, name)):
            wrote.append(name)
    print(f"sarcos_plots: wrote {', '.join(wrote) or 'nothing'} in {a.out}", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()

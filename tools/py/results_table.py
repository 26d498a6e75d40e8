#!/usr/bin/env python3
"""Markdown table of several ilogmr-experiment runs side by side: per task, in-area / outside success [%],
then each run's worst degradation ratio and how many of its targets are met.

  tools/py/results_table.py out/seed1/results.json out/seed2/results.json ...
  tools/py/results_table.py --label "seed 1" a/results.json --label "seed 2" b/results.json
"""
import argparse
import json
import sys

NAMES = {1: "1 reach (hand-object)", 2: "2 S (hand-start)", 3: "3 encircle (hand-object)",
         4: "4 square (hand-robot)", 5: "5 loop around the start (hand-start)",
         6: "6 half circle around the object (hand-object)"}


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("results_table: %s: %s" % (path, e))


def pct(r, cond, task):
    s = r.get(cond, {}).get(str(task))
    return "-" if s is None else "%.0f" % (100 * s["success_rate"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", nargs="+", help="results.json of ilogmr-experiment runs")
    ap.add_argument("--label", action="append", default=[], help="column label per file, in order")
    a = ap.parse_intermixed_args()
    runs = [load(p) for p in a.results]
    labels = a.label + [p.rsplit("/", 2)[-2] for p in a.results[len(a.label):]]
    tasks = sorted({int(t) for r in runs for t in r.get("in_area", {})})
    print("| task (frame) | " + " | ".join(labels) + " |")
    print("|---|" + "---|" * len(runs))
    for t in tasks:
        print("| %s | " % NAMES.get(t, t) + " | ".join("%s / %s" % (pct(r, "in_area", t), pct(r, "outside", t))
                                                     for r in runs) + " |")
    worst = []
    for r in runs:
        ratios = [(d.get("ratio_all_over_only"), t) for t, d in r.get("degradation", {}).items()
                  if d.get("ratio_all_over_only") is not None]
        worst.append("%.2f (task %s)" % max(ratios) if ratios else "-")
    print("| worst degradation ratio | " + " | ".join(worst) + " |")
    met = ["%d of %d" % (sum(v["met"] for v in r["targets"].values()), len(r["targets"])) for r in runs]
    print("| targets met | " + " | ".join(met) + " |")


if __name__ == "__main__":
    main()

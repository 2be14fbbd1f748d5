#!/usr/bin/env python3
"""Verdicts of two eval reports of one batch of grasps, side by side, per hand (and method).

  scripts/compare_reports.py A.json B.json [--by method] [--names ode,mujoco]
  scripts/compare_reports.py --phat A.json B.json      # two trial seeds: |p_A - p_B| <= 0.25

Prints, per hand, how many grasps each report holds, how many verdicts agree, and the flips in
each direction; with --phat, the share of grasps whose success probabilities agree within 0.25.
Both reports must be of the same batch (eval writes its identity into every report).
"""
import argparse
import json
import sys
from collections import defaultdict


def load(path):
    with open(path) as f:
        report = json.load(f)
    if "grasps" not in report or "batch" not in report:
        sys.exit(f"compare_reports: {path}: not an eval report with a batch identity")
    return report


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--by", choices=["hand", "method"], default="hand")
    p.add_argument("--names", default="A,B")
    p.add_argument("--phat", action="store_true", help="compare success probabilities (eval --trials)")
    p.add_argument("--tolerance", type=float, default=0.25)
    args = p.parse_args()
    a, b = load(args.a), load(args.b)
    if a["batch"]["id"] != b["batch"]["id"]:
        sys.exit(f"compare_reports: {args.b}: not a report of the same batch as {args.a}")
    name_a, name_b = args.names.split(",")
    rows = defaultdict(lambda: defaultdict(int))
    for ga, gb in zip(sorted(a["grasps"], key=lambda g: g["index"]), sorted(b["grasps"], key=lambda g: g["index"])):
        key = ga.get(args.by, "-") if args.by == "method" else ga["hand"]
        for k in (key, "all"):
            r = rows[k]
            r["n"] += 1
            if args.phat:
                if "trials" not in ga or "trials" not in gb:
                    sys.exit("compare_reports: --phat needs reports made with eval --trials")
                pa = ga["trials"]["held"] / ga["trials"]["count"]
                pb = gb["trials"]["held"] / gb["trials"]["count"]
                r["within"] += abs(pa - pb) <= args.tolerance + 1e-12
                r["sum_a"] += pa
                r["sum_b"] += pb
            else:
                r["held_a"] += ga["success"]
                r["held_b"] += gb["success"]
                r["agree"] += ga["success"] == gb["success"]
                r["a_only"] += ga["success"] and not gb["success"]
                r["b_only"] += gb["success"] and not ga["success"]
    if args.phat:
        print(f"| {args.by} | grasps | mean p {name_a} | mean p {name_b} | within {args.tolerance} |")
        print("|---|---|---|---|---|")
        for k, r in sorted(rows.items(), key=lambda kv: (kv[0] == "all", kv[0])):
            print(f"| {k} | {r['n']} | {r['sum_a'] / r['n']:.2f} | {r['sum_b'] / r['n']:.2f} | "
                  f"{r['within']} ({100 * r['within'] / r['n']:.0f}%) |")
        return
    print(f"| {args.by} | grasps | held {name_a} | held {name_b} | agree | held by {name_a} only | held by {name_b} only |")
    print("|---|---|---|---|---|---|---|")
    for k, r in sorted(rows.items(), key=lambda kv: (kv[0] == "all", kv[0])):
        print(f"| {k} | {r['n']} | {r['held_a']} | {r['held_b']} | {r['agree']} ({100 * r['agree'] / r['n']:.0f}%) | "
              f"{r['a_only']} | {r['b_only']} |")


if __name__ == "__main__":
    main()

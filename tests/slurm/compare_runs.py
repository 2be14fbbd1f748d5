#!/usr/bin/env python3
"""Compares a cluster run with a single-machine run of the same seeds, for tests/slurm/test_slurm.sh.

  compare_runs.py datasets A B   two synth data sets hold the same records (any shard layout, any
                                 order; the timing fields aside), the same manifest and clouds
  compare_runs.py reports A B    two eval reports agree on every grasp's outcome and on the totals
                                 (the per-grasp timings and the shard field aside)
Prints what differs and exits 1 when they differ.
"""
import glob
import json
import os
import sys

TIMING = ("seconds", "cpu_seconds")


def records(ds):
    out, seen = [], set()
    for path in sorted(glob.glob(os.path.join(ds, "grasps", "*.jsonl"))):
        with open(path) as f:
            for line in f:
                r = json.loads(line)
                key = (r["hand"], r["object"], r["attempt"])
                if key in seen:
                    sys.exit(f"{path}: attempt {key} appears twice")
                seen.add(key)
                for k in TIMING:
                    r.get("metrics", {}).pop(k, None)
                out.append(json.dumps(r, sort_keys=True))
    return sorted(out)


def clouds(ds):
    result = {}
    for path in sorted(glob.glob(os.path.join(ds, "clouds", "*"))):
        with open(path, "rb") as f:
            result[os.path.basename(path)] = f.read()
    return result


def manifest(ds):
    with open(os.path.join(ds, "manifest.json")) as f:
        return json.load(f)


def report(path):
    with open(path) as f:
        r = json.load(f)
    r.pop("shard", None)
    for g in r.get("grasps", []):
        for k in TIMING:
            g.pop(k, None)
    return r


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("datasets", "reports"):
        sys.exit(__doc__)
    kind, a, b = sys.argv[1:]
    if kind == "datasets":
        ra, rb = records(a), records(b)
        if not ra:
            sys.exit(f"{a}: no records")
        checks = [("records", ra, rb), ("manifest", manifest(a), manifest(b)), ("clouds", clouds(a), clouds(b))]
        what = f"{len(ra)} records"
    else:
        ra, rb = report(a), report(b)
        if not ra.get("grasps"):
            sys.exit(f"{a}: no grasps")
        checks = [(k, ra.get(k), rb.get(k)) for k in sorted(set(ra) | set(rb))]
        what = f"{len(ra['grasps'])} grasps"
    bad = [name for name, x, y in checks if x != y]
    if bad:
        sys.exit(f"{a} and {b} differ in: {', '.join(bad)}")
    print(f"same {kind}: {a} and {b} ({what})")


if __name__ == "__main__":
    main()

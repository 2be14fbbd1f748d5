"""Overhead of the shake test from Python against `geomatch eval` on the same grasps.

    PYTHONPATH=build/python python3 python/bench_shake.py [--hand gripper3] [--object sphere] [--count 8]

Makes `count` approach-and-close grasps with the CLI, then times (medians of 3 rounds) the
CLI's `eval -j 1` per grasp (process start, loading, physics) and geomatch.shake_test per grasp
in this process, and prints the physics time both report for the same grasps.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import geomatch


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hand", default="gripper3")
    p.add_argument("--object", default="sphere")
    p.add_argument("--count", type=int, default=8)
    p.add_argument("--cli", default=os.environ.get("GEOMATCH_CLI", "build/app/geomatch"))
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as d:
        grasps = os.path.join(d, "g.json")
        subprocess.run([a.cli, "baseline", "--method", "approach", "--hand", a.hand, "--object", a.object, "--count",
                        str(a.count), "-o", grasps], check=True, stdout=subprocess.DEVNULL)
        qs = np.array([g["q"] for g in json.load(open(grasps))["grasps"]])
        cli_rounds, cli_physics = [], []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([a.cli, "eval", "--grasps", grasps, "-j", "1", "-o", os.path.join(d, "r.json")], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            cli_rounds.append((time.perf_counter() - t0) / len(qs))
            cli_physics.append(statistics.median(g["seconds"] for g in json.load(open(os.path.join(d, "r.json")))["grasps"]))
        t0 = time.perf_counter()
        hand, obj = geomatch.Hand(a.hand), geomatch.Object(a.object)
        load = time.perf_counter() - t0
        py_calls, py_physics = [], []
        for _ in range(3):
            for q in qs:
                t0 = time.perf_counter()
                r = geomatch.shake_test(hand, obj, q)
                py_calls.append(time.perf_counter() - t0)
                py_physics.append(r["seconds"])
    m = statistics.median
    print(f"{a.hand} on {a.object}, {len(qs)} grasps, medians of 3 rounds:")
    print(f"  geomatch eval -j 1:  {1000 * m(cli_rounds):7.1f} ms per grasp (whole command), physics {1000 * m(cli_physics):.1f} ms")
    print(f"  geomatch.shake_test: {1000 * m(py_calls):7.1f} ms per call, physics {1000 * m(py_physics):.1f} ms, "
          f"overhead {1000 * (m(py_calls) - m(py_physics)):.2f} ms per call; Hand + Object load {1000 * load:.0f} ms once")


if __name__ == "__main__":
    main()

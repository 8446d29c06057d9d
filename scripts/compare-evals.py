#!/usr/bin/env python3
"""Compares two `footsteps eval --json-out` files run on the same worlds, world by world.

    footsteps eval --random 200 --seed 5001 --no-cnn --json-out before.json   # main
    footsteps eval --random 200 --seed 5001 --no-cnn --json-out after.json    # the change
    python3 scripts/compare-evals.py before.json after.json [before2.json after2.json ...]

A change to the tracker reshuffles the outcome of a chaotic closed loop in many worlds,
so the count of worlds with a failure moves by several in either direction whatever the
change. The comparison is paired: for each outcome (a world with an identity switch, on
the wrong target, with a collision while the robot moves, below 0.9 completion) it
counts the worlds that failed only before and only after, and gives the exact two-sided
McNemar p-value of that split (the binomial test of the discordant worlds at one half).
Several pairs of files (say, several held-out seed ranges) are pooled. Only the standard
library is used.
"""

import argparse
import json
import math
import sys


def outcomes(run):
    """The failures of one run of the eval's JSON, by name."""
    report = run["report"]
    classes = set(run.get("classes", []))
    completion = report.get("completion")
    return {
        "identity switch": report.get("identity_switches", 0) > 0,
        "wrong target": "wrong_target" in classes,
        "collision moving": report.get("collisions_robot_moving", 0) > 0,
        "completion < 0.9": completion is None or completion < 0.9,
    }


def load(path):
    """The runs of an eval JSON file by seed; exits with a message naming the file."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        return {run["seed"]: outcomes(run) for run in data["runs"]}
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"compare-evals: {path}: not an eval JSON file ({e})")


def mcnemar_p(only_before, only_after):
    """Exact two-sided McNemar p-value of a split of the discordant worlds."""
    n = only_before + only_after
    if n == 0:
        return 1.0
    k = min(only_before, only_after)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return min(1.0, 2.0 * tail)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+", help="BEFORE.json AFTER.json, in pairs")
    args = parser.parse_args()
    if len(args.files) % 2:
        sys.exit("compare-evals: give the files in pairs: BEFORE.json AFTER.json ...")
    totals = {}
    worlds = 0
    for before_path, after_path in zip(args.files[::2], args.files[1::2]):
        before, after = load(before_path), load(after_path)
        common = sorted(set(before) & set(after))
        if not common:
            sys.exit(f"compare-evals: {before_path} and {after_path} share no seed")
        worlds += len(common)
        for seed in common:
            for name, failed_before in before[seed].items():
                failed_after = after[seed][name]
                t = totals.setdefault(name, [0, 0, 0, 0])
                t[0] += failed_before
                t[1] += failed_after
                t[2] += failed_before and not failed_after
                t[3] += failed_after and not failed_before
    print(f"{worlds} worlds in {len(args.files) // 2} pair(s) of files")
    print("| outcome | worlds before | worlds after | only before | only after | McNemar p |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, (b, a, only_b, only_a) in totals.items():
        p = mcnemar_p(only_b, only_a)
        print(f"| {name} | {b} | {a} | {only_b} | {only_a} | {p:.3f} |")


if __name__ == "__main__":
    main()

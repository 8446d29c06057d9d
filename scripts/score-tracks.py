#!/usr/bin/env python3
"""Scores person tracks written by `footsteps replay --tracks` against a ROS 1 bag's
annotated people with py-motmetrics (CLEAR MOT and identity metrics).

    python3 -m venv /tmp/footsteps-mot-venv
    /tmp/footsteps-mot-venv/bin/pip install motmetrics rosbags
    footsteps replay BAG --lidar-only --tracks tracks.csv
    /tmp/footsteps-mot-venv/bin/python scripts/score-tracks.py BAG tracks.csv

The bag is read with `rosbags` (not the project's reader). Annotations
(`leg_tracker/Person` on --ground-truth, positions in the scan's frame and no header)
belong to the last scan recorded before them, as `footsteps replay` takes them. Only
annotated scans are scored: the data set annotates some scans, so a scan without
annotations says nothing about who was there. A track matches an annotation within
--max-distance metres (0.5); MOTP is the mean matched distance in metres.

--split T scores the annotated scans before and after T seconds from the first scan
apart as well (a studied part and a held-out part). Several CSVs are scored side by
side, named by --names.
"""

import argparse
import csv
import json
import sys
import tempfile
import zipfile
from collections import defaultdict
from pathlib import Path

METRICS = [
    "num_frames",
    "num_objects",
    "mota",
    "motp",
    "idf1",
    "num_switches",
    "num_fragmentations",
    "num_false_positives",
    "num_misses",
    "mostly_tracked",
    "mostly_lost",
]


def fail(message):
    print(f"score-tracks: {message}", file=sys.stderr)
    sys.exit(2)


def bag_path(path, workdir):
    """The .bag itself, or the first .bag inside a .zip, extracted into `workdir`."""
    if path.suffix != ".zip":
        return path
    with zipfile.ZipFile(path) as z:
        names = sorted(n for n in z.namelist() if n.endswith(".bag"))
        if not names:
            fail(f"{path} holds no .bag")
        return Path(z.extract(names[0], workdir))


def read_annotations(path, scan_topic, truth_topic):
    """(first scan stamp, {scan stamp: [(id, x, y)]}) in bag order."""
    from rosbags.rosbag1 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    annotations = defaultdict(list)
    first = None
    last_scan = None
    with Reader(path) as reader:
        topics = {c.topic for c in reader.connections}
        for topic in (scan_topic, truth_topic):
            if topic not in topics:
                fail(f"{path} has no topic {topic} (it has {', '.join(sorted(topics))})")
        for c in reader.connections:
            if c.topic == truth_topic:
                store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
        wanted = [c for c in reader.connections if c.topic in (scan_topic, truth_topic)]
        for c, _, raw in reader.messages(connections=wanted):
            message = store.deserialize_ros1(raw, c.msgtype)
            if c.topic == scan_topic:
                stamp = message.header.stamp
                last_scan = round(stamp.sec + stamp.nanosec * 1e-9, 6)
                first = last_scan if first is None else first
            elif last_scan is not None:
                p = message.pose.position
                annotations[last_scan].append((int(message.id), p.x, p.y))
    if first is None:
        fail(f"{path} has no scans on {scan_topic}")
    return first, annotations


def read_tracks(path):
    """{scan stamp: [(track id, x, y)]}."""
    tracks = defaultdict(list)
    try:
        with open(path, newline="") as f:
            rows = csv.DictReader(f)
            if rows.fieldnames != ["t", "track_id", "x", "y"]:
                fail(f"{path}: header is {rows.fieldnames}, expected t,track_id,x,y")
            for n, row in enumerate(rows, start=2):
                try:
                    t = round(float(row["t"]), 6)
                    tracks[t].append((int(row["track_id"]), float(row["x"]), float(row["y"])))
                except (TypeError, ValueError):
                    fail(f"{path}:{n}: not a number in {row}")
    except OSError as e:
        fail(f"{path}: {e}")
    return tracks


def score(annotations, tracks, stamps, max_distance_m):
    import motmetrics as mm
    import numpy as np

    acc = mm.MOTAccumulator(auto_id=True)
    for stamp in stamps:
        truth = annotations[stamp]
        hyps = tracks.get(stamp, [])
        distances = np.full((len(truth), len(hyps)), np.nan)
        for i, (_, tx, ty) in enumerate(truth):
            for j, (_, hx, hy) in enumerate(hyps):
                d = float(np.hypot(tx - hx, ty - hy))
                if d <= max_distance_m:
                    distances[i, j] = d
        acc.update([a[0] for a in truth], [h[0] for h in hyps], distances)
    summary = mm.metrics.create().compute(acc, metrics=METRICS, name="all")
    return {k: float(summary[k].iloc[0]) for k in METRICS}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", type=Path)
    parser.add_argument("tracks", type=Path, nargs="+")
    parser.add_argument("--names", help="comma-separated names of the CSVs")
    parser.add_argument("--max-distance", type=float, default=0.5)
    parser.add_argument("--split", type=float, help="seconds from the first scan")
    parser.add_argument("--scan-topic", default="/scan")
    parser.add_argument("--ground-truth", default="/ground_truth_people_tracks")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    names = args.names.split(",") if args.names else [p.name for p in args.tracks]
    if len(names) != len(args.tracks):
        fail(f"--names has {len(names)} names for {len(args.tracks)} CSVs")
    if not args.bag.exists():
        fail(f"{args.bag} does not exist")
    with tempfile.TemporaryDirectory() as workdir:
        first, annotations = read_annotations(
            bag_path(args.bag, workdir), args.scan_topic, args.ground_truth
        )
    stamps = sorted(annotations)
    if not stamps:
        fail(f"{args.bag} has no annotations on {args.ground_truth}")
    parts = {"all": stamps}
    if args.split is not None:
        parts[f"before {args.split:g} s"] = [s for s in stamps if s - first < args.split]
        parts[f"from {args.split:g} s"] = [s for s in stamps if s - first >= args.split]
    results = {}
    for name, path in zip(names, args.tracks):
        tracks = read_tracks(path)
        missing = [s for s in stamps if s not in tracks]
        if len(missing) == len(stamps) and tracks:
            fail(f"{path}: no track row at any annotated scan's stamp (another bag?)")
        results[name] = {
            part: score(annotations, tracks, part_stamps, args.max_distance)
            for part, part_stamps in parts.items()
            if part_stamps
        }
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"{len(stamps)} annotated scans, match within {args.max_distance} m")
    header = ["tracks", "part", "MOTA", "MOTP (m)", "IDF1", "ID switches", "fragmentations",
              "false positives", "misses", "objects"]
    print("| " + " | ".join(header) + " |")
    print("|" + " --- |" * len(header))
    for name, by_part in results.items():
        for part, m in by_part.items():
            row = [name, part, f"{m['mota']:.3f}", f"{m['motp']:.3f}", f"{m['idf1']:.3f}",
                   f"{m['num_switches']:.0f}", f"{m['num_fragmentations']:.0f}",
                   f"{m['num_false_positives']:.0f}", f"{m['num_misses']:.0f}",
                   f"{m['num_objects']:.0f}"]
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Reads an MCAP file with the Python `mcap` + `mcap-ros2-support` readers and prints one
JSON object: per-topic message counts and schema names, plus the first message of a few
topics decoded to plain values. Exits 1 if any message fails to decode.

Used by crates/footsteps-io/tests/mcap_recorder.rs when FOOTSTEPS_PY_MCAP names a python
with those packages, e.g.
    FOOTSTEPS_PY_MCAP=/work/io-venv/bin/python cargo test -p footsteps-io --test mcap_recorder
"""
import json
import math
import sys

from mcap_ros2.reader import read_ros2_messages


def plain(value):
    """A decoded ROS message as JSON-friendly values (NaN/inf as strings)."""
    if hasattr(value, "__slots__"):
        return {name: plain(getattr(value, name)) for name in value.__slots__}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, bytes):
        return list(value)
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value


def main(path):
    topics = {}
    first = {}
    last_time = -1
    ordered = True
    for m in read_ros2_messages(path):
        t = m.channel.topic
        info = topics.setdefault(t, {"count": 0, "schema": m.schema.name})
        info["count"] += 1
        if m.log_time_ns < last_time:
            ordered = False
        last_time = m.log_time_ns
        if t not in first:
            first[t] = plain(m.ros_msg)
    print(json.dumps({"topics": topics, "first": first, "ordered": ordered}))


if __name__ == "__main__":
    try:
        main(sys.argv[1])
    except Exception as e:  # noqa: BLE001 - any failure means the file is not readable
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)

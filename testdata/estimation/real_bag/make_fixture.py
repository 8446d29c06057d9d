#!/usr/bin/env python3
"""Trims the real ROS 1 bag `general_tracking_moving_1.bag` into the compact fixture
`general_tracking_moving_1.fsbag` that `tests/real_bag_clustering.rs` reads.

Usage: python3 make_fixture.py path/to/general_tracking_moving_1.bag [out.fsbag]

Only the standard library is used: the bag is uncompressed ROS bag v2.0, whose records
are walked directly. The window 17 s .. 55 s after the bag's start holds every
hand-annotated person of /ground_truth_people_tracks.

Fixture layout (all little-endian):
  magic      8 bytes  b"FSBAG1\\0\\0"
  laser      3 f64    base_link -> left_laser (x, y, yaw), from /tf (static)
  scan hdr   u32 beams, f64 angle_min, f64 angle_increment, f64 range_min, f64 range_max
  n_scans    u32, then per scan: i64 header stamp (ns), u16[beams] ranges in mm
             (0 = no valid return: NaN, inf or outside [range_min, range_max])
  n_odom     u32, then per message: i64 header stamp (ns), f64 x, f64 y, f64 yaw
             (odom_from_base_link)
  n_truth    u32, then per annotation: u32 scan index, u32 person id, f64 x, f64 y
             (position in the left_laser frame of that scan; leg_tracker/Person has no
             header: the frame is left_laser, as the annotation markers on
             /visualization_marker say, and an annotation belongs to the last scan
             recorded before it)
"""
import math
import struct
import sys

WINDOW_S = (17.0, 55.0)


def fields_of(h):
    i, out = 0, {}
    while i < len(h):
        (n,) = struct.unpack_from("<I", h, i)
        i += 4
        k, v = h[i : i + n].split(b"=", 1)
        i += n
        out[k.decode()] = v
    return out


def records(buf, pos, end):
    while pos < end:
        (hl,) = struct.unpack_from("<I", buf, pos)
        pos += 4
        h = fields_of(buf[pos : pos + hl])
        pos += hl
        (dl,) = struct.unpack_from("<I", buf, pos)
        pos += 4
        yield h, buf[pos : pos + dl]
        pos += dl


class Reader:
    def __init__(self, b):
        self.b, self.p = b, 0

    def take(self, fmt):
        v = struct.unpack_from(fmt, self.b, self.p)
        self.p += struct.calcsize(fmt)
        return v

    def string(self):
        (n,) = self.take("<I")
        s = self.b[self.p : self.p + n].decode()
        self.p += n
        return s

    def header(self):
        _seq, sec, nsec = self.take("<III")
        return sec * 1_000_000_000 + nsec, self.string()


def yaw_of(qx, qy, qz, qw):
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def main():
    data = open(sys.argv[1], "rb").read()
    out_path = sys.argv[2] if len(sys.argv) > 2 else "general_tracking_moving_1.fsbag"
    assert data[:13] == b"#ROSBAG V2.0\n"
    topics, msgs = {}, []
    for h, body in records(data, 13, len(data)):
        op = h["op"][0]
        inner = records(body, 0, len(body)) if op == 5 else [(h, body)]
        for h2, d2 in inner:
            op2 = h2["op"][0]
            if op2 == 7:
                topics[struct.unpack("<I", h2["conn"])[0]] = h2["topic"].decode()
            elif op2 == 2:
                sec, nsec = struct.unpack("<II", h2["time"])
                msgs.append((sec * 1_000_000_000 + nsec, struct.unpack("<I", h2["conn"])[0], d2))
    msgs.sort(key=lambda m: m[0])
    t0 = msgs[0][0]
    lo, hi = (t0 + int(w * 1e9) for w in WINDOW_S)
    laser = None
    scan_hdr = None
    scans, odom, truth = [], [], []
    for bag_t, conn, body in msgs:
        topic = topics[conn]
        r = Reader(body)
        if topic == "/tf" and laser is None:
            (n,) = r.take("<I")
            for _ in range(n):
                _, parent = r.header()
                child = r.string()
                x, y, _z, qx, qy, qz, qw = r.take("<7d")
                if parent.strip("/") == "base_link" and child.strip("/") == "left_laser":
                    laser = (x, y, yaw_of(qx, qy, qz, qw))
        if not (lo <= bag_t <= hi):
            continue
        if topic == "/scan":
            stamp, frame = r.header()
            assert frame == "left_laser", frame
            amin, _amax, ainc, _tinc, _stime, rmin, rmax = r.take("<7f")
            (n,) = r.take("<I")
            ranges = r.take("<%df" % n)
            hdr = (n, amin, ainc, rmin, rmax)
            assert scan_hdr is None or scan_hdr == hdr
            scan_hdr = hdr
            mm = [int(round(x * 1000.0)) if math.isfinite(x) and rmin <= x <= rmax else 0 for x in ranges]
            scans.append((stamp, mm))
        elif topic == "/odom":
            stamp, _ = r.header()
            r.string()
            x, y, _z, qx, qy, qz, qw = r.take("<7d")
            odom.append((stamp, x, y, yaw_of(qx, qy, qz, qw)))
        elif topic == "/ground_truth_people_tracks" and scans:
            x, y, _z, _qx, _qy, _qz, _qw = r.take("<7d")
            (pid,) = r.take("<I")
            truth.append((len(scans) - 1, pid, x, y))
    assert laser is not None
    with open(out_path, "wb") as f:
        f.write(b"FSBAG1\0\0")
        f.write(struct.pack("<3d", *laser))
        n, amin, ainc, rmin, rmax = scan_hdr
        f.write(struct.pack("<I4d", n, amin, ainc, rmin, rmax))
        f.write(struct.pack("<I", len(scans)))
        for stamp, mm in scans:
            f.write(struct.pack("<q%dH" % n, stamp, *mm))
        f.write(struct.pack("<I", len(odom)))
        for o in odom:
            f.write(struct.pack("<q3d", *o))
        f.write(struct.pack("<I", len(truth)))
        for t in truth:
            f.write(struct.pack("<II2d", *t))
    print(f"{len(scans)} scans, {len(odom)} odometry, {len(truth)} annotations -> {out_path}")


if __name__ == "__main__":
    main()

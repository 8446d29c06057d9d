#!/usr/bin/env python3
"""Bad-input probes for the footsteps command line, bounded in time and memory.

Each probe writes a hostile or unlucky input (a ROS 1 bag whose chunk claims 4 GiB, an
LZ4 bomb, a corrupted or unfinished MCAP, a zip bomb, a 20000 x 20000 grey PNG, a path
file with a 3 m jump, a map with walls at 1e12 m, ...) into a scratch folder and runs
`footsteps` on it under

  - RLIMIT_DATA = 1 GiB: an allocation past 1 GB fails (Rust aborts), which the probe sees;
  - a wall-clock timeout (a hang is killed and reported);

then checks the outcome: refused with an error naming the problem, or handled (read up to
what is good, skipped and counted), never a panic, a hang, a signal or more than 1 GB.
It prints one table row per probe and exits 1 if any probe fails.

    scripts/probe-bad-input.py [--bin target/release/footsteps] [--markdown] [--keep DIR]

Only the Python standard library is used. `crates/footsteps/tests/probe_bad_input.rs` runs
it on the test build of the binary.
"""

import argparse
import bz2
import json
import os
import resource
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zipfile
import zlib
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
MEMORY_LIMIT = 1 << 30  # bytes of data segment (heap and anonymous maps)
TIMEOUT_S = 120.0
PANIC_EXIT = 101


# ---------------------------------------------------------------------------------------
# Input writers (hand-written: these files are wrong on purpose, no library writes them).


def ros1_field(name, value):
    body = name.encode() + b"=" + value
    return struct.pack("<I", len(body)) + body


def ros1_record(fields, data):
    header = b"".join(fields)
    return struct.pack("<I", len(header)) + header + struct.pack("<I", len(data)) + data


def ros1_time(secs):
    return struct.pack("<II", int(secs), 0)


def ros1_bag(path, compression, declared_size, chunk_data, data_len=None):
    """A one-chunk bag: `chunk_data` stored as is, the header declaring `declared_size`
    and `data_len` (default: the real length)."""
    conn = ros1_record(
        [ros1_field("op", b"\x07"), ros1_field("conn", struct.pack("<I", 0)), ros1_field("topic", b"/scan")],
        ros1_field("topic", b"/scan")
        + ros1_field("type", b"sensor_msgs/LaserScan")
        + ros1_field("md5sum", b"90c7ef2dc6895d81024acba2ac42f369")
        + ros1_field("message_definition", b"# probe"),
    )
    chunk_header = b"".join(
        [
            ros1_field("op", b"\x05"),
            ros1_field("compression", compression),
            ros1_field("size", struct.pack("<I", declared_size)),
        ]
    )
    n = len(chunk_data) if data_len is None else data_len
    chunk = struct.pack("<I", len(chunk_header)) + chunk_header + struct.pack("<I", n) + chunk_data
    magic = b"#ROSBAG V2.0\n"
    chunk_pos = len(magic) + 4096
    index_pos = chunk_pos + len(chunk)
    info = ros1_record(
        [
            ros1_field("op", b"\x06"),
            ros1_field("ver", struct.pack("<I", 1)),
            ros1_field("chunk_pos", struct.pack("<Q", chunk_pos)),
            ros1_field("start_time", ros1_time(1)),
            ros1_field("end_time", ros1_time(2)),
            ros1_field("count", struct.pack("<I", 1)),
        ],
        struct.pack("<II", 0, 1),
    )
    header_fields = [
        ros1_field("op", b"\x03"),
        ros1_field("index_pos", struct.pack("<Q", index_pos)),
        ros1_field("conn_count", struct.pack("<I", 1)),
        ros1_field("chunk_count", struct.pack("<I", 1)),
    ]
    header_len = sum(len(f) for f in header_fields)
    padding = 4096 - 8 - header_len
    header = ros1_record(header_fields, b" " * padding)
    path.write_bytes(magic + header + chunk + conn + info)


def ros1_chunk_records():
    conn = ros1_record(
        [ros1_field("op", b"\x07"), ros1_field("conn", struct.pack("<I", 0)), ros1_field("topic", b"/scan")],
        ros1_field("topic", b"/scan") + ros1_field("type", b"sensor_msgs/LaserScan"),
    )
    msg = ros1_record(
        [ros1_field("op", b"\x02"), ros1_field("conn", struct.pack("<I", 0)), ros1_field("time", ros1_time(1))],
        b"\x00" * 64,
    )
    return conn + msg


def xxh32_short(data, seed=0):
    """xxHash32 of fewer than 16 bytes (the LZ4 frame descriptor's checksum)."""
    p1, p2, p3, p4, p5 = 2654435761, 2246822519, 3266489917, 668265263, 374761393
    m = 0xFFFFFFFF

    def rotl(x, r):
        return ((x << r) | (x >> (32 - r))) & m

    h = (seed + p5 + len(data)) & m
    i = 0
    while i + 4 <= len(data):
        h = (h + struct.unpack_from("<I", data, i)[0] * p3) & m
        h = (rotl(h, 17) * p4) & m
        i += 4
    while i < len(data):
        h = (h + data[i] * p5) & m
        h = (rotl(h, 11) * p1) & m
        i += 1
    h ^= h >> 15
    h = (h * p2) & m
    h ^= h >> 13
    h = (h * p3) & m
    h ^= h >> 16
    return h


def lz4_zeros_frame(total):
    """An LZ4 frame that decompresses to `total` zero bytes from about total/250 bytes:
    4 MiB blocks of one literal, one long match and five closing literals."""
    descriptor = bytes([0x60, 0x70])  # version 1, independent blocks; 4 MiB blocks
    out = bytearray(b"\x04\x22\x4d\x18" + descriptor + bytes([(xxh32_short(descriptor) >> 8) & 0xFF]))
    block_max = 4 << 20
    left = total
    while left > 0:
        n = min(block_max, left)
        if n < 16:
            block = bytes([n << 4]) + b"\x00" * n
        else:
            match = n - 1 - 5
            extra = match - 4 - 15
            block = bytearray([0x1F, 0x00, 0x01, 0x00])
            block += b"\xff" * (extra // 255) + bytes([extra % 255])
            block += bytes([0x50]) + b"\x00" * 5
        out += struct.pack("<I", len(block)) + block
        left -= n
    out += b"\x00\x00\x00\x00"
    return bytes(out)


def png(path, width, height, colour_type, fill=0):
    """A PNG of one colour, written a row at a time (never held whole)."""
    channels = {0: 1, 2: 3}[colour_type]

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    compressor = zlib.compressobj(9)
    row = b"\x00" + bytes([fill]) * (width * channels)
    idat = bytearray()
    for _ in range(height):
        idat += compressor.compress(row)
    idat += compressor.flush()
    ihdr = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", bytes(idat)) + chunk(b"IEND", b""))


MCAP_MAGIC = b"\x89MCAP0\r\n"


def mcap_records(data):
    """(offset, opcode, body offset, body length) of the top-level records."""
    pos = len(MCAP_MAGIC)
    out = []
    while pos + 9 <= len(data):
        opcode = data[pos]
        length = struct.unpack_from("<Q", data, pos + 1)[0]
        out.append((pos, opcode, pos + 9, length))
        if opcode == 0x02:
            break
        pos += 9 + length
    return out


def mcap_chunks(data):
    """(records offset, records length, crc field offset) of every uncompressed chunk."""
    out = []
    for _, opcode, body, _ in mcap_records(data):
        if opcode != 0x06:
            continue
        compression_len = struct.unpack_from("<I", data, body + 28)[0]
        records_len = struct.unpack_from("<Q", data, body + 32 + compression_len)[0]
        out.append((body + 32 + compression_len + 8, records_len, body + 24))
    return out


def mcap_channel_ids(data, topic):
    ids = set()
    for records, length, _ in mcap_chunks(data):
        pos = records
        while pos < records + length:
            opcode = data[pos]
            n = struct.unpack_from("<Q", data, pos + 1)[0]
            if opcode == 0x04:
                cid = struct.unpack_from("<H", data, pos + 9)[0]
                tlen = struct.unpack_from("<I", data, pos + 13)[0]
                if data[pos + 17 : pos + 17 + tlen] == topic.encode():
                    ids.add(cid)
            pos += 9 + n
    return ids


def mcap_set_odometry_x(data, value):
    """Writes `value` into the first odometry message's position.x (the CDR layout of
    nav_msgs/Odometry), then reseals the chunk CRC and the data section CRC, as a writer
    would that recorded the bad value."""
    data = bytearray(data)
    odom = mcap_channel_ids(data, "/odom")
    for records, length, crc_at in mcap_chunks(data):
        pos = records
        while pos < records + length:
            opcode = data[pos]
            n = struct.unpack_from("<Q", data, pos + 1)[0]
            if opcode == 0x05 and struct.unpack_from("<H", data, pos + 9)[0] in odom:
                cdr = pos + 9 + 22 + 4  # message header, encapsulation
                p = 8  # stamp
                for _ in range(2):  # frame_id, child_frame_id
                    slen = struct.unpack_from("<I", data, cdr + p)[0]
                    p += 4 + slen
                    p = (p + 3) // 4 * 4
                p = (p + 7) // 8 * 8
                struct.pack_into("<d", data, cdr + p, value)
                struct.pack_into("<I", data, crc_at, zlib.crc32(bytes(data[records : records + length])))
                for start, op, body, _ in mcap_records(data):
                    if op == 0x0F:
                        struct.pack_into("<I", data, body, zlib.crc32(bytes(data[:start])))
                return bytes(data)
            pos += 9 + n
    raise RuntimeError("no odometry message in the recording")


def path_file(path, segments, map_id="lab", frame="world", reseal=True):
    """A footsteps path file (format 2) with its CRC-32 checksum, as `PathFile::save`
    writes it (compact JSON of metadata and segments; the floats here print the same in
    Python and in Rust)."""
    metadata = {"frame": frame, "recorded_at": 0, "map_id": map_id}
    segs = [
        {"x0": s[0], "y0": s[1], "theta0": s[2], "kappa0": 0.0, "dkappa": 0.0, "length": s[3]}
        for s in segments
    ]
    content = json.dumps({"metadata": metadata, "segments": segs}, separators=(",", ":"))
    checksum = "crc32:%08x" % zlib.crc32(content.encode())
    if not reseal:
        segs[0]["length"] = segs[0]["length"] + 0.5
    doc = {"format": "footsteps-path", "version": 2, "metadata": metadata, "segments": segs, "checksum": checksum}
    path.write_text(json.dumps(doc, indent=2))


def straight(n, start=(1.0, 1.0), length=0.5):
    return [(start[0] + i * length, start[1], 0.0, length) for i in range(n)]


# ---------------------------------------------------------------------------------------
# Running one command under the limits.


def limit_memory():
    resource.setrlimit(resource.RLIMIT_DATA, (MEMORY_LIMIT, MEMORY_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


class Run:
    def __init__(self, rc, signal_number, timed_out, peak_rss_mb, seconds, stdout, stderr):
        self.rc = rc
        self.signal = signal_number
        self.timed_out = timed_out
        self.peak_rss_mb = peak_rss_mb
        self.seconds = seconds
        self.stdout = stdout
        self.stderr = stderr


def run(argv, env=None, timeout=TIMEOUT_S, interrupt_after=None, interrupt=signal.SIGINT, cwd=None,
        interrupt_when=None):
    """Runs `argv` under the limits; sends `interrupt` after `interrupt_after` seconds, or
    as soon as `interrupt_when()` holds."""
    started = time.monotonic()
    out = tempfile.TemporaryFile()
    err = tempfile.TemporaryFile()
    proc = subprocess.Popen(
        argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL, preexec_fn=limit_memory, env=env, cwd=cwd
    )
    timed_out = False
    sent = False
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid == proc.pid:
            break
        elapsed = time.monotonic() - started
        due = (interrupt_after is not None and elapsed >= interrupt_after) or (
            interrupt_when is not None and interrupt_when())
        if due and not sent:
            os.kill(proc.pid, interrupt)
            sent = True
        if elapsed > timeout:
            timed_out = True
            os.kill(proc.pid, signal.SIGKILL)
        time.sleep(0.005)
    proc.returncode = 0
    seconds = time.monotonic() - started
    out.seek(0)
    err.seek(0)
    rc = os.WEXITSTATUS(status) if os.WIFEXITED(status) else None
    sig = os.WTERMSIG(status) if os.WIFSIGNALED(status) else None
    return Run(rc, sig, timed_out, usage.ru_maxrss / 1024.0, seconds, out.read().decode(errors="replace"),
               err.read().decode(errors="replace"))


# ---------------------------------------------------------------------------------------
# The probes.


class Probe:
    def __init__(self, name, expect, check_text=None):
        self.name = name
        self.expect = expect  # "refused" or "handled"
        self.check_text = check_text


def first_error_line(text):
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("Caused by") and "WARN" not in line[:40]:
            return line
    return ""


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bin", default=str(REPO / "target/release/footsteps"), help="the footsteps binary")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--keep", help="write the inputs here and keep them")
    parser.add_argument("--real-bag", default=str(REPO.parent / "shared/data/laser/general_tracking_moving_1.bag.zip"))
    args = parser.parse_args()
    binary = str(Path(args.bin).resolve())
    if not os.access(binary, os.X_OK):
        sys.exit(f"probe-bad-input: no footsteps binary at {binary} (build it, or pass --bin)")
    scratch = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="footsteps-probes-"))
    scratch.mkdir(parents=True, exist_ok=True)
    tmpdir = scratch / "tmp"
    if tmpdir.exists():
        import shutil
        shutil.rmtree(tmpdir)
    tmpdir.mkdir()
    env = dict(os.environ, TMPDIR=str(tmpdir), RUST_BACKTRACE="0", NO_COLOR="1")
    fs = [binary]
    rows = []

    def record(name, expect, result, ok, outcome):
        outcome = outcome.replace(str(scratch) + "/", "")
        panicked = result.rc == PANIC_EXIT or "panicked at" in result.stderr
        memory_ok = result.peak_rss_mb < MEMORY_LIMIT / (1 << 20) and "memory allocation" not in result.stderr
        verdict = ok and not panicked and not result.timed_out and result.signal is None and memory_ok
        rows.append(
            {
                "probe": name,
                "expected": expect,
                "exit": "timeout" if result.timed_out else (f"signal {result.signal}" if result.signal else str(result.rc)),
                "peak_mb": result.peak_rss_mb,
                "seconds": result.seconds,
                "outcome": outcome[:150],
                "pass": verdict,
            }
        )

    def refused(name, argv, needle, **kw):
        kw.setdefault("cwd", str(scratch))
        r = run(fs + argv, env=env, **kw)
        text = r.stderr + r.stdout
        ok = r.rc not in (0, None, PANIC_EXIT) and needle.lower() in text.lower()
        line = next((l for l in text.splitlines() if needle.lower() in l.lower()), first_error_line(r.stderr))
        record(name, "refused", r, ok, line.strip() if ok else f"expected an error with `{needle}`: {first_error_line(text)}")
        return r

    def handled(name, argv, check, **kw):
        kw.setdefault("cwd", str(scratch))
        r = run(fs + argv, env=env, **kw)
        ok, outcome = check(r)
        record(name, "handled", r, ok, outcome)
        return r

    # --- ROS 1 bags -------------------------------------------------------------------
    records = ros1_chunk_records()
    bag = scratch / "chunk_claims_4gib.bag"
    ros1_bag(bag, b"bz2", 0xFFFFFFFF, bz2.compress(records))
    refused("ROS 1: a 5 KB bag whose bz2 chunk claims 4 GiB", ["replay", str(bag), "--json"], "more than the limit")

    bag = scratch / "lz4_bomb.bag"
    ros1_bag(bag, b"lz4", len(records), lz4_zeros_frame(1200 << 20))
    refused(
        "ROS 1: %.1f MB bag, LZ4 chunk inflating to 1.2 GB" % (bag.stat().st_size / 1e6),
        ["replay", str(bag), "--json"],
        "past its declared size",
    )

    bag = scratch / "chunk_overrun.bag"
    ros1_bag(bag, b"none", len(records), records, data_len=0x7FFFFFF0)
    refused("ROS 1: chunk data length past the end of the file", ["replay", str(bag), "--json"], "claims")

    excerpt = (REPO / "testdata/io/tracking_moving_1_excerpt.bag").read_bytes()
    bag = scratch / "truncated.bag"
    bag.write_bytes(excerpt[: len(excerpt) * 3 // 5])
    refused("ROS 1: bag cut at 60 % (no index)", ["replay", str(bag), "--json"], "truncated or unindexed")

    # --- MCAP -------------------------------------------------------------------------
    rec = scratch / "recording.mcap"
    r = run(fs + ["sim", str(REPO / "scenarios/hallway.toml"), "--duration", "30", "--out",
                  str(scratch / "sim"), "--record", str(rec), "--force"], env=env)
    record("MCAP: `sim --record` writes the probe recording", "handled", r, r.rc == 0 and rec.exists(),
           f"{rec.stat().st_size if rec.exists() else 0} bytes")
    good = rec.read_bytes() if rec.exists() else b""

    def replay_check(want):
        def check(r):
            if r.rc != 0:
                return False, first_error_line(r.stderr)
            try:
                report = json.loads(r.stdout)
            except ValueError:
                return False, "no JSON report"
            return want(report)
        return check

    if good:
        flipped = bytearray(good)
        records_at, length, _ = mcap_chunks(good)[len(mcap_chunks(good)) // 2]
        flipped[records_at + length // 2] ^= 0x40
        bad = scratch / "flipped_bit.mcap"
        bad.write_bytes(bytes(flipped))
        handled(
            "MCAP: one bit flipped inside a chunk",
            ["replay", str(bad), "--json"],
            replay_check(lambda rep: (rep["corrupt_chunks_skipped"] == 1,
                                      f"replayed {rep['scans']} scans, corrupt_chunks_skipped {rep['corrupt_chunks_skipped']}")),
        )

        absurd = scratch / "odometry_5e39.mcap"
        absurd.write_bytes(mcap_set_odometry_x(good, 5e39))
        handled(
            "MCAP: odometry x = 5e39 m with valid CRCs",
            ["replay", str(absurd), "--json"],
            replay_check(lambda rep: (rep["refused_messages"] >= 1,
                                      f"refused_messages {rep['refused_messages']}, {rep['scans']} scans replayed")),
        )

        cut = scratch / "unfinished.mcap"
        cut.write_bytes(good[: len(good) * 6 // 10])
        handled(
            "MCAP: recording cut at 60 % (writer killed)",
            ["replay", str(cut), "--json"],
            replay_check(lambda rep: (any("unfinished" in w for w in rep["warnings"]),
                                      f"{rep['scans']} scans read; warning: {rep['warnings'][0][:70] if rep['warnings'] else ''}")),
        )

        huge = bytearray(good)
        offset, _, _, _ = mcap_records(good)[1]
        struct.pack_into("<Q", huge, offset + 1, 1 << 62)
        bad = scratch / "record_claims_4eib.mcap"
        bad.write_bytes(bytes(huge))
        refused("MCAP: a record claiming 2^62 bytes in a finished file", ["replay", str(bad), "--json"],
                "closing magic: corrupt")

        refused("--record onto the input", ["replay", str(rec), "--record", str(rec)], "never overwrites its input")
        existing = scratch / "existing.mcap"
        existing.write_bytes(b"keep me")
        refused("--record onto an existing file without --force", ["replay", str(rec), "--record", str(existing)],
                "--force")
        record_ok = existing.read_bytes() == b"keep me"
        if not record_ok:
            rows[-1]["pass"] = False
            rows[-1]["outcome"] = "the existing file was overwritten"

    term = scratch / "sigterm.mcap"
    r = run(fs + ["sim", str(REPO / "scenarios/hallway.toml"), "--duration", "600", "--out",
                  str(scratch / "sim2"), "--record", str(term), "--force"], env=env, interrupt_after=1.5,
            interrupt=signal.SIGTERM)
    closed = run(fs + ["replay", str(term), "--json"], env=env) if term.exists() else None
    ok = r.rc == 130 and closed is not None and closed.rc == 0 and "unfinished" not in closed.stdout
    scans = json.loads(closed.stdout)["scans"] if ok else 0
    record("SIGTERM during `sim --record`", "handled", r, ok,
           f"exit {r.rc}; the recording is closed (no unfinished warning), {scans} scans" if ok
           else f"exit {r.rc}; {first_error_line(closed.stderr if closed else r.stderr)}")

    # --- Zip replay -------------------------------------------------------------------
    bomb = scratch / "bomb.zip"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as z:
        with z.open("bomb.bag", "w", force_zip64=True) as f:
            block = b"\x00" * (1 << 20)
            for _ in range(400):
                f.write(block)
    refused("zip: %.1f MB zip claiming 400 MB (ratio > 100)" % (bomb.stat().st_size / 1e6),
            ["replay", str(bomb), "--json"], "zip bomb")

    real = Path(args.real_bag)
    if real.exists():
        def no_leftovers(r):
            left = [p.name for p in tmpdir.iterdir()]
            children = [p for p in Path("/proc").iterdir() if p.name.isdigit() and _cmdline_mentions(p, str(tmpdir))]
            ok = r.rc == 130 and not left and not children
            return ok, f"exit {r.rc}; temporary folders left: {left or 'none'}; child processes: {len(children)}"
        handled("zip: SIGINT while replaying the real zipped bag", ["replay", str(real), "--json"], no_leftovers,
                interrupt_when=lambda: any(tmpdir.iterdir()))

    # --- Images -----------------------------------------------------------------------
    big = scratch / "grey_20000"
    big.mkdir(exist_ok=True)
    png(big / "frame_000.png", 20000, 20000, 0)
    refused("image: 20000x20000 grey PNG of %d KB" % ((big / "frame_000.png").stat().st_size // 1000),
            ["track", str(big), "--tracker", "mosse", "--init", "10,10,40,80"], "larger than the limit")

    frames = scratch / "frames_4000x3000"
    frames.mkdir(exist_ok=True)
    png(frames / "frame_000.png", 4000, 3000, 2, fill=90)
    for i in range(1, 60):
        target = frames / f"frame_{i:03}.png"
        if not target.exists():
            os.link(frames / "frame_000.png", target)
    handled("image: `track` over 60 frames of 4000x3000",
            ["track", str(frames), "--tracker", "mosse", "--init", "1900,1400,200,400", "--json"],
            lambda r: (r.rc == 0, f"{json.loads(r.stdout)['frames']} frames tracked" if r.rc == 0 else first_error_line(r.stderr)))

    # --- Teach-and-repeat path files --------------------------------------------------
    scenario = str(REPO / "scenarios/g_teach_repeat.toml")
    repeat = ["repeat", "--scenario", scenario, "--place-at-start", "--duration", "2"]
    segs = straight(6)
    pf = scratch / "jump.json"
    path_file(pf, segs[:3] + [(s[0] + 3.0, s[1], s[2], s[3]) for s in segs[3:]])
    refused("path file: a 3 m jump between segments 2 and 3", repeat[:1] + [str(pf)] + repeat[1:], "do not join")
    pf = scratch / "flipped.json"
    path_file(pf, segs[:2] + [(segs[2][0], segs[2][1], 3.141592653589793, segs[2][3])] + segs[3:])
    refused("path file: a heading flipped by pi", repeat[:1] + [str(pf)] + repeat[1:], "heading jump 3.14")
    pf = scratch / "hallway_path.json"
    path_file(pf, segs, map_id="hallway")
    refused("path file: taught on map `hallway`, repeated in `lab`", repeat[:1] + [str(pf)] + repeat[1:], "recorded with map_id")
    pf = scratch / "edited.json"
    path_file(pf, segs, reseal=False)
    refused("path file: edited after saving (checksum)", repeat[:1] + [str(pf)] + repeat[1:],
            "does not match its content")
    pf = scratch / "good.json"
    path_file(pf, segs)
    handled("path file: a good one is driven", repeat[:1] + [str(pf)] + repeat[1:],
            lambda r: ("path file" not in r.stderr and r.rc in (0, 1) and '"path_length_m"' in r.stdout,
                       "accepted and driven" if '"path_length_m"' in r.stdout else first_error_line(r.stderr)))

    # --- Simulator, maps and path tools -----------------------------------------------
    base = (REPO / "scenarios/g_teach_repeat.toml").read_text()
    base = base.replace('"../maps/', '"%s/' % (REPO / "maps")).replace('"../testdata/', '"%s/' % (REPO / "testdata"))

    def scenario_with(name, text):
        p = scratch / name
        p.write_text(text)
        return str(p)

    far_map = scratch / "far_walls.toml"
    far_map.write_text('name = "far"\n[[wall]]\npoints = [[-1e12, -1e12], [1e12, 1e12]]\n'
                       '[[wall]]\nclosed = true\npoints = [[0.0, 0.0], [10.0, 0.0], [10.0, 8.0], [0.0, 8.0]]\n')
    s = scenario_with("far_walls_scenario.toml", base.replace('map = "%s/lab.toml"' % (REPO / "maps"), 'map = "%s"' % far_map))
    refused("map: walls at +-1e12 m", ["sim", s, "--out", str(scratch / "o")], "MAX_MAP_COORDINATE_M")

    (scratch / "coarse.pgm").write_bytes((REPO / "maps/hallway.pgm").read_bytes())
    (scratch / "coarse.yaml").write_text((REPO / "maps/hallway.yaml").read_text().replace("resolution: 0.05", "resolution: 1e7")
                                         .replace("image: hallway.pgm", "image: coarse.pgm"))
    s = scenario_with("coarse_scenario.toml", base.replace('map = "%s/lab.toml"' % (REPO / "maps"), 'map = "%s"' % (scratch / "coarse.yaml")))
    refused("map YAML: resolution 1e7 m per cell", ["sim", s, "--out", str(scratch / "o")], "MAP_RESOLUTION_RANGE_M")

    s = scenario_with("dt.toml", "physics_dt_s = 1e-6\n" + base)
    refused("scenario: physics_dt_s = 1e-6", ["sim", s, "--out", str(scratch / "o")], "MIN_PHYSICS_DT_S")
    s = scenario_with("name.toml", base.replace('name = "g_teach_repeat"', 'name = "../../x"'))
    refused("scenario: name = \"../../x\"", ["sim", s], "field `name`")
    s = scenario_with("speed.toml", base.replace("[robot]\n", "[robot]\nparams = { max_speed_m_s = 1e9 }\n"))
    refused("scenario: robot max_speed_m_s = 1e9", ["sim", s, "--out", str(scratch / "o")], "MAX_ROBOT_SPEED_M_S")

    for key, section, value in [
        ("max_speed_m_s", "limits", "1e9"),
        ("detect_every", "recognition", "4294967295"),
        ("waypoint_spacing_m", "path", "1e-9"),
    ]:
        cfg = scratch / f"robot_{key}.toml"
        cfg.write_text(f"[{section}]\n{key} = {value}\n")
        refused(f"robot config: [{section}] {key} = {value}",
                ["demo", "--no-cnn", "--config", str(cfg), "--out", str(scratch / "o")], f"[{section}] {key} =")

    csv = scratch / "million.csv"
    with csv.open("w") as f:
        f.write("t,x,y\n")
        for i in range(1_000_000):
            f.write(f"{i * 0.01:.2f},{i * 0.001:.3f},0\n")
    refused("`path loess` of 1e6 points", ["path", "loess", str(csv)], "MAX_LOESS_WORK")

    # --- Report -----------------------------------------------------------------------
    failed = [row for row in rows if not row["pass"]]
    if args.markdown:
        print("| probe | expected | exit | peak RSS (MB) | time (s) | outcome | pass |")
        print("| --- | --- | --- | ---: | ---: | --- | --- |")
        for row in rows:
            outcome = row["outcome"].replace("|", "\\|")
            print(f"| {row['probe']} | {row['expected']} | {row['exit']} | {row['peak_mb']:.0f} | {row['seconds']:.1f} | {outcome} | {'yes' if row['pass'] else 'NO'} |")
    else:
        width = max(len(row["probe"]) for row in rows)
        print(f"{'probe':{width}}  {'expected':8}  {'exit':9}  {'peak MB':>7}  {'time s':>6}  pass  outcome")
        for row in rows:
            print(f"{row['probe']:{width}}  {row['expected']:8}  {row['exit']:9}  {row['peak_mb']:7.0f}  {row['seconds']:6.1f}  "
                  f"{'yes ' if row['pass'] else 'NO  '}  {row['outcome']}")
    print(f"{len(rows) - len(failed)} passed, {len(failed)} failed")
    if not args.keep:
        import shutil
        shutil.rmtree(scratch, ignore_errors=True)
    sys.exit(1 if failed else 0)


def _cmdline_mentions(proc_dir, text):
    try:
        return text.encode() in (proc_dir / "cmdline").read_bytes()
    except OSError:
        return False


if __name__ == "__main__":
    main()

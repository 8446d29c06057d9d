#!/usr/bin/env python3
"""Writes ros2_python.mcap: one message of each ROS 2 type footsteps-io decodes, written by
the Python `mcap` + `mcap-ros2-support` packages (the reference CDR encoder), so that the
Rust decoder is tested against an independent implementation.

Run once, from a virtual environment outside the repository:
    python3 -m venv /work/io-venv && /work/io-venv/bin/pip install mcap mcap-ros2-support
    /work/io-venv/bin/python testdata/io/make_ros2_fixture.py testdata/io/ros2_python.mcap

The values below are asserted by crates/footsteps-io/tests/ros2_python_fixture.rs.
The definitions follow the ROS 2 interface files (comments, defaults and constants
included where ROS has them, to exercise the schema parser).
"""
import math
import struct
import sys
import zlib

from mcap.writer import CompressionType
from mcap_ros2.writer import Writer

SEP = "=" * 80 + "\n"

DEFS = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
    "builtin_interfaces/Duration": "int32 sec\nuint32 nanosec\n",
    "std_msgs/Header": "# Standard metadata\nbuiltin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/String": "string data\n",
    "std_msgs/Bool": "bool data\n",
    "std_msgs/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "geometry_msgs/Pose": "Point position\nQuaternion orientation\n",
    "geometry_msgs/PoseStamped": "std_msgs/Header header\nPose pose\n",
    "geometry_msgs/PoseWithCovariance": "Pose pose\nfloat64[36] covariance\n",
    "geometry_msgs/PoseWithCovarianceStamped": "std_msgs/Header header\nPoseWithCovariance pose\n",
    "geometry_msgs/Twist": "Vector3 linear\nVector3 angular\n",
    "geometry_msgs/TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
    "geometry_msgs/Transform": "Vector3 translation\nQuaternion rotation\n",
    "geometry_msgs/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
    "nav_msgs/Odometry": "std_msgs/Header header\nstring child_frame_id\n"
    "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
    "nav_msgs/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
    "sensor_msgs/LaserScan": "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\n"
    "float32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\nfloat32 range_min\n"
    "float32 range_max\nfloat32[] ranges\nfloat32[] intensities\n",
    "sensor_msgs/Image": "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
    "uint8 is_bigendian\nuint32 step\nuint8[] data\n",
    "sensor_msgs/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
    "sensor_msgs/RegionOfInterest": "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n",
    "sensor_msgs/CameraInfo": "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
    "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\n"
    "RegionOfInterest roi\n",
    "visualization_msgs/UVCoordinate": "float32 u\nfloat32 v\n",
    "visualization_msgs/MeshFile": "string filename\nuint8[] data\n",
    "visualization_msgs/Marker": "int32 ARROW=0\nint32 LINE_STRIP=4\nint32 ADD=0\n"
    "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n"
    "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n"
    "bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\n"
    "string texture_resource\nsensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\n"
    "string text\nstring mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n",
    "visualization_msgs/MarkerArray": "Marker[] markers\n",
}


def deps(name, out):
    pkg = name.split("/")[0]
    for line in DEFS[name].splitlines():
        words = line.split("#")[0].split()
        # Skip blank lines, comments and constants (`int32 NAME=value`).
        if len(words) < 2 or "=" in words[1]:
            continue
        t = words[0].split("[")[0]
        if t in ("bool", "int32", "uint32", "uint8", "float32", "float64", "string"):
            continue
        full = t if "/" in t else f"{pkg}/{t}"
        if full not in out:
            out.append(full)
            deps(full, out)
    return out


def schema(name):
    text = DEFS[name]
    for d in deps(name, []):
        text += SEP + "MSG: " + d + "\n" + DEFS[d]
    pkg, typ = name.split("/")
    return f"{pkg}/msg/{typ}", text


def png_rgb(width, height, pixels):
    """A minimal 8-bit RGB PNG (no filter), so no imaging library is needed."""
    raw = b"".join(b"\x00" + bytes(pixels[y * width * 3:(y + 1) * width * 3]) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def header(sec, nanosec, frame):
    return {"stamp": {"sec": sec, "nanosec": nanosec}, "frame_id": frame}


def yaw_q(yaw):
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


def main(path):
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.NONE)
        schemas = {}

        def put(topic, typ, msg, t_ns):
            if typ not in schemas:
                name, text = schema(typ)
                schemas[typ] = w.register_msgdef(name, text)
            w.write_message(topic, schemas[typ], msg, log_time=t_ns, publish_time=t_ns)

        t = 100_250_000_000
        h = header(100, 250_000_000, "laser")
        put("/scan", "sensor_msgs/LaserScan", {
            "header": h, "angle_min": -1.5, "angle_max": 1.5, "angle_increment": 0.75,
            "time_increment": 0.0, "scan_time": 0.1, "range_min": 0.1, "range_max": 20.0,
            "ranges": [1.0, 2.5, float("inf"), float("nan"), 3.25], "intensities": [],
        }, t)
        cov = [0.0] * 36
        cov[0], cov[7], cov[35], cov[1], cov[6] = 0.01, 0.02, 0.03, 0.005, 0.005
        tcov = [0.0] * 36
        tcov[0], tcov[35] = 0.04, 0.05
        put("/odom", "nav_msgs/Odometry", {
            "header": header(100, 260_000_000, "odom"), "child_frame_id": "base_link",
            "pose": {"pose": {"position": {"x": 1.0, "y": 2.0, "z": 0.0}, "orientation": yaw_q(0.5)}, "covariance": cov},
            "twist": {"twist": {"linear": {"x": 0.4, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": -0.2}},
                      "covariance": tcov},
        }, t + 10_000_000)
        put("/cmd_vel", "geometry_msgs/Twist", {"linear": {"x": 0.7}, "angular": {"z": 0.3}}, t + 20_000_000)
        lcov = [0.0] * 36
        lcov[0], lcov[7] = 0.09, 0.16
        put("/footsteps/leader", "geometry_msgs/PoseWithCovarianceStamped", {
            "header": header(100, 270_000_000, "odom"),
            "pose": {"pose": {"position": {"x": 3.0, "y": -1.0, "z": 0.0}, "orientation": yaw_q(-1.0)}, "covariance": lcov},
        }, t + 30_000_000)
        put("/footsteps/path", "nav_msgs/Path", {
            "header": header(100, 280_000_000, "odom"),
            "poses": [{"header": header(100, 280_000_000, "odom"),
                       "pose": {"position": {"x": float(i), "y": 0.5 * i, "z": 0.0}, "orientation": yaw_q(0.1 * i)}}
                      for i in range(3)],
        }, t + 40_000_000)
        put("/robot_pose", "geometry_msgs/PoseStamped", {
            "header": header(100, 290_000_000, "world"),
            # No orientation given: the schema default (w = 1) applies.
            "pose": {"position": {"x": -2.0, "y": 4.0, "z": 0.0}},
        }, t + 50_000_000)
        put("/footsteps/state", "std_msgs/String", {"data": "following leader"}, t + 60_000_000)
        put("/footsteps/alarm", "std_msgs/Bool", {"data": True}, t + 70_000_000)
        pixels = [(3 * i + c) % 256 for i in range(12) for c in range(3)]
        put("/camera/color/image_raw", "sensor_msgs/Image", {
            "header": header(100, 300_000_000, "camera"), "height": 3, "width": 4, "encoding": "rgb8",
            "is_bigendian": 0, "step": 12, "data": bytes(pixels),
        }, t + 80_000_000)
        depth = b"".join(struct.pack("<f", 0.5 + 0.25 * i) for i in range(12))
        put("/camera/aligned_depth_to_color/image_raw", "sensor_msgs/Image", {
            "header": header(100, 300_000_000, "camera"), "height": 3, "width": 4, "encoding": "32FC1",
            "is_bigendian": 0, "step": 16, "data": depth,
        }, t + 80_000_000)
        put("/camera/color/camera_info", "sensor_msgs/CameraInfo", {
            "header": header(100, 300_000_000, "camera"), "height": 3, "width": 4, "distortion_model": "plumb_bob",
            "d": [0.0] * 5, "k": [2.0, 0.0, 2.0, 0.0, 2.5, 1.5, 0.0, 0.0, 1.0],
            "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            "p": [2.0, 0.0, 2.0, 0.0, 0.0, 2.5, 1.5, 0.0, 0.0, 0.0, 1.0, 0.0],
            "binning_x": 0, "binning_y": 0,
            "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
        }, t + 80_000_000)
        put("/camera/color/image_raw/compressed", "sensor_msgs/CompressedImage", {
            "header": header(100, 300_000_000, "camera"), "format": "png", "data": png_rgb(4, 3, pixels),
        }, t + 80_000_000)
        put("/footsteps/boxes", "visualization_msgs/MarkerArray", {"markers": [{
            "header": header(100, 300_000_000, "camera"), "ns": "people", "id": 7, "type": 4, "action": 0,
            "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}}, "scale": {"x": 0.02, "y": 0.0, "z": 0.0},
            "color": {"r": 0.1, "g": 0.9, "b": 0.2, "a": 1.0}, "lifetime": {"sec": 0, "nanosec": 0},
            "frame_locked": False,
            "points": [{"x": -0.5, "y": -1.0, "z": 2.0}, {"x": 0.5, "y": -1.0, "z": 2.0}],
            "colors": [], "texture_resource": "", "texture": {"header": header(0, 0, ""), "format": "", "data": b""},
            "uv_coordinates": [], "text": "leader", "mesh_resource": "",
            "mesh_file": {"filename": "", "data": b""}, "mesh_use_embedded_materials": False,
        }]}, t + 90_000_000)
        put("/tf", "tf2_msgs/TFMessage", {"transforms": [{
            "header": header(100, 310_000_000, "odom"), "child_frame_id": "base_link",
            "transform": {"translation": {"x": 1.0, "y": 2.0, "z": 0.0}, "rotation": yaw_q(0.5)},
        }]}, t + 100_000_000)
        w.finish()


def compressed(path):
    """A zstd-compressed file, which footsteps-io must refuse with a clear message."""
    with open(path, "wb") as f:
        w = Writer(f, compression=CompressionType.ZSTD)
        name, text = schema("std_msgs/String")
        w.write_message("/chatter", w.register_msgdef(name, text), {"data": "hello"}, log_time=1, publish_time=1)
        w.finish()


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "ros2_python.mcap"
    main(out)
    compressed(out.replace(".mcap", "_zstd.mcap"))

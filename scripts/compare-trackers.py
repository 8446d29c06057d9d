#!/usr/bin/env python3
"""Runs OpenCV's trackers (the anchor script ../shared/anchors/trackers.py) and
`footsteps track` interleaved on the same sequences, so that a shared machine's load hits
both alike, and prints fps, IoU and lost frames side by side (docs/benchmarks/trackers.md).

Usage:
  compare-trackers.py FOOTSTEPS_BINARY SYNTH_SEQ_DIR [--reps 3] [--trackers mosse,kcf,csrt]
                      [--python PYTHON_WITH_CV2] [-o OUT.json]
SYNTH_SEQ_DIR is the output of `make_sequence.py --out DIR --ext jpg` (seed 3); the tennis
clip is ../shared/data/video/tennis, started from TensorFlow's detector box on frame 0 and
scored against its boxes on frames 20, 40 and 69 (../shared/reference/ssd/detections.json).
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.normpath(os.path.join(HERE, "../../shared"))
ANCHOR = os.path.join(SHARED, "anchors/trackers.py")
TENNIS = os.path.join(SHARED, "data/video/tennis")
TENNIS_INIT = "316.41,118.09,116.78,244.36"


def iou(a, b):
    ix = max(0.0, min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = a[2] * a[3] + b[2] * b[3] - inter
    return inter / union if union > 0 else 0.0


def detector_boxes():
    """TensorFlow's first detection on tennis frames 20, 40, 69, as x, y, w, h in pixels."""
    ref = json.load(open(os.path.join(SHARED, "reference/ssd/detections.json")))["images"]
    boxes = {}
    for frame in (20, 40, 69):
        im = ref[f"{frame:05d}.jpg"]
        y0, x0, y1, x1 = im["detections"][0]["box_yxyx"]
        w, h = im["width"], im["height"]
        boxes[frame] = [x0 * w, y0 * h, (x1 - x0) * w, (y1 - y0) * h]
    return boxes


def synth_scores(seq, boxes, lost):
    vis = json.load(open(os.path.join(seq, "meta.json")))["visible_fraction"]
    truth = [[float(v) for v in line.split(",")]
             for line in open(os.path.join(seq, "groundtruth.txt")) if line.strip()]
    occluded = [i for i, v in enumerate(vis) if v < 1.0 and i > 0]
    after = [i for i in range(len(truth)) if i > occluded[-1]]
    ious = [iou(b, t) for b, t in zip(boxes, truth)]
    lost_frames = [i for i, flag in enumerate(lost) if flag]
    return {"mean_iou": statistics.mean(ious[1:]),
            "iou_occluded": statistics.mean(ious[i] for i in occluded),
            "iou_after": statistics.mean(ious[i] for i in after),
            "lost": len(lost_frames),
            "lost_span": [lost_frames[0], lost_frames[-1]] if lost_frames else None}


def tennis_scores(boxes, lost, reference):
    scores = {f"iou_{f}": iou(boxes[f], reference[f]) for f in reference}
    scores["lost"] = sum(lost)
    return scores


def run_opencv(python, seq, tracker, init, scratch):
    out = os.path.join(scratch, "opencv.json")
    cmd = [python, ANCHOR, seq, "--trackers", tracker, "--threads", "1", "--reps", "1", "-o", out]
    if init:
        cmd += ["--init", init]
    subprocess.run(cmd, check=True, capture_output=True)
    r = json.load(open(out))["trackers"][tracker]
    return r["fps"], r["boxes_xywh"], [not ok for ok in r["ok"]]


def run_rust(binary, seq, tracker, init):
    cmd = [binary, "track", seq, "--tracker", tracker, "--json"]
    if init:
        cmd += ["--init", init]
    r = json.loads(subprocess.run(cmd, check=True, capture_output=True).stdout)
    frames = r["per_frame"]
    return r["fps"], [[f["x"], f["y"], f["w"], f["h"]] for f in frames], [f["lost"] for f in frames]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("binary")
    ap.add_argument("synth")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--trackers", default="mosse,kcf,csrt")
    ap.add_argument("--python", default="python3", help="a python that imports cv2 5.1")
    ap.add_argument("-o", "--output")
    a = ap.parse_args()
    reference = detector_boxes()
    results = {}
    with tempfile.TemporaryDirectory() as scratch:
        for rep in range(a.reps):
            for tracker in a.trackers.split(","):
                for seq_name, seq, init in (("synth", a.synth, None), ("tennis", TENNIS, TENNIS_INIT)):
                    for impl in ("opencv", "rust"):
                        load = open("/proc/loadavg").read().split()[0]
                        if impl == "opencv":
                            fps, boxes, lost = run_opencv(a.python, seq, tracker, init, scratch)
                        else:
                            fps, boxes, lost = run_rust(a.binary, seq, tracker, init)
                        entry = results.setdefault(f"{seq_name}/{impl}/{tracker}", {"fps": [], "load": []})
                        entry["fps"].append(round(fps, 1))
                        entry["load"].append(float(load))
                        if seq_name == "synth":
                            entry.update(synth_scores(seq, boxes, lost))
                        else:
                            entry.update(tennis_scores(boxes, lost, reference))
                        print(seq_name, impl, tracker, rep, round(fps, 1), load, flush=True)
    for key, entry in results.items():
        entry["fps_median"] = statistics.median(entry["fps"])
        print(key, json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in entry.items()}))
    if a.output:
        json.dump(results, open(a.output, "w"), indent=1)


if __name__ == "__main__":
    main()
